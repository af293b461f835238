//! How a sweep is written down: [`SweepDef`], the one definition the CLI (`--axis KEY=LO:HI:N`),
//! the browser (`window.biped.map(json)`) and the share link (`map=…`) all produce. It is plain
//! data (serde), checked and expanded by [`super::Sweep::new`].

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// Most axes a sweep may have.
pub const MAX_AXES: usize = 3;
/// Most values on one axis.
pub const MAX_AXIS_VALUES: usize = 1000;
/// Most runs in one sweep (a million 20-s walks is a week on one core; beyond that, split the
/// campaign into several sweeps).
pub const MAX_RUNS: usize = 1_000_000;
/// Most seeds per cell.
pub const MAX_SEEDS: usize = 1000;
/// Default success tolerance on the mean MSM speed, m/s (section 4's ±0.05 m/s).
pub const DEFAULT_TOLERANCE: f64 = 0.05;

/// A sweep as written: a base preset, one to three axes, seeds, a duration and the success
/// tolerance. Everything but the axes has a default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepDef {
    /// The base: a built-in preset name or a share link / fragment (default `paper`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// The axes, slowest-varying first.
    pub axes: Vec<AxisDef>,
    /// Seeds of random-step terrain: a count N (seeds 1..N) or a list.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<SeedsDef>,
    /// Length of every run, s (default: the base link's stop time, else 20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Success tolerance on the mean MSM speed, m/s (default [`DEFAULT_TOLERANCE`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// The metric a map is coloured by (presentation only: not part of the sweep's identity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub metric: Option<String>,
}

/// Seeds: `N` means seeds 1..N; a list is used as given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SeedsDef {
    /// Seeds 1..N.
    Count(u64),
    /// These seeds, in this order.
    List(Vec<u64>),
}

/// One axis: a registry key and either a numeric range (`lo`, `hi`, `n`, optional `scale`) or a
/// list of `values` (numbers, or names for choice parameters).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisDef {
    /// Registry key.
    pub key: String,
    /// First value of a range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lo: Option<f64>,
    /// Last value of a range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hi: Option<f64>,
    /// Number of values of a range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n: Option<u64>,
    /// `lin` or `log` spacing of a range (default: the registry's scale for the key where
    /// both ends are positive, else `lin`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<String>,
    /// An explicit list of values instead of a range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<AxisValue>>,
}

/// A listed axis value: a number, or text (a choice's name, `true`/`false`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum AxisValue {
    /// A number.
    Num(f64),
    /// Text, read as the parameter reads it in a link.
    Text(String),
}

fn sweep_err(part: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Sweep {
        part: part.into(),
        message: message.into(),
    }
}

impl AxisDef {
    /// Reads the CLI's `KEY=LO:HI:N[:lin|:log]` or `KEY=V1,V2,…`.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let t = text.trim();
        let Some((key, rest)) = t.split_once('=') else {
            return Err(sweep_err(
                format!("axis '{}'", short(t)),
                "not KEY=LO:HI:N or KEY=V1,V2,…",
            ));
        };
        let key = key.trim().to_string();
        let rest = rest.trim();
        let part = || format!("axis {}", short(&key));
        if rest.contains(':') {
            let f: Vec<&str> = rest.split(':').map(str::trim).collect();
            if f.len() != 3 && f.len() != 4 {
                return Err(sweep_err(
                    part(),
                    format!("'{}' is not LO:HI:N or LO:HI:N:log", short(rest)),
                ));
            }
            let num = |s: &str, what: &str| -> Result<f64, Error> {
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        sweep_err(part(), format!("{what} '{}' is not a number", short(s)))
                    })
            };
            let lo = num(f[0], "LO")?;
            let hi = num(f[1], "HI")?;
            let n = f[2].parse::<u64>().map_err(|_| {
                sweep_err(part(), format!("N '{}' is not a whole number", short(f[2])))
            })?;
            Ok(Self {
                key,
                lo: Some(lo),
                hi: Some(hi),
                n: Some(n),
                scale: f.get(3).map(|s| s.to_string()),
                values: None,
            })
        } else {
            let values = rest
                .split(',')
                .map(str::trim)
                .map(|s| match s.parse::<f64>() {
                    Ok(v) if v.is_finite() => AxisValue::Num(v),
                    _ => AxisValue::Text(s.to_string()),
                })
                .collect();
            Ok(Self {
                key,
                values: Some(values),
                ..Self::default()
            })
        }
    }

    /// The CLI form of this axis (what [`AxisDef::parse`] reads).
    pub fn to_text(&self) -> String {
        match &self.values {
            Some(vs) => {
                let v: Vec<String> = vs
                    .iter()
                    .map(|v| match v {
                        AxisValue::Num(x) => format!("{x}"),
                        AxisValue::Text(s) => s.clone(),
                    })
                    .collect();
                format!("{}={}", self.key, v.join(","))
            }
            None => {
                let mut s = format!(
                    "{}={}:{}:{}",
                    self.key,
                    self.lo.unwrap_or(f64::NAN),
                    self.hi.unwrap_or(f64::NAN),
                    self.n.unwrap_or(0)
                );
                if let Some(sc) = &self.scale {
                    s.push(':');
                    s.push_str(sc);
                }
                s
            }
        }
    }
}

