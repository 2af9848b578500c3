//! Files: the general CSV rules, inputs, trajectories, logs and bench
//! exports (FORMATS §3). io reads and writes files; it knows the model's
//! types, but neither the model nor the integrator knows io.

pub mod bench;
pub mod inputs;
pub mod table;
pub mod text;
pub mod trajectory;

pub use table::Table;
pub use text::file_text;
