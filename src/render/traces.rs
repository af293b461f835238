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
    /// Where the data area's bottom-left corner is in the mesh, points. Several plots can share
    /// one mesh (one draw): everything is clipped to its own area here, not by the viewport.
    pub origin: [f64; 2],
}

impl View {
    /// Time → points from the area's left edge (not clipped).
    fn px(&self, x: f64) -> f64 {
        (x - self.x[0]) / (self.x[1] - self.x[0]) * self.size[0]
    }
    /// Value → points from the area's bottom, clipped to the area.
    fn py(&self, y: f64) -> f64 {
        ((y - self.y[0]) / (self.y[1] - self.y[0]) * self.size[1]).clamp(0.0, self.size[1])
    }
    /// A point of the area (in its points) into the mesh.
    fn at(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.origin[0] + p[0].clamp(0.0, self.size[0]),
            self.origin[1] + p[1],
        ]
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
            if let Some(a) = prev {
                if let Some((a, b)) = clip_x(a, q, view.size[0]) {
                    let (a, b) = (view.at(a), view.at(b));
                    mesh.line(a, b, width, color);
                    // A square cap hides the gap at the joint.
                    mesh.rect(
                        [b[0] - half, b[1] - half],
                        [b[0] + half, b[1] + half],
                        color,
                    );
                }
            } else if (0.0..=view.size[0]).contains(&q[0]) {
                let c = view.at(q);
                mesh.rect(
                    [c[0] - half, c[1] - half],
                    [c[0] + half, c[1] + half],
                    color,
                );
            }
            prev = Some(q);
        }
        return;
    }
    // Envelope: per pixel column, the range of the values in it joined to the last value
    // before it; then a ribbon through the columns' ranges, its straight stretches merged.
    let mut ribbon = Ribbon::new(half, color);
    let mut col = i64::MIN;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut last: Option<f64> = None;
    for p in pts {
        let [t, y] = at(p);
        if !y.is_finite() {
            continue;
        }
        let c = view.px(t).floor() as i64;
        let v = view.py(y);
        if c != col {
            if col != i64::MIN {
                ribbon.push(mesh, view, col as f64 + 0.5, lo, hi);
            }
            col = c;
            lo = last.map_or(v, |l| l.min(v));
            hi = last.map_or(v, |l| l.max(v));
        }
        lo = lo.min(v);
        hi = hi.max(v);
        last = Some(v);
    }
    if col != i64::MIN {
        ribbon.push(mesh, view, col as f64 + 0.5, lo, hi);
    }
    ribbon.finish(mesh, view);
}

/// The part of segment `a`–`b` with 0 ≤ x ≤ `w`, if any.
fn clip_x(a: [f64; 2], b: [f64; 2], w: f64) -> Option<([f64; 2], [f64; 2])> {
    let (mut a, mut b) = (a, b);
    if a[0] > b[0] {
        std::mem::swap(&mut a, &mut b);
    }
    if b[0] < 0.0 || a[0] > w {
        return None;
    }
    let lerp = |p: [f64; 2], q: [f64; 2], x: f64| {
        let t = if q[0] != p[0] {
            (x - p[0]) / (q[0] - p[0])
        } else {
            0.0
        };
        [x, p[1] + t * (q[1] - p[1])]
    };
    let a2 = if a[0] < 0.0 { lerp(a, b, 0.0) } else { a };
    let b2 = if b[0] > w { lerp(a, b, w) } else { b };
    Some((a2, b2))
}

/// How far (points) a merged ribbon may stray from the columns it stands for.
const RIBBON_TOLERANCE: f64 = 0.35;

/// A band through a sequence of columns `[lo, hi]`, drawn as quads between kept columns. A
/// stretch over which both edges stay within [`RIBBON_TOLERANCE`] of straight lines is one quad
/// (the "sleeve" method: the range of slopes through every column's tolerance window is narrowed
/// column by column; when it empties, the stretch ends). Smooth signals cost a few quads per
/// hundred columns; spikes keep a quad per column.
struct Ribbon {
    half: f64,
    color: Color32,
    /// The stretch's start: x, lo, hi.
    anchor: Option<[f64; 3]>,
    /// Slopes still possible for the lower and upper edge.
    lo_slopes: [f64; 2],
    hi_slopes: [f64; 2],
    /// The last column taken into the stretch.
    end: Option<[f64; 3]>,
}

impl Ribbon {
    fn new(half: f64, color: Color32) -> Self {
        Self {
            half,
            color,
            anchor: None,
            lo_slopes: [f64::NEG_INFINITY, f64::INFINITY],
            hi_slopes: [f64::NEG_INFINITY, f64::INFINITY],
            end: None,
        }
    }

    fn push(&mut self, mesh: &mut Mesh, view: &View, x: f64, lo: f64, hi: f64) {
        let Some(a) = self.anchor else {
            self.anchor = Some([x, lo, hi]);
            return;
        };
        let dx = x - a[0];
        if dx <= 0.0 {
            return;
        }
        let tol = RIBBON_TOLERANCE;
        let narrow = |s: [f64; 2], v: f64, v0: f64| {
            [s[0].max((v - tol - v0) / dx), s[1].min((v + tol - v0) / dx)]
        };
        let lo_s = narrow(self.lo_slopes, lo, a[1]);
        let hi_s = narrow(self.hi_slopes, hi, a[2]);
        if lo_s[0] <= lo_s[1] && hi_s[0] <= hi_s[1] {
            self.lo_slopes = lo_s;
            self.hi_slopes = hi_s;
            self.end = Some([x, lo, hi]);
            return;
        }
        // The stretch ends at the last column it could take; the next one starts there.
        self.flush(mesh, view);
        self.push(mesh, view, x, lo, hi);
    }

