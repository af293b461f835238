//! The push test's window: the settings (phases, push duration, tolerance), Run / Stop,
//! progress, and the bars of the largest push survived at each phase (forward up, backward
//! down); a click on a bar opens the run of that push. The job is `jobs::push_test`.

use crate::app::tuner::Tuner;
use crate::app::ui::theme;
use biped_core::analysis::push::Search;
use eframe::egui::{self, RichText};
use egui_plot::{Bar, BarChart, GridMark, Plot};

/// The window: settings, the start button, progress and the chart. Returns where it was drawn.
pub fn window_ui(ctx: &egui::Context, t: &mut Tuner) -> Option<egui::Rect> {
    let now = t.now_s();
    let preset = t.driver.preset().clone();
    let pal = theme::of(ctx);
    let pt = &mut t.push;
    if !pt.open {
        pt.drawn = None;
        return None;
    }
    let mut open = pt.open;
    let mut start = false;
    let mut drawn = None;
    let mut open_link = None;
    let shown = egui::Window::new("Push test")
        .open(&mut open)
        .default_width(560.0)
        .default_pos(egui::pos2(380.0, 120.0))
        .show(ctx, |ui| {
            super::robustness::events_note_ui(ui, preset.events.len(), "push test");
            ui.label(format!(
                "The largest forward and backward push at the torso's centre of mass the walker \
                 survives at each phase of a settled step (biped push-recovery): no fall for \
                 {} s after it and the MSM speed back within ±{} m/s.",
                pt.opts.walk_after_s, pt.opts.tolerance_mps
            ));
            ui.horizontal(|ui| {
                ui.label("phases");
                ui.add(egui::DragValue::new(&mut pt.opts.phases).range(1..=32));
                ui.label("push duration");
                ui.add(
                    egui::DragValue::new(&mut pt.opts.duration_s)
                        .range(0.001..=1.0)
                        .speed(0.005)
                        .suffix(" s"),
                );
                ui.label("tolerance ±");
                ui.add(
                    egui::DragValue::new(&mut pt.opts.tolerance_mps)
                        .range(0.005..=0.5)
                        .speed(0.001)
                        .suffix(" m/s"),
                )
                .on_hover_text(
                    "The band around the walk's own settled MSM speed that it must be back in \
                     after a push (biped push-recovery --tolerance)",
                );
                if ui
                    .button(if pt.running() {
                        "Restart"
                    } else {
                        "Run push test"
                    })
                    .on_hover_text("Runs in the background; the walker keeps walking")
                    .clicked()
                {
                    start = true;
                }
                if pt.running() && ui.button("Stop").clicked() {
                    pt.stop();
                }
            });
            for n in pt.notices() {
                ui.label(RichText::new(n).color(pal.notice));
            }
            let Some(j) = pt.job() else {
                pt.drawn = None;
                return;
            };
            let slot = pt.slot();
            let took = slot.took_s(now);
            ui.label(format!(
                "{} of {} searches · {took:.1} s · walker {:.1} kg (1 N·s = {:.3} m/s)",
                slot.done(),
                slot.total(),
                j.mass_kg,
                1.0 / j.mass_kg
            ));
            let results: Vec<Option<&Search>> = slot
                .rows()
                .iter()
                .map(|r| r.as_ref().map(|r| &r.value))
                .collect();
            let n = j.opts.phases;
            let bar = |i: usize, s: &Search, sign: f64| {
                Bar::new(i as f64, sign * s.max_ns).width(0.6).name(format!(
                    "phase {:.3} ({} s): {} N·s {}, {} steps to recover",
                    s.phase,
                    s.time_s,
                    s.max_ns,
                    if sign > 0.0 { "forward" } else { "backward" },
                    s.steps_to_recover
                ))
            };
            let fwd: Vec<Bar> = (0..n)
                .filter_map(|i| results[2 * i].map(|s| bar(i, s, 1.0)))
                .collect();
            let bwd: Vec<Bar> = (0..n)
                .filter_map(|i| results[2 * i + 1].map(|s| bar(i, s, -1.0)))
                .collect();
            // The legend above the chart, not over the bars.
            // The swatches in the bars' colours, the words in the text's (readable in both themes).
            ui.horizontal(|ui| {
                ui.spacing_mut().item_spacing.x = 3.0;
                ui.label(RichText::new("■").color(pal.forward));
                ui.label("forward (up)");
                ui.add_space(8.0);
                ui.label(RichText::new("■").color(pal.backward));
                ui.label("backward (down)");
            });
            // Room above the tallest bar and below the deepest, so a bar's hover text fits.
            let top = results
                .iter()
                .flatten()
                .map(|s| s.max_ns)
                .fold(10.0, f64::max);
            let resp = Plot::new("push test chart")
                .height(260.0)
                .x_axis_label("phase of the step (0 = touchdown)")
                .y_axis_label("impulse (N·s)")
                .include_x(-0.6)
                .include_x(n as f64 - 0.4)
                .include_y(1.35 * top)
                .include_y(-1.35 * top)
                .allow_scroll(false)
                // A label under every bar: one grid mark per phase.
                .x_grid_spacer(move |_| {
                    (0..n)
                        .map(|i| GridMark {
                            value: i as f64,
                            step_size: 1.0,
                        })
                        .collect()
                })
                .x_axis_formatter(move |m, _| {
                    let i = m.value.round();
                    if (m.value - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                        format!("{:.3}", i / n as f64)
                    } else {
                        String::new()
                    }
                })
                .show(ui, |p| {
                    p.bar_chart(BarChart::new("forward", fwd).color(pal.forward));
                    p.bar_chart(BarChart::new("backward", bwd).color(pal.backward));
                    p.pointer_coordinate()
                });
            let r = resp.response.rect;
            drawn = Some([r.min.x, r.min.y, r.max.x, r.max.y]);
            if resp.response.clicked() {
                if let Some(c) = resp.inner {
                    let i = c.x.round();
                    if i >= 0.0 && (i as usize) < n {
                        let k = 2 * i as usize + usize::from(c.y < 0.0);
                        if let Some(s) = results[k] {
                            open_link = Some(s.link_survived.clone());
                        }
                    }
                }
            }
            ui.label(
                RichText::new("click a bar to open the run of the largest push survived there")
                    .small(),
            );
        });
    let pt = &mut t.push;
    pt.open = open;
    if drawn.is_some() {
        pt.drawn = drawn;
    }
    if open_link.is_some() {
        pt.open_request = open_link;
    }
    if start {
        let opts = pt.opts.clone();
        // A refusal is the window's notice (and stops its timer).
        let _ = pt.start(&preset, opts, now);
    }
    if !pt.open && pt.running() {
        pt.stop();
    }
    shown.map(|r| r.response.rect)
}
