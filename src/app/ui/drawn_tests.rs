//! What the UI draws, read back from egui's output (the text shapes of headless frames in many
//! states: wide and narrow, help, the shortcut sheet, the map, push and auto-tune windows, a link's
//! notices) and from its sources (every string literal of the app, every label, unit and
//! description of the parameter registry and the presets, every command in every state — the
//! tooltips and menus a frame does not show unless hovered or opened):
//! - every character has a glyph in the fonts the app loads (egui's and the bundled symbols, not
//!   the browser's fallback rasterizer, which the desktop lacks);
//! - in either theme every text colour a frame draws has AA contrast against that theme's
//!   panel and window fills: no text of the other theme (the mixed look of a half-applied theme).

use super::theme;
use crate::app::command::Command;
use crate::app::session::link_history::{Memory, UrlSync};
use crate::app::session::view::ThemeChoice;
use crate::app::TunerApp;
use eframe::egui::{self, Color32, FontFamily, FontId, Pos2, Rect, Theme, Vec2};

/// A run of text as drawn: its characters, family and colour, and where it came from.
struct Run {
    text: String,
    family: FontFamily,
    color: Color32,
    from: String,
}

fn app() -> TunerApp {
    let mut a = TunerApp::with(
        UrlSync::new(Memory::default()),
        Box::<crate::app::session::library::Memory>::default(),
        "none".into(),
        "tests".into(),
        None,
    );
    for _ in 0..2000 {
        a.tuner.driver.step_once();
    }
    a
}

fn collect(shape: &egui::Shape, from: &str, out: &mut Vec<Run>) {
    match shape {
        egui::Shape::Vec(v) => v.iter().for_each(|s| collect(s, from, out)),
        egui::Shape::Text(t) => {
            let job = &t.galley.job;
            for s in &job.sections {
                let color = match t.override_text_color {
                    Some(c) => c,
                    None if s.format.color == Color32::PLACEHOLDER => t.fallback_color,
                    None => s.format.color,
                };
                out.push(Run {
                    text: job.text[s.byte_range.start.0..s.byte_range.end.0].to_string(),
                    family: s.format.font_id.family.clone(),
                    color: color.gamma_multiply(t.opacity_factor),
                    from: from.to_string(),
                });
            }
        }
        _ => {}
    }
}

/// The text runs of a few frames of `a` at `size` in `system` theme.
fn frames(a: &mut TunerApp, ctx: &egui::Context, size: Vec2, from: &str) -> Vec<Run> {
    let mut out = Vec::new();
    for i in 0..4 {
        let input = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, size)),
            time: Some(i as f64 / 30.0),
            system_theme: Some(Theme::Light),
            ..Default::default()
        };
        let output = ctx.run_ui(input, |ui| a.run_frame(ui));
        if i == 3 {
            for s in &output.shapes {
                collect(&s.shape, from, &mut out);
            }
        }
    }
    out
}

/// A state of the app worth a look: its name, the window's size and how to get there.
type State = (&'static str, Vec2, fn(&mut TunerApp));

/// Every state worth a look, each as a few frames: the text runs they draw, in `choice`.
fn drawn(choice: ThemeChoice) -> (egui::Context, Vec<Run>) {
    let ctx = egui::Context::default();
    super::install(&ctx);
    let mut out = Vec::new();
    let wide = Vec2::new(1280.0, 800.0);
    let narrow = Vec2::new(390.0, 844.0);
    let states: [State; 8] = [
        ("wide", wide, |_| {}),
        ("help", wide, |a| a.tuner.view.help = true),
        ("sheet", wide, |a| a.tuner.view.shortcuts = true),
        ("map window", wide, |a| a.tuner.map.open = true),
        ("push window", wide, |a| a.tuner.push.open = true),
        ("tune window", wide, |a| a.tuner.tune.open = true),
        ("notices", wide, |a| {
            a.tuner.open_link("preset=paper&kv=nonsense&zz=1")
        }),
        ("narrow drawer", narrow, |a| a.tuner.view.drawer_open = true),
    ];
    for (name, size, setup) in states {
        let mut a = app();
        a.tuner.set_theme(choice);
        // The first frame takes the window's size (the narrow layout closes the drawer then).
        let _ = frames(&mut a, &ctx, size, name);
        setup(&mut a);
        out.extend(frames(&mut a, &ctx, size, name));
    }
    (ctx, out)
}

/// String literals of a Rust source (outside comments), roughly lexed: enough for ours.
fn literals(src: &str) -> Vec<String> {
    let b: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            '/' if b.get(i + 1) == Some(&'/') => {
                while i < b.len() && b[i] != '\n' {
                    i += 1;
                }
            }
            '/' if b.get(i + 1) == Some(&'*') => {
                while i + 1 < b.len() && !(b[i] == '*' && b[i + 1] == '/') {
                    i += 1;
                }
                i += 2;
            }
            '\'' if b.get(i + 1) == Some(&'\\') => {
                i += 2;
                while i < b.len() && b[i] != '\'' {
                    i += 1;
                }
                i += 1;
            }
            '\'' if b.get(i + 2) == Some(&'\'') => i += 3,
            '"' => {
                let mut s = String::new();
                i += 1;
                while i < b.len() && b[i] != '"' {
                    if b[i] == '\\' {
                        // An escape: \" \\ \' stand for themselves; \n, \u{…} are ASCII in
                        // the source, nothing to draw.
                        i += 1;
                        if let Some(c @ ('"' | '\\' | '\'')) = b.get(i) {
                            s.push(*c);
                        }
                    } else {
                        s.push(b[i]);
                    }
                    i += 1;
                }
                out.push(s);
                i += 1;
            }
            _ => i += 1,
        }
    }
    out
}

