//! The robustness map's window: its settings (axes, seeds, duration, metric), progress and
//! Download results, and the heatmap that fills in cell by cell — the colour of the chosen
//! metric, a thick line around the cells whose success rate is at least ½, a cell's numbers on
//! hover, its run on click. The job itself is `jobs::map`.

use crate::app::jobs::map::{range, Robustness, DEFAULT_DURATION_S, DEFAULT_N};
use crate::app::tuner::Tuner;
use crate::app::ui::theme::{self, Palette};
use biped_core::preset::{param, Preset, PARAMS};
use biped_core::sweep::{
    boundary_edges, inside_boundary, ramp, CellStats, Metric, SeedsDef, Sweep, FALL_KINDS, METRICS,
};
use eframe::egui::{self, Color32, RichText};

/// The map's window over the scene (when open): settings, progress, the heatmap. Returns where
/// the window was drawn.
pub fn window_ui(ctx: &egui::Context, t: &mut Tuner) -> Option<egui::Rect> {
    let preset = t.driver.preset().clone();
    let m = &mut t.map;
    if !m.open {
        m.drawn = None;
        return None;
    }
    let mut open = true;
    let mut download = false;
    let shown = egui::Window::new("Robustness map")
        .open(&mut open)
        .default_pos(egui::pos2(ctx.content_rect().right() - 500.0, 90.0))
        .default_width(460.0)
        .resizable(true)
        .show(ctx, |ui| {
            events_note_ui(ui, preset.events.len(), "map");
            settings_ui(ui, m, &preset);
            download = status_ui(ui, m);
            heatmap_ui(ui, m, &preset);
            cells_table_ui(ui, m);
        });
    if !open {
        m.open = false;
    }
    if download {
        t.save_map_results();
    }
    shown.map(|r| r.response.rect)
}

/// A note that a job is of the run's own parameters, when the run has events.
pub fn events_note_ui(ui: &mut egui::Ui, events: usize, what: &str) {
    if events > 0 {
        ui.label(
            RichText::new(format!(
                "The run has {events} event{}: the {what} is of its parameters at t = 0 (the \
                 events are not part of it).",
                if events == 1 { "" } else { "s" }
            ))
            .small()
            .italics(),
        );
    }
}

/// The axes, seeds, duration and metric.
fn settings_ui(ui: &mut egui::Ui, m: &mut Robustness, preset: &Preset) {
    let mut def = m.def.clone();
    let mut changed = false;
    let numeric: Vec<&str> = PARAMS
        .iter()
        .filter(|p| {
            matches!(
                p.kind,
                biped_core::preset::Kind::Real | biped_core::preset::Kind::Int
            ) && p.key != "until"
                && (p.shown)(preset)
        })
        .map(|p| p.key)
        .collect();
    egui::Grid::new("map-axes")
        .num_columns(5)
        .spacing([6.0, 3.0])
        .show(ui, |ui| {
            for (k, name) in ["x", "y"].iter().enumerate() {
                changed |= axis_row_ui(ui, k, name, &mut def, &numeric);
            }
        });
    ui.horizontal(|ui| {
            let seeded = preset.terrain.kind == biped_core::terrain::TerrainKind::Steps;
            let mut seeds = match &def.seeds {
                Some(SeedsDef::Count(n)) => *n,
                Some(SeedsDef::List(v)) => v.len() as u64,
                None => 0,
            };
            if !seeded {
                ui.label("seeds —").on_hover_text(
                    "This terrain has no seed: one run per cell (random steps take seeds 1..N per cell).",
                );
            } else if ui
                .add(egui::DragValue::new(&mut seeds).range(0..=20).prefix("seeds "))
                .on_hover_text("Random-step terrain: seeds 1..N per cell (0: the preset's seed).")
                .changed()
            {
                def.seeds = (seeds > 0).then_some(SeedsDef::Count(seeds));
                changed = true;
            }
            let mut d = def.duration.unwrap_or(DEFAULT_DURATION_S);
            if ui
                .add(egui::DragValue::new(&mut d).range(0.5..=120.0).speed(0.1).suffix(" s"))
                .on_hover_text("Length of every run of the map.")
                .changed()
            {
                def.duration = Some(d);
                changed = true;
            }
            egui::ComboBox::from_id_salt("map-metric")
                .selected_text(m.metric.name)
                .show_ui(ui, |ui| {
                    for x in METRICS {
                        if ui.selectable_label(m.metric.name == x.name, x.name).on_hover_text(x.label).clicked() {
                            m.metric = x;
                        }
                    }
                });
            if !m.auto && ui.button("Default axes").on_hover_text("Roughness × desired speed on this terrain").clicked() {
                m.auto = true;
            }
        });
    if changed {
        m.def = def;
        m.auto = false;
    }
}

