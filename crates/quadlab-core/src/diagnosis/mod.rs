//! Diagnosis of measured logs (issue 4).
