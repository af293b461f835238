//! `biped run`: one walk (with its events), its one-line JSON summary, and with `--out` the
//! summary, the trace and the paper's figures; or two walks compared (`--compare`, or a link that
//! carries its comparison run as `a=`), with both summaries, the A/B table and figures with both
//! runs overlaid.

use super::output::{self, check_space, Staged};
use super::{preset_arg, CliError};
use crate::figures::{self, FigureInput, Format, Overlay};
use crate::video::Recorder;
use biped_core::compare::compare;
use biped_core::preset::{comparison_fragment, Preset};
use biped_core::run;
use biped_core::sample::Sample;
use biped_core::trace::{csv_header, csv_row};
use biped_core::walk::Walker;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Figures are drawn from at most this much of the walk (the trace always has all of it), s.
const FIGURE_SPAN: f64 = 600.0;

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// A built-in preset (paper, paper-position-control, paper-pure-sign, flat, rough-steps,
    /// slow, fast, vertical-risers, robust, paper-hard-ground), or a share link / its fragment
    /// (events `e=…` included; a link with `a=…` is a comparison and runs both).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Compare with this run: --preset is run A, this one run B. Prints both summaries and the
    /// A/B table; with --out, both traces and figures with both runs overlaid.
    #[arg(long, value_name = "LINK_B")]
    compare: Option<String>,
    /// Simulated time, s (default: the link's stop time, else 20; both runs of a comparison).
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Override a parameter, KEY=VALUE, or add an event, e=T:KEY=VALUE or e=T:push=IX,IY,DUR
    /// (repeatable; keys in the README; applies to --preset).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Write summary.json, trace.csv and the figures into this directory (a comparison: a/ and
    /// b/ with each run's files, and the overlaid figures). An earlier run's directory is
    /// replaced as a whole once the new one is complete.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Base URL of the share link in the summary.
    #[arg(long, default_value = super::DEFAULT_BASE_URL)]
    base_url: String,
    /// With --out: `svg` also writes the figures as SVG beside the PNGs.
    #[arg(long, value_name = "FORMAT", default_value = "png", value_parser = ["png", "svg"])]
    figures: String,
    /// Render the walk as an animated GIF: the walker, the ground and the contact forces, for
    /// papers and slides (one run, not a comparison).
    #[arg(long, value_name = "FILE.gif")]
    video: Option<PathBuf>,
    /// Frames per second of simulated time in --video (1 to 50; real time when played).
    #[arg(long, default_value_t = 25, requires = "video")]
    fps: u32,
}

use biped_core::run::SUMMARY_SCHEMA;

/// Every name `--out` holds (either kind of run), for [`Staged::begin`].
fn out_names() -> Vec<&'static str> {
    let mut names = vec!["summary.json", "trace.csv", "steps.csv", "a", "b"];
    names.extend(figures::FILES);
    names.extend(figures::SVG_FILES);
    names
}

/// Bytes of `trace.csv` per control sample, about (0.92 kB measured for `paper`; errs high).
const TRACE_ROW_BYTES: u64 = 1_100;
/// Room for the figures, `steps.csv` and `summary.json`.
const FIXED_BYTES: u64 = 5_000_000;

/// The disk `--out` needs for walks of these durations at this control period.
fn space_needed(walks: &[(f64, f64)]) -> (u64, String) {
    let samples: f64 = walks.iter().map(|(d, cdt)| (d / cdt).ceil()).sum();
    (
        (samples * TRACE_ROW_BYTES as f64) as u64 + FIXED_BYTES,
        format!("{samples:.0} rows of trace.csv"),
    )
}

pub fn run(a: RunArgs) -> Result<(), CliError> {
    if a.figures == "svg" && a.out.is_none() {
        return Err(CliError::Usage(
            "--figures svg writes into the --out directory: give --out DIR",
        ));
    }
    let (main, named) = preset_arg::resolve_pair(&a.preset, &a.set)?;
    if a.video.is_some() && (a.compare.is_some() || named.is_some()) {
        return Err(CliError::Usage(
            "--video records one run: give it without --compare or a comparison link",
        ));
    }
    match (&a.compare, named) {
        (Some(_), Some(_)) => Err(CliError::Usage(
            "--preset already names a comparison run (a=…): give --compare or a link with a=, not both",
        )),
        (Some(b), None) => {
            let b = run::resolve(b).map_err(|e| CliError::input("--compare: ", e))?;
            comparison(&a, &main, &b)
        }
        // A comparison link shows run B and carries run A.
        (None, Some(other)) => comparison(&a, &other, &main),
        (None, None) => single(&a, &main),
    }
}