/// Progress, Download results, Recompute and the notices; returns whether Download was clicked.
fn status_ui(ui: &mut egui::Ui, m: &mut Robustness) -> bool {
    let mut download = false;
    let pal = theme::of(ui.ctx());
    ui.horizontal_wrapped(|ui| {
        match m.job() {
            Some(j) => {
                let workers = m.workers.max(m.slot().threads());
                let state = match m.slot().elapsed_s() {
                    Some(e) => format!("done in {e:.1} s"),
                    None if m.stopped() => "stopped".into(),
                    None => format!("{workers} workers"),
                };
                ui.monospace(format!(
                    "{}/{} runs · {state}",
                    j.cells.done(),
                    j.sweep.runs()
                ));
                if ui
                    .button("Download results")
                    .on_hover_text("results.jsonl: the rows biped sweep writes for this sweep")
                    .clicked()
                {
                    download = true;
                }
            }
            None => {
                ui.monospace("no map");
            }
        }
        if ui.button("Recompute").clicked() {
            m.recompute();
        }
    });
    for n in m.notices() {
        ui.label(RichText::new(n).color(pal.notice));
    }
    download
}

/// One axis of the map's settings (x: `k` 0, y: 1): its key, and its range and count unless it
/// lists values. Returns whether the definition changed.
fn axis_row_ui(
    ui: &mut egui::Ui,
    k: usize,
    name: &str,
    def: &mut biped_core::sweep::SweepDef,
    numeric: &[&str],
) -> bool {
    let mut changed = false;
    ui.label(name);
    let current = def.axes.get(k).map(|a| a.key.clone());
    let mut pick = current.clone();
    egui::ComboBox::from_id_salt(("map-axis", k))
        .selected_text(current.clone().unwrap_or_else(|| "none".into()))
        .show_ui(ui, |ui| {
            if k == 1 {
                ui.selectable_value(&mut pick, None, "none");
            }
            for key in numeric {
                let label = param(key)
                    .map(|p| format!("{key} ({})", p.label))
                    .unwrap_or_default();
                ui.selectable_value(&mut pick, Some(key.to_string()), label);
            }
        });
    if pick != current {
        changed = true;
        match pick {
            None => def.axes.truncate(1),
            Some(key) => {
                let p = param(&key).expect("a registry key");
                let (lo, hi) = p.slider_range();
                let a = range(&key, lo.max(p.min), hi.min(p.max));
                if k < def.axes.len() {
                    def.axes[k] = a;
                } else {
                    def.axes.push(a);
                }
            }
        }
    }
    if let Some(a) = def.axes.get_mut(k) {
        if a.values.is_none() {
            let mut lo = a.lo.unwrap_or(0.0);
            let mut hi = a.hi.unwrap_or(1.0);
            let mut n = a.n.unwrap_or(DEFAULT_N);
            let speed = ((hi - lo).abs() / 200.0).max(1e-6);
            changed |= ui
                .add(egui::DragValue::new(&mut lo).speed(speed).prefix("from "))
                .changed();
            changed |= ui
                .add(egui::DragValue::new(&mut hi).speed(speed).prefix("to "))
                .changed();
            changed |= ui
                .add(egui::DragValue::new(&mut n).range(1..=64).prefix("n "))
                .changed();
            (a.lo, a.hi, a.n) = (Some(lo), Some(hi), Some(n));
        } else {
            ui.label(a.to_text());
            ui.label("");
            ui.label("");
        }
    } else {
        ui.label("");
        ui.label("");
        ui.label("");
    }
    ui.end_row();
    changed
}

/// Where the heatmap's cells are on screen: the grid's rectangle and one cell's size.
#[derive(Clone, Copy)]
struct Grid {
    rect: egui::Rect,
    nx: usize,
    ny: usize,
}

impl Grid {
    fn cell_w(&self) -> f32 {
        self.rect.width() / self.nx as f32
    }

