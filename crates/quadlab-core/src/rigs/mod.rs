//! How the vehicle is held (FORMATS §1).
//!
//! - `free`: six degrees of freedom.
//! - `gimbal`: the 3-DOF bench of the test-benches paper: position fixed,
//!   rotation free about a pivot.
//! - `hinge-x` / `hinge-y`: the 1-DOF bench: rotation about body x (roll) or
//!   body y (pitch) only; every other state stays zero.
//!
//! On a rig the pivot is the origin of rotation; without `pendulum_offset` it
//! is at the centre of mass. The constraint is applied to the derivative (the
//! held states get zero rates), so a rig never drifts off its axis.

use crate::error::{Error, Result};

/// A rig.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Rig {
    #[default]
    Free,
    Gimbal,
    HingeX,
    HingeY,
}

impl Rig {
    /// All rigs, in the contract's order.
    pub const ALL: [Rig; 4] = [Rig::Free, Rig::Gimbal, Rig::HingeX, Rig::HingeY];

    /// The contract's name.
    pub fn name(self) -> &'static str {
        match self {
            Rig::Free => "free",
            Rig::Gimbal => "gimbal",
            Rig::HingeX => "hinge-x",
            Rig::HingeY => "hinge-y",
        }
    }

    /// Parse a contract name.
    pub fn parse(s: &str) -> Result<Rig> {
        Rig::ALL
            .into_iter()
            .find(|r| r.name() == s.trim())
            .ok_or_else(|| {
                Error::msg(format!(
                    "unknown rig '{s}' (expected one of: free, gimbal, hinge-x, hinge-y)"
                ))
            })
    }

    /// Whether the vehicle translates.
    pub fn translates(self) -> bool {
        self == Rig::Free
    }

    /// Which body rates (p, q, r) are free.
    pub fn free_rates(self) -> [bool; 3] {
        match self {
            Rig::Free | Rig::Gimbal => [true; 3],
            Rig::HingeX => [true, false, false],
            Rig::HingeY => [false, true, false],
        }
    }

    /// Whether a trajectory column may be non-zero on this rig (position is
    /// held where it starts on a bench, so x, y, z are allowed there).
    pub fn allows(self, column: &str) -> bool {
        let [p, q, r] = self.free_rates();
        match column {
            "x" | "y" | "z" => true,
            "vx" | "vy" | "vz" => self.translates(),
            "roll" | "p" => p,
            "pitch" | "q" => q,
            "yaw" | "r" => r,
            _ => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn names_round_trip() {
        for r in Rig::ALL {
            assert_eq!(Rig::parse(r.name()).unwrap(), r);
        }
        assert!(Rig::parse("hinge-z")
            .unwrap_err()
            .to_string()
            .contains("hinge-x"));
    }
}
