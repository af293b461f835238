//! The fonts: egui's own (Ubuntu-Light for text, Hack for numbers), and after them a subset of
//! DejaVu Sans that carries the symbols they lack — arrows (← → ↺ ↶ ↷), shapes (▲ ▼ ■ ●),
//! check marks and crosses (✔ ✕), ☰, ⋯, ⊕, modifier letters (ᵀ) — in both builds, so the
//! desktop draws what the browser draws (where the browser's own fonts would otherwise stand in
//! for the missing glyphs) and neither depends on the fonts of the machine.
//!
//! The subset is `assets/fonts/DejaVuSans-symbols.ttf` (39 KB; built by
//! `scripts/subset-font.sh`, which lists its blocks), under the Bitstream Vera licence with
//! DejaVu's changes in the public domain (`assets/fonts/DejaVu-LICENSE.txt`; the copyright and
//! licence are also in the font's name table). `drawn_tests` checks that every character the
//! UI draws has a glyph in these fonts.

use eframe::egui::{self, FontData, FontFamily, FontInsert, FontPriority, InsertFontFamily};

/// The subset of DejaVu Sans with the symbols egui's fonts lack.
pub const SYMBOLS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans-symbols.ttf");

/// Its name among egui's fonts.
pub const SYMBOLS_NAME: &str = "DejaVuSans-symbols";

/// Adds the symbol font to `ctx` as the last fallback of both families (egui's fonts keep the
/// text's look; the symbols come from DejaVu Sans).
pub fn install(ctx: &egui::Context) {
    let lowest = |family| InsertFontFamily {
        family,
        priority: FontPriority::Lowest,
    };
    ctx.add_font(FontInsert::new(
        SYMBOLS_NAME,
        FontData::from_static(SYMBOLS),
        vec![
            lowest(FontFamily::Proportional),
            lowest(FontFamily::Monospace),
        ],
    ));
}
