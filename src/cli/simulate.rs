//! `quadlab simulate --params P.json --inputs U.csv --out X.csv [--rig free]
//! [--dt 0.001] [--init S.json]` (CONTRACT §5).

use super::{load_params, read_file, write_file, Args};
use quadlab_core::integrator::{initial_state, simulate, Init, SimOptions};
use quadlab_core::io::inputs::read_inputs;
use quadlab_core::io::trajectory::write_trajectory;
use quadlab_core::{Error, Model, Result, Rig};

/// The most RK4 steps a run may take (a day of flight at the default step).
const MAX_STEPS: f64 = 1e8;

pub fn run(args: &[String]) -> Result<()> {
    let a = Args::parse(args, &[])?;
    let params = load_params(a.req("params")?)?;
    let inputs_path = a.req("inputs")?;
    let out = a.req("out")?;
    let rig = Rig::parse(a.get("rig").unwrap_or("free"))
        .map_err(|e| Error::msg(format!("option --rig: {e}")))?;
    let dt = a.f64_opt("dt")?.unwrap_or(1e-3);
    if !(dt > 0.0 && dt <= 1.0) {
        return Err(Error::msg(format!(
            "option --dt: must be in (0, 1] s, found {dt}"
        )));
    }
    let init_path = a.get("init");
    let init = match init_path {
        Some(p) => Init::from_json_str(&read_file(p)?, p)?,
        None => Init::default(),
    };
    a.finish()?;
    if !a.positional.is_empty() {
        return Err(Error::msg(format!(
            "simulate: unexpected argument '{}'",
            a.positional[0]
        )));
    }
    let inputs = read_inputs(&read_file(inputs_path)?, inputs_path, Some(&params))?;
    // A run that would take hours (a time column in ms read as s, a tiny
    // --dt) is refused up front rather than left to hang.
    let span = inputs.t[inputs.len() - 1] - inputs.t[0];
    if span / dt > MAX_STEPS {
        return Err(Error::msg(format!(
            "{inputs_path}: {span:e} s of inputs at --dt {dt:e} s would take {:.1e} steps (at most {MAX_STEPS:e}): \
             is the time column in seconds?",
            span / dt
        )));
    }
    let model = Model::new(&params, rig);
    let opts = SimOptions {
        dt,
        ..Default::default()
    };
    // An initial state the rig cannot take is the init file's fault, found
    // before anything is written.
    if let (Some(p), false) = (init_path, inputs.is_empty()) {
        initial_state(&model, &init, &inputs.command(0), opts.form)
            .map_err(|e| Error::msg(format!("{p}: {e}")))?;
    }
    match simulate(&model, &inputs, &init, opts) {
        Ok(tr) => write_file(out, &write_trajectory(&tr, &[])),
        Err(d) => {
            // Keep what was computed: the rows before the divergence.
            write_file(out, &write_trajectory(&d.partial, &[]))?;
            Err(Error::msg(format!(
                "{}\n({} rows before it written to {out})",
                d.message,
                d.partial.t.len()
            )))
        }
    }
}