    fn cell_h(&self) -> f32 {
        self.rect.height() / self.ny as f32
    }

    /// Cell `(i, k)`: `i` across, `k` up.
    fn cell(&self, i: usize, k: usize) -> egui::Rect {
        egui::Rect::from_min_size(
            self.corner(i, k + 1),
            egui::vec2(self.cell_w(), self.cell_h()),
        )
    }

    /// Grid corner `(i, k)` (the lower left of cell `(i, k)`).
    fn corner(&self, i: usize, k: usize) -> egui::Pos2 {
        egui::pos2(
            self.rect.min.x + i as f32 * self.cell_w(),
            self.rect.max.y - k as f32 * self.cell_h(),
        )
    }

    /// The cell under `p`, if any.
    fn at(&self, p: egui::Pos2) -> Option<(usize, usize)> {
        self.rect.contains(p).then(|| {
            let i = (((p.x - self.rect.min.x) / self.cell_w()) as usize).min(self.nx - 1);
            let k = (((self.rect.max.y - p.y) / self.cell_h()) as usize).min(self.ny - 1);
            (i, k)
        })
    }
}

/// The heatmap: cells coloured by the metric, the success boundary, axes, legend, hover and
/// click.
fn heatmap_ui(ui: &mut egui::Ui, m: &mut Robustness, current: &Preset) {
    let pal = theme::of(ui.ctx());
    let metric = m.metric;
    let Some(j) = m.job() else {
        m.drawn = None;
        return;
    };
    let s = &j.sweep;
    let axes = s.axes();
    let mut slice = m.slice;
    if axes.len() == 3 {
        let n3 = axes[2].values.len();
        let mut k = slice.min(n3 - 1);
        let label = format!("{} = {}", axes[2].param.key, axes[2].label(k));
        ui.add(egui::Slider::new(&mut k, 0..=n3 - 1).text(label));
        slice = k;
    }
    let (nx, ny) = (
        axes[0].values.len(),
        axes.get(1).map_or(1, |a| a.values.len()),
    );
    let complete: Vec<&CellStats> = j.cells.all().iter().flatten().collect();
    let (lo, hi) = metric.extent(complete.iter().copied());
    let avail = ui.available_width().max(240.0);
    let (resp, painter) = ui.allocate_painter(
        egui::vec2(avail, (avail * 0.7).clamp(160.0, 420.0)),
        egui::Sense::click(),
    );
    let full = resp.rect;
    let grid = Grid {
        rect: egui::Rect::from_min_max(
            full.min + egui::vec2(52.0, 4.0),
            full.max - egui::vec2(44.0, 30.0),
        ),
        nx,
        ny,
    };
    let cell_of = |i: usize, k: usize| {
        let mut idx = vec![i];
        if axes.len() > 1 {
            idx.push(k);
        }
        if axes.len() > 2 {
            idx.push(slice);
        }
        s.cell_at(&idx)
    };
    for i in 0..nx {
        for k in 0..ny {
            let colour = match j.cells.stats(cell_of(i, k)) {
                Some(st) => match metric.value(st) {
                    Some(v) => {
                        let c = ramp(metric.position(v, lo, hi));
                        Color32::from_rgb(c[0], c[1], c[2])
                    }
                    None => pal.no_value,
                },
                None => pal.pending,
            };
            painter.rect_filled(grid.cell(i, k).shrink(0.5), 0.0, colour);
        }
    }
    // The success boundary: the core's, as the PNG map draws it.
    let edge = egui::Stroke::new(2.5, pal.boundary);
    let inside =
        |i, k| inside_boundary(j.cells.stats(cell_of(i, k)).and_then(|st| st.success_rate));
    for e in boundary_edges(nx, ny, inside) {
        let [a, b] = e.corners();
        painter.line_segment([grid.corner(a.0, a.1), grid.corner(b.0, b.1)], edge);
    }
    axes_labels(&painter, &grid, full, axes, pal);
    let marker = operating_point(&painter, &grid, axes, current, pal);
    legend(&painter, &grid, lo, hi, metric, pal);
    ui.label(
        RichText::new(format!(
            "{} · thick line: success rate ≥ 0.5 · grey: no value · ⊕ this run · click a cell to open its run",
            metric.label
        ))
        .small(),
    );
    let hovered = resp
        .hover_pos()
        .and_then(|p| grid.at(p))
        .map(|(i, k)| cell_of(i, k));
    let mut click = None;
    if let Some(c) = hovered {
        let text = cell_text(s, c, j.cells.stats(c), &j.cells);
        resp.clone().on_hover_text_at_pointer(text);
        if resp.clicked() {
            click = Some(c);
        }
    }
    let r = grid.rect;
    m.slice = slice;
    m.drawn = Some(([r.min.x, r.min.y, r.width(), r.height()], nx, ny));
    m.marker = marker;
    if click.is_some() {
        m.open_request = click;
    }
}

