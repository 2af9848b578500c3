//! Built-in presets: parameters files shipped as data (`presets/*.json`),
//! loadable by name ([`Params::preset`]; the default vehicle is one). The
//! parameters file's reader (`params.rs`) knows nothing of them.

use super::params::Params;
use crate::error::{Error, Result};

/// (name, JSON text) of every built-in preset.
pub const PRESETS: [(&str, &str); 3] = [
    (
        "luukkonen-450",
        include_str!("../../presets/luukkonen-450.json"),
    ),
    (
        "luukkonen-450-nodrag",
        include_str!("../../presets/luukkonen-450-nodrag.json"),
    ),
    (
        "testbench-1200",
        include_str!("../../presets/testbench-1200.json"),
    ),
];

/// Names of the built-in presets.
pub fn names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// A built-in preset by name.
pub fn get(name: &str) -> Result<Params> {
    let (_, text) = PRESETS.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        Error::msg(format!(
            "no preset named '{name}' (presets: {})",
            names().join(", ")
        ))
    })?;
    Params::from_json_str(text, &format!("preset {name}"))
}

impl Params {
    /// A built-in preset by name.
    pub fn preset(name: &str) -> Result<Params> {
        get(name)
    }
}

/// The default vehicle is the `luukkonen-450` preset.
impl Default for Params {
    fn default() -> Self {
        Params::preset("luukkonen-450").expect("built-in preset")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn every_preset_loads_and_is_named_after_its_file() {
        for n in names() {
            let p = get(n).unwrap();
            assert_eq!(p.name.as_deref(), Some(n));
        }
        assert!(get("nope")
            .unwrap_err()
            .to_string()
            .contains("luukkonen-450"));
        let tb = get("testbench-1200").unwrap();
        let line = tb.pwm.unwrap();
        // The paper's line at hover: 4 rotors lift m·g.
        let pwm_hover = (tb.mass * tb.g / 4.0 - line.khb) / line.kha;
        assert!((1300.0..1500.0).contains(&pwm_hover), "{pwm_hover}");
        assert!((tb.b - tb.r_h.unwrap() * tb.k).abs() < 1e-10);
    }
}
