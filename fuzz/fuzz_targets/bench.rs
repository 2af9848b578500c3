//! Bench exports (FORMATS §3.4: canonical, RCbenchmark/Flight Stand,
//! Crazyflie), read and then fitted by every kind the way the page's
//! `fit(csv, kind)` and `quadlab fit --json` do.
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::identification::{fit_csv_json, Kind};
use quadlab_core::io::bench::BenchData;

fuzz_target!(|data: &[u8]| {
    // As the CLI and the page read a file: gunzipped when it is gzip.
    let Ok(text) = quadlab_core::io::file_text(data, "f.csv") else { return };
    let Ok(d) = BenchData::parse(&text, "b.csv") else { return };
    let _ = d.time_or_index();
    for name in ["pwm", "w", "thrust", "torque", "t"] {
        let _ = d.need(name, "fuzz", &["pwm", "w", "thrust"]);
    }
    for kind in Kind::ALL {
        if let Ok(json) = fit_csv_json(&text, "b.csv", kind.name()) {
            serde_json::from_str::<serde_json::Value>(&json).expect("fit JSON parses");
        }
    }
});
