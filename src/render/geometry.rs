//! Triangle lists for the renderer: thick lines, polylines, discs, arrows and filled ground,
//! built on the CPU each frame in world units relative to the view centre.

use super::{Uniforms, Vertex};
use biped_core::control::swing::SwingPlan;
use biped_core::model::{Model, Pose};
use biped_core::terrain::Terrain;
use eframe::egui::Color32;

/// A triangle list in a 2-D view.
pub struct Mesh {
    /// The triangles.
    pub vertices: Vec<Vertex>,
    center: [f64; 2],
    /// World units per screen point.
    pub per_point: f64,
}

fn rgba(c: Color32) -> [u8; 4] {
    c.to_array()
}

impl Mesh {
    /// An empty mesh for a view centred at `center` with `per_point` world units per point.
    pub fn new(center: [f64; 2], per_point: f64) -> Self {
        Self {
            vertices: Vec::with_capacity(8192),
            center,
            per_point,
        }
    }

    fn v(&mut self, p: [f64; 2], c: [u8; 4]) {
        self.vertices.push(Vertex {
            pos: [
                (p[0] - self.center[0]) as f32,
                (p[1] - self.center[1]) as f32,
            ],
            color: c,
        });
    }

    /// A filled triangle.
    pub fn triangle(&mut self, a: [f64; 2], b: [f64; 2], c: [f64; 2], color: Color32) {
        let k = rgba(color);
        self.v(a, k);
        self.v(b, k);
        self.v(c, k);
    }

    /// A quad with per-end colours (for fading trails).
    fn quad2(&mut self, a: [f64; 2], b: [f64; 2], half: f64, ca: [u8; 4], cb: [u8; 4]) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len <= 1e-12 {
            return;
        }
        let (nx, ny) = (-dy / len * half, dx / len * half);
        let a1 = [a[0] + nx, a[1] + ny];
        let a2 = [a[0] - nx, a[1] - ny];
        let b1 = [b[0] + nx, b[1] + ny];
        let b2 = [b[0] - nx, b[1] - ny];
        self.v(a1, ca);
        self.v(a2, ca);
        self.v(b1, cb);
        self.v(b1, cb);
        self.v(a2, ca);
        self.v(b2, cb);
    }

    /// An axis-aligned rectangle from `a` to `b` (any two opposite corners).
    pub fn rect(&mut self, a: [f64; 2], b: [f64; 2], color: Color32) {
        let k = rgba(color);
        let (c, d) = ([a[0], b[1]], [b[0], a[1]]);
        self.v(a, k);
        self.v(c, k);
        self.v(b, k);
        self.v(a, k);
        self.v(b, k);
        self.v(d, k);
    }

    /// A quad with corners `a0`, `a1` on one side and `b0`, `b1` on the other (a ribbon piece).
    pub fn quad_between(
        &mut self,
        a0: [f64; 2],
        a1: [f64; 2],
        b0: [f64; 2],
        b1: [f64; 2],
        color: Color32,
    ) {
        let k = rgba(color);
        self.v(a0, k);
        self.v(a1, k);
        self.v(b1, k);
        self.v(a0, k);
        self.v(b1, k);
        self.v(b0, k);
    }

    /// A segment `width` screen points wide.
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], width: f64, color: Color32) {
        let k = rgba(color);
        self.quad2(a, b, 0.5 * width * self.per_point, k, k);
    }

    /// A polyline `width` points wide (joints are covered by discs for wide lines).
    pub fn polyline(&mut self, pts: &[[f64; 2]], width: f64, color: Color32) {
        for w in pts.windows(2) {
            self.line(w[0], w[1], width, color);
        }
    }

    /// A dashed polyline: `dash` and `gap` in screen points.
    pub fn dashed(&mut self, pts: &[[f64; 2]], width: f64, dash: f64, gap: f64, color: Color32) {
        let (dash, gap) = (dash * self.per_point, gap * self.per_point);
        let mut on = true;
        let mut left = dash;
        for w in pts.windows(2) {
            let (mut a, b) = (w[0], w[1]);
            let mut seg = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            while seg > 1e-12 {
                let step = seg.min(left);
                let t = step / seg;
                let m = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
                if on {
                    self.line(a, m, width, color);
                }
                a = m;
                seg -= step;
                left -= step;
                if left <= 1e-12 {
                    on = !on;
                    left = if on { dash } else { gap };
                }
            }
        }
    }

    /// A disc of `radius` screen points.
    pub fn disc(&mut self, c: [f64; 2], radius: f64, color: Color32) {
        let r = radius * self.per_point;
        let n = 16;
        for i in 0..n {
            let a0 = std::f64::consts::TAU * i as f64 / n as f64;
            let a1 = std::f64::consts::TAU * (i + 1) as f64 / n as f64;
            self.triangle(
                c,
                [c[0] + r * a0.cos(), c[1] + r * a0.sin()],
                [c[0] + r * a1.cos(), c[1] + r * a1.sin()],
                color,
            );
        }
    }

    /// An arrow from `a` to `b`, `width` points wide, with a head of `head` points.
    pub fn arrow(&mut self, a: [f64; 2], b: [f64; 2], width: f64, head: f64, color: Color32) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len <= 1e-9 {
            return;
        }
        let h = (head * self.per_point).min(0.5 * len);
        let (ux, uy) = (dx / len, dy / len);
        let base = [b[0] - ux * h, b[1] - uy * h];
        self.line(a, base, width, color);
        let w = 0.5 * h;
        self.triangle(
            b,
            [base[0] - uy * w, base[1] + ux * w],
            [base[0] + uy * w, base[1] - ux * w],
            color,
        );
    }

    /// The uniform that maps this mesh into a viewport `size` points wide and high.
    pub fn uniforms(&self, size: [f32; 2]) -> Uniforms {
        let w = size[0].max(1.0) as f64 * self.per_point;
        let h = size[1].max(1.0) as f64 * self.per_point;
        Uniforms {
            scale: [(2.0 / w) as f32, (2.0 / h) as f32],
            offset: [0.0, 0.0],
        }
    }
}

