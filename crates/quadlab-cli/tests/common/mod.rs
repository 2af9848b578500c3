//! Helpers shared by the CLI tests: a fresh directory per test, running the
//! `quadlab` binary, reading the CSV files it writes.
#![allow(dead_code)] // each test crate uses some of them

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `quadlab` binary cargo built for these tests.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_quadlab")
}

/// A test's own directory, removed when the test ends, but kept when it
/// fails, so that what the test wrote can be read.
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A fresh, empty directory for one test (named after the test crate, the
/// process and `name`), removed when the test passes.
pub fn dir(name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!(
        "quadlab-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// `quadlab ARGS` run in `cwd`.
pub fn run(cwd: &Path, args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run quadlab")
}

/// Standard output and error as text.
pub fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Exit code, stdout and stderr of `quadlab ARGS` run in `cwd`.
pub fn quadlab_in(cwd: &Path, args: &[&str]) -> (i32, String, String) {
    let o = run(cwd, args);
    let (out, err) = text(&o);
    (o.status.code().unwrap_or(-1), out, err)
}

/// Exit code, stdout and stderr of `quadlab ARGS`.
pub fn quadlab(args: &[&str]) -> (i32, String, String) {
    quadlab_in(Path::new("."), args)
}

/// A numeric CSV written by quadlab: its header and rows.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = std::fs::read_to_string(path).unwrap();
    let mut lines = s.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}
