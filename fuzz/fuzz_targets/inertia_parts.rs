//! Parts files (`quadlab inertia PARTS.json`).
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::identification::inertia_parts;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(c) = inertia_parts::from_json_str(&text, "parts.json") {
        // No silent inf or NaN: what is accepted is finite.
        assert!(c.mass.is_finite() && c.mass > 0.0, "{}", c.mass);
        assert!(c
            .com
            .iter()
            .chain(c.tensor.iter().flatten())
            .chain(&c.principal)
            .all(|x| x.is_finite()));
        let _ = c.to_text();
        let _ = c.to_json();
    }
});