/// The colours of the scene and the phase plot, by what they show. The app's theme holds one
/// for each of its themes and passes it in (this module knows no theme).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScenePalette {
    /// Ground fill.
    pub ground: Color32,
    /// Ground outline and the distance ticks.
    pub ground_line: Color32,
    /// Support leg.
    pub support: Color32,
    /// Swing leg.
    pub swing: Color32,
    /// Torso.
    pub torso: Color32,
    /// Joints.
    pub joint: Color32,
    /// The dot at the torso's centre of mass (on the torso).
    pub com: Color32,
    /// Contact force while sticking.
    pub force: Color32,
    /// Contact force while slipping.
    pub slip: Color32,
    /// Friction cone (translucent).
    pub cone: Color32,
    /// Desired swing path (translucent).
    pub path: Color32,
    /// The phase plot's axes through zero.
    pub axis: Color32,
    /// The phase plot's newest point.
    pub now: Color32,
}

/// What the scene shows.
pub struct SceneInput<'a> {
    /// Body constants.
    pub model: &'a Model,
    /// Ground.
    pub terrain: &'a Terrain,
    /// Pose of the walker.
    pub pose: &'a Pose,
    /// World forces on the support and swing feet, N.
    pub forces: [[f64; 2]; 2],
    /// Contact normals of both feet.
    pub normals: [[f64; 2]; 2],
    /// Normal forces of both feet, N.
    pub normal_forces: [f64; 2],
    /// Feet slipping.
    pub slipping: [bool; 2],
    /// Friction coefficient.
    pub mu: f64,
    /// The current swing plan and the desired hip height (the plan is relative to the hip).
    pub plan: Option<(&'a SwingPlan, f64)>,
    /// Metres of arrow per newton.
    pub force_scale: f64,
    /// Its colours.
    pub palette: &'a ScenePalette,
}