fn single(a: &RunArgs, preset: &Preset) -> Result<(), CliError> {
    let duration = run::duration(preset, a.duration).map_err(|e| CliError::input("--", e))?;
    let staged = match &a.out {
        Some(dir) => {
            let (need, what) = space_needed(&[(duration, preset.control.control_dt)]);
            check_space(dir, need, what)?;
            Some(Staged::begin(dir, "run", &out_names())?)
        }
        None => None,
    };
    let dir = staged.as_ref().map(|s| s.dir().to_path_buf());
    let mut recorder = match &a.video {
        Some(path) => Some(Recorder::new(
            path,
            &preset.setup(),
            a.fps,
            format!("preset {}", preset.base),
        )?),
        None => None,
    };
    let done = walk_one(
        preset,
        duration,
        dir.as_deref(),
        &a.base_url,
        "",
        recorder.as_mut(),
    )?;
    let mut json = done.json;
    if let (Some(r), Some(path)) = (recorder, &a.video) {
        let every = r.every();
        let frames = r.finish()?;
        json["video"] = serde_json::json!({
            "file": path.display().to_string(),
            "frames": frames,
            "fps": a.fps,
            "samples_per_frame": every,
        });
    }
    if let (Some(s), Some(dir)) = (staged, &dir) {
        let input = figure_input(preset, &done.samples, &done.walker, None);
        let figs = figures::write_all(dir, &input)?;
        json["figures"] = final_paths(&s, &figs).into();
        if a.figures == "svg" {
            let svg = figures::write_as(dir, &input, Format::Svg)?;
            json["figures_svg"] = final_paths(&s, &svg).into();
        }
        write_json(&dir.join("summary.json"), &json)?;
        s.commit()?;
    }
    output::print_json(&json)
}

/// The figures' paths as they will be once the staged directory is in place.
fn final_paths(s: &Staged, written: &[String]) -> Vec<String> {
    written
        .iter()
        .map(|p| {
            let name = std::path::Path::new(p)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            s.final_path(&name)
        })
        .collect()
}

fn comparison(a: &RunArgs, pa: &Preset, pb: &Preset) -> Result<(), CliError> {
    let da = run::duration(pa, a.duration).map_err(|e| CliError::input("A: --", e))?;
    let db = run::duration(pb, a.duration).map_err(|e| CliError::input("B: --", e))?;
    let staged = match &a.out {
        Some(dir) => {
            let (need, what) =
                space_needed(&[(da, pa.control.control_dt), (db, pb.control.control_dt)]);
            check_space(dir, need, what)?;
            Some(Staged::begin(dir, "run", &out_names())?)
        }
        None => None,
    };
    let dir = staged.as_ref().map(|s| s.dir().to_path_buf());
    let sub = |name: &str| dir.as_ref().map(|d| d.join(name));
    let (dir_a, dir_b) = (sub("a"), sub("b"));
    let ra = walk_one(pa, da, dir_a.as_deref(), &a.base_url, "A: ", None)?;
    let rb = walk_one(pb, db, dir_b.as_deref(), &a.base_url, "B: ", None)?;
    let table = compare(&ra.walker.summary(), &rb.walker.summary());
    let frag = comparison_fragment(pb, pa);
    let base = a.base_url.split('#').next().unwrap_or(&a.base_url);
    let mut json = serde_json::json!({
        "schema": SUMMARY_SCHEMA,
        "a": ra.json,
        "b": rb.json,
        "compare": table,
        "preset": frag,
        "link": format!("{base}#{frag}"),
    });
    if let (Some(s), Some(dir), Some(da), Some(db)) = (staged, &dir, &dir_a, &dir_b) {
        write_json(&da.join("summary.json"), &json["a"])?;
        write_json(&db.join("summary.json"), &json["b"])?;
        let overlay = Overlay {
            samples: &ra.samples,
            label: "A".into(),
        };
        let input = figure_input(pb, &rb.samples, &rb.walker, Some(overlay));
        let figs = figures::write_all(dir, &input)?;
        json["figures"] = final_paths(&s, &figs).into();
        if a.figures == "svg" {
            let svg = figures::write_as(dir, &input, Format::Svg)?;
            json["figures_svg"] = final_paths(&s, &svg).into();
        }
        write_json(&dir.join("summary.json"), &json)?;
        s.commit()?;
    }
    output::print_json(&json)
}

/// One finished walk: the walker, the samples kept for figures, its summary as JSON.
struct Walked {
    walker: Walker,
    samples: Vec<Sample>,
    json: serde_json::Value,
}

