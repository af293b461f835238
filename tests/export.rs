//! The exports for papers, slides and other simulators, as a user runs them: `biped run --figures
//! svg` writes Figures 5–11 as SVG that parse as SVG documents, `biped run --video` a GIF that
//! decodes with one frame per 1/fps of the walk, `biped model --mjcf` the MuJoCo XML (checked in
//! MuJoCo by python/tests/test_mjcf.py).

mod common;

use common::{assert_one_line_error, biped, json, tmp};

#[test]
fn svg_figures_are_valid_svg_beside_the_pngs() {
    let dir = tmp("export", "svg");
    let d = dir.to_str().unwrap();
    let (code, out, err) = biped(&["run", "--duration", "2", "--out", d, "--figures", "svg"]);
    assert_eq!(code, 0, "{err}");
    let j = json(&out);
    let pngs = j["figures"].as_array().unwrap();
    let svgs = j["figures_svg"].as_array().unwrap();
    assert_eq!(pngs.len(), 7);
    assert_eq!(svgs.len(), 7);
    for (png, svg) in pngs.iter().zip(svgs) {
        let (png, svg) = (png.as_str().unwrap(), svg.as_str().unwrap());
        assert_eq!(png.trim_end_matches(".png"), svg.trim_end_matches(".svg"));
        assert!(std::path::Path::new(png).is_file());
        let text = std::fs::read_to_string(svg).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{svg}: {e}"));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg", "{svg}");
        assert_eq!(
            root.tag_name().namespace(),
            Some("http://www.w3.org/2000/svg")
        );
        assert_eq!(root.attribute("width"), Some("1100"));
        // Drawn, not empty: the curves are polylines or paths, the captions text.
        let drawn = doc
            .descendants()
            .filter(|n| matches!(n.tag_name().name(), "polyline" | "path" | "line"))
            .count();
        let captions: String = doc
            .descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter_map(|n| n.text())
            .collect();
        assert!(drawn > 10, "{svg}: {drawn} lines");
        assert!(captions.contains("Fig."), "{svg}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["figures_svg"], j["figures_svg"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_video_decodes_with_one_frame_per_period() {
    let dir = tmp("export", "gif");
    std::fs::create_dir_all(&dir).unwrap();
    let gif_path = dir.join("walk.gif");
    let g = gif_path.to_str().unwrap();
    let (code, out, err) = biped(&[
        "run",
        "--preset",
        "rough-steps",
        "--duration",
        "1.5",
        "--video",
        g,
        "--fps",
        "20",
    ]);
    assert_eq!(code, 0, "{err}");
    let j = json(&out);
    // Samples 0, 50, …, 1450 of 1500: 30 frames, 5 cs apart.
    assert_eq!(j["video"]["frames"], 30);
    assert_eq!(j["video"]["samples_per_frame"], 50);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    assert_eq!((dec.width(), dec.height()), (640, 360));
    let mut frames = 0;
    let mut first: Option<Vec<u8>> = None;
    let mut changed = false;
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.delay, 5);
        match &first {
            None => first = Some(f.buffer.to_vec()),
            Some(b) => changed |= b.as_slice() != &f.buffer[..],
        }
        frames += 1;
    }
    assert_eq!(frames, 30);
    assert!(changed, "the walker moves between frames");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_flags_refuse_what_they_cannot_do() {
    let (code, _, err) = biped(&["run", "--duration", "1", "--figures", "svg"]);
    assert_one_line_error(code, &err, "--out");
    let (code, _, err) = biped(&[
        "run",
        "--duration",
        "1",
        "--video",
        "/tmp/x.gif",
        "--compare",
        "flat",
    ]);
    assert_one_line_error(code, &err, "--video records one run");
    let (code, _, err) = biped(&[
        "run",
        "--duration",
        "1",
        "--video",
        "/tmp/x.gif",
        "--fps",
        "0",
    ]);
    assert_one_line_error(code, &err, "--fps");
    let (code, _, err) = biped(&["run", "--duration", "1", "--figures", "pdf"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn model_writes_mjcf_and_still_prints_the_dynamics() {
    let dir = tmp("export", "mjcf");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("biped.xml");
    let p = path.to_str().unwrap();
    let (code, out, err) = biped(&["model", "--mjcf", p]);
    assert_eq!(code, 0, "{err}");
    let j = json(&out);
    assert_eq!(j["mjcf"], p);
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(j["mjcf_bytes"], text.len());
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(doc.root_element().tag_name().name(), "mujoco");
    assert_eq!(
        doc.descendants()
            .filter(|n| n.tag_name().name() == "joint" && n.attribute("name").is_some())
            .count(),
        7
    );
    let (code, out, _) = biped(&[
        "model",
        "--mjcf",
        p,
        "--state",
        r#"{"q":[0,0,-0.364,0.792,-0.428,0.997,-0.54]}"#,
    ]);
    assert_eq!(code, 0);
    let j = json(&out);
    assert!(j["M"].is_array() && j["mjcf"] == p);
    let (code, _, err) = biped(&["model", "--mjcf", "/nonexistent-dir/x.xml"]);
    assert_one_line_error(code, &err, "--mjcf");
    let (code, _, _) = biped(&["model"]);
    assert_eq!(code, 2);
    let _ = std::fs::remove_dir_all(&dir);
}
