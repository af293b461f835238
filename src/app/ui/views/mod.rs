//! What the window shows of the walk and of the jobs: the scene with the phase plane
//! ([`scene`]), the live plots ([`plots`], [`ticks`]), the timeline ([`timeline`]), the mouse
//! pull ([`perturbation`]), run A's ghost and the A/B table ([`compare`]), and the windows of
//! the background jobs ([`robustness`], [`push_test`], [`return_map`], [`tune`]).

pub mod compare;
pub mod perturbation;
pub mod plots;
pub mod push_test;
pub mod return_map;
pub mod robustness;
pub mod scene;
pub mod ticks;
pub mod timeline;
pub mod tune;