/// The axes' tick labels (at most eight per axis) and titles with their symbols and units.
fn axes_labels(
    painter: &egui::Painter,
    grid: &Grid,
    full: egui::Rect,
    axes: &[biped_core::sweep::Axis],
    pal: &Palette,
) {
    let font = egui::FontId::proportional(11.0);
    let grey = pal.label;
    let step_x = grid.nx.div_ceil(8).max(1);
    for i in (0..grid.nx).step_by(step_x) {
        painter.text(
            grid.cell(i, 0).center_bottom() + egui::vec2(0.0, 2.0),
            egui::Align2::CENTER_TOP,
            short_label(&axes[0].label(i)),
            font.clone(),
            grey,
        );
    }
    painter.text(
        grid.rect.center_bottom() + egui::vec2(0.0, 15.0),
        egui::Align2::CENTER_TOP,
        axis_title(axes[0].param),
        font.clone(),
        grey,
    );
    if let Some(a) = axes.get(1) {
        let step_y = grid.ny.div_ceil(8).max(1);
        for k in (0..grid.ny).step_by(step_y) {
            painter.text(
                grid.cell(0, k).left_center() - egui::vec2(3.0, 0.0),
                egui::Align2::RIGHT_CENTER,
                short_label(&a.label(k)),
                font.clone(),
                grey,
            );
        }
        painter.text(
            full.left_top(),
            egui::Align2::LEFT_TOP,
            axis_title(a.param),
            font,
            grey,
        );
    }
}

/// The preset being tuned, where it sits on the map (⊕); its position on screen, if it is on
/// the map.
fn operating_point(
    painter: &egui::Painter,
    grid: &Grid,
    axes: &[biped_core::sweep::Axis],
    current: &Preset,
    pal: &Palette,
) -> Option<[f32; 2]> {
    let at = |a: &biped_core::sweep::Axis| grid_position(&a.values, a.param.get(current));
    let px = at(&axes[0])?;
    let py = axes.get(1).map_or(Some(0.5), at)?;
    let p = egui::pos2(
        grid.rect.min.x + px * grid.cell_w(),
        grid.rect.max.y - py * grid.cell_h(),
    );
    painter.circle_stroke(p, 7.0, egui::Stroke::new(2.5, pal.window));
    painter.circle_stroke(p, 7.0, egui::Stroke::new(1.5, pal.boundary));
    let cross = egui::Stroke::new(1.5, pal.boundary);
    painter.line_segment([p - egui::vec2(4.0, 0.0), p + egui::vec2(4.0, 0.0)], cross);
    painter.line_segment([p - egui::vec2(0.0, 4.0), p + egui::vec2(0.0, 4.0)], cross);
    Some([p.x, p.y])
}

/// The legend: the ramp from the range's low to its high end, beside the grid.
fn legend(painter: &egui::Painter, grid: &Grid, lo: f64, hi: f64, metric: &Metric, pal: &Palette) {
    let font = egui::FontId::proportional(11.0);
    let g = grid.rect;
    let bar = egui::Rect::from_min_max(
        egui::pos2(g.max.x + 10.0, g.min.y),
        egui::pos2(g.max.x + 22.0, g.max.y),
    );
    let steps = 24;
    for t in 0..steps {
        let v = hi - (hi - lo) * (t as f64 + 0.5) / steps as f64;
        let c = ramp(metric.position(v, lo, hi));
        let y0 = bar.min.y + bar.height() * t as f32 / steps as f32;
        painter.rect_filled(
            egui::Rect::from_min_max(
                egui::pos2(bar.min.x, y0),
                egui::pos2(bar.max.x, y0 + bar.height() / steps as f32 + 0.5),
            ),
            0.0,
            Color32::from_rgb(c[0], c[1], c[2]),
        );
    }
    painter.text(
        bar.right_top() + egui::vec2(2.0, 0.0),
        egui::Align2::LEFT_TOP,
        short_label(&format!("{hi}")),
        font.clone(),
        pal.label,
    );
    painter.text(
        bar.right_bottom() + egui::vec2(2.0, 0.0),
        egui::Align2::LEFT_BOTTOM,
        short_label(&format!("{lo}")),
        font,
        pal.label,
    );
}

