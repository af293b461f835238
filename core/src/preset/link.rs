//! The share link: a versioned URL fragment, `v=1&preset=NAME&key=value…`, that writes only what
//! differs (bit for bit) from its base preset, and its reader, which applies everything valid
//! and reports everything else, one notice per rejected part.
//!
//! Besides the parameters, a link has reserved keys, each read by a function of its own:
//! `e=T:KEY=VALUE` / `e=T:push=IX,IY,DUR` (timed events, [`crate::events`], any number of them,
//! written after the parameters) and `a=<percent-encoded fragment>` (the run a comparison is
//! made against, written last).

use super::constraints;
use super::registry::{param, short, Param, PARAMS};
use super::{builtin, builtin_names, paper, Preset, BUILTINS};
use crate::error::Error;
pub use crate::error::Notice;
use crate::events::{self, Action, Event, Push, PUSH};

/// Version of the link format this build writes.
pub const LINK_VERSION: u32 = 1;
/// Longest fragment accepted, bytes (room for a comparison of two runs with a few seconds of
/// recorded mouse pushes each; browsers take URLs far longer).
pub const MAX_FRAGMENT: usize = 16384;

/// Keys a link gives that are not registry parameters: the header, events, the comparison run.
const RESERVED: &[&str] = &["v", "preset", EVENT_KEY, COMPARE_KEY, MAP_KEY, TUNE_KEY];
/// The key of a timed event.
const EVENT_KEY: &str = "e";
/// The key of the run a comparison is made against.
const COMPARE_KEY: &str = "a";

impl Notice {
    /// A notice for a refused part: `key` is what the link wrote, the message the error's and
    /// what became of the part ("ignored", "kept …").
    pub fn refused(key: &str, e: &Error, outcome: &str) -> Self {
        Self {
            key: short(key),
            message: format!("{e}: {outcome}"),
        }
    }
}

/// The outcome of reading a link: the preset (every valid part applied) and a notice for each
/// part that was not.
#[derive(Clone, Debug, PartialEq)]
pub struct Parsed {
    /// The preset.
    pub preset: Preset,
    /// What was rejected, and why.
    pub notices: Vec<Notice>,
    /// The run the link compares against (`a=`), if it names one.
    pub compare: Option<Preset>,
}

impl Parsed {
    /// The preset if every part of the link applied; otherwise every notice as one error (for
    /// callers that run exactly what was asked or nothing: the CLI, the WASM core API).
    pub fn strict(self) -> Result<Preset, Error> {
        self.strict_pair().map(|(p, _)| p)
    }

    /// [`Parsed::strict`] with the comparison run, if the link names one.
    pub fn strict_pair(self) -> Result<(Preset, Option<Preset>), Error> {
        if self.notices.is_empty() {
            Ok((self.preset, self.compare))
        } else {
            Err(Error::Link(self.notices))
        }
    }
}

/// Reads a share link, a bare fragment (`#…` optional) or a preset name. Never fails: what is
/// valid is applied on top of the base preset, everything else is reported in `notices`.
///
/// The stages: take the fragment, read its header (version and base preset, wherever they are),
/// apply the `key=value` pairs in order, repair what breaks a constraint between keys, then read
/// the reserved keys: the events (against the parameters as they now are) and the comparison.
pub fn parse_link(text: &str) -> Parsed {
    parse_nested(text, true)
}

/// [`parse_link`]; a comparison run (`a=`) is read only where `compare` allows it (not inside
/// another one).
fn parse_nested(text: &str, compare: bool) -> Parsed {
    let mut notes = Notes::default();
    let Some(frag) = notes.fragment(text) else {
        return notes.into_parsed(paper());
    };
    if !frag.contains('=') && !frag.is_empty() {
        // A bare preset name.
        let preset = notes
            .base_preset(frag)
            .and_then(builtin)
            .unwrap_or_else(paper);
        return notes.into_parsed(preset);
    }
    let pairs: Vec<&str> = frag.split('&').filter(|s| !s.is_empty()).collect();
    let base = notes.header(&pairs);
    let mut preset = builtin(base).unwrap_or_else(paper);
    let set_by_link = notes.apply_pairs(&mut preset, &pairs);
    notes.resolve_conflicts(&mut preset, &set_by_link);
    notes.read_events(&mut preset, &pairs);
    let other = notes.read_comparison(&pairs, compare);
    let mut parsed = notes.into_parsed(preset);
    parsed.compare = other;
    parsed
}

/// The notices gathered while reading a link.
#[derive(Default)]
struct Notes(Vec<Notice>);

