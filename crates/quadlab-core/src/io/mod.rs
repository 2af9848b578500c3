//! Files: the general CSV rules, inputs, trajectories, logs, bench exports,
//! and JSON helpers (FORMATS §2, §3).

pub mod bench;
pub mod inputs;
pub mod json;
pub mod table;
pub mod text;
pub mod trajectory;

pub use table::Table;
pub use text::file_text;
