//! The inputs file (FORMATS §3.1), with and without a parameters file that
//! has the `pwm` line (so `pwm1..pwm4` inputs are read too).
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::io::inputs::read_inputs;
use quadlab_core::Params;

fuzz_target!(|data: &[u8]| {
    // As the CLI and the page read a file: gunzipped when it is gzip.
    let Ok(text) = quadlab_core::io::file_text(data, "f.csv") else { return };
    let p = Params::preset("testbench-1200").unwrap();
    for params in [None, Some(&p)] {
        if let Ok(u) = read_inputs(&text, "u.csv", params) {
            assert!(!u.is_empty() && u.w.len() == u.len() && u.m.len() == u.len());
            assert!(u.t.windows(2).all(|w| w[1] > w[0]));
            for w in &u.w {
                assert!(w.iter().all(|x| x.is_finite() && *x >= 0.0), "{w:?}");
            }
        }
    }
});
