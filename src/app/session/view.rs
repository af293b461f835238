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

/// A theme: the look the window is drawn in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shade {
    /// Dark text on light fills.
    #[default]
    Light,
    /// Light text on dark fills.
    Dark,
}

impl Shade {
    /// Its name in the JS API (`state().theme`).
    pub fn name(self) -> &'static str {
        match self {
            Shade::Light => "light",
            Shade::Dark => "dark",
        }
    }
}

/// Which theme the user wants: the system's (the browser's `prefers-color-scheme`, the desktop's
/// setting) or one of them whatever the system says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ThemeChoice {
    /// Follow the system.
    #[default]
    System,
    /// Always light.
    Light,
    /// Always dark.
    Dark,
}

impl ThemeChoice {
    /// Every choice, in the order the toolbar's button steps through them.
    pub const ALL: &'static [ThemeChoice] =
        &[ThemeChoice::System, ThemeChoice::Light, ThemeChoice::Dark];

    /// Its name in the JS API (`biped.theme(name)`) and in the stored preferences.
    pub fn name(self) -> &'static str {
        match self {
            ThemeChoice::System => "system",
            ThemeChoice::Light => "light",
            ThemeChoice::Dark => "dark",
        }
    }

    /// The choice of a name.
    pub fn by_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.name() == name)
    }

    /// The next choice (the toolbar's button steps system → light → dark → system).
    pub fn next(self) -> Self {
        match self {
            ThemeChoice::System => ThemeChoice::Light,
            ThemeChoice::Light => ThemeChoice::Dark,
            ThemeChoice::Dark => ThemeChoice::System,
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
    /// The theme the last frame was drawn in.
    pub shade: Shade,
    /// The system's theme as the last frame saw it (`None`: the system does not say).
    pub system_shade: Option<Shade>,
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
            shade: Shade::Light,
            system_shade: None,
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
