//! `quadlab diagnose LOG.csv --params P.json [--rig R] [--json]
//! [--out-params EXT.json]` (CONTRACT §5), with `--horizon S` and
//! `--held-out F` to change the metric.

use super::{load_params, read_file, write_file, Args};
use quadlab_core::diagnosis::{diagnose, log::Log, Options};
use quadlab_core::{Error, Result, Rig};

pub fn run(args: &[String]) -> Result<()> {
    let a = Args::parse(args, &["json"])?;
    let [log_path] = a.positional.as_slice() else {
        return Err(Error::msg(
            "diagnose: give one log file: quadlab diagnose LOG.csv --params P.json [--rig R] [--json] [--out-params EXT.json]",
        ));
    };
    let params = load_params(a.req("params")?)?;
    let rig = a.get("rig").map(Rig::parse).transpose()?;
    let json = a.flag("json");
    let out_params = a.get("out-params");
    let mut opts = Options::default();
    if let Some(h) = a.f64_opt("horizon")? {
        if !(h > 0.0 && h <= 10.0) {
            return Err(Error::msg(format!("option --horizon: must be in (0, 10] s, found {h}")));
        }
        opts.horizon = Some(h);
    }
    if let Some(f) = a.f64_opt("held-out")? {
        if !(f > 0.05 && f < 0.95) {
            return Err(Error::msg(format!("option --held-out: must be in (0.05, 0.95), found {f}")));
        }
        opts.held_out = f;
    }
    a.finish()?;
    let log = Log::read(&read_file(log_path)?, log_path, rig)?;
    let report = diagnose(&log, &params, opts)?;
    if let Some(path) = out_params {
        write_file(path, &(report.extended_params.to_json_pretty() + "\n"))?;
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&report.to_json()).unwrap_or_default());
    } else {
        print!("{}", report.to_text());
        if let Some(path) = out_params {
            println!("extended parameters written to {path}");
        }
    }
    Ok(())
}
