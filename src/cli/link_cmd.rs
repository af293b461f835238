//! `biped link`: the share link of a preset (of a comparison, when the link given is one).

use super::{output, preset_arg, CliError};
use biped_core::preset::{comparison_fragment, link};

#[derive(clap::Args, Debug)]
pub struct LinkArgs {
    /// A built-in preset or a share link to start from.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Override a parameter, KEY=VALUE, or add an event, e=T:KEY=VALUE or e=T:push=IX,IY,DUR
    /// (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Address of the app the link opens.
    #[arg(long, default_value = super::DEFAULT_BASE_URL)]
    base_url: String,
}

pub fn run(a: LinkArgs) -> Result<(), CliError> {
    let (p, other) = preset_arg::resolve_pair(&a.preset, &a.set)?;
    match other {
        Some(o) => {
            let base = a.base_url.split('#').next().unwrap_or(&a.base_url);
            output::print_line(&format!("{base}#{}", comparison_fragment(&p, &o)))
        }
        None => output::print_line(&link(&a.base_url, &p)),
    }
}
