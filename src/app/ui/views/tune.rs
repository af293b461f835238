//! The auto-tune's window: the free parameters with their bounds, the objective, budget, seed
//! and walk length; Start / Stop / Resume; the convergence chart (best so far, each
//! generation's best and mean, the held-out scores of the start and the best); a scatter of
//! every evaluation on two axes the user picks; the evaluations, best first, each with Adopt.
//! The search itself is `jobs::tune`.

use crate::app::jobs::tune::{AutoTune, Settings};
use crate::app::tuner::Tuner;
use crate::app::ui::theme::{self, Palette};
use biped_core::preset::{param, MAP_KEY};
use biped_core::tune::{tunable_params, Evaluation, FreeDef, MAP_PREFIX, OBJECTIVES};
use eframe::egui::{self, RichText};
use egui_plot::{Legend, Line, MarkerShape, Plot, PlotPoints, Points};

/// What the window asked for this frame.
#[derive(Default)]
struct Asked {
    start: bool,
    stop: bool,
    resume: bool,
    /// Adopt: the evaluation (`None`: the best).
    adopt: Option<Option<usize>>,
}

/// The window over the scene (when open). Returns where it was drawn.
pub fn window_ui(ctx: &egui::Context, t: &mut Tuner) -> Option<egui::Rect> {
    if !t.tune.open {
        t.tune.drawn = None;
        return None;
    }
    let now = t.now_s();
    let events = t.driver.preset().events.len();
    let map_text = format!("{MAP_PREFIX}{}", t.map.def.to_map_text());
    let pal = theme::of(ctx);
    let mut open = true;
    let mut asked = Asked::default();
    let tune = &mut t.tune;
    let shown = egui::Window::new("Auto-tune")
        .open(&mut open)
        .default_pos(egui::pos2(ctx.content_rect().right() - 560.0, 110.0))
        .default_width(520.0)
        .resizable(true)
        .show(ctx, |ui| {
            super::robustness::events_note_ui(ui, events, "tune");
            ui.label(
                RichText::new(
                    "CMA-ES over the free parameters for the objective's scenarios (biped \
                     tune), in the background; the held-out scenarios are scored for the start \
                     and the best, never optimised.",
                )
                .small(),
            );
            let editable = !tune.running();
            ui.add_enabled_ui(editable, |ui| {
                settings_ui(ui, &mut tune.settings, &map_text)
            });
            controls_ui(ui, tune, &mut asked);
            for n in tune.notices() {
                ui.label(RichText::new(n).color(pal.notice));
            }
            if tune.search().is_none() {
                return;
            }
            progress_ui(ui, tune, now);
            convergence_ui(ui, tune, pal);
            scatter_ui(ui, tune, pal);
            evaluations_ui(ui, tune, &mut asked);
        });
    if !open {
        t.tune.open = false;
    }
    apply(t, asked, now);
    shown.map(|r| r.response.rect)
}

/// Does what the window asked.
fn apply(t: &mut Tuner, asked: Asked, now: f64) {
    if asked.start {
        if let Err(e) = t.start_tune() {
            t.messages.warn(e.to_string());
        }
    }
    if asked.stop {
        t.tune.stop(now);
    }
    if asked.resume {
        t.tune.resume(now);
    }
    if let Some(i) = asked.adopt {
        if let Err(e) = t.adopt_tuned(i) {
            t.messages.warn(e.to_string());
        }
    }
}

/// The free list, the objective, budget, seed, walk length and population.
fn settings_ui(ui: &mut egui::Ui, s: &mut Settings, map_text: &str) {
    ui.label(RichText::new("free parameters").strong());
    free_list_ui(ui, &mut s.free);
    egui::Grid::new("tune settings")
        .num_columns(2)
        .spacing([8.0, 4.0])
        .show(ui, |ui| {
            ui.label("objective");
            objective_ui(ui, &mut s.objective, map_text);
            ui.end_row();
            ui.label("budget");
            ui.add(
                egui::DragValue::new(&mut s.budget)
                    .range(1..=biped_core::tune::MAX_BUDGET)
                    .suffix(" evaluations"),
            )
            .on_hover_text("Evaluations of search candidates (the start and the final check of the best come on top)");
            ui.end_row();
            ui.label("seed");
            ui.add(egui::DragValue::new(&mut s.seed))
                .on_hover_text("The optimiser's seed: the same settings and seed give the same search, here and in biped tune");
            ui.end_row();
            ui.label("walk length");
            ui.horizontal(|ui| {
                let mut own = s.duration.is_none();
                ui.checkbox(&mut own, "the objective's")
                    .on_hover_text("Each scenario walks the objective's own duration; untick for shorter walks (faster, less telling)");
                if own {
                    s.duration = None;
                } else {
                    let mut d = s.duration.unwrap_or(crate::app::jobs::tune::DEFAULT_DURATION_S);
                    ui.add(egui::DragValue::new(&mut d).range(1.0..=60.0).speed(0.1).suffix(" s"));
                    s.duration = Some(d);
                }
            });
            ui.end_row();
            ui.label("population");
            ui.horizontal(|ui| {
                let mut auto = s.popsize.is_none();
                ui.checkbox(&mut auto, "CMA-ES's default");
                if auto {
                    s.popsize = None;
                } else {
                    let mut n = s.popsize.unwrap_or(6);
                    ui.add(egui::DragValue::new(&mut n).range(2..=64).suffix(" per generation"));
                    s.popsize = Some(n);
                }
            });
            ui.end_row();
        });
}

