//! Integration: the fixed-step RK4 of FORMATS §5, a tight-tolerance
//! reference, and the simulator that turns an inputs file into a trajectory.

pub mod batch;
pub mod delay;
pub mod reference;
pub mod rk4;
pub mod simulate;

pub use crate::io::inputs::Inputs;
pub use crate::io::trajectory::{Trajectory, TRAJ_COLS};
pub use simulate::{
    initial_state, simulate, state_to_row, Diverged, Init, SimOptions, Simulator, INIT_KEYS,
};