/// The summary as `biped run` reports it: the core's summary, the schema, the keys of earlier
/// releases beside their new names, and the run's duration, preset and link.
fn summary_json(
    walker: &Walker,
    duration: f64,
    preset: &Preset,
    base_url: &str,
) -> Result<serde_json::Value, CliError> {
    let json = biped_core::run::summary_json(&walker.summary(), duration, preset, base_url);
    Ok(json)
}

/// Walks `preset` for `duration` s; with `dir`, writes trace.csv and steps.csv there; with
/// `video`, hands it every sample. `who` prefixes error messages ("A: ", "B: " in a comparison).
fn walk_one(
    preset: &Preset,
    duration: f64,
    dir: Option<&Path>,
    base_url: &str,
    who: &str,
    mut video: Option<&mut Recorder>,
) -> Result<Walked, CliError> {
    let mut csv = match dir {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|e| CliError::io("create", dir, e))?;
            let path = dir.join("trace.csv");
            let f = std::fs::File::create(&path).map_err(|e| CliError::io("write", &path, e))?;
            let mut w = std::io::BufWriter::new(f);
            w.write_all(csv_header().as_bytes())
                .map_err(|e| CliError::io("write", &path, e))?;
            Some((w, path))
        }
        None => None,
    };
    let keep = dir.is_some();
    let mut samples: Vec<Sample> = Vec::new();
    let progress = (std::io::stderr().is_terminal() && duration >= 30.0).then(|| {
        let pb = indicatif::ProgressBar::new((duration * 1000.0) as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} simulating {msg} [{bar:30}] {percent}% ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    });
    let mut row = String::with_capacity(1024);
    let mut io_error: Option<std::io::Error> = None;
    let mut video_error: Option<crate::video::VideoError> = None;
    let walker = run::walk(preset, duration, |s| {
        if let Some(v) = video.as_deref_mut() {
            if video_error.is_none() {
                video_error = v.sample(s).err();
            }
        }
        if let Some((w, _)) = csv.as_mut() {
            if io_error.is_none() {
                row.clear();
                csv_row(&mut row, s);
                if let Err(e) = w.write_all(row.as_bytes()) {
                    io_error = Some(e);
                }
            }
        }
        if keep && s.time <= FIGURE_SPAN {
            samples.push(*s);
        }
        if let Some(pb) = &progress {
            if (s.time * 1000.0) as u64 % 250 == 0 {
                pb.set_position((s.time * 1000.0) as u64);
                pb.set_message(format!("{who}{:.1} s", s.time));
            }
        }
    })
    .map_err(|e| match e {
        biped_core::Error::Event { .. } => CliError::input(who, e),
        e => CliError::input(format!("{who}invalid preset: "), e),
    })?;
    if let Some(pb) = progress {
        pb.finish_and_clear();
    }
    if let Some(e) = video_error {
        return Err(e.into());
    }
    let json = summary_json(&walker, duration, preset, base_url)?;
    if let (Some(dir), Some((mut w, path))) = (dir, csv) {
        if let Some(e) = io_error {
            return Err(CliError::io("write", &path, e));
        }
        w.flush().map_err(|e| CliError::io("write", &path, e))?;
        output::write_file(dir, "steps.csv", steps_csv(&walker).as_bytes())?;
    }
    Ok(Walked {
        walker,
        samples,
        json,
    })
}

fn figure_input<'a>(
    preset: &Preset,
    samples: &'a [Sample],
    walker: &Walker,
    other: Option<Overlay<'a>>,
) -> FigureInput<'a> {
    let setup = preset.setup();
    let title = match &other {
        Some(o) => format!("preset {}, {} grey", preset.base, o.label),
        None => format!("preset {}", preset.base),
    };
    FigureInput {
        samples,
        summary: walker.summary(),
        y_des: setup.control.y_des,
        mu: setup.contact.mu,
        f_clip: setup.control.height.f_clip,
        torque_limit: setup.sim.torque_limit,
        title,
        other,
    }
}

fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), CliError> {
    std::fs::write(path, serde_json::to_string_pretty(v)? + "\n")
        .map_err(|e| CliError::io("write", path, e))
}

/// One row per step: touchdown time, duration, length, MSM time and speed, α, peak force.
fn steps_csv(w: &Walker) -> String {
    let mut s = String::from(
        "step,start_s,duration_s,length_m,msm_time_s,msm_speed_mps,alpha_rad,alpha_saturated,fy_peak_n\n",
    );
    for (i, r) in w.metrics.steps.iter().enumerate() {
        s.push_str(&format!(
            "{i},{},{},{},{},{},{},{},{}\n",
            r.start,
            r.duration,
            r.length,
            r.msm_time,
            r.msm_speed,
            r.alpha,
            r.alpha_saturated as u8,
            r.fy_peak
        ));
    }
    s
}
