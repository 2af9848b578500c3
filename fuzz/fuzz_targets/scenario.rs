//! Scenario files (`quadlab fly --scenario S.json`): a scenario that reads
//! also passes the checks of scenarios built in code.
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::control::Scenario;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(s) = Scenario::from_json_str(&text, "s.json") else { return };
    s.validate().expect("a scenario read from a file validates");
    let _ = s.steps();
});