impl Notes {
    fn note(&mut self, key: &str, message: String) {
        self.0.push(Notice {
            key: short(key),
            message,
        });
    }

    fn into_parsed(self, preset: Preset) -> Parsed {
        Parsed {
            preset,
            notices: self.0,
            compare: None,
        }
    }

    /// The fragment of a whole URL (what follows '#'), of a bare fragment, or None (with a
    /// notice) for text over [`MAX_FRAGMENT`] bytes.
    fn fragment<'a>(&mut self, text: &'a str) -> Option<&'a str> {
        let trimmed = text.trim();
        if trimmed.len() > MAX_FRAGMENT {
            self.note(
                "",
                format!(
                    "link is {} bytes, longer than the {MAX_FRAGMENT}-byte limit: ignored",
                    trimmed.len()
                ),
            );
            return None;
        }
        Some(match trimmed.find('#') {
            Some(i) => &trimmed[i + 1..],
            None => trimmed,
        })
    }

    /// The built-in called `name`, or None with a notice.
    fn base_preset<'a>(&mut self, name: &'a str) -> Option<&'a str> {
        if BUILTINS.iter().any(|b| b.name == name) {
            return Some(name);
        }
        self.note(
            "preset",
            format!(
                "preset: unknown preset '{}' (allowed: {}); using paper",
                short(name),
                builtin_names().join(", ")
            ),
        );
        None
    }

    /// Version and base preset, wherever they are in the link.
    fn header(&mut self, pairs: &[&str]) -> &'static str {
        let mut version: Option<String> = None;
        let mut base = "paper";
        for pair in pairs {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            let v = percent_decode(v);
            match k {
                "v" => version = Some(v),
                "preset" => {
                    if let Some(b) = self
                        .base_preset(&v)
                        .and_then(|n| BUILTINS.iter().find(|b| b.name == n))
                    {
                        base = b.name;
                    }
                }
                _ => {}
            }
        }
        match version.as_deref() {
            None => self.note("v", format!("link has no version (v=…); read as v={LINK_VERSION}")),
            Some(v) if v == LINK_VERSION.to_string() => {}
            Some(v) => self.note(
                "v",
                format!(
                    "v: unsupported link version '{}' (this build reads v={LINK_VERSION}); keys read as v={LINK_VERSION} where they exist",
                    short(v)
                ),
            ),
        }
        base
    }

    /// Applies every `key=value` pair (range-checked, in order; the last of a repeated key
    /// wins). Returns the registry keys the link gave.
    fn apply_pairs(&mut self, preset: &mut Preset, pairs: &[&str]) -> Vec<&'static str> {
        let mut seen: Vec<&'static str> = Vec::new();
        for pair in pairs {
            let Some((k, v)) = pair.split_once('=') else {
                self.note(pair, format!("'{}' is not key=value: ignored", short(pair)));
                continue;
            };
            if RESERVED.contains(&k) {
                continue;
            }
            let v = percent_decode(v);
            let Some(p) = migrate_v1(k) else {
                self.note(
                    k,
                    format!(
                        "{}: unknown key (see the README's parameter table): ignored",
                        short(k)
                    ),
                );
                continue;
            };
            if seen.contains(&p.key) {
                self.note(
                    k,
                    format!("{}: given more than once; the last value is used", p.key),
                );
            } else {
                seen.push(p.key);
            }
            if let Err(e) = p.parse(&v).and_then(|x| preset.assign(p, x)) {
                self.note(k, format!("{e}: ignored"));
            }
        }
        seen
    }

    /// Values that are valid alone but break a constraint together: the link's own values among the
    /// rule's keys go back to the base preset's (the last good parameters), one notice per rule.
    /// Every rule holds for every built-in, so reverting all of a rule's keys the link set repairs
    /// it; the loop ends after at most one pass per rule.
    fn resolve_conflicts(&mut self, preset: &mut Preset, set_by_link: &[&'static str]) {
        let base = builtin(preset.base).unwrap_or_else(paper);
        for _ in 0..constraints::RULES.len() {
            let Some((rule, err)) = constraints::failing(preset).next() else {
                return;
            };
            let mut reverted = Vec::new();
            for key in rule.keys.iter().filter(|k| set_by_link.contains(k)) {
                if let Some(p) = param(key) {
                    p.put(preset, p.get(&base));
                    reverted.push(*key);
                }
            }
            if reverted.is_empty() {
                // Not the link's doing (cannot happen for a valid base): keep the base whole.
                *preset = base.clone();
            }
            self.0.push(Notice {
                key: reverted.first().copied().unwrap_or("").to_string(),
                message: format!(
                    "{err}: kept {} of the {} preset",
                    if reverted.is_empty() {
                        "every value".to_string()
                    } else {
                        reverted.join(", ")
                    },
                    preset.base
                ),
            });
        }
    }
}