/// Builds the walker scene into `mesh`; `half_width` is the visible half-width in metres.
pub fn scene(mesh: &mut Mesh, s: &SceneInput, half_width: f64) {
    let m = s.model;
    let p = s.pose;
    let pal = s.palette;
    let cx = mesh.center[0];
    // Ground: a filled band under the outline, then the outline.
    let mut outline = Vec::with_capacity(256);
    s.terrain
        .outline(cx - half_width - 0.5, cx + half_width + 0.5, &mut outline);
    let bottom = mesh.center[1] - 10.0;
    for w in outline.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ab = [a[0], bottom];
        let bb = [b[0], bottom];
        mesh.triangle(a, ab, b, pal.ground);
        mesh.triangle(b, ab, bb, pal.ground);
    }
    mesh.polyline(&outline, 2.0, pal.ground_line);
    // Distance ticks every 0.5 m.
    let start = ((cx - half_width) / 0.5).floor() as i64;
    let end = ((cx + half_width) / 0.5).ceil() as i64;
    for k in start..=end {
        let x = k as f64 * 0.5;
        let y = s.terrain.height(x);
        let len = if k % 2 == 0 { 10.0 } else { 5.0 };
        mesh.line([x, y], [x, y - len * mesh.per_point], 1.5, pal.ground_line);
    }
    // Desired swing path of eqs. 14–15, placed under a hip at y_des above the support foot.
    if let Some((plan, y_des)) = s.plan {
        let foot = p.base;
        let (x0, x1) = (plan.x_start, plan.x_n + 0.05);
        let n = 60;
        let mut pts = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let x = x0 + (x1 - x0) * i as f64 / n as f64;
            let (d, _) = plan.eval(x);
            pts.push([foot[0] + x + d[0], foot[1] + y_des + d[1]]);
        }
        mesh.dashed(&pts, 2.0, 6.0, 4.0, pal.path);
    }
    // The walker: support leg, torso, swing leg, joints.
    let foot_st = p.base;
    let knee_st = p.point(&m.knee_st);
    let hip = p.point(&m.hip);
    let top = p.point(&m.torso_top);
    let knee_sw = p.point(&m.knee_sw);
    let foot_sw = p.point(&m.foot_sw);
    mesh.polyline(&[foot_sw, knee_sw, hip], 7.0, pal.swing);
    mesh.line(hip, top, 11.0, pal.torso);
    mesh.polyline(&[foot_st, knee_st, hip], 7.0, pal.support);
    for j in [knee_sw, knee_st] {
        mesh.disc(j, 4.5, pal.joint);
    }
    mesh.disc(hip, 6.0, pal.joint);
    mesh.disc(p.point(&m.torso_com), 3.0, pal.com);
    mesh.disc(foot_st, 4.0, pal.support);
    mesh.disc(foot_sw, 4.0, pal.swing);
    // Contact forces and friction cones.
    for (i, foot) in [foot_st, foot_sw].into_iter().enumerate() {
        let f = s.forces[i];
        if s.normal_forces[i] <= 0.0 {
            continue;
        }
        let n = s.normals[i];
        let t = [n[1], -n[0]];
        let len_n = s.normal_forces[i] * s.force_scale;
        for sign in [1.0, -1.0] {
            let edge = [
                foot[0] + len_n * (n[0] + sign * s.mu * t[0]),
                foot[1] + len_n * (n[1] + sign * s.mu * t[1]),
            ];
            mesh.line(foot, edge, 1.5, pal.cone);
        }
        let tip = [
            foot[0] + f[0] * s.force_scale,
            foot[1] + f[1] * s.force_scale,
        ];
        let color = if s.slipping[i] { pal.slip } else { pal.force };
        mesh.arrow(foot, tip, 3.0, 10.0, color);
    }
}

/// The phase plot of the hip's horizontal motion: `trail`, whose points `at` reads as (x_hip,
/// ẋ_hip), oldest first, in `color` faded with age, in a viewport of `size` points showing
/// `[x0, x1] × [v0, v1]`, with the axes and the newest point in `pal`'s colours. The mesh must be
/// `Mesh::new([w/2, h/2], 1.0)`: its world units are the viewport's points.
pub fn phase<T>(
    mesh: &mut Mesh,
    trail: &[T],
    at: impl Fn(&T) -> [f64; 2],
    bounds: [f64; 4],
    size: [f32; 2],
    color: Color32,
    pal: &ScenePalette,
) {
    let [x0, x1, v0, v1] = bounds;
    let (w, h) = (size[0] as f64, size[1] as f64);
    let map = |p: [f64; 2]| [(p[0] - x0) / (x1 - x0) * w, (p[1] - v0) / (v1 - v0) * h];
    let axis = pal.axis;
    // Axes through zero, where visible.
    if x0 < 0.0 && x1 > 0.0 {
        mesh.line(map([0.0, v0]), map([0.0, v1]), 1.0, axis);
    }
    if v0 < 0.0 && v1 > 0.0 {
        mesh.line(map([x0, 0.0]), map([x1, 0.0]), 1.0, axis);
    }
    let n = trail.len();
    let half = 0.5 * 2.0 * mesh.per_point;
    let base = color;
    let fade = |i: usize| {
        let a = 0.08 + 0.92 * (i as f32 / n.max(1) as f32);
        rgba(base.gamma_multiply(a))
    };
    // Samples closer than this to the last one drawn are skipped: at 1 kHz the trail moves a
    // fraction of a point per sample, and every quad costs in software rendering.
    let min_step = 1.5 * mesh.per_point;
    let mut last_drawn = 0;
    for i in 1..n {
        let (a, b) = (map(at(&trail[last_drawn])), map(at(&trail[i])));
        // Role exchanges make x_hip jump: no line across them.
        if (at(&trail[i])[0] - at(&trail[i - 1])[0]).abs() > 0.05 {
            last_drawn = i;
            continue;
        }
        let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        if d < min_step && i + 1 < n {
            continue;
        }
        mesh.quad2(a, b, half, fade(last_drawn), fade(i));
        last_drawn = i;
    }
    if let Some(last) = trail.last() {
        mesh.disc(map(at(last)), 5.0, pal.now);
    }
}
