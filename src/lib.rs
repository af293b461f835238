//! The compliant biped walker of *Compliant Biped Walking on Uneven Terrain with Point Feet*:
//! the tuner (egui panel, wgpu drawing; natively and in the browser through WebAssembly) and the
//! `biped` command line, both on the simulation core [`biped_core`].

pub mod app;
pub mod render;

#[cfg(not(target_arch = "wasm32"))]
pub mod analysis_figures;
#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
#[cfg(not(target_arch = "wasm32"))]
pub mod figures;
#[cfg(not(target_arch = "wasm32"))]
pub mod sweep_map;
#[cfg(not(target_arch = "wasm32"))]
pub mod video;
#[cfg(target_arch = "wasm32")]
pub mod web;

/// The address `scripts/serve.sh` serves the app on; share links default to it.
pub const DEFAULT_BASE_URL: &str = "http://127.0.0.1:8080/";
