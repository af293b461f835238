//! Mouse perturbation, the gesture: press on the walker (any link) and drag to pull it with a
//! spring, drawn as an arrow while held — in the spirit of MuJoCo's perturbation, but recorded
//! (the spring and its recording as push events are `session::pull`).

use crate::app::session::driver::Driver;
use crate::app::session::pull::PULL_WINDOW_S;
use crate::app::ui::theme;
use crate::render::geometry::Mesh;
use biped_core::walk::Walker;
use eframe::egui::{self, Pos2};

/// How close to a link a press must be to grab it, screen points.
const GRAB_POINTS: f64 = 14.0;

/// Screen points ↔ world metres of the scene.
#[derive(Clone, Copy, Debug)]
pub struct ScreenMap {
    /// The scene's rectangle on screen.
    pub rect: egui::Rect,
    /// World point at its centre.
    pub center: [f64; 2],
    /// World metres per screen point.
    pub per_point: f64,
}

impl ScreenMap {
    /// World coordinates of a screen point.
    pub fn to_world(&self, p: Pos2) -> [f64; 2] {
        let c = self.rect.center();
        [
            self.center[0] + (p.x - c.x) as f64 * self.per_point,
            self.center[1] - (p.y - c.y) as f64 * self.per_point,
        ]
    }

    /// Screen point of world coordinates.
    pub fn to_screen(&self, w: [f64; 2]) -> Pos2 {
        let c = self.rect.center();
        Pos2::new(
            c.x + ((w[0] - self.center[0]) / self.per_point) as f32,
            c.y - ((w[1] - self.center[1]) / self.per_point) as f32,
        )
    }
}

/// Distance from `p` to the segment `a`–`b`.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (qx, qy) = (a[0] + t * dx, a[1] + t * dy);
    ((p[0] - qx).powi(2) + (p[1] - qy).powi(2)).sqrt()
}

/// Is world point `p` on one of the walker's links (within `tol` m)?
pub fn on_walker(w: &Walker, p: [f64; 2], tol: f64) -> bool {
    let pose = &w.sim.data.pose;
    let m = &w.sim.model;
    let pts = [
        pose.base,
        pose.point(&m.knee_st),
        pose.point(&m.hip),
        pose.point(&m.knee_sw),
        pose.point(&m.foot_sw),
    ];
    let top = pose.point(&m.torso_top);
    pts.windows(2)
        .map(|s| to_segment(p, s[0], s[1]))
        .chain([to_segment(p, pts[2], top)])
        .any(|d| d <= tol)
}

/// The pointer over the scene: a press on the walker starts a pull, dragging moves its
/// target, releasing ends it. Returns whether a pull is under way.
pub fn interact_ui(ui: &mut egui::Ui, map: &ScreenMap, driver: &mut Driver) -> bool {
    let resp = ui.interact(map.rect, ui.scope_id().with("pull"), egui::Sense::drag());
    if resp.drag_started() {
        // Where the button went down (the drag starts a few points later).
        let origin = ui.input(|i| i.pointer.press_origin());
        if let Some(pos) = origin.or(resp.interact_pointer_pos()) {
            let p = map.to_world(pos);
            if on_walker(driver.walker(), p, GRAB_POINTS * map.per_point) {
                driver.start_pull(p);
            }
        }
    }
    if let Some(pos) = resp.interact_pointer_pos() {
        if resp.dragged() {
            driver.pull_to(map.to_world(pos));
        }
    }
    if !resp.dragged() {
        driver.end_pull();
    }
    if driver.pull().is_some() {
        ui.ctx().set_cursor_icon(egui::CursorIcon::Grabbing);
    } else if resp.hovered() {
        if let Some(pos) = resp.hover_pos() {
            if on_walker(
                driver.walker(),
                map.to_world(pos),
                GRAB_POINTS * map.per_point,
            ) {
                ui.ctx().set_cursor_icon(egui::CursorIcon::Grab);
            }
        }
    }
    driver.pull().is_some()
}

/// The pull drawn into the scene: an arrow from the grabbed point to the mouse.
pub fn draw(mesh: &mut Mesh, driver: &Driver, pal: &theme::Palette) {
    if let Some(pull) = driver.pull() {
        let a = pull.anchor(driver.walker());
        mesh.arrow(a, pull.target, 3.0, 12.0, pal.push);
        mesh.disc(a, 4.0, pal.push);
    }
}

/// The pull's force as a label next to the mouse.
pub fn label(painter: &egui::Painter, map: &ScreenMap, driver: &Driver) {
    let pal = theme::of(painter.ctx());
    if let Some(pull) = driver.pull() {
        let f = pull.spring(driver.walker());
        painter.text(
            map.to_screen(pull.target) + egui::vec2(10.0, -10.0),
            egui::Align2::LEFT_BOTTOM,
            format!(
                "pull {:.0} N (recorded as pushes every {} s)",
                (f[0] * f[0] + f[1] * f[1]).sqrt(),
                PULL_WINDOW_S
            ),
            egui::FontId::proportional(12.0),
            pal.push,
        );
    }
}
