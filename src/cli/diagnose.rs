//! `quadlab diagnose LOG.csv --params P.json [--rig R] [--json]
//! [--out-params EXT.json]` (CONTRACT §5), with `--horizon S` and
//! `--folds K` to change the metric.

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
    let rig = a
        .get("rig")
        .map(|r| Rig::parse(r).map_err(|e| Error::msg(format!("option --rig: {e}"))))
        .transpose()?;
    let json = a.flag("json");
    let out_params = a.get("out-params");
    let mut opts = Options::default();
    if let Some(h) = a.f64_opt("horizon")? {
        if !(h > 0.0 && h <= 10.0) {
            return Err(Error::msg(format!(
                "option --horizon: must be in (0, 10] s, found {h}"
            )));
        }
        opts.horizon = Some(h);
    }
    if let Some(k) = a.f64_opt("folds")? {
        if !(k.fract() == 0.0 && (2.0..=10.0).contains(&k)) {
            return Err(Error::msg(format!(
                "option --folds: must be a whole number from 2 to 10, found {k}"
            )));
        }
        opts.folds = k as usize;
    }
    a.finish()?;
    let log = Log::read_for(&read_file(log_path)?, log_path, rig, Some(&params))?;
    let report = diagnose(&log, &params, opts)?;
    if let Some(path) = out_params {
        write_file(path, &(report.extended_params.to_json_pretty() + "\n"))?;
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report.to_json()).unwrap_or_default()
        );
    } else {
        print!("{}", report.to_text());
        if let Some(path) = out_params {
            println!("extended parameters written to {path}");
        }
    }
    Ok(())
}
