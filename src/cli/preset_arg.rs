//! Resolving `--preset` (a built-in name, a share link or its fragment) and `--set`.

use super::CliError;
use biped_core::preset::Preset;
use biped_core::run;

/// Reads `--preset`, applies every `--set` and checks the result as a whole. Any notice from a
/// link is an error: the CLI runs exactly what was asked or nothing. The one-run form, for the
/// commands that take no comparison (`run` and `link` read both runs of a comparison link).
pub fn resolve(preset: &str, sets: &[String]) -> Result<Preset, CliError> {
    resolve_pair(preset, sets).map(|(p, _)| p)
}

/// [`resolve`], with the run a comparison link compares against (`a=`), if it names one (the
/// `--set` overrides apply to the main run only).
pub fn resolve_pair(preset: &str, sets: &[String]) -> Result<(Preset, Option<Preset>), CliError> {
    run::preset_pair_with(preset, sets).map_err(|e| match e {
        biped_core::Error::Link(_) | biped_core::Error::UnknownPreset { .. } => {
            CliError::input("", e)
        }
        e if e.key().is_some() || matches!(e, biped_core::Error::NotAnAssignment { .. }) => {
            CliError::input("--set ", e)
        }
        e => CliError::input("invalid preset: ", e),
    })
}
