//! Analyses of the walker that the locomotion literature reports: push recovery
//! ([`push`]), step-to-step stability at the middle support moment ([`stability`], on the
//! Poincaré section of [`section`]), and the ground behind the paper's force bound ([`ground`]).
//! The numerical machinery ([`maps`]: Jacobians, Newton, multipliers, the gait sensitivity norm;
//! [`bisect`]: thresholds) is generic and tested on maps with known answers.
//!
//! Like the rest of the core: no threads, no clocks, no I/O. The searches are sequences of
//! independent walks; front ends run them in parallel (the CLI with rayon, the browser in the
//! robustness view's Web Workers) through the per-phase and per-point functions here.

pub mod bisect;
pub mod ground;
pub mod maps;
pub mod push;
pub mod section;
pub mod stability;
