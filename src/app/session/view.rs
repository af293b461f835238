//! What the window shows — the plot area and its plots, the parameter panel or drawer, the
//! overlays — as plain state: the keyboard, the toolbar and the JS API change it through
//! commands, the layout reads it.

/// The views of the plot area, as tabs. One today; a view added here gets its tab.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlotView {
    /// The five live time plots.
    #[default]
    Time,
}

impl PlotView {
    /// Every view, in tab order.
    pub const ALL: &'static [PlotView] = &[PlotView::Time];

    /// The tab's title.
    pub fn title(self) -> &'static str {
        match self {
            PlotView::Time => "Time plots",
        }
    }
}

/// What the window shows.
pub struct View {
    /// The plot area is shown.
    pub show_plots: bool,
    /// Which plots of the time view are shown (in `ui::views::plots::IDS` order).
    pub plots_on: [bool; 5],
    /// The plot area's view.
    pub plot_view: PlotView,
    /// Wide layout: the parameter panel is shown.
    pub params_wide: bool,
    /// Narrow layout: the drawer is open.
    pub drawer_open: bool,
    /// The help overlay is shown.
    pub help: bool,
    /// The shortcut sheet is shown.
    pub shortcuts: bool,
    /// The last frame used the narrow layout.
    pub narrow: bool,
    /// Share of the height below the toolbar the plot area takes (follows its resize handle).
    pub plots_share: f32,
    /// The window size the plot area was last laid out for, points.
    pub screen: [f32; 2],
    /// Bumped when the window size changes, so the plot area takes its share of the new size.
    pub plots_gen: u32,
}

impl Default for View {
    fn default() -> Self {
        Self {
            show_plots: true,
            plots_on: [true; 5],
            plot_view: PlotView::Time,
            params_wide: true,
            drawer_open: false,
            help: false,
            shortcuts: false,
            narrow: false,
            plots_share: 0.56,
            screen: [0.0; 2],
            plots_gen: 0,
        }
    }
}

impl View {
    /// Shows or hides the parameters (the drawer when narrow).
    pub fn toggle_params(&mut self) {
        if self.narrow {
            self.drawer_open = !self.drawer_open;
        } else {
            self.params_wide = !self.params_wide;
        }
    }

    /// Shows or hides the parameters (the drawer when narrow).
    pub fn show_params(&mut self, on: bool) {
        if self.narrow {
            self.drawer_open = on;
        } else {
            self.params_wide = on;
        }
    }

    /// Closes the help, the sheet and the drawer (Esc).
    pub fn close_overlays(&mut self) {
        self.help = false;
        self.shortcuts = false;
        self.drawer_open = false;
    }
}
