//! The general CSV rules of FORMATS §3, shared by every reader.
//!
//! - A UTF-8 byte-order mark is dropped.
//! - Lines starting with `#` before the header are comments; `# key: value`
//!   is metadata. `#` lines and blank lines after the header are skipped too.
//! - The separator is found on the header line: `,` then `;` then tab, else
//!   runs of white space.
//! - Cells are parsed as numbers once; an empty cell is "missing" (NaN), a
//!   cell that is not a finite number is remembered with its line and column
//!   and reported only when a command asks for that column, so a text column
//!   such as RCbenchmark's `App message` does no harm.
//! - Every data row has as many fields as the header: one more or one less
//!   is an error at that line and column, never a row read shifted (issue
//!   15: `1,620,6,630,620.6,611` under `t,w1,w2,w3,w4` is a decimal comma,
//!   not w1 = 620, w2 = 6). Empty fields after the last column are allowed
//!   (RCbenchmark ends every line, its header too or not, with a separator).
//!   When the extra fields could all be the fractional parts of numbers
//!   written with a decimal comma, the message says "decimal comma?"; see
//!   [`looks_like_decimal_comma`].
//! - Messages quote at most 40 characters of a cell and of the header, with
//!   control characters escaped, so that garbage (random bytes) gets a
//!   message of one line.

use crate::error::{Error, Result};

/// A parsed numeric table.
#[derive(Debug, Clone)]
pub struct Table {
    /// Name of the file, for messages.
    pub source: String,
    /// `# key: value` comments before the header, in order.
    pub meta: Vec<(String, String)>,
    /// Column names as written (trimmed), in order.
    pub header: Vec<String>,
    /// Physical line (from 1) of the header.
    pub header_line: usize,
    /// Physical line of each data row.
    pub row_lines: Vec<usize>,
    cols: Vec<Vec<f64>>,
    bad: Vec<Option<(usize, String)>>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Sep {
    Byte(u8),
    Whitespace,
}

fn detect_sep(header: &str) -> Sep {
    for b in [b',', b';', b'\t'] {
        if header.as_bytes().contains(&b) {
            return Sep::Byte(b);
        }
    }
    Sep::Whitespace
}

/// Parse one cell: `Ok(None)` for empty, `Err(())` for anything that is not a
/// finite number (the caller names the line and column).
#[allow(clippy::result_unit_err)]
pub fn parse_cell(s: &str) -> std::result::Result<Option<f64>, ()> {
    let s = s.trim();
    if s.is_empty() {
        return Ok(None);
    }
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Some(v)),
        _ => Err(()),
    }
}

