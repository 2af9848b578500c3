//! Least-squares identification from bench data (issue 6).
