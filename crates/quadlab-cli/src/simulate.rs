//! `quadlab simulate --params P.json --inputs U.csv --out X.csv [--rig free]
//! [--dt 0.001] [--init S.json]` (FORMATS §5).

use super::{finite, load_params, read_file, rig, usage, write_file, Outcome};
use quadlab_core::integrator::{initial_state, simulate, Init, SimOptions};
use quadlab_core::io::inputs::read_inputs;
use quadlab_core::io::trajectory::write_trajectory;
use quadlab_core::{Error, Model, Rig};

/// The most RK4 steps a run may take (a day of flight at the default step).
const MAX_STEPS: f64 = 1e8;

/// Integrate the model under held rotor-speed (w1..w4, or pwm1..pwm4) and
/// moment (mx, my, mz) inputs; writes the trajectory.
#[derive(clap::Args)]
#[command(
    override_usage = "quadlab simulate --params P.json|PRESET --inputs U.csv --out X.csv [--rig free] [--dt 0.001] [--init S.json]",
    after_help = "Starts at rest at the origin, level, unless --init gives a state.\n\n\
Example:\n  quadlab simulate --params luukkonen-450 --inputs u.csv --out x.csv --dt 0.0005"
)]
pub struct Opts {
    /// The vehicle: a parameters file (docs/FORMATS.md §2) or a preset name
    #[arg(long, value_name = "P.json|PRESET")]
    params: String,
    /// Inputs file: t (s), w1..w4 (rad/s) or pwm1..pwm4 (µs), optional mx,my,mz (N·m), held to the next row
    #[arg(long, value_name = "U.csv")]
    inputs: String,
    /// Trajectory file to write: t,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r (SI units, rad)
    #[arg(long, value_name = "X.csv")]
    out: String,
    /// How the vehicle is held: free, gimbal, hinge-x or hinge-y
    #[arg(long, value_name = "RIG", default_value = "free", value_parser = rig)]
    rig: Rig,
    /// Integration step, s, in (0, 1]
    #[arg(long, value_name = "S", default_value = "0.001", value_parser = finite)]
    dt: f64,
    /// Initial state: a JSON object of trajectory columns, e.g. {"z": 1, "roll": 0.1}
    #[arg(long, value_name = "S.json")]
    init: Option<String>,
}

pub fn run(o: Opts) -> Outcome {
    let dt = o.dt;
    if !(dt > 0.0 && dt <= 1.0) {
        return Err(usage(format!(
            "option --dt: must be in (0, 1] s, found {dt}"
        )));
    }
    let params = load_params(&o.params)?;
    let (inputs_path, out, rig) = (o.inputs.as_str(), o.out.as_str(), o.rig);
    let init_path = o.init.as_deref();
    let init = match init_path {
        Some(p) => Init::from_json_str(&read_file(p)?, p)?,
        None => Init::default(),
    };
    let inputs = read_inputs(&read_file(inputs_path)?, inputs_path, Some(&params))?;
    // A run that would take hours (a time column in ms read as s, a tiny
    // --dt) is refused up front rather than left to hang.
    let span = inputs.t[inputs.len() - 1] - inputs.t[0];
    if span / dt > MAX_STEPS {
        return Err(Error::msg(format!(
            "{inputs_path}: {span:e} s of inputs at --dt {dt:e} s would take {:.1e} steps (at most {MAX_STEPS:e}): \
             is the time column in seconds?",
            span / dt
        ))
        .into());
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
        Ok(tr) => Ok(write_file(out, &write_trajectory(&tr, &[]))?),
        Err(d) => {
            // Keep what was computed: the rows before the divergence.
            write_file(out, &write_trajectory(&d.partial, &[]))?;
            Err(Error::msg(format!(
                "{}\n({} rows before it written to {out})",
                d.message,
                d.partial.t.len()
            ))
            .into())
        }
    }
}
