//! The layout, run headless (egui without a window): at the sizes the browser tests use, every
//! plot fits with labels on its axes, the scene keeps room, the parameter panel keeps its width,
//! and a message moves nothing. The browser tests check the same from `window.biped.layout()`
//! on both backends; these run in `cargo test` in a fraction of a second.

use crate::app::session::link_history::{Memory, UrlSync};
use crate::app::TunerApp;
use eframe::egui::{self, Pos2, Rect, Vec2};

fn app() -> TunerApp {
    let mut a = TunerApp::with(
        UrlSync::new(Memory::default()),
        Box::<crate::app::session::library::Memory>::default(),
        "none".into(),
        "tests".into(),
        None,
    );
    // Four seconds of walk into the plots.
    for _ in 0..4000 {
        a.tuner.driver.step_once();
    }
    a
}

fn run(app: &mut TunerApp, ctx: &egui::Context, size: Vec2, frames: usize, t0: f64) {
    for i in 0..frames {
        let input = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(Pos2::ZERO, size)),
            time: Some(t0 + i as f64 / 30.0),
            ..Default::default()
        };
        let _ = ctx.run_ui(input, |ui| app.run_frame(ui));
    }
}

fn inside(outer: Rect, inner: Rect) -> bool {
    outer.expand(0.5).contains_rect(inner)
}

#[test]
fn every_plot_fits_with_labelled_axes_at_every_size() {
    for (w, h) in [
        (1280.0, 800.0),
        (390.0, 844.0),
        (1920.0, 1080.0),
        (640.0, 400.0),
    ] {
        let ctx = egui::Context::default();
        let mut a = app();
        run(&mut a, &ctx, Vec2::new(w, h), 6, 0.0);
        let r = &a.screen.report;
        let screen = r.screen;
        assert_eq!(r.plots.len(), 5, "{w}×{h}: {} plots", r.plots.len());
        // Plots scrolled out of view in a low window are skipped, so count those checked: a
        // window where every plot scrolled away would otherwise check nothing.
        let mut checked = 0;
        for p in &r.plots {
            // Below ~500 points of height the plots scroll (a visible scroll bar) instead.
            if h >= 500.0 {
                assert!(
                    inside(screen, p.rect),
                    "{w}×{h}: plot {} at {:?} leaves the window",
                    p.id,
                    p.rect
                );
            } else if !r.regions["plots"].contains_rect(p.frame) {
                continue; // scrolled out of view: egui does not draw its axes
            }
            assert!(
                p.y_ticks.len() >= 2,
                "{w}×{h}: plot {} has y labels {:?}",
                p.id,
                p.y_ticks
            );
            assert!(
                p.frame.height() >= 30.0,
                "{w}×{h}: plot {} is {} tall",
                p.id,
                p.frame.height()
            );
            checked += 1;
        }
        let want = if h >= 500.0 { 5 } else { 1 };
        assert!(
            checked >= want,
            "{w}×{h}: only {checked} of the plots were in view to check"
        );
        let lefts: Vec<f32> = r.plots.iter().map(|p| p.frame.left()).collect();
        assert!(
            lefts.iter().all(|l| (l - lefts[0]).abs() < 0.5),
            "{w}×{h}: the plots' data areas start at {lefts:?}: their time axes do not line up"
        );
        let low = r.plots.last().unwrap();
        if h >= 500.0 {
            assert!(
                low.x_ticks.len() >= 2,
                "{w}×{h}: time labels {:?}",
                low.x_ticks
            );
        }
        let scene = r.regions["scene"];
        assert!(
            scene.height() >= 100.0 && scene.width() >= 200.0,
            "{w}×{h}: scene {scene:?}"
        );
        assert!(inside(screen, r.regions["status"]), "{w}×{h}: status line");
        assert_eq!(r.narrow, w < super::shell::layout::NARROW_PX);
        if !r.narrow {
            let params = r.regions["params"];
            assert!(
                (params.width() - super::shell::layout::PARAMS_W).abs() < 2.0,
                "{w}×{h}: the parameter panel is {} wide",
                params.width()
            );
        }
    }
}

#[test]
fn a_message_or_an_edit_moves_nothing() {
    let ctx = egui::Context::default();
    let mut a = app();
    let size = Vec2::new(1280.0, 800.0);
    run(&mut a, &ctx, size, 6, 0.0);
    let before = a.screen.report.regions.clone();
    let plots: Vec<Rect> = a.screen.report.plots.iter().map(|p| p.rect).collect();
    a.tuner.messages.warn("a very long message ".repeat(20));
    a.tuner.driver.show_indicators_for_tests(Some(1.234));
    run(&mut a, &ctx, size, 3, 1.0);
    for (name, r) in &before {
        if *name == "message" {
            continue;
        }
        assert_eq!(
            a.screen.report.regions[name], *r,
            "{name} moved when a message came"
        );
    }
    let after: Vec<Rect> = a.screen.report.plots.iter().map(|p| p.rect).collect();
    assert_eq!(plots, after, "the plots moved");
    assert_eq!(
        a.screen.report.regions["status"].height(),
        before["status"].height()
    );
}

#[test]
fn typed_values_out_of_range_are_clamped_with_a_message() {
    let p = biped_core::preset::param("kv").unwrap();
    let (v, msg) = super::panel::clamp_typed(p, 50.0);
    assert_eq!(v, p.max);
    let msg = msg.expect("a message");
    assert!(
        msg.contains("50") && msg.contains("10") && msg.contains("above"),
        "{msg}"
    );
    let (v, msg) = super::panel::clamp_typed(p, 1.25);
    assert_eq!((v, msg), (1.25, None));
    let (v, msg) = super::panel::clamp_typed(p, -3.0);
    assert_eq!(v, p.min);
    assert!(msg.unwrap().contains("below"));
}