fn sources(dir: &std::path::Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            let text = std::fs::read_to_string(&p).unwrap();
            let name = p.display().to_string();
            out.extend(literals(&text).into_iter().map(|s| (name.clone(), s)));
        }
    }
}

/// Every string the UI can show that a frame above does not draw: commands in every state
/// (labels, tooltips, keys), the shortcut sheet, the registry and presets, and every string
/// literal of the app and the core (tooltips, menus, messages, notices, fall reasons).
fn listed() -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut t = app().tuner;
    for choice in ThemeChoice::ALL {
        t.set_theme(*choice);
        for playing in [false, true] {
            t.driver.set_playing(playing);
            for c in Command::ALL {
                out.push(("command label".into(), c.label(&t).to_string()));
                out.push(("command tooltip".into(), c.tooltip()));
            }
        }
    }
    for (section, rows) in super::shell::keys::sheet() {
        out.push(("shortcut sheet".into(), section.to_string()));
        for r in rows {
            out.push(("shortcut sheet".into(), format!("{} {}", r.keys, r.action)));
        }
    }
    for g in biped_core::preset::GROUPS {
        out.push(("registry group".into(), g.title.to_string()));
    }
    for p in biped_core::preset::PARAMS {
        for s in [p.label, p.unit, p.doc, p.eq] {
            out.push((format!("registry {}", p.key), s.to_string()));
        }
    }
    for b in biped_core::preset::BUILTINS {
        out.push((
            format!("preset {}", b.name),
            format!("{} {}", b.name, b.doc),
        ));
    }
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    sources(&root.join("src/app"), &mut out);
    sources(&root.join("core/src"), &mut out);
    out
}

fn missing(ctx: &egui::Context, family: &FontFamily, text: &str) -> Vec<char> {
    let font = FontId::new(12.0, family.clone());
    ctx.fonts_mut(|f| {
        text.chars()
            .filter(|c| !c.is_control() && !f.has_glyph(&font, *c))
            .collect()
    })
}

#[test]
fn every_character_the_ui_draws_has_a_glyph() {
    let (ctx, runs) = drawn(ThemeChoice::System);
    let mut bad = Vec::new();
    let mut chars = 0;
    for r in &runs {
        chars += r.text.chars().count();
        for c in missing(&ctx, &r.family, &r.text) {
            bad.push(format!(
                "{c:?} U+{:04X} in {:?} ({}, {:?})",
                c as u32, r.text, r.from, r.family
            ));
        }
    }
    for (from, text) in listed() {
        chars += text.chars().count();
        for c in missing(&ctx, &FontFamily::Proportional, &text) {
            bad.push(format!("{c:?} U+{:04X} in {text:?} ({from})", c as u32));
        }
    }
    bad.sort();
    bad.dedup();
    assert!(chars > 50_000, "only {chars} characters looked at");
    assert!(
        bad.is_empty(),
        "{} characters without a glyph in the loaded fonts:\n{}",
        bad.len(),
        bad.join("\n")
    );
    // The symbols egui's own fonts lack come from the bundled font.
    let font = FontId::proportional(12.0);
    for c in [
        '↺', '↶', '↷', '←', '→', '▲', '▼', '⊕', '✔', '✕', '☰', '⋯', '●', '■', 'ᵀ',
    ] {
        assert!(ctx.fonts_mut(|f| f.has_glyph(&font, c)), "{c}");
    }
}

