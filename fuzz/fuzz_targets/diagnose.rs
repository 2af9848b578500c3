//! `diagnose(log, params, Options::default())` on arbitrary logs. Bounded so
//! that a million runs finish: logs of at most 100 rows over at most 1.5 s
//! (longer ones are skipped after reading, which is itself fuzzed).
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::diagnosis::{diagnose, log::Log, Options};
use quadlab_core::Params;

const MAX_ROWS: usize = 100;
const MAX_SECONDS: f64 = 1.5;

fuzz_target!(|data: &[u8]| {
    // As the CLI and the page read a file: gunzipped when it is gzip.
    let Ok(text) = quadlab_core::io::file_text(data, "f.csv") else { return };
    let Ok(log) = Log::read(&text, "l.csv", None) else { return };
    if log.len() > MAX_ROWS || log.t[log.len() - 1] - log.t[0] > MAX_SECONDS {
        return;
    }
    let params = if log.rig == quadlab_core::Rig::Free {
        Params::preset("luukkonen-450").unwrap()
    } else {
        Params::preset("testbench-1200").unwrap()
    };
    if let Ok(r) = diagnose(&log, &params, Options::default()) {
        let _ = r.to_text();
        let _ = r.to_json();
    }
});
