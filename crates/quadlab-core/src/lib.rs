//! quadlab's numerics, free of any UI: the model of FORMATS §1 with the
//! effects of §4, rigs, integration, control, identification from bench data,
//! and the diagnosis of measured logs. Builds natively and for
//! `wasm32-unknown-unknown`; the CLI and the page are thin layers over it.
//!
//! Map (see ARCHITECTURE.md): [`model`] (parameters, rotor map, equations),
//! [`effects`] (one file per effect), [`rigs`], [`integrator`], [`control`],
//! [`identification`], [`diagnosis`], [`io`]; [`montecarlo`] (percentile
//! bands of flights from a fit's uncertainty); [`json`] (reading JSON key by
//! key, below the model, which reads its parameters with it).

// Numerical code indexes several arrays with one loop variable and tests
// `!(x > 0.0)` on purpose (it is true for NaN too).
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod control;
pub mod diagnosis;
pub mod effects;
pub mod error;
pub mod identification;
pub mod integrator;
pub mod io;
pub mod json;
pub mod lanes;
pub mod model;
pub mod montecarlo;
pub mod num;
pub mod par;
pub mod rigs;
pub mod workloads;

pub use error::{Error, Result};
pub use model::{Model, Params};
pub use rigs::Rig;
