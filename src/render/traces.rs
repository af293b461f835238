//! The live plots' lines and grids, as triangles for [`super`]'s pipeline, in the points of a
//! plot's data area (origin at its bottom-left corner: `Mesh::new([w / 2, h / 2], 1.0)`).
//!
//! A 10-s window holds 2500 samples per series, two to three per pixel column. Drawing each
//! as a feathered polyline segment (egui_plot's way) costs tens of thousands of triangles per
//! plot and, in software rendering, most of a frame. Where samples are denser than the pixels,
//! a series is drawn as its envelope instead: per pixel column one bar from the smallest to the
//! largest value in the column (joined to the neighbouring columns), which is what the
//! polyline covers at that resolution, spikes included. Zoomed in (fewer samples than
//! pixels), the samples are joined by segments.

use super::geometry::Mesh;
use eframe::egui::Color32;

/// The data range a plot shows and the size of its data area, points.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Time range shown, s.
    pub x: [f64; 2],
    /// Value range shown.
    pub y: [f64; 2],
    /// Data area, points.
    pub size: [f64; 2],
}

impl View {
    fn px(&self, x: f64) -> f64 {
        (x - self.x[0]) / (self.x[1] - self.x[0]) * self.size[0]
    }
    fn py(&self, y: f64) -> f64 {
        // Far-off values are held a little outside the area (the viewport clips them).
        ((y - self.y[0]) / (self.y[1] - self.y[0]) * self.size[1])
            .clamp(-self.size[1], 2.0 * self.size[1])
    }
    fn valid(&self) -> bool {
        self.x[1] > self.x[0] && self.y[1] > self.y[0] && self.size[0] > 0.0 && self.size[1] > 0.0
    }
}

/// Draws the series `pts` (time-ordered `(t, value)` pairs given by `at`) `width` points wide.
pub fn trace<P>(
    mesh: &mut Mesh,
    pts: &[P],
    at: impl Fn(&P) -> [f64; 2],
    view: &View,
    width: f64,
    color: Color32,
) {
    if !view.valid() || pts.is_empty() {
        return;
    }
    // The samples inside the time range, with one more on each side so lines reach the edges.
    let start = pts
        .partition_point(|p| at(p)[0] < view.x[0])
        .saturating_sub(1);
    let end = (pts.partition_point(|p| at(p)[0] <= view.x[1]) + 1).min(pts.len());
    let pts = &pts[start..end];
    if pts.is_empty() {
        return;
    }
    let half = 0.5 * width;
    let dense = pts.len() as f64 > 1.2 * view.size[0];
    if !dense {
        let mut prev: Option<[f64; 2]> = None;
        for p in pts {
            let [t, y] = at(p);
            if !y.is_finite() {
                prev = None;
                continue;
            }
            let q = [view.px(t), view.py(y)];
            match prev {
                Some(a) => {
                    mesh.line(a, q, width, color);
                    // A square cap hides the gap at the joint.
                    mesh.rect(
                        [q[0] - half, q[1] - half],
                        [q[0] + half, q[1] + half],
                        color,
                    );
                }
                None => mesh.rect(
                    [q[0] - half, q[1] - half],
                    [q[0] + half, q[1] + half],
                    color,
                ),
            }
            prev = Some(q);
        }
        return;
    }
    // Envelope: per pixel column, the range of the values in it and the last value before it.
    let mut col = i64::MIN;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut last: Option<f64> = None;
    let flush = |col: i64, lo: f64, hi: f64, mesh: &mut Mesh| {
        if col == i64::MIN || lo > hi {
            return;
        }
        let x = col as f64 + 0.5;
        mesh.rect([x - half, lo - half], [x + half, hi + half], color);
    };
    for p in pts {
        let [t, y] = at(p);
        if !y.is_finite() {
            continue;
        }
        let c = view.px(t).floor() as i64;
        let v = view.py(y);
        if c != col {
            flush(col, lo, hi, mesh);
            col = c;
            // Join to the previous column's last value.
            lo = last.map_or(v, |l| l.min(v));
            hi = last.map_or(v, |l| l.max(v));
        }
        lo = lo.min(v);
        hi = hi.max(v);
        last = Some(v);
    }
    flush(col, lo, hi, mesh);
}

/// A horizontal line at value `y` across the area, dashed (`dash`, `gap` in points) or solid.
pub fn hline(
    mesh: &mut Mesh,
    view: &View,
    y: f64,
    width: f64,
    dash: Option<(f64, f64)>,
    color: Color32,
) {
    if !view.valid() || !(view.y[0]..=view.y[1]).contains(&y) {
        return;
    }
    let py = view.py(y);
    let half = 0.5 * width;
    match dash {
        None => mesh.rect([0.0, py - half], [view.size[0], py + half], color),
        Some((d, g)) => {
            let mut x = 0.0;
            while x < view.size[0] {
                let e = (x + d).min(view.size[0]);
                mesh.rect([x, py - half], [e, py + half], color);
                x += d + g;
            }
        }
    }
}

/// A vertical line at time `x` across the area.
pub fn vline(mesh: &mut Mesh, view: &View, x: f64, width: f64, color: Color32) {
    if !view.valid() || !(view.x[0]..=view.x[1]).contains(&x) {
        return;
    }
    let px = view.px(x);
    let half = 0.5 * width;
    mesh.rect([px - half, 0.0], [px + half, view.size[1]], color);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(n: usize) -> View {
        View {
            x: [0.0, n as f64],
            y: [-1.0, 1.0],
            size: [100.0, 50.0],
        }
    }

    #[test]
    fn dense_series_cost_one_bar_per_column_and_keep_their_spikes() {
        // 2500 samples over 100 columns with one spike.
        let pts: Vec<[f64; 2]> = (0..2500)
            .map(|i| [i as f64 / 25.0, if i == 1234 { 0.9 } else { 0.0 }])
            .collect();
        let mut m = Mesh::new([50.0, 25.0], 1.0);
        trace(&mut m, &pts, |p| *p, &view(100), 1.5, Color32::RED);
        // 101 columns at most (both edges), 6 vertices each.
        assert!(m.vertices.len() <= 102 * 6, "{} vertices", m.vertices.len());
        let top = m.vertices.iter().map(|v| v.pos[1]).fold(f32::MIN, f32::max);
        // The spike reaches 0.9 → 47.5 points (relative to the mesh centre at 25).
        assert!(top + 25.0 > 47.0, "the spike is lost: top {top}");
    }

    #[test]
    fn sparse_series_are_joined_segments() {
        let pts: Vec<[f64; 2]> = (0..10).map(|i| [i as f64, 0.1 * i as f64 - 0.5]).collect();
        let mut m = Mesh::new([50.0, 25.0], 1.0);
        trace(&mut m, &pts, |p| *p, &view(10), 1.5, Color32::RED);
        // 10 caps and 9 segments, 6 vertices each.
        assert_eq!(m.vertices.len(), (10 + 9) * 6);
    }

    #[test]
    fn dashed_and_solid_rules() {
        let v = view(10);
        let mut m = Mesh::new([50.0, 25.0], 1.0);
        hline(&mut m, &v, 0.5, 1.0, Some((6.0, 4.0)), Color32::GRAY);
        assert_eq!(m.vertices.len(), 10 * 6, "ten dashes over 100 points");
        hline(&mut m, &v, 5.0, 1.0, None, Color32::GRAY);
        assert_eq!(m.vertices.len(), 10 * 6, "outside the range: nothing");
    }
}