impl SeedsDef {
    /// Reads `N` (seeds 1..N) or `S1,S2,…`.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let t = text.trim();
        let bad = || {
            sweep_err(
                "seeds",
                format!("'{}' is not a count N ≥ 1 or a list of seeds", short(t)),
            )
        };
        if t.contains(',') {
            t.split(',')
                .map(|s| s.trim().parse::<u64>().map_err(|_| bad()))
                .collect::<Result<Vec<_>, _>>()
                .map(SeedsDef::List)
        } else {
            t.parse::<u64>().map(SeedsDef::Count).map_err(|_| bad())
        }
    }

    fn to_text(&self) -> String {
        match self {
            SeedsDef::Count(n) => n.to_string(),
            SeedsDef::List(v) => v
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(","),
        }
    }
}

/// Option names of the share link's `map=` text (none of them is a registry key).
const MAP_SEEDS: &str = "seeds";
const MAP_DURATION: &str = "duration";
const MAP_TOLERANCE: &str = "tol";
const MAP_METRIC: &str = "metric";

impl SweepDef {
    /// Reads the share link's map text: `;`-separated parts, each an axis in the CLI's form
    /// (`amp=0:0.03:8`, `terrain=flat,eq25`) or an option `seeds=N|S1,S2`, `duration=S`,
    /// `tol=V`, `metric=NAME`. The base preset is the link's own (not part of the text).
    pub fn from_map_text(text: &str) -> Result<Self, Error> {
        let mut def = SweepDef::default();
        for part in text.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = part.split_once('=').unwrap_or((part, ""));
            let num = |what: &str| {
                v.trim()
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| sweep_err(what, format!("'{}' is not a number", short(v))))
            };
            match k.trim() {
                MAP_SEEDS => def.seeds = Some(SeedsDef::parse(v)?),
                MAP_DURATION => def.duration = Some(num("duration")?),
                MAP_TOLERANCE => def.tolerance = Some(num("tol")?),
                MAP_METRIC => def.metric = Some(v.trim().to_string()),
                _ => def.axes.push(AxisDef::parse(part)?),
            }
        }
        Ok(def)
    }

    /// The share link's map text of this definition (read back by [`SweepDef::from_map_text`]);
    /// the base preset is left out, as the link carries it.
    pub fn to_map_text(&self) -> String {
        let mut parts: Vec<String> = self.axes.iter().map(AxisDef::to_text).collect();
        if let Some(s) = &self.seeds {
            parts.push(format!("{MAP_SEEDS}={}", s.to_text()));
        }
        if let Some(d) = self.duration {
            parts.push(format!("{MAP_DURATION}={d}"));
        }
        if let Some(t) = self.tolerance {
            parts.push(format!("{MAP_TOLERANCE}={t}"));
        }
        if let Some(m) = &self.metric {
            parts.push(format!("{MAP_METRIC}={m}"));
        }
        parts.join(";")
    }
}

/// Text shortened to one readable line for a message.
pub(super) fn short(t: &str) -> String {
    let clean: String = t
        .chars()
        .map(|c| if c.is_control() { '\u{FFFD}' } else { c })
        .collect();
    if clean.chars().count() > 32 {
        format!("{}…", clean.chars().take(32).collect::<String>())
    } else {
        clean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_text_round_trips() {
        for t in [
            "amp=0:0.03:7",
            "kp=1000:100000:5:log",
            "terrain=flat,eq25,steps",
            "vdes=0.5,0.7,0.9",
        ] {
            assert_eq!(AxisDef::parse(t).unwrap().to_text(), t);
        }
        assert!(AxisDef::parse("amp").is_err());
        assert!(AxisDef::parse("amp=0:x:3").is_err());
        assert!(AxisDef::parse("amp=0:1:-3").is_err());
        assert!(AxisDef::parse("amp=0:1").is_err());
    }

    #[test]
    fn map_text_round_trips() {
        let t = "amp=0:0.03:8;vdes=0.4:1.1:8;seeds=2;duration=20;tol=0.05;metric=success";
        let d = SweepDef::from_map_text(t).unwrap();
        assert_eq!(d.axes.len(), 2);
        assert_eq!(d.seeds, Some(SeedsDef::Count(2)));
        assert_eq!(d.to_map_text(), t);
        assert!(SweepDef::from_map_text("amp=0:1:3;duration=abc").is_err());
    }
}
