//! The parameters file (FORMATS §2): what is accepted round-trips through
//! its JSON value and its JSON text, and builds a model and a controller.
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::control::ControllerConfig;
use quadlab_core::{Model, Params, Rig};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(p) = Params::from_json_str(&text, "p.json") else { return };
    let back = Params::from_value(&p.to_value(), "again").expect("written parameters read back");
    assert_eq!(back, p);
    let again = Params::from_json_str(&p.to_json_pretty(), "text").expect("written text reads back");
    assert_eq!(again, p);
    for rig in [Rig::Free, Rig::Gimbal, Rig::HingeX] {
        let _ = Model::new(&p, rig);
    }
    let _ = ControllerConfig::for_params(&p);
});
