//! Parts files (`quadlab inertia PARTS.json`).
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::identification::inertia_parts;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(c) = inertia_parts::from_json_str(&text, "parts.json") {
        let _ = c.to_text();
        let _ = c.to_json();
    }
});
