//! Files as real loggers and users give them, through every command
//! (FORMATS §3.3, §5; issues 13 and 15): gzip-compressed CSVs read as
//! their content, a corrupt one named in one line, rows with a field too
//! many or too few refused at their line ("decimal comma?"), fits that
//! check the columns they need, and garbage answered in at most 3 lines.

mod common;
use common::*;
use std::io::Write;
use std::path::Path;

fn gz(text: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(text).unwrap();
    e.finish().unwrap()
}

fn data(rel: &str) -> String {
    format!("{}/../../tests/data/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// A command that must fail with a short message holding `want`.
fn fails(cwd: &Path, args: &[&str], want: &str) -> String {
    let (code, _, err) = quadlab_in(cwd, args);
    assert_ne!(code, 0, "{args:?} should fail");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!((1..=3).contains(&err.lines().count()), "{args:?}: {err}");
    assert!(err.contains(want), "{args:?}: expected {want:?} in: {err}");
    err
}

const PARAMS: &str = r#"{"mass":0.468,"arm":0.225,"k":2.98e-6,"b":1.14e-7,
 "inertia":[4.856e-3,4.856e-3,8.801e-3]}"#;

#[test]
fn every_command_reads_a_gzipped_csv_as_its_content() {
    let d = dir("gz");
    std::fs::write(d.join("p.json"), PARAMS).unwrap();
    let u = "t,w1,w2,w3,w4\n0,620,620,620,620\n0.5,620,620,620,620\n";
    // By its magic bytes, whatever the name.
    std::fs::write(d.join("u.csv.gz"), gz(u.as_bytes())).unwrap();
    std::fs::write(d.join("u_renamed.csv"), gz(u.as_bytes())).unwrap();
    std::fs::write(d.join("u.csv"), u).unwrap();
    let mut outs = Vec::new();
    for f in ["u.csv", "u.csv.gz", "u_renamed.csv"] {
        let out = format!("x_{f}.csv");
        let (code, _, err) = quadlab_in(
            &d,
            &[
                "simulate", "--params", "p.json", "--inputs", f, "--out", &out,
            ],
        );
        assert_eq!(code, 0, "{f}: {err}");
        outs.push(std::fs::read_to_string(d.join(&out)).unwrap());
    }
    assert!(outs.iter().all(|o| o == &outs[0]));
    let bench = std::fs::read(data("bench/rcbenchmark-strawson2018/a1_7.csv")).unwrap();
    std::fs::write(d.join("a1_7.csv.gz"), gz(&bench)).unwrap();
    let (code, out, err) = quadlab_in(
        &d,
        &["fit", "a1_7.csv.gz", "--kind", "thrust-pwm", "--json"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"kHa\""), "{out}");
    let (code, out, err) = quadlab_in(
        &d,
        &[
            "diagnose",
            &data("flight/crazypad-masalimov2024/cp001.csv.gz"),
            "--params",
            &data("flight/crazypad-masalimov2024/params_E8.json"),
            "--horizon",
            "0.2",
            "--json",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"verdict\""), "{out}");
}

#[test]
fn a_corrupt_gzip_is_one_line_naming_the_file() {
    let d = dir("corrupt");
    std::fs::write(d.join("p.json"), PARAMS).unwrap();
    let mut z = gz("t,w1,w2,w3,w4\n0,620,620,620,620\n".repeat(50).as_bytes());
    let n = z.len();
    z.truncate(n / 2);
    std::fs::write(d.join("u.csv.gz"), &z).unwrap();
    let e = fails(
        &d,
        &[
            "simulate", "--params", "p.json", "--inputs", "u.csv.gz", "--out", "x.csv",
        ],
        "u.csv.gz: not a readable gzip file",
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    fails(
        &d,
        &["fit", "u.csv.gz", "--kind", "thrust-pwm"],
        "u.csv.gz: not a readable gzip file",
    );
    fails(
        &d,
        &["diagnose", "u.csv.gz", "--params", "p.json"],
        "u.csv.gz: not a readable gzip file",
    );
}

#[test]
fn a_decimal_comma_is_refused_at_its_line_not_read_shifted() {
    let d = dir("comma");
    std::fs::write(d.join("p.json"), PARAMS).unwrap();
    std::fs::write(
        d.join("u.csv"),
        "t,w1,w2,w3,w4\n0,620,620,620,620\n1,620,6,630,620.6,611\n",
    )
    .unwrap();
    fails(
        &d,
        &[
            "simulate", "--params", "p.json", "--inputs", "u.csv", "--out", "x.csv",
        ],
        "u.csv:3:6: row has 6 fields, the header 5 (decimal comma?",
    );
    std::fs::write(
        d.join("short.csv"),
        "t,w1,w2,w3,w4\n0,620,620,620,620\n1,620,620\n",
    )
    .unwrap();
    fails(
        &d,
        &[
            "simulate",
            "--params",
            "p.json",
            "--inputs",
            "short.csv",
            "--out",
            "x.csv",
        ],
        "short.csv:3:4: row has 3 fields, the header 5",
    );
    assert!(!d.join("x.csv").exists(), "nothing written");
}

#[test]
fn fits_refuse_files_without_the_columns_their_model_needs() {
    let d = dir("fitcols");
    let mut steps = String::from("pwm,w\n");
    for i in 0..60 {
        steps.push_str(&format!(
            "{},{}\n",
            if i < 20 { 1100 } else { 1300 },
            if i < 20 { 0 } else { 180 }
        ));
    }
    std::fs::write(d.join("steps.csv"), &steps).unwrap();
    fails(
        &d,
        &["fit", "steps.csv", "--kind", "motor-step"],
        "missing: t (s)",
    );
    let (code, _, err) = quadlab_in(
        &d,
        &["fit", "steps.csv", "--kind", "motor-step", "--dt", "0.01"],
    );
    assert_eq!(code, 0, "{err}");
    let mut inertia = String::from("t,q,my\n");
    for i in 0..100 {
        let t = i as f64 * 0.01;
        let m = if i == 30 {
            ""
        } else if (0.1..0.7).contains(&t) {
            "0.055"
        } else {
            "0"
        };
        inertia.push_str(&format!("{t},{},{m}\n", t * t));
    }
    std::fs::write(d.join("inertia.csv"), &inertia).unwrap();
    fails(
        &d,
        &["fit", "inertia.csv", "--kind", "inertia-step"],
        "inertia.csv:32:3: column 'my': empty cell",
    );
}

#[test]
fn garbage_gets_at_most_three_lines_from_every_command() {
    use std::hash::{BuildHasher, Hasher};
    let d = dir("garbage");
    std::fs::write(d.join("p.json"), PARAMS).unwrap();
    // 2 kB of pseudo-random bytes, a few different ones.
    let mut state = std::collections::hash_map::RandomState::new().build_hasher();
    for n in 0..6 {
        let bytes: Vec<u8> = (0..2048)
            .map(|i| {
                state.write_usize(i * 31 + n);
                state.finish() as u8
            })
            .collect();
        let name = format!("g{n}.csv");
        std::fs::write(d.join(&name), &bytes).unwrap();
        for args in [
            vec![
                "simulate", "--params", "p.json", "--inputs", &name, "--out", "x.csv",
            ],
            vec!["fit", &name, "--kind", "thrust-pwm"],
            vec!["fit", &name, "--kind", "inertia-step"],
            vec!["diagnose", &name, "--params", "p.json"],
        ] {
            fails(&d, &args, &name);
        }
    }
}
