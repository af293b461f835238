//! `biped params`: the parameter registry — every key `--set` and share links accept, with unit,
//! range, default, meaning and paper equation. `--markdown` prints the README's table.

use super::{output, CliError};
use biped_core::preset::{builtin, Kind, PARAMS};

#[derive(clap::Args, Debug)]
pub struct ParamsArgs {
    /// Print a Markdown table (the README's parameter table is this output).
    #[arg(long)]
    markdown: bool,
}

/// The Markdown table of every parameter, defaults from the `paper` preset.
pub fn markdown() -> String {
    let base = builtin("paper").expect("paper preset");
    let mut s = String::from(
        "| key | group | symbol | unit | range | default (`paper`) | applies | paper | meaning |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for p in PARAMS {
        let range = match p.kind {
            Kind::Choice(names) => names.join(" / "),
            Kind::Bool => "true / false".into(),
            _ => format!("{} … {}", p.format(p.min), p.format(p.max)),
        };
        let default = if p.key == "until" && base.until.is_none() {
            "none".to_string()
        } else {
            p.format(base.get(p))
        };
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            p.key,
            p.group,
            p.label,
            if p.unit.is_empty() { "–" } else { p.unit },
            range,
            default,
            if p.live { "live" } else { "reset" },
            if p.eq.is_empty() { "–" } else { p.eq },
            p.doc.replace('|', "\\|"),
        ));
    }
    s
}

pub fn run(a: ParamsArgs) -> Result<(), CliError> {
    if a.markdown {
        return output::print_text(&markdown());
    }
    let base = builtin("paper").expect("paper preset");
    let mut text = String::new();
    for p in PARAMS {
        text.push_str(&format!(
            "{:<8} {:<10} {:>14} {:<10} {}\n",
            p.key,
            p.group,
            p.format(base.get(p)),
            p.unit,
            p.doc
        ));
    }
    output::print_text(&text)
}