/// How a cell or a column name is quoted in a message: control characters
/// escaped (a stray carriage return would break the message's line), at
/// most `max` characters.
pub fn shown(s: &str, max: usize) -> String {
    let s = s.trim();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i == max {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

fn is_digits(s: &[u8]) -> bool {
    !s.is_empty() && s.iter().all(u8::is_ascii_digit)
}

/// Whether a `,`-separated row with `extra` fields more than its header
/// could be numbers written with a decimal comma: at least `extra` pairs of
/// neighbouring fields, not overlapping, where an integer (`620`, `-3`) is
/// followed by a field of digits only (`6`), each pair one number cut in
/// two (`620,6` for 620.6). A row of integers with one stray field also
/// passes: the message only asks ("decimal comma?").
pub fn looks_like_decimal_comma(cells: &[&[u8]], extra: usize) -> bool {
    let trimmed: Vec<&[u8]> = cells.iter().map(|c| c.trim_ascii()).collect();
    let mut pairs = 0;
    let mut i = 1;
    while i < trimmed.len() {
        let prev = trimmed[i - 1];
        let int = prev.strip_prefix(b"-").unwrap_or(prev);
        if is_digits(int) && is_digits(trimmed[i]) {
            pairs += 1;
            i += 2;
        } else {
            i += 1;
        }
    }
    extra > 0 && pairs >= extra
}

/// " (decimal comma?)" for a cell such as `620,6` (a number written with a
/// decimal comma in a file separated by `;`, tabs or spaces), else "".
fn comma_hint(cell: &str) -> &'static str {
    let b = cell.trim().as_bytes();
    let b = b.strip_prefix(b"-").unwrap_or(b);
    match b.iter().position(|&c| c == b',') {
        Some(i) if is_digits(&b[..i]) && is_digits(&b[i + 1..]) => {
            " (decimal comma? numbers must use '.')"
        }
        _ => "",
    }
}

impl Table {
    /// The header for a message: its names, comma-separated, each shown as
    /// [`shown`] does and at most 20 of them.
    pub fn header_list(&self) -> String {
        let mut names: Vec<String> = self.header.iter().take(20).map(|h| shown(h, 40)).collect();
        if self.header.len() > 20 {
            names.push(format!("… {} more", self.header.len() - 20));
        }
        names.join(", ")
    }

    /// Parse `text` (the whole file) named `source`.
    pub fn parse(text: &str, source: &str) -> Result<Table> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut meta = Vec::new();
        let mut offset = 0usize;
        let mut line_no = 0usize;
        let mut header_line = 0usize;
        let mut header_text = None;
        for raw in text.split_inclusive('\n') {
            line_no += 1;
            let line = raw.trim_end_matches(['\n', '\r']);
            let trimmed = line.trim();
            if trimmed.is_empty() {
                offset += raw.len();
                continue;
            }
            if let Some(c) = trimmed.strip_prefix('#') {
                if let Some((k, v)) = c.split_once(':') {
                    let k = k.trim();
                    if !k.is_empty() && !k.contains(char::is_whitespace) {
                        meta.push((k.to_string(), v.trim().to_string()));
                    }
                }
                offset += raw.len();
                continue;
            }
            header_line = line_no;
            header_text = Some(line);
            offset += raw.len();
            break;
        }
        let Some(header_text) = header_text else {
            return Err(Error::in_file(source, "empty file: no header row"));
        };
        let sep = detect_sep(header_text);
        let mut header: Vec<String> = split_line(header_text, sep)
            .into_iter()
            .map(|s| s.trim().trim_matches('"').trim().to_string())
            .collect();
        // A trailing separator (RCbenchmark) leaves empty names at the end.
        while header.last().is_some_and(|h| h.is_empty()) {
            header.pop();
        }
        if header.is_empty() {
            return Err(Error::at_line(source, header_line, "empty header row"));
        }
        for (i, h) in header.iter().enumerate() {
            if header[..i].contains(h) && !h.is_empty() {
                return Err(Error::at(
                    source,
                    header_line,
                    i + 1,
                    format!("column '{}' appears twice in the header", shown(h, 40)),
                ));
            }
        }
        let ncol = header.len();
        let mut table = Table {
            source: source.to_string(),
            meta,
            header,
            header_line,
            row_lines: Vec::new(),
            cols: vec![Vec::new(); ncol],
            bad: vec![None; ncol],
        };
        let rest = &text[offset..];
        match sep {
            Sep::Byte(b) => table.read_csv(rest, b, header_line)?,
            Sep::Whitespace => table.read_ws(rest, header_line)?,
        }
        Ok(table)
    }

    fn push_row<'a>(
        &mut self,
        line: usize,
        cells: impl Iterator<Item = &'a [u8]>,
        sep: Option<u8>,
    ) -> Result<()> {
        let ncol = self.cols.len();
        let cells: Vec<&[u8]> = cells.collect();
        // Empty fields after the last column: trailing separators.
        let mut nf = cells.len();
        while nf > ncol && cells[nf - 1].trim_ascii().is_empty() {
            nf -= 1;
        }
        if nf > ncol {
            let hint = if sep == Some(b',') && looks_like_decimal_comma(&cells[..nf], nf - ncol) {
                " (decimal comma? numbers must use '.', or the file ';' as its separator)"
            } else {
                ""
            };
            return Err(Error::at(
                &self.source,
                line,
                ncol + 1,
                format!("row has {nf} fields, the header {ncol}{hint}"),
            ));
        }
        if nf < ncol {
            return Err(Error::at(
                &self.source,
                line,
                nf + 1,
                format!(
                    "row has {nf} fields, the header {ncol} (column '{}' and after missing)",
                    shown(&self.header[nf], 40)
                ),
            ));
        }
        for (j, cell) in cells[..ncol].iter().enumerate() {
            let v = match std::str::from_utf8(cell)
                .map_err(|_| ())
                .and_then(parse_cell)
            {
                Ok(Some(v)) => v,
                Ok(None) => f64::NAN,
                Err(()) => {
                    if self.bad[j].is_none() {
                        self.bad[j] = Some((line, shown(&String::from_utf8_lossy(cell), 40)));
                    }
                    f64::NAN
                }
            };
            self.cols[j].push(v);
        }
        self.row_lines.push(line);
        Ok(())
    }

    fn read_csv(&mut self, rest: &str, sep: u8, header_line: usize) -> Result<()> {
        // Lines are split here so that line numbers stay physical (the csv
        // crate does not count the blank and comment lines it skips); a line
        // with quotes goes through the csv crate, the rest is split directly.
        let mut rec = csv::ByteRecord::new();
        for (i, raw) in rest.lines().enumerate() {
            let line = header_line + 1 + i;
            let t = raw.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            if t.contains('"') {
                let mut rdr = csv::ReaderBuilder::new()
                    .delimiter(sep)
                    .has_headers(false)
                    .flexible(true)
                    .trim(csv::Trim::All)
                    .from_reader(t.as_bytes());
                match rdr.read_byte_record(&mut rec) {
                    Ok(_) => self.push_row(line, rec.iter(), Some(sep))?,
                    Err(e) => {
                        return Err(Error::at_line(
                            &self.source,
                            line,
                            format!("unreadable CSV: {e}"),
                        ))
                    }
                }
            } else {
                self.push_row(line, t.as_bytes().split(|&c| c == sep), Some(sep))?;
            }
        }
        Ok(())
    }

    fn read_ws(&mut self, rest: &str, header_line: usize) -> Result<()> {
        for (i, line) in rest.lines().enumerate() {
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            self.push_row(
                header_line + 1 + i,
                t.split_whitespace().map(str::as_bytes),
                None,
            )?;
        }
        Ok(())
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.row_lines.len()
    }

    /// Index of a column by exact name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Whether a column of that name exists.
    pub fn has(&self, name: &str) -> bool {
        self.index(name).is_some()
    }

    /// Metadata value of `# key: value`.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.meta
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// A column whose every cell must be a finite number.
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        let j = self.index(name).ok_or_else(|| {
            Error::in_file(
                &self.source,
                format!("missing column '{name}' (found: {})", self.header_list()),
            )
        })?;
        self.column_at(j)
    }

    /// As [`Table::column`], by index.
    pub fn column_at(&self, j: usize) -> Result<&[f64]> {
        if let Some((line, text)) = &self.bad[j] {
            return Err(Error::at(
                &self.source,
                *line,
                j + 1,
                format!(
                    "column '{}': '{text}' is not a finite number{}",
                    self.header[j],
                    comma_hint(text)
                ),
            ));
        }
        let col = &self.cols[j];
        if let Some(i) = col.iter().position(|v| v.is_nan()) {
            return Err(Error::at(
                &self.source,
                self.row_lines[i],
                j + 1,
                format!("column '{}': empty cell", self.header[j]),
            ));
        }
        Ok(col)
    }

    /// A column where empty cells are allowed (NaN); non-numbers still fail.
    pub fn column_sparse(&self, name: &str) -> Option<Result<&[f64]>> {
        let j = self.index(name)?;
        if let Some((line, text)) = &self.bad[j] {
            return Some(Err(Error::at(
                &self.source,
                *line,
                j + 1,
                format!(
                    "column '{name}': '{text}' is not a finite number{}",
                    comma_hint(text)
                ),
            )));
        }
        Some(Ok(&self.cols[j]))
    }

    /// Whether a column has at least one numeric cell and no bad cells.
    pub fn is_numeric(&self, j: usize) -> bool {
        self.bad[j].is_none() && self.cols[j].iter().any(|v| !v.is_nan())
    }

    /// A strictly increasing time column.
    pub fn time(&self, name: &str) -> Result<&[f64]> {
        let t = self.column(name)?;
        let j = self.index(name).unwrap_or(0);
        for i in 1..t.len() {
            if !(t[i] > t[i - 1]) {
                return Err(Error::at(
                    &self.source,
                    self.row_lines[i],
                    j + 1,
                    format!(
                        "column '{name}': time {} does not increase (previous row: {})",
                        t[i],
                        t[i - 1]
                    ),
                ));
            }
        }
        Ok(t)
    }

    /// An error unless the table has at least `n` rows.
    pub fn require_rows(&self, n: usize) -> Result<()> {
        if self.rows() < n {
            return Err(Error::in_file(
                &self.source,
                format!("{} data rows, at least {n} needed", self.rows()),
            ));
        }
        Ok(())
    }
}

