//! Simulation core of the compliant 5-link biped of *Compliant Biped Walking on Uneven Terrain
//! with Point Feet* (International Journal of Advanced Robotic Systems, DOI 10.5772/62330):
//! dynamics (eq. 1), compliant contact (eq. 2), role exchange (eq. 3), terrain (eq. 25) and the
//! walking controller (section 3).
//!
//! No I/O, no UI, no threads, no platform-dependent floating point: every transcendental
//! function comes from `libm`, so the same inputs give the same bits natively and in
//! WebAssembly. The modules import one way, lowest first (ARCHITECTURE.md):
//! `error`, `lanes` → `model` → `dynamics`, `mjcf` → `terrain` → `contact` → `sim` → `control` →
//! `sample` → `metrics`, `trace` → `walk` → `events` → `preset` → `run` → `batch` → `compare`,
//! `scenarios`, `sweep`, `timeline` → `analysis` → `tune` → `jobs`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod analysis;
pub mod batch;
pub mod compare;
pub mod contact;
pub mod control;
pub mod dynamics;
pub mod error;
pub mod events;
pub mod jobs;
pub mod lanes;
pub mod metrics;
pub mod mjcf;
pub mod model;
pub mod preset;
pub mod run;
pub mod sample;
pub mod scenarios;
pub mod sim;
pub mod sweep;
pub mod terrain;
pub mod timeline;
pub mod trace;
pub mod tune;
pub mod walk;

pub use error::Error;