/// The link key of the robustness map's settings (`map=amp=0:0.03:8;vdes=0.4:1.1:8;seeds=2`):
/// not a parameter, so the preset reader skips it and [`map_part`] hands it to the app.
pub const MAP_KEY: &str = "map";

/// The map settings a link carries (the value of its last `map=` pair, percent-decoded), if
/// any. The text is read by the sweeps (`SweepDef::from_map_text`), above this module.
pub fn map_part(text: &str) -> Option<String> {
    reserved_part(text, MAP_KEY)
}

/// The link key of an auto-tune's definition (`tune=free=kv,h1;budget=100;seed=1;objective=reach`):
/// not a parameter, so the preset reader skips it. The text is read by `tune::Spec::parse`.
pub const TUNE_KEY: &str = "tune";

/// The tune definition a link carries (the value of its last `tune=` pair, percent-decoded), if
/// any.
pub fn tune_part(text: &str) -> Option<String> {
    reserved_part(text, TUNE_KEY)
}

/// The value of the last `key=` pair of a link's fragment, percent-decoded.
fn reserved_part(text: &str, key: &str) -> Option<String> {
    let t = text.trim();
    if t.len() > MAX_FRAGMENT {
        return None;
    }
    let frag = t.find('#').map_or(t, |i| &t[i + 1..]);
    frag.split('&')
        .filter_map(|pair| pair.split_once('='))
        .filter(|(k, _)| *k == key)
        .map(|(_, v)| percent_decode(v))
        .next_back()
}

/// Reading the events (`e=`) of a link: its own stage, after the parameters.
impl Notes {
    /// Reads every `e=` pair: each is parsed, then checked in time order against the parameters
    /// as the events before it leave them; one notice per event that cannot apply, the rest
    /// become the preset's events.
    fn read_events(&mut self, preset: &mut Preset, pairs: &[&str]) {
        let mut parsed: Vec<Event> = Vec::new();
        for pair in pairs {
            let Some((EVENT_KEY, v)) = pair.split_once('=') else {
                continue;
            };
            let text = percent_decode(v);
            match parse_event(&text) {
                Ok(e) => parsed.push(e),
                Err(e) => self.note(EVENT_KEY, format!("{e}: ignored")),
            }
        }
        events::sort(&mut parsed);
        let mut live = preset.without_events();
        for e in parsed {
            match live.check_event(&e) {
                Ok(()) => {
                    live.apply_event(&e);
                    preset.events.push(e);
                }
                Err(err) => self.note(EVENT_KEY, format!("{err}: ignored")),
            }
        }
    }
}

/// Reads one event as links write it: `T:KEY=VALUE` (a registry key; choices by name) or
/// `T:push=IX,IY,DUR` (N·s, N·s, s). Only the syntax and the value's own range are checked here;
/// whether the event can apply to a run is [`Preset::check_event`].
pub fn parse_event(text: &str) -> Result<Event, Error> {
    let refuse = |message: String| Error::Event {
        event: short(text),
        message,
    };
    let Some((t, rest)) = text.split_once(':') else {
        return Err(refuse(
            "not T:KEY=VALUE or T:push=IX,IY,DUR (T in seconds)".into(),
        ));
    };
    let time: f64 = match t.trim().parse() {
        Ok(v) if f64::is_finite(v) => v,
        _ => {
            return Err(refuse(format!(
                "time '{}' is not a number of seconds",
                short(t)
            )))
        }
    };
    let Some((key, value)) = rest.split_once('=') else {
        return Err(refuse(format!(
            "'{}' is not KEY=VALUE or push=IX,IY,DUR",
            short(rest)
        )));
    };
    let key = key.trim();
    let action = if key == PUSH {
        let nums: Vec<Option<f64>> = value
            .split(',')
            .map(|x| x.trim().parse::<f64>().ok())
            .collect();
        let [Some(ix), Some(iy), Some(dur)] = nums[..] else {
            return Err(refuse(format!(
                "push needs IX,IY,DUR: two impulses in N·s and a duration in s (got '{}')",
                short(value)
            )));
        };
        let p = Push {
            impulse: [ix, iy],
            duration: dur,
        };
        p.check().map_err(|m| refuse(format!("push: {m}")))?;
        Action::Push(p)
    } else {
        let p = migrate_v1(key).ok_or_else(|| {
            refuse(format!(
                "unknown key '{}' (see the README's parameter table)",
                short(key)
            ))
        })?;
        let v = p.parse(value).map_err(|e| refuse(e.to_string()))?;
        Action::Set {
            key: p.key,
            value: v,
        }
    };
    Ok(Event { time, action })
}