#[test]
fn the_string_lexer_reads_literals_and_skips_comments() {
    let src =
        "// \"no\"\nlet a = \"θ ↺\"; /* \"no\" */ let c = '\"'; let d = 'x'; f::<'a>(\"→\\\"\");";
    assert_eq!(literals(src), vec!["θ ↺".to_string(), "→\"".to_string()]);
}

#[test]
fn every_text_drawn_in_a_theme_is_that_theme_s_and_readable() {
    for (choice, p) in [
        (ThemeChoice::Light, &theme::LIGHT),
        (ThemeChoice::Dark, &theme::DARK),
    ] {
        let (ctx, runs) = drawn(choice);
        assert_eq!(
            ctx.global_style().visuals,
            theme::visuals(p),
            "{choice:?}: egui draws with another style"
        );
        let mut bad = Vec::new();
        let mut looked = 0;
        for r in runs.iter().filter(|r| !r.text.trim().is_empty()) {
            // Disabled widgets are drawn translucent (WCAG exempts inactive controls).
            if r.color.a() < 255 {
                continue;
            }
            looked += 1;
            for (name, fill) in [("background", p.background), ("window", p.window)] {
                let c = theme::contrast(r.color, fill);
                if c < 4.5 {
                    bad.push(format!(
                        "{choice:?}: {:?} in {:?} on {name}: {c:.2}:1 ({})",
                        r.text, r.color, r.from
                    ));
                }
            }
        }
        bad.sort();
        bad.dedup();
        assert!(looked > 500, "{choice:?}: only {looked} runs");
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }
}

/// Where the texts of `shape` are drawn.
fn text_rects(shape: &egui::Shape, out: &mut Vec<(Rect, String)>) {
    match shape {
        egui::Shape::Vec(v) => v.iter().for_each(|s| text_rects(s, out)),
        egui::Shape::Text(t) => {
            let r = t.galley.rect.translate(t.pos.to_vec2());
            out.push((r, t.galley.job.text.clone()));
        }
        _ => {}
    }
}

/// The toolbar keeps to its line at every width: no button (the theme's, the last, included) is
/// pushed past the window's right edge, where it could not be clicked.
#[test]
fn the_toolbar_fits_the_window_at_every_width() {
    // Each side of the narrow layout (700), of the windows' buttons (950) and of the full line
    // (1380; less the panel's margins).
    let widths = [
        390.0, 699.0, 700.0, 949.0, 966.0, 1000.0, 1280.0, 1395.0, 1396.0, 1400.0, 1920.0,
    ];
    for w in widths {
        let ctx = egui::Context::default();
        super::install(&ctx);
        let mut a = app();
        let size = Vec2::new(w, 800.0);
        let mut shapes = Vec::new();
        for i in 0..4 {
            let input = egui::RawInput {
                screen_rect: Some(Rect::from_min_size(Pos2::ZERO, size)),
                time: Some(i as f64 / 30.0),
                ..Default::default()
            };
            let output = ctx.run_ui(input, |ui| a.run_frame(ui));
            shapes = output.shapes;
        }
        let bar = a.screen.report.regions["toolbar"];
        let mut texts = Vec::new();
        for s in &shapes {
            text_rects(&s.shape, &mut texts);
        }
        let ours: Vec<_> = texts
            .iter()
            .filter(|(r, _)| bar.contains(r.center()))
            .collect();
        assert!(ours.len() >= 5, "{w}: {} texts in the toolbar", ours.len());
        for (r, text) in ours {
            assert!(
                r.right() <= w + 0.5,
                "{w} pt: {text:?} in the toolbar ends at {} pt, past the window",
                r.right()
            );
        }
        let theme = texts
            .iter()
            .any(|(_, t)| ["◐", "☀", "☾"].contains(&t.as_str()));
        let menu = texts.iter().any(|(_, t)| t == "⋯");
        assert!(
            theme || menu,
            "{w} pt: neither the theme's button nor the ⋯ menu"
        );
    }
}
