//! A file's bytes as the text every reader parses: the one place where a
//! gzip-compressed file is opened (FORMATS §3.3: "a file ending in `.gz`
//! is gzip-compressed and is read as its content; this holds for every CSV
//! the project reads").
//!
//! Compression is recognised by gzip's magic bytes `1f 8b` at the start,
//! not by the name: a file renamed without its `.gz`, or one a browser or a
//! download tool already decompressed but kept the name of, reads right
//! either way. Concatenated gzip members (what `cat a.gz b.gz` or a logger
//! that appends makes) are read one after the other, as `gzip -d` does.
//! Bytes that are not UTF-8 are replaced (U+FFFD) rather than refused: the
//! readers then name the line and column of any cell they cannot read.
//!
//! The CLI reads every file through [`file_text`], and the page passes the
//! bytes of a dropped or picked file through it too, so a `.csv.gz` works
//! wherever a `.csv` does.

use crate::error::{Error, Result};
use std::io::Read;

/// Largest text read out of a compressed file (bytes): a corrupt or
/// malicious gzip that inflates without end stops here with a message
/// instead of exhausting memory (a 25 000-row log is about 2 MB).
pub const MAX_TEXT: usize = 256 * 1024 * 1024;

/// Whether `bytes` start with gzip's magic number.
pub fn is_gzip(bytes: &[u8]) -> bool {
    bytes.starts_with(&[0x1f, 0x8b])
}

/// The text of a file's `bytes`, decompressed when they are gzip;
/// `source` names the file in the (one-line) error of a corrupt gzip.
pub fn file_text(bytes: &[u8], source: &str) -> Result<String> {
    if !is_gzip(bytes) {
        return Ok(String::from_utf8_lossy(bytes).into_owned());
    }
    let mut out = Vec::new();
    let mut dec = flate2::read::MultiGzDecoder::new(bytes).take(MAX_TEXT as u64 + 1);
    dec.read_to_end(&mut out).map_err(|e| {
        let why = e.to_string();
        let why = why.lines().next().unwrap_or("unreadable").trim();
        Error::in_file(
            source,
            format!("not a readable gzip file (corrupt or cut short: {why})"),
        )
    })?;
    if out.len() > MAX_TEXT {
        return Err(Error::in_file(
            source,
            format!(
                "gzip content larger than {} MiB: not read",
                MAX_TEXT / (1024 * 1024)
            ),
        ));
    }
    Ok(String::from_utf8_lossy(&out).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn gz(text: &[u8]) -> Vec<u8> {
        use std::io::Write;
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        e.write_all(text).unwrap();
        e.finish().unwrap()
    }

    #[test]
    fn gzip_is_recognised_by_its_magic_bytes_not_by_the_name() {
        let text = "t,w1\n0,1\n";
        let z = gz(text.as_bytes());
        assert_eq!(file_text(&z, "log.csv").unwrap(), text);
        assert_eq!(file_text(&z, "log.csv.gz").unwrap(), text);
        assert_eq!(file_text(text.as_bytes(), "log.csv.gz").unwrap(), text);
    }

    #[test]
    fn concatenated_gzip_members_are_read_one_after_the_other() {
        let mut z = gz(b"t,w1\n0,1\n");
        z.extend(gz(b"0.1,2\n"));
        assert_eq!(file_text(&z, "f").unwrap(), "t,w1\n0,1\n0.1,2\n");
    }

    #[test]
    fn a_corrupt_gzip_is_one_line_naming_the_file() {
        let mut z = gz("t,w1\n0,1\n".repeat(200).as_bytes());
        let n = z.len();
        for b in &mut z[12..n - 8] {
            *b ^= 0x5a;
        }
        let e = file_text(&z, "bad.csv.gz").unwrap_err().to_string();
        assert!(e.starts_with("bad.csv.gz: not a readable gzip file"), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
        let cut = gz(b"t,w1\n0,1\n");
        let e = file_text(&cut[..cut.len() - 6], "cut.gz")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("cut.gz: not a readable gzip file"), "{e}");
    }
}
