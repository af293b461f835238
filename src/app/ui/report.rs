//! What the last frame drew, in points: the rectangles of the window's regions and of every
//! parameter's controls, and per plot its frame, axis ranges and the tick labels egui_plot was
//! given to draw. `window.biped.layout()` returns it as JSON, so the browser tests check the
//! layout and the axes from the app's own account rather than guessing from pixels; the help
//! overlay uses the same rectangles to name what is where.

use crate::app::api::{LayoutInfo, ParamRects, PlotInfo, RectInfo};
use eframe::egui::Rect;
use std::collections::BTreeMap;

/// One plot as drawn.
#[derive(Clone, Debug)]
pub struct PlotReport {
    /// Stable id ("torso", "hip", "fy", "fx", "tau").
    pub id: &'static str,
    /// The value axis' name, with its unit.
    pub y_label: String,
    /// The data area.
    pub frame: Rect,
    /// The whole plot, axes included.
    pub rect: Rect,
    /// Shown time range, s.
    pub x_range: [f64; 2],
    /// Shown value range.
    pub y_range: [f64; 2],
    /// Labels drawn on the value axis, bottom to top.
    pub y_ticks: Vec<String>,
    /// Labels drawn on the time axis (only the lowest plot has them: the time axes are linked).
    pub x_ticks: Vec<String>,
    /// The y range follows the data (not zoomed or panned by the user).
    pub auto_y: bool,
}

/// The frame's account of itself.
#[derive(Clone, Debug)]
pub struct Report {
    /// Named regions: "toolbar", "status", "params", "scene", "phase", "plots", "message" …
    pub regions: BTreeMap<&'static str, Rect>,
    /// Per parameter key: the rectangles of its slider and of its value field.
    pub params: BTreeMap<&'static str, (Rect, Rect)>,
    /// The plots, top to bottom.
    pub plots: Vec<PlotReport>,
    /// The window, points.
    pub screen: Rect,
    /// Physical pixels per point (the device pixel ratio times the zoom).
    pub pixels_per_point: f32,
    /// The layout is the narrow one (parameters in a drawer).
    pub narrow: bool,
    /// The drawer is open (narrow layout).
    pub drawer_open: bool,
    /// The help overlay is shown.
    pub help: bool,
    /// The shortcut sheet is shown.
    pub shortcuts: bool,
}

impl Default for Report {
    fn default() -> Self {
        Self {
            regions: BTreeMap::new(),
            params: BTreeMap::new(),
            plots: Vec::new(),
            screen: Rect::NOTHING,
            pixels_per_point: 1.0,
            narrow: false,
            drawer_open: false,
            help: false,
            shortcuts: false,
        }
    }
}

impl Report {
    /// Starts a new frame's account.
    pub fn begin(&mut self, screen: Rect, pixels_per_point: f32) {
        self.regions.clear();
        self.params.clear();
        self.plots.clear();
        self.screen = screen;
        self.pixels_per_point = pixels_per_point;
    }

    /// Records a region.
    pub fn region(&mut self, name: &'static str, rect: Rect) {
        self.regions.insert(name, rect);
    }

    /// The account as the JS API gives it.
    pub fn info(&self) -> LayoutInfo {
        let r = |r: &Rect| RectInfo {
            x: r.min.x,
            y: r.min.y,
            w: r.width(),
            h: r.height(),
        };
        LayoutInfo {
            screen: r(&self.screen),
            pixels_per_point: self.pixels_per_point,
            narrow: self.narrow,
            drawer_open: self.drawer_open,
            help: self.help,
            shortcuts: self.shortcuts,
            regions: self
                .regions
                .iter()
                .map(|(k, v)| (k.to_string(), r(v)))
                .collect(),
            params: self
                .params
                .iter()
                .map(|(k, (s, v))| {
                    (
                        k.to_string(),
                        ParamRects {
                            slider: r(s),
                            value: r(v),
                        },
                    )
                })
                .collect(),
            plots: self
                .plots
                .iter()
                .map(|p| PlotInfo {
                    id: p.id.to_string(),
                    y_label: p.y_label.clone(),
                    frame: r(&p.frame),
                    rect: r(&p.rect),
                    x_range: p.x_range,
                    y_range: p.y_range,
                    y_ticks: p.y_ticks.clone(),
                    x_ticks: p.x_ticks.clone(),
                    auto_y: p.auto_y,
                })
                .collect(),
        }
    }
}
