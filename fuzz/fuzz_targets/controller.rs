//! Controller files (`quadlab fly --controller C.json`), laid over the
//! defaults of a vehicle; what is accepted round-trips.
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::control::{Controller, ControllerConfig};
use quadlab_core::Params;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let p = Params::default();
    let base = ControllerConfig::for_vehicle(&p);
    let Ok(c) = ControllerConfig::from_json_str(&text, "c.json", &base) else { return };
    let back = ControllerConfig::from_value(&c.to_value(), "again", &base).expect("written controller reads back");
    assert_eq!(back, c);
    let _ = Controller::new(&p, &c);
});