/// An event as links write it (without the `e=`): `T:KEY=VALUE` or `T:push=IX,IY,DUR`, numbers
/// in their shortest exact form.
pub fn event_text(e: &Event) -> String {
    match e.action {
        Action::Set { key, value } => {
            let v = param(key)
                .map(|p| p.format(value))
                .unwrap_or_else(|| format!("{value}"));
            format!("{}:{key}={v}", e.time)
        }
        Action::Push(p) => format!(
            "{}:{PUSH}={},{},{}",
            e.time, p.impulse[0], p.impulse[1], p.duration
        ),
    }
}

/// Reading the comparison run (`a=`) of a link: its own stage, last.
impl Notes {
    /// The run named by the last `a=` pair (a whole fragment, percent-encoded), read as a link of
    /// its own; its notices are prefixed "a: ". A comparison inside a comparison is refused.
    fn read_comparison(&mut self, pairs: &[&str], allowed: bool) -> Option<Preset> {
        let v = pairs
            .iter()
            .filter_map(|p| p.split_once('='))
            .filter(|(k, _)| *k == COMPARE_KEY)
            .map(|(_, v)| v)
            .next_back()?;
        if !allowed {
            self.note(
                COMPARE_KEY,
                "a: the compared run names a comparison of its own: ignored".into(),
            );
            return None;
        }
        let inner = parse_nested(&percent_decode(v), false);
        for n in inner.notices {
            self.0.push(Notice {
                key: COMPARE_KEY.into(),
                message: format!("a: {}", n.message),
            });
        }
        Some(inner.preset)
    }
}

/// Maps a key of a version-1 link to today's parameter. Version 1 is the current version, so this
/// is the identity; when a key is renamed, the old name is mapped here, so old links keep opening.
fn migrate_v1(key: &str) -> Option<&'static Param> {
    param(key)
}

/// Decodes `%XX` escapes (links pasted from some chat clients arrive encoded).
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(v) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Encodes a fragment as the value of `a=`: everything but letters, digits and `-._~:,` as
/// `%XX`, so its `&`, `=` and `#` stay inside the value.
fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len() * 3 / 2);
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~:,".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The fragment of a comparison: run `b` (the one shown), then `a=` with the fragment of `a`
/// (the run it is compared against) percent-encoded.
pub fn comparison_fragment(b: &Preset, a: &Preset) -> String {
    format!(
        "{}&{COMPARE_KEY}={}",
        fragment(b),
        percent_encode(&fragment(a))
    )
}

/// Writes the fragment of a preset: version, base preset, then every parameter that differs from
/// the base (bit for bit), in registry order, then the events in time order.
pub fn fragment(p: &Preset) -> String {
    let base = builtin(p.base).unwrap_or_else(paper);
    let mut s = format!("v={LINK_VERSION}&preset={}", p.base);
    for param in PARAMS {
        let v = param.get(p);
        if v.to_bits() != param.get(&base).to_bits() {
            s.push('&');
            s.push_str(param.key);
            s.push('=');
            s.push_str(&param.format(v));
        }
    }
    for e in &p.events {
        s.push('&');
        s.push_str(EVENT_KEY);
        s.push('=');
        s.push_str(&event_text(e));
    }
    s
}

/// The share link of a preset under `base_url` (e.g. `http://127.0.0.1:8080/`).
pub fn link(base_url: &str, p: &Preset) -> String {
    let base = base_url.split('#').next().unwrap_or(base_url);
    format!("{base}#{}", fragment(p))
}

/// Applies `key=value` on top of a preset (the CLI's `--set`), checking the value's range; a
/// list of them is checked against the constraints afterwards ([`Preset::validate`]).
///
/// `e=T:KEY=VALUE` and `e=T:push=IX,IY,DUR` add an event (kept in time order; checked with the
/// rest by [`Preset::validate`]).
pub fn apply_set(p: &mut Preset, assignment: &str) -> Result<(), Error> {
    let Some((k, v)) = assignment.split_once('=') else {
        return Err(Error::NotAnAssignment {
            text: short(assignment),
        });
    };
    if k.trim() == EVENT_KEY {
        let e = parse_event(v)?;
        p.events.push(e);
        events::sort(&mut p.events);
        return Ok(());
    }
    let param = super::param_or_err(k.trim())?;
    let x = param.parse(v)?;
    p.assign(param, x)
}
