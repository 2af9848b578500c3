//! Bench files (CONTRACT §3.4).
