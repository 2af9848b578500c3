//! Argument parsing and the commands. Each command reads its files, calls the
//! core, writes its output; errors go to stderr as one to three lines and the
//! exit code is non-zero (CONTRACT §5).

mod diagnose;
mod fit;
mod fly;
mod inertia;
mod simulate;

use quadlab_core::{Error, Params, Result};
use std::collections::BTreeMap;

const USAGE: &str = "\
quadlab: a quadcopter lab (see README.md)

usage:
  quadlab simulate --params P.json|PRESET --inputs U.csv --out X.csv [--rig free] [--dt 0.001] [--init S.json]
      integrate the model under held rotor-speed (w1..w4, or pwm1..pwm4) and moment (mx,my,mz) inputs
  quadlab fly --params P.json --scenario NAME|S.json [--controller C.json] [--wind Fx,Fy,Fz] --out X.csv
      [--rate HZ] [--duration S] [--continue] [--save-controller C.json]
      [--monte-carlo N --fit FIT.json [--bands B.csv] [--seed S] [--channels x,y,z,...]]
      closed-loop flight; scenarios: hover, step-z, step-xy, vrml-sequence, room-tour, manual
      --monte-carlo: X.csv flies the estimates of FIT.json (quadlab fit --json); N draws from its
      covariance give 5/50/95 % bands per channel in B.csv (default X.bands.csv): t, c_p05,c_p50,c_p95
  quadlab fit FILE.csv... --kind KIND [--json] [--out-params P.json] [--params BASE] [--diagnose]
      [--moment N*m] [--axis x|y|z] [--eta 0.75] [--rotors N] [--usable F] ...
      KIND: thrust-pwm thrust-pwm2 thrust-speed torque-thrust torque-speed inertia-step motor-step
            drag-power motor-constants power
  quadlab diagnose LOG.csv --params P.json [--rig R] [--json] [--out-params EXT.json] [--horizon 1] [--folds 3]
      what the model gets wrong in a log, the cause, the extended model and its held-out gain
  quadlab inertia PARTS.json [--json]   inertia from parts (parallel-axis theorem)
  quadlab presets                       list the built-in parameter presets
  quadlab app                           the page as a desktop window (built with --features desktop)

Parameters may name a built-in preset instead of a file.";

/// Parsed arguments: positionals and `--key value` options.
pub struct Args {
    pub cmd: String,
    pub positional: Vec<String>,
    opts: BTreeMap<String, Option<String>>,
    used: std::cell::RefCell<Vec<String>>,
}

impl Args {
    /// Parse `args` (without the program name); `flags` take no value.
    pub fn parse(args: &[String], flags: &[&str]) -> Result<Args> {
        let mut it = args.iter();
        let cmd = it.next().cloned().unwrap_or_default();
        let mut positional = Vec::new();
        let mut opts = BTreeMap::new();
        while let Some(a) = it.next() {
            if let Some(key) = a.strip_prefix("--") {
                let (key, inline) = match key.split_once('=') {
                    Some((k, v)) => (k.to_string(), Some(v.to_string())),
                    None => (key.to_string(), None),
                };
                if opts.contains_key(&key) {
                    return Err(Error::msg(format!("option --{key} given twice")));
                }
                if flags.contains(&key.as_str()) {
                    opts.insert(key, None);
                } else {
                    let v = match inline {
                        Some(v) => v,
                        None => it
                            .next()
                            .cloned()
                            .ok_or_else(|| Error::msg(format!("option --{key} needs a value")))?,
                    };
                    opts.insert(key, Some(v));
                }
            } else {
                positional.push(a.clone());
            }
        }
        Ok(Args {
            cmd,
            positional,
            opts,
            used: Default::default(),
        })
    }

    /// An optional option value.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.used.borrow_mut().push(key.to_string());
        self.opts.get(key).and_then(|v| v.as_deref())
    }

    /// A required option value.
    pub fn req(&self, key: &str) -> Result<&str> {
        self.get(key)
            .ok_or_else(|| Error::msg(format!("{}: missing required option --{key}", self.cmd)))
    }

    /// Whether a flag is present.
    pub fn flag(&self, key: &str) -> bool {
        self.used.borrow_mut().push(key.to_string());
        self.opts.contains_key(key)
    }

    /// A number option.
    pub fn f64_opt(&self, key: &str) -> Result<Option<f64>> {
        match self.get(key) {
            None => Ok(None),
            Some(s) => s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| Error::msg(format!("option --{key}: '{s}' is not a finite number"))),
        }
    }

    /// Fail on options the command did not read.
    pub fn finish(&self) -> Result<()> {
        let used = self.used.borrow();
        for k in self.opts.keys() {
            if !used.contains(k) {
                return Err(Error::msg(format!("{}: unknown option --{k}", self.cmd)));
            }
        }
        Ok(())
    }
}

/// Read a whole file as text, decompressed when it is gzip (every command
/// reads every file through here: CONTRACT v2 §3.3); the error names it.
pub fn read_file(path: &str) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::msg(format!("{path}: cannot read: {e}")))?;
    quadlab_core::io::file_text(&bytes, path)
}

/// Write a whole file; the error names it.
pub fn write_file(path: &str, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::msg(format!("{path}: cannot write: {e}")))
}

/// Parameters from a file, or a built-in preset by name when no such file
/// exists.
pub fn load_params(arg: &str) -> Result<Params> {
    if std::path::Path::new(arg).exists() {
        Params::from_json_str(&read_file(arg)?, arg)
    } else if quadlab_core::model::presets::names().contains(&arg) {
        Params::preset(arg)
    } else {
        Err(Error::msg(format!(
            "{arg}: no such file, and no preset of that name (presets: {})",
            quadlab_core::model::presets::names().join(", ")
        )))
    }
}

/// A reader that closes the pipe early (`quadlab help | head`) ends the
/// output, not the program with a panic: print! panics on a broken pipe, so
/// that one panic exits quietly; every other keeps the default report.
fn quiet_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

/// Run the CLI; returns the exit code.
pub fn run(args: &[String]) -> i32 {
    quiet_broken_pipe();
    let cmd = args.first().map(String::as_str).unwrap_or("");
    let result = match cmd {
        "simulate" => simulate::run(args),
        "fit" => fit::run(args),
        "fly" => fly::run(args),
        "diagnose" => diagnose::run(args),
        "inertia" => inertia::run(args),
        "app" => crate::run_desktop().map_err(Error::msg),
        "presets" => {
            for n in quadlab_core::model::presets::names() {
                println!("{n}");
            }
            Ok(())
        }
        "" | "help" | "--help" | "-h" => {
            println!("{USAGE}");
            Ok(())
        }
        other => Err(Error::msg(format!(
            "unknown command '{other}' (run 'quadlab help')"
        ))),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("quadlab: {e}");
            2
        }
    }
}
