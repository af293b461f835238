//! The tuner's state and what changes it, without any UI: the walk shown and its run A
//! ([`driver`], [`pinned`], [`pull`]), its plot buffers ([`plot_buffers`]), the recorded trace
//! and its export ([`recording`], [`export`], [`download`]), the runs kept to compare with
//! ([`library`]), the link in the address bar and
//! undo over its entries ([`link_history`]), the status line's messages ([`messages`]), the
//! wish for a video recording ([`video`]), what the window shows ([`view`]) and the display
//! preferences kept across reloads ([`prefs`]). Nothing here imports egui: the drawing is `ui`'s.

pub mod download;
pub mod driver;
pub mod export;
pub mod library;
pub mod link_history;
pub mod messages;
pub mod pinned;
pub mod plot_buffers;
pub mod prefs;
pub mod pull;
pub mod recording;
pub mod video;
pub mod view;
