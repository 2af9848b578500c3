//! The general CSV reader (CONTRACT §3): any bytes give a table or an error,
//! and every accessor of a parsed table answers without panicking.
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::io::Table;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(t) = Table::parse(&text, "f.csv") else { return };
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
