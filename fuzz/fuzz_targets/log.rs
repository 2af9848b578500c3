//! The log file (CONTRACT §3.3), with the file's own `# rig:` and with each
//! rig forced (as `--rig` does).
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::diagnosis::log::Log;
use quadlab_core::Rig;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for rig in [None, Some(Rig::Free), Some(Rig::Gimbal), Some(Rig::HingeX), Some(Rig::HingeY)] {
        if let Ok(log) = Log::read(&text, "l.csv", rig) {
            assert!(log.len() >= 10 && log.w.len() == log.len() && log.m.len() == log.len());
            assert!(!log.measured().is_empty());
            let _ = log.median_dt();
        }
    }
});
