//! The window's frame around the views: the layout of its regions ([`layout`]), the toolbar,
//! the status line, the help overlay and shortcut sheet, the keyboard.

pub mod help;
pub mod keys;
pub mod layout;
pub mod status;
pub mod toolbar;
