//! `quadlab diagnose LOG.csv --params P.json [--rig R] [--json]
//! [--out-params EXT.json]` (FORMATS §5), with `--horizon S` and
//! `--folds K` to change the metric.

use super::{finite, load_params, print_json, read_file, rig, usage, write_file, Outcome};
use quadlab_core::diagnosis::{diagnose, log::Log, Options};
use quadlab_core::Rig;

/// What the model gets wrong in a log: the cause, the extended model and
/// its held-out gain.
#[derive(clap::Args)]
#[command(
    override_usage = "quadlab diagnose LOG.csv --params P.json|PRESET [--rig R] [--json] [--out-params EXT.json] [--horizon 1] [--folds 3]",
    after_help = "Example:\n  quadlab diagnose flight.csv --params luukkonen-450 --json --out-params extended.json"
)]
pub struct Opts {
    /// The log (docs/FORMATS.md §3.3; .gz is read as its content)
    #[arg(value_name = "LOG.csv")]
    logs: Vec<String>,
    /// The model to compare with the log: a parameters file or a preset name
    #[arg(long, value_name = "P.json|PRESET")]
    params: String,
    /// How the vehicle was held: free, gimbal, hinge-x or hinge-y [default: the log's `# rig:`, else free]
    #[arg(long, value_name = "R", value_parser = rig)]
    rig: Option<Rig>,
    /// Print the report as JSON (verdict, gain, errors, effects) instead of text
    #[arg(long)]
    json: bool,
    /// Write the extended model (the parameters with the cause added) to this file
    #[arg(long, value_name = "EXT.json")]
    out_params: Option<String>,
    /// The longest prediction horizon allowed, s, in (0, 10] [default: 1; the horizon used is the longest at which the model beats holding the state, see the report]
    #[arg(long, value_name = "S", value_parser = finite)]
    horizon: Option<f64>,
    /// Folds of the held-out cross-validation, a whole number from 2 to 10
    #[arg(long, value_name = "K", default_value = "3", value_parser = finite)]
    folds: f64,
}

pub fn run(o: Opts) -> Outcome {
    let [log_path] = o.logs.as_slice() else {
        return Err(usage(
            "diagnose: give one log file: quadlab diagnose LOG.csv --params P.json [--rig R] [--json] [--out-params EXT.json]",
        ));
    };
    let mut opts = Options::default();
    if let Some(h) = o.horizon {
        if !(h > 0.0 && h <= 10.0) {
            return Err(usage(format!(
                "option --horizon: must be in (0, 10] s, found {h}"
            )));
        }
        opts.horizon = Some(h);
    }
    let k = o.folds;
    if !(k.fract() == 0.0 && (2.0..=10.0).contains(&k)) {
        return Err(usage(format!(
            "option --folds: must be a whole number from 2 to 10, found {k}"
        )));
    }
    opts.folds = k as usize;
    let params = load_params(&o.params)?;
    let (json, out_params, rig) = (o.json, o.out_params.as_deref(), o.rig);
    let log = Log::read_for(&read_file(log_path)?, log_path, rig, Some(&params))?;
    let report = diagnose(&log, &params, opts)?;
    if let Some(path) = out_params {
        write_file(path, &(report.extended_params.to_json_pretty() + "\n"))?;
    }
    if json {
        print_json(&report.to_json())?;
    } else {
        print!("{}", report.to_text());
        if let Some(path) = out_params {
            println!("extended parameters written to {path}");
        }
    }
    Ok(())
}