    /// Draws the stretch so far and starts the next one at its end.
    fn flush(&mut self, mesh: &mut Mesh, view: &View) {
        let (Some(a), Some(e)) = (self.anchor, self.end) else {
            return;
        };
        let dx = e[0] - a[0];
        let mid = |s: [f64; 2]| 0.5 * (s[0] + s[1]);
        let b = [
            e[0],
            a[1] + mid(self.lo_slopes) * dx,
            a[2] + mid(self.hi_slopes) * dx,
        ];
        let h = self.half;
        let ymax = view.size[1];
        let edge = |x: f64, y: f64| view.at([x, y.clamp(0.0, ymax)]);
        mesh.quad_between(
            edge(a[0], a[1] - h),
            edge(a[0], a[2] + h),
            edge(b[0], b[1] - h),
            edge(b[0], b[2] + h),
            self.color,
        );
        self.anchor = Some(b);
        self.end = None;
        self.lo_slopes = [f64::NEG_INFINITY, f64::INFINITY];
        self.hi_slopes = [f64::NEG_INFINITY, f64::INFINITY];
    }

    fn finish(&mut self, mesh: &mut Mesh, view: &View) {
        match (self.anchor, self.end) {
            (Some(_), Some(_)) => self.flush(mesh, view),
            (Some(a), None) => {
                // A single column: a bar.
                let h = self.half;
                let ymax = view.size[1];
                mesh.rect(
                    view.at([a[0] - h, (a[1] - h).clamp(0.0, ymax)]),
                    view.at([a[0] + h, (a[2] + h).clamp(0.0, ymax)]),
                    self.color,
                );
            }
            _ => {}
        }
    }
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
        None => mesh.rect(
            view.at([0.0, py - half]),
            view.at([view.size[0], py + half]),
            color,
        ),
        Some((d, g)) => {
            let mut x = 0.0;
            while x < view.size[0] {
                let e = (x + d).min(view.size[0]);
                mesh.rect(view.at([x, py - half]), view.at([e, py + half]), color);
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
    mesh.rect(
        view.at([px - half, 0.0]),
        view.at([px + half, view.size[1]]),
        color,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view(n: usize) -> View {
        View {
            x: [0.0, n as f64],
            y: [-1.0, 1.0],
            size: [100.0, 50.0],
            origin: [0.0, 0.0],
        }
    }

    #[test]
    fn dense_series_cost_little_and_keep_their_spikes() {
        // 2500 samples over 100 columns, flat but for one spike.
        let pts: Vec<[f64; 2]> = (0..2500)
            .map(|i| [i as f64 / 25.0, if i == 1234 { 0.9 } else { 0.0 }])
            .collect();
        let mut m = Mesh::new([50.0, 25.0], 1.0);
        trace(&mut m, &pts, |p| *p, &view(100), 1.5, Color32::RED);
        // Flat stretches merge: a handful of quads, not one per column.
        assert!(m.vertices.len() <= 8 * 6, "{} vertices", m.vertices.len());
        let top = m.vertices.iter().map(|v| v.pos[1]).fold(f32::MIN, f32::max);
        // The spike reaches 0.9 → 47.5 points (relative to the mesh centre at 25).
        assert!(top + 25.0 > 47.0, "the spike is lost: top {top}");
    }

    /// The merged ribbon covers every column's range to within the tolerance.
    #[test]
    fn the_ribbon_stays_on_the_columns() {
        let pts: Vec<[f64; 2]> = (0..5000)
            .map(|i| {
                let t = i as f64 / 50.0;
                [t, 0.6 * (t * 0.7).sin() + 0.05 * (t * 13.0).sin()]
            })
            .collect();
        let v = view(100);
        let mut m = Mesh::new([50.0, 25.0], 1.0);
        trace(&mut m, &pts, |p| *p, &v, 1.0, Color32::RED);
        let quads = m.vertices.len() / 6;
        assert!(
            quads < 100,
            "{quads} quads for 100 columns of a smooth signal"
        );
        // Per column, the data's range must lie inside the drawn band (± tolerance + width).
        for c in 0..100 {
            let x = c as f64 + 0.5;
            let (lo, hi) = pts
                .iter()
                .filter(|p| (v.px(p[0]).floor() as i64) == c)
                .map(|p| v.py(p[1]))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                    (a.min(y), b.max(y))
                });
            let mut cover = (f64::INFINITY, f64::NEG_INFINITY);
            for q in m.vertices.chunks(6) {
                let xs: Vec<f64> = q.iter().map(|v| v.pos[0] as f64 + 50.0).collect();
                let (x0, x1) = (
                    xs.iter().cloned().fold(f64::INFINITY, f64::min),
                    xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                );
                if x < x0 - 1e-6 || x > x1 + 1e-6 {
                    continue;
                }
                for v in q {
                    cover.0 = cover.0.min(v.pos[1] as f64 + 25.0);
                    cover.1 = cover.1.max(v.pos[1] as f64 + 25.0);
                }
            }
            assert!(
                cover.0 <= lo + 0.5 + RIBBON_TOLERANCE && cover.1 >= hi - 0.5 - RIBBON_TOLERANCE,
                "column {c}: data {lo:.2} … {hi:.2}, drawn {:.2} … {:.2}",
                cover.0,
                cover.1
            );
        }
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
