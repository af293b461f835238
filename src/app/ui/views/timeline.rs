//! The timeline bar: a slider over the whole run so far (the walker, its forces and every plot
//! follow it), with a tick for every event, the time shown against the newest, and a way back to
//! the newest sample. Its keys (← → Home) are commands (`crate::app::command`).

use crate::app::session::driver::Driver;
use crate::app::ui::theme;
use biped_core::events::Action;
use eframe::egui;

/// Draws the bar.
pub fn bar_ui(ui: &mut egui::Ui, d: &mut Driver) {
    ui.horizontal(|ui| {
        let head = d.head().time();
        let mut t = d.walker().time();
        ui.label("timeline").on_hover_text(
            "The whole run so far: drag to see the walker, its forces and the plots at any time. \
             Play from a past time to replay it; an edit or a push there forks the run (the old \
             future is kept as run A when none is pinned). ←/→ one control sample, Home the start.",
        );
        let label_w = 230.0;
        ui.spacing_mut().slider_width = (ui.available_width() - label_w).max(120.0);
        let resp = ui.add(
            egui::Slider::new(&mut t, 0.0..=head.max(1e-9))
                .show_value(false)
                .clamping(egui::SliderClamping::Always),
        );
        if resp.changed() {
            d.set_playing(false);
            d.seek(t);
        }
        ticks(ui, &resp.rect, d, head);
        ui.monospace(format!("{:8.3} / {:.3} s", d.walker().time(), head));
        if d.scrubbed()
            && ui
                .button("Newest")
                .on_hover_text("Back to the newest sample")
                .clicked()
        {
            d.seek_samples(u64::MAX);
        }
    });
}

/// A tick above the slider for every event.
fn ticks(ui: &egui::Ui, rect: &egui::Rect, d: &Driver, head: f64) {
    if head <= 0.0 {
        return;
    }
    let pal = theme::of(ui.ctx());
    let painter = ui.painter_at(rect.expand(4.0));
    for e in d.events() {
        if e.time > head {
            continue;
        }
        let x = rect.left() + (e.time / head) as f32 * rect.width();
        let c = match e.action {
            Action::Set { .. } => pal.set_event,
            Action::Push(_) => pal.push,
        };
        painter.line_segment(
            [
                egui::pos2(x, rect.top() - 2.0),
                egui::pos2(x, rect.top() + 5.0),
            ],
            egui::Stroke::new(2.0, c),
        );
    }
}