/// The spread of a cell's runs (its seeds): the range of distance, time walked and the MSM
/// speed's error over them.
fn spread_text(s: &Sweep, c: usize, cells: &biped_core::sweep::Cells) -> String {
    let rows: Vec<_> = s.cell_runs(c).filter_map(|r| cells.row(r)).collect();
    let range = |f: &dyn Fn(&biped_core::sweep::RunRow) -> Option<f64>| -> String {
        let v: Vec<f64> = rows.iter().filter_map(|r| f(r)).collect();
        match (
            v.iter().copied().reduce(f64::min),
            v.iter().copied().reduce(f64::max),
        ) {
            (Some(lo), Some(hi)) => format!("{lo:.2} … {hi:.2}"),
            _ => "—".into(),
        }
    };
    let target = s.base().control.v_des;
    format!(
        "across its {} runs: distance {} m · walked {} s · MSM mean − target {} m/s",
        rows.len(),
        range(&|r| r.summary.as_ref().map(|x| x.distance_m)),
        range(&|r| r.summary.as_ref().map(|x| x.t_end_s)),
        range(&|r| r
            .summary
            .as_ref()
            .and_then(|x| x.msm_speed_mean_mps)
            .map(|v| v - target)),
    )
}

/// The cells as a table beside the map, sortable by any column (click its head): the axes'
/// values, the success rate, the metric shown and the falls; a row's click opens its run.
fn cells_table_ui(ui: &mut egui::Ui, m: &mut Robustness) {
    let Some(j) = m.job() else { return };
    let s = &j.sweep;
    let metric = m.metric;
    let axes = s.axes();
    let mut heads: Vec<String> = axes.iter().map(|a| axis_title(a.param)).collect();
    heads.extend([
        "success".to_string(),
        metric.name.to_string(),
        "falls".to_string(),
    ]);
    // One row per computed cell: its values by column (None sorts last).
    let mut rows: Vec<(usize, Vec<Option<f64>>)> = (0..s.cells())
        .filter_map(|c| {
            let st = j.cells.stats(c)?;
            let idx = s.cell_index(c);
            let mut v: Vec<Option<f64>> = axes
                .iter()
                .zip(&idx)
                .map(|(a, i)| Some(a.values[*i]))
                .collect();
            v.push(st.success_rate);
            v.push(metric.value(st));
            v.push(Some(st.falls as f64));
            Some((c, v))
        })
        .collect();
    let (col, desc) = m.table_sort;
    let col = col.min(heads.len() - 1);
    rows.sort_by(|a, b| {
        let (x, y) = (a.1[col], b.1[col]);
        let o = match (x, y) {
            (Some(x), Some(y)) => x.total_cmp(&y),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => std::cmp::Ordering::Equal,
        };
        let o = if desc && x.is_some() && y.is_some() {
            o.reverse()
        } else {
            o
        };
        o.then(a.0.cmp(&b.0))
    });
    let mut open = None;
    let mut sort = None;
    egui::CollapsingHeader::new(format!("Cells ({} of {})", rows.len(), s.cells()))
        .default_open(false)
        .show(ui, |ui| {
            egui::ScrollArea::both()
                .id_salt("map cells")
                .max_height(220.0)
                .show(ui, |ui| {
                    egui::Grid::new("map cells grid")
                        .striped(true)
                        .spacing([10.0, 2.0])
                        .show(ui, |ui| {
                            for (i, h) in heads.iter().enumerate() {
                                let mark = match (i == col, desc) {
                                    (true, false) => " ▲",
                                    (true, true) => " ▼",
                                    _ => "",
                                };
                                if ui
                                    .button(format!("{h}{mark}"))
                                    .on_hover_text("sort by this column")
                                    .clicked()
                                {
                                    sort = Some((i, i == col && !desc));
                                }
                            }
                            ui.label("");
                            ui.end_row();
                            for (c, v) in &rows {
                                for x in v {
                                    ui.monospace(
                                        x.map_or("—".into(), |x| short_label(&format!("{x}"))),
                                    );
                                }
                                if ui.small_button("open").clicked() {
                                    open = Some(*c);
                                }
                                ui.end_row();
                            }
                        });
                });
        });
    if let Some(s) = sort {
        m.table_sort = s;
    }
    if open.is_some() {
        m.open_request = open;
    }
}

