//! Monte Carlo from a fit's uncertainty (issue 8): how uncertain is the
//! prediction of a model whose parameters were fitted?
//!
//! 1. [`Uncertainty`]: a fit's estimates and their covariance, read from the
//!    `--json` document of `quadlab fit` ([`Uncertainty::from_fit_json`],
//!    keys `params`, `stderr`, `covariance`, `param_order`) or from a
//!    [`FitReport`] directly.
//! 2. [`Uncertainty::sample`]: N parameter sets from the multivariate normal
//!    N(θ̂, Σ): θ = θ̂ + L·z with L·Lᵀ = Σ (nalgebra's Cholesky; a
//!    semi-definite Σ, e.g. zero, through its eigen-decomposition) and z
//!    standard normal (rand_distr's `StandardNormal` on [`Draws`], ChaCha12
//!    seeded by `--seed`: the same seed gives the same draws on every
//!    platform and, the generator being fixed by its algorithm rather than
//!    by rand's choice of `StdRng`, in every version; a test pins the first
//!    draws).
//! 3. [`Uncertainty::apply`]: each set mapped onto the vehicle's parameters
//!    as the fit itself would be ([`VehicleChange`](crate::identification::VehicleChange)):
//!    `thrust-speed` k → `k`; `torque-speed` b → `b`; `torque-thrust` R_H →
//!    `R_H` and `b = R_H·k` (τ = R_H·f = R_H·k·ω²); `inertia-step` I → the
//!    fitted axis of `inertia`; `motor-step` T → `motor_lag.tau_m`.
//! 4. [`Plan`]: the nominal flight (θ̂ itself, which fixes a common time
//!    grid, and the controller's model), the sets drawn and re-drawn, every
//!    set flown as the plant under the controller designed on the
//!    estimates ([`RunSpec`]: four in lockstep), and the percentile bands
//!    ([`bands`]: 5, 50 and 95 %) of any channel. [`fly_bands`] flies the
//!    whole plan at once, natively spread over the machine's cores
//!    (`std::thread::scope`); the page flies it a group of runs per frame.
//!    The draws do not depend on the number of threads nor on the slices.
//!
//! One idea a file: `read.rs` (a fit's document), `uncertainty.rs` (the
//! estimates, checked, onto the vehicle), `sample.rs` (the draws),
//! `runs.rs` (runs on the grid), `plan.rs` (the plan), `bands.rs` (the
//! percentiles), `threads.rs` (work over the cores).

mod bands;
mod plan;
mod read;
mod runs;
mod sample;
mod threads;
mod uncertainty;

pub use bands::{bands, Bands};
pub use plan::{fly_bands, FlightBands, McOptions, Plan};
pub use runs::RunSpec;
pub use sample::{draws, Draws};
pub use uncertainty::Uncertainty;

/// The channels a flight's bands can hold: the trajectory columns of
/// FORMATS §3.2 (without `t`) and the rotor commands `w1..w4`.
pub const CHANNELS: [&str; 16] = [
    "x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r", "w1", "w2", "w3", "w4",
];

/// The fit kinds whose estimates map onto the flight model.
pub const KINDS: [&str; 5] = [
    "thrust-speed",
    "torque-speed",
    "torque-thrust",
    "inertia-step",
    "motor-step",
];
