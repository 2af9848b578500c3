//! The log file (FORMATS §3.3), with the file's own `# rig:` and with each
//! rig forced (as `--rig` does).
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::diagnosis::log::Log;
use quadlab_core::Rig;

fuzz_target!(|data: &[u8]| {
    // As the CLI and the page read a file: gunzipped when it is gzip.
    let Ok(text) = quadlab_core::io::file_text(data, "f.csv") else { return };
    for rig in [None, Some(Rig::Free), Some(Rig::Gimbal), Some(Rig::HingeX), Some(Rig::HingeY)] {
        if let Ok(log) = Log::read(&text, "l.csv", rig) {
            assert!(log.len() >= 10 && log.w.len() == log.len() && log.m.len() == log.len());
            assert!(!log.measured().is_empty());
            let _ = log.median_dt();
        }
    }
});