fn split_line(line: &str, sep: Sep) -> Vec<&str> {
    match sep {
        Sep::Byte(b) => line.split(b as char).collect(),
        Sep::Whitespace => line.split_whitespace().collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn physical_line_numbers_with_comments_and_bom() {
        let text = "\u{feff}# rig: hinge-x\n# a comment\nt,w1\n0,1\n\n0.1,abc\n";
        let t = Table::parse(text, "f.csv").unwrap();
        assert_eq!(t.meta("rig"), Some("hinge-x"));
        assert_eq!(t.header_line, 3);
        assert_eq!(t.row_lines, vec![4, 6]);
        let e = t.column("w1").unwrap_err().to_string();
        assert_eq!(e, "f.csv:6:2: column 'w1': 'abc' is not a finite number");
    }

    #[test]
    fn separators() {
        for text in [
            "a;b\n1;2\n",
            "a\tb\n1\t2\n",
            "a  b\n 1   2\n",
            "a,b,\n1,2,\n",
        ] {
            let t = Table::parse(text, "s").unwrap();
            assert_eq!(t.header, vec!["a", "b"], "{text:?}");
            assert_eq!(t.column("b").unwrap(), &[2.0]);
        }
    }

    #[test]
    fn a_decimal_comma_is_an_error_at_its_line_that_asks_about_it() {
        let e = Table::parse(
            "t,w1,w2,w3,w4\n0,620,630,620,611\n1,620,6,630,620.6,611\n",
            "u.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("u.csv:3:6: row has 6 fields, the header 5 (decimal comma?"),
            "{e}"
        );
        // Two numbers cut in two: two extra fields.
        let e = Table::parse("t,w1,w2\n0,1,2\n0,5,620,6,630,5\n", "v")
            .unwrap_err()
            .to_string();
        assert!(e.contains("decimal comma?"), "{e}");
    }

    #[test]
    fn a_decimal_comma_inside_a_cell_is_asked_about() {
        let t = Table::parse("t;w1\n0;620,6\n", "s.csv").unwrap();
        let e = t.column("w1").unwrap_err().to_string();
        assert_eq!(
            e,
            "s.csv:2:2: column 'w1': '620,6' is not a finite number (decimal comma? numbers must use '.')"
        );
        let t = Table::parse("t;w1\n0;6x\n", "s.csv").unwrap();
        assert!(!t.column("w1").unwrap_err().to_string().contains("comma"));
    }

    #[test]
    fn an_extra_field_that_cannot_be_a_fraction_does_not_suggest_a_decimal_comma() {
        for row in ["0.5,1.5,2.5,abc", "0.5,1.5,2.5,7", "0.5,1.5,2.5,-1"] {
            let e = Table::parse(&format!("t,a,b\n{row}\n"), "f.csv")
                .unwrap_err()
                .to_string();
            assert_eq!(e, "f.csv:2:4: row has 4 fields, the header 3", "{row}");
        }
        // With ';' as the separator a comma is no separator at all.
        let e = Table::parse("t;a\n0;1;2\n", "s").unwrap_err().to_string();
        assert_eq!(e, "s:2:3: row has 3 fields, the header 2");
    }

    #[test]
    fn a_row_with_fewer_fields_than_the_header_is_an_error_at_its_line() {
        let e = Table::parse("t,w1,w2\n0,1,2\n# c\n0.1,1\n", "u.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "u.csv:4:3: row has 2 fields, the header 3 (column 'w2' and after missing)"
        );
        let e = Table::parse("t a b\n0 1 2\n1 2\n", "w")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("w:3:3: row has 2 fields"), "{e}");
    }

    #[test]
    fn empty_fields_after_the_last_column_are_trailing_separators() {
        for text in ["a,b,\n1,2,\n", "a,b\n1,2,\n", "a,b,\n1,2\n", "a,b\n1,2,,\n"] {
            let t = Table::parse(text, "s").unwrap();
            assert_eq!(t.column("b").unwrap(), &[2.0], "{text:?}");
        }
        // An empty cell inside the row is still a cell.
        let t = Table::parse("a,b,c\n1,,3\n", "s").unwrap();
        assert!(t.column_sparse("b").unwrap().unwrap()[0].is_nan());
    }

    #[test]
    fn garbage_gets_a_one_line_message() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(15);
        for _ in 0..50 {
            let bytes: Vec<u8> = (0..2048).map(|_| rng.gen()).collect();
            let text = String::from_utf8_lossy(&bytes);
            let msg = match Table::parse(&text, "g.bin") {
                Err(e) => e.to_string(),
                Ok(t) => t.column("t").unwrap_err().to_string(),
            };
            assert_eq!(msg.lines().count(), 1, "{msg}");
            assert!(msg.starts_with("g.bin:"), "{msg}");
            assert!(msg.chars().count() < 1500, "{msg}");
        }
    }

    #[test]
    fn nan_and_time_order_rejected() {
        let t = Table::parse("t,x\n0,NaN\n1,2\n1,3\n", "g").unwrap();
        assert!(t.column("x").unwrap_err().to_string().starts_with("g:2:2:"));
        assert!(t.time("t").unwrap_err().to_string().starts_with("g:4:1:"));
        assert!(Table::parse("# only\n\n", "e").is_err());
        let m = t.column("y").unwrap_err().to_string();
        assert!(
            m.contains("missing column 'y'") && m.contains("t, x"),
            "{m}"
        );
    }
}
