//! The page's URL fragment (`#s=<base64url JSON>`, `#preset=NAME`): the
//! page's own decoder, src/app/share.rs, with the typed `Setup` it
//! restores (src/app/setup.rs), compiled here as they are (no eframe).
#![no_main]
use libfuzzer_sys::fuzz_target;

// At the crate root, as siblings: they name each other as `super::...`.
#[allow(dead_code, unused_imports, clippy::all)]
#[path = "../../src/app/setup.rs"]
mod setup;
#[allow(dead_code, unused_imports, clippy::all)]
#[path = "../../src/app/share.rs"]
mod share;

use share::{decode, encode, Restore};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match decode(&text) {
        Ok(Restore::Setup(s)) => {
            // What was restored is shared again unchanged.
            let again = decode(&encode(&s)).expect("a restored setup encodes to a link that decodes");
            assert_eq!(again, Restore::Setup(s));
        }
        Ok(Restore::Nothing) => {}
        Err(e) => assert!(e.starts_with("shared link"), "{e}"),
    }
});