/// An axis' title as the panel writes the parameter: its symbol and unit.
fn axis_title(p: &biped_core::preset::Param) -> String {
    if p.unit.is_empty() {
        p.label.to_string()
    } else {
        format!("{} ({})", p.label, p.unit)
    }
}

/// Where `v` falls on an axis of cells at `values` (ascending or descending), in cells from its
/// start (cell i spans i … i + 1, its value at i + ½); `None` off the axis by more than half a cell.
fn grid_position(values: &[f64], v: f64) -> Option<f32> {
    let n = values.len();
    if n == 0 || !v.is_finite() {
        return None;
    }
    if n == 1 {
        return (v == values[0]).then_some(0.5);
    }
    let up = values[n - 1] >= values[0];
    let t = |i: usize| if up { values[i] } else { -values[i] };
    let x = if up { v } else { -v };
    let half = |i: usize, j: usize| 0.5 * (t(j) - t(i));
    if x < t(0) - half(0, 1) || x > t(n - 1) + half(n - 2, n - 1) {
        return None;
    }
    let k = (1..n).find(|&k| x <= t(k)).unwrap_or(n - 1);
    let (a, b) = (t(k - 1), t(k));
    let f = if b > a {
        ((x - a) / (b - a)).clamp(-0.5, 1.5)
    } else {
        0.0
    };
    Some((k - 1) as f32 + 0.5 + f as f32)
}

fn short_label(t: &str) -> String {
    match t.parse::<f64>() {
        Ok(v) if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-3) => format!("{v:.1e}"),
        Ok(v) => {
            let s = format!("{v:.3}");
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        }
        Err(_) => t.to_string(),
    }
}

/// The hover text of a cell: its values and aggregates.
fn cell_text(
    s: &Sweep,
    c: usize,
    st: Option<&CellStats>,
    cells: &biped_core::sweep::Cells,
) -> String {
    let idx = s.cell_index(c);
    let mut t: Vec<String> = s
        .axes()
        .iter()
        .zip(&idx)
        .map(|(a, i)| format!("{} = {} {}", a.param.key, a.label(*i), a.param.unit))
        .collect();
    let f = |v: Option<f64>, d: usize| v.map_or("—".to_string(), |v| format!("{v:.d$}"));
    match st {
        None => t.push("computing…".into()),
        Some(st) => {
            t.push(format!(
                "runs {} (valid {}), success {}/{}",
                st.runs, st.valid, st.successes, st.valid
            ));
            if let Some(e) = &st.error {
                t.push(format!("invalid: {e}"));
            }
            if st.falls > 0 {
                let kinds: Vec<String> = FALL_KINDS
                    .iter()
                    .zip(st.falls_by_kind)
                    .filter(|(_, n)| *n > 0)
                    .map(|(k, n)| format!("{k} {n}"))
                    .collect();
                t.push(format!("falls {} ({})", st.falls, kinds.join(", ")));
            }
            t.push(format!(
                "|MSM error| mean {} m/s, max {}",
                f(st.msm_error_mean, 3),
                f(st.msm_error_max, 3)
            ));
            t.push(format!(
                "peak F_y {} N · max |θtor| {} rad",
                f(st.fy_max, 0),
                f(st.torso_max, 4)
            ));
            t.push(format!(
                "rebounds {} · distance {} m · walked {} s · slip {} s",
                f(st.rebounds_mean, 1),
                f(st.distance_mean, 2),
                f(st.time_to_fall_mean, 2),
                f(st.slip_mean, 3)
            ));
            if st.runs > 1 {
                t.push(spread_text(s, c, cells));
            }
            if let Some(h) = &st.trace_hash {
                t.push(format!("trace hash (first run) {h}"));
            }
        }
    }
    t.push("click: open this run".into());
    t.join("\n")
}
