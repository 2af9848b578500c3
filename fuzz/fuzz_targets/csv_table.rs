//! The general CSV reader (FORMATS §3): any bytes (gzip-compressed or not)
//! give a table or a one-line error, and every accessor of a parsed table
//! answers without panicking.
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::io::Table;

fuzz_target!(|data: &[u8]| {
    // As the CLI and the page read a file: gunzipped when it is gzip.
    let Ok(text) = quadlab_core::io::file_text(data, "f.csv") else { return };
    let parsed = Table::parse(&text, "f.csv");
    if let Err(e) = &parsed {
        // Garbage gets a message of one line (FORMATS §5 allows three).
        assert_eq!(e.to_string().lines().count(), 1, "{e}");
    }
    let Ok(t) = parsed else { return };
    assert_eq!(t.row_lines.len(), t.rows());
    let _ = t.meta("rig");
    let _ = t.require_rows(2);
    for (j, name) in t.header.iter().enumerate() {
        let _ = t.is_numeric(j);
        if let Ok(col) = t.column(name) {
            assert_eq!(col.len(), t.rows());
            assert!(col.iter().all(|v| v.is_finite()), "column() gives finite numbers only");
        }
        let _ = t.column_at(j);
        let _ = t.column_sparse(name);
        if let Ok(time) = t.time(name) {
            assert!(time.windows(2).all(|w| w[1] > w[0]));
        }
    }
    let _ = t.column("no such column");
});