/// The free parameters, each with its bounds (the registry's range unless ticked) and a
/// remove button; a menu adds one.
fn free_list_ui(ui: &mut egui::Ui, free: &mut Vec<FreeDef>) {
    let mut remove = None;
    for (i, f) in free.iter_mut().enumerate() {
        let Some(p) = param(&f.key) else {
            continue;
        };
        ui.horizontal(|ui| {
            ui.label(RichText::new(p.key).monospace())
                .on_hover_text(format!("{} ({})", p.label, p.doc));
            let mut own = f.lo.is_some();
            ui.checkbox(&mut own, "bounds").on_hover_text(format!(
                "Without: the registry's range {} … {} {}",
                p.format(p.min),
                p.format(p.max),
                p.unit
            ));
            if own {
                let (s_lo, s_hi) = p.slider.unwrap_or((p.min, p.max));
                let mut lo = f.lo.unwrap_or(s_lo);
                let mut hi = f.hi.unwrap_or(s_hi);
                let speed = (p.max - p.min).abs().max(1e-9) * 1e-3;
                ui.add(
                    egui::DragValue::new(&mut lo)
                        .range(p.min..=p.max)
                        .speed(speed),
                );
                ui.label("…");
                ui.add(
                    egui::DragValue::new(&mut hi)
                        .range(p.min..=p.max)
                        .speed(speed),
                );
                ui.label(p.unit);
                f.lo = Some(lo);
                f.hi = Some(hi);
            } else {
                f.lo = None;
                f.hi = None;
                f.scale = None;
            }
            if ui.small_button("✕").on_hover_text("not free").clicked() {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = remove {
        free.remove(i);
    }
    let taken: Vec<String> = free.iter().map(|f| f.key.clone()).collect();
    let mut add = None;
    egui::ComboBox::from_id_salt("tune add free")
        .selected_text("add a parameter…")
        .height(320.0)
        .show_ui(ui, |ui| {
            for p in tunable_params().filter(|p| !taken.iter().any(|k| k == p.key)) {
                if ui
                    .selectable_label(false, format!("{} — {}", p.key, p.label))
                    .clicked()
                {
                    add = Some(p.key);
                }
            }
        });
    if let Some(k) = add {
        if let Ok(f) = FreeDef::parse(k) {
            free.push(f);
        }
    }
}

/// The objective: a named one, or the robustness map's grid.
fn objective_ui(ui: &mut egui::Ui, objective: &mut String, map_text: &str) {
    let shown = if objective.starts_with(MAP_PREFIX) {
        "the robustness map's grid".to_string()
    } else {
        objective.clone()
    };
    egui::ComboBox::from_id_salt("tune objective")
        .selected_text(shown)
        .width(220.0)
        .show_ui(ui, |ui| {
            for (name, doc) in OBJECTIVES {
                ui.selectable_value(objective, name.to_string(), *name)
                    .on_hover_text(*doc);
            }
            ui.selectable_value(objective, map_text.to_string(), "the robustness map's grid")
                .on_hover_text(format!(
                    "Tune for the map's settings ({MAP_KEY} window): success over its cells"
                ));
        });
}

/// Start (or Restart), Stop, Resume, Adopt best, show the best as A.
fn controls_ui(ui: &mut egui::Ui, tune: &mut AutoTune, asked: &mut Asked) {
    ui.horizontal(|ui| {
        let label = if tune.search().is_some() {
            "Restart"
        } else {
            "Start"
        };
        if ui
            .button(label)
            .on_hover_text(
                "From the current run's parameters (its events left out); the walker keeps walking",
            )
            .clicked()
        {
            asked.start = true;
        }
        if tune.running() && ui.button("Stop").clicked() {
            asked.stop = true;
        }
        if tune.paused() && ui.button("Resume").clicked() {
            asked.resume = true;
        }
        let best = tune.result().and_then(|r| r.best_link).is_some();
        if ui
            .add_enabled(best, egui::Button::new("Adopt best"))
            .on_hover_text("Make the best evaluation the run's parameters (one undo step)")
            .clicked()
        {
            asked.adopt = Some(None);
        }
        ui.checkbox(&mut tune.show_best, "best as A")
            .on_hover_text("Show the current best as run A's ghost beside the walk");
    });
}

/// Generation, evaluations, scores, time.
fn progress_ui(ui: &mut egui::Ui, tune: &AutoTune, now: f64) {
    let Some(r) = tune.result() else {
        return;
    };
    let (done, total) = tune.progress();
    let state = if r.done {
        "done".to_string()
    } else if tune.paused() {
        "stopped".to_string()
    } else {
        format!("generation {}: {done} of {total} walks", r.generations)
    };
    let f = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.4}"));
    ui.label(format!(
        "{state} · {} of {} evaluations · {:.1} s",
        r.evaluations,
        r.evaluations_total,
        tune.took_s(now)
    ));
    ui.label(format!(
        "score: start {} → best {} · held-out: start {} → best {}",
        f(r.start_score),
        f(r.best_score),
        f(r.heldout_start_score),
        f(r.heldout_best_score)
    ));
}

/// Best so far, each generation's best and mean; the held-out scores as points.
fn convergence_ui(ui: &mut egui::Ui, tune: &mut AutoTune, pal: &Palette) {
    let Some(search) = tune.search() else {
        return;
    };
    let h = search.history();
    let line = |f: fn(&biped_core::tune::GenerationStat) -> f64| -> PlotPoints {
        h.iter().map(|g| [g.generation as f64, f(g)]).collect()
    };
    let best = line(|g| g.best_score);
    let gbest = line(|g| g.generation_best);
    let mean = line(|g| g.generation_mean);
    let r = tune.result();
    let last = h.last().map_or(1.0, |g| g.generation as f64).max(1.0);
    let resp = Plot::new("tune convergence")
        .height(150.0)
        .include_y(0.0)
        .include_y(1.0)
        .include_x(0.0)
        .allow_scroll(false)
        .allow_drag(false)
        .allow_zoom(false)
        .legend(Legend::default().position(egui_plot::Corner::RightBottom))
        .x_axis_label("generation")
        .y_axis_label("score")
        .show(ui, |p| {
            p.line(
                Line::new("best so far", best)
                    .color(pal.series[0])
                    .width(2.0),
            );
            p.line(Line::new("generation's best", gbest).color(pal.series[1]));
            p.line(Line::new("generation's mean", mean).color(pal.series[2]));
            if let Some(r) = &r {
                let mut held = Vec::new();
                if let Some(s) = r.heldout_start_score {
                    held.push([0.0, s]);
                }
                if let Some(s) = r.heldout_best_score {
                    held.push([last, s]);
                }
                p.points(
                    Points::new("held-out (start, best)", PlotPoints::from(held))
                        .shape(MarkerShape::Diamond)
                        .radius(5.0)
                        .color(pal.marker),
                );
            }
        });
    let rect = resp.response.rect;
    tune.drawn = Some([rect.min.x, rect.min.y, rect.max.x, rect.max.y]);
}

/// What an axis of the scatter reads from an evaluation (`None`: not measured).
type Measure = Box<dyn Fn(&Evaluation) -> Option<f64>>;

/// An axis of the scatter: a name and the value of an evaluation.
struct Axis {
    name: String,
    value: Measure,
}

/// The axes to pick from: the score, the held-out score, peak F_y, cost of transport, speed
/// error, torso, and every free parameter.
fn axes(tune: &AutoTune) -> Vec<Axis> {
    fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
        (n > 0).then(|| s / n as f64)
    }
    let mut a = vec![
        Axis {
            name: "score".into(),
            value: Box::new(|e| Some(e.score)),
        },
        Axis {
            name: "held-out score".into(),
            value: Box::new(|e| e.heldout_score),
        },
        Axis {
            name: "peak F_y (N, worst scenario)".into(),
            value: Box::new(|e| e.scenarios.iter().map(|s| s.fy_max_n).reduce(f64::max)),
        },
        Axis {
            name: "cost of transport (mean)".into(),
            value: Box::new(|e| mean(e.scenarios.iter().filter_map(|s| s.cot_mech))),
        },
        Axis {
            name: "|MSM speed error| (m/s, mean)".into(),
            value: Box::new(|e| {
                mean(
                    e.scenarios
                        .iter()
                        .filter_map(|s| s.msm_error_mps.map(f64::abs)),
                )
            }),
        },
        Axis {
            name: "|θtor| max (rad)".into(),
            value: Box::new(|e| {
                e.scenarios
                    .iter()
                    .map(|s| s.torso_max_abs_rad)
                    .reduce(f64::max)
            }),
        },
    ];
    for f in &tune.settings.free {
        let key = f.key.clone();
        a.push(Axis {
            name: key.clone(),
            value: Box::new(move |e| e.values.0.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)),
        });
    }
    a
}

/// Every evaluation on the two axes picked (the best ringed).
fn scatter_ui(ui: &mut egui::Ui, tune: &mut AutoTune, pal: &Palette) {
    let axes = axes(tune);
    let (mut x, mut y) = tune.scatter;
    if x >= axes.len() {
        x = 2;
    }
    if y >= axes.len() {
        y = 0;
    }
    ui.horizontal(|ui| {
        ui.label("scatter:");
        for (id, pick) in [("tune scatter y", &mut y), ("tune scatter x", &mut x)] {
            egui::ComboBox::from_id_salt(id)
                .selected_text(axes[*pick].name.as_str())
                .width(170.0)
                .show_ui(ui, |ui| {
                    for (i, a) in axes.iter().enumerate() {
                        ui.selectable_value(pick, i, a.name.as_str());
                    }
                });
            if id.ends_with('y') {
                ui.label("against");
            }
        }
    });
    tune.scatter = (x, y);
    let (ax, ay) = (&axes[x], &axes[y]);
    let pts: Vec<[f64; 2]> = tune
        .evaluations()
        .iter()
        .filter_map(|e| Some([(ax.value)(e)?, (ay.value)(e)?]))
        .collect();
    let best = tune
        .result()
        .and_then(|r| r.best_index)
        .and_then(|i| tune.evaluations().iter().find(|e| e.index == i))
        .and_then(|e| Some([(ax.value)(e)?, (ay.value)(e)?]));
    Plot::new("tune scatter")
        .height(150.0)
        .allow_scroll(false)
        .x_axis_label(ax.name.as_str())
        .y_axis_label(ay.name.as_str())
        .show(ui, |p| {
            p.points(
                Points::new("evaluations", PlotPoints::from(pts))
                    .radius(2.5)
                    .filled(true)
                    .color(pal.series[0]),
            );
            if let Some(b) = best {
                p.points(
                    Points::new("best", PlotPoints::from(vec![b]))
                        .shape(MarkerShape::Circle)
                        .filled(false)
                        .radius(6.0)
                        .color(pal.marker),
                );
            }
        });
}

/// The evaluations, best first, with their values and Adopt.
fn evaluations_ui(ui: &mut egui::Ui, tune: &AutoTune, asked: &mut Asked) {
    let mut order: Vec<&Evaluation> = tune.evaluations().iter().collect();
    order.sort_by(|a, b| b.score.total_cmp(&a.score).then(a.index.cmp(&b.index)));
    ui.label(RichText::new(format!("evaluations ({}), best first", order.len())).strong());
    let row_h = ui.text_style_height(&egui::TextStyle::Body) + 6.0;
    egui::ScrollArea::vertical()
        .max_height(160.0)
        .auto_shrink([false, true])
        .show_rows(ui, row_h, order.len(), |ui, range| {
            for e in &order[range] {
                ui.horizontal(|ui| {
                    if ui
                        .small_button("Adopt")
                        .on_hover_text("Make this evaluation the run's parameters (one undo step)")
                        .clicked()
                    {
                        asked.adopt = Some(Some(e.index));
                    }
                    let held = e
                        .heldout_score
                        .map_or(String::new(), |h| format!(" · held-out {h:.4}"));
                    let values: Vec<String> = e
                        .values
                        .0
                        .iter()
                        .map(|(k, v)| {
                            format!("{k}={}", param(k).map_or(v.to_string(), |p| p.format(*v)))
                        })
                        .collect();
                    ui.label(
                        RichText::new(format!(
                            "#{} g{} {:.4}{held} · {}",
                            e.index,
                            e.generation,
                            e.score,
                            values.join(" ")
                        ))
                        .monospace()
                        .size(11.0),
                    );
                });
            }
        });
}
