//! The candidate extensions of a linear fit (the list in the module's
//! docs): each a named term with its unit and description, built from the
//! fit's design and the file's other columns, in a fixed order.

use super::heldout::Ctx;
use crate::identification::{Base, Kind};
use crate::io::bench::{BenchData, Series};

/// What an extension adds to the design: a column, or the input through a
/// first-order lag instead of the input.
#[derive(Clone, Debug)]
pub(super) enum Term {
    Col(Vec<f64>),
    Lag,
}

/// A candidate extension of the model (the module's list).
#[derive(Clone, Debug)]
pub(super) struct Extension {
    pub(super) name: String,
    pub(super) unit: String,
    pub(super) description: String,
    pub(super) term: Term,
}

impl Extension {
    pub(super) fn column(&self) -> Option<&[f64]> {
        match &self.term {
            Term::Col(v) => Some(v.as_slice()),
            Term::Lag => None,
        }
    }

    pub(super) fn is_lag(&self) -> bool {
        matches!(self.term, Term::Lag)
    }
}

fn centred(v: &[f64]) -> Vec<f64> {
    let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
    v.iter().map(|x| x - m).collect()
}

/// The candidate extensions of the fit, in the module's order, and why the
/// ones that cannot be tried were not.
pub(super) fn extensions(ctx: &Ctx) -> (Vec<Extension>, Vec<String>) {
    let mut exts = Vec::new();
    let mut skipped = Vec::new();
    battery_terms(ctx, &mut exts, &mut skipped);
    exts.push(time_term(ctx));
    match rate_term(ctx) {
        Some(e) => exts.push(e),
        None => skipped.push("input rate: the input does not change between rows".into()),
    }
    exts.push(lag_term(ctx));
    exts.push(power_term(ctx));
    if !ctx.design.base.has_offset() {
        exts.push(Extension {
            name: "offset".into(),
            unit: ctx.design.y_unit.clone(),
            description:
                "a constant: the load cell's zero, or output the law does not start at zero".into(),
            term: Term::Col(vec![1.0; ctx.n()]),
        });
    }
    column_terms(ctx, &mut exts, &mut skipped);
    (exts, skipped)
}

/// The battery voltage's two extensions (`battery_voltage`,
/// `battery_voltage_x_input`), where the file has it on every row used and
/// the fit's y does not contain it.
fn battery_terms(ctx: &Ctx, exts: &mut Vec<Extension>, skipped: &mut Vec<String>) {
    let design = ctx.design;
    let power_fit = matches!(ctx.report.kind, Kind::DragPower | Kind::Power);
    match (battery(ctx.d), power_fit) {
        (Some(v), false) => {
            let vv = ctx.on_rows(&v.values);
            if vv.iter().all(|x| x.is_finite()) {
                let gname = ctx.gname();
                let c = centred(&vv);
                let g = ctx.on_rows(&ctx.g_full);
                exts.push(Extension {
                    name: "battery_voltage".into(),
                    unit: format!("{}/V", design.y_unit),
                    description: format!(
                        "the battery voltage ('{}'): the output follows V − V̄",
                        v.column
                    ),
                    term: Term::Col(c.clone()),
                });
                exts.push(Extension {
                    name: "battery_voltage_x_input".into(),
                    unit: format!("{}/(V·{gname})", design.y_unit),
                    description: format!(
                        "the battery voltage ('{}') times {gname}: the output per unit of input scales with V",
                        v.column
                    ),
                    term: Term::Col(c.iter().zip(&g).map(|(a, b)| a * b).collect()),
                });
            } else {
                skipped.push(format!(
                    "battery voltage: '{}' has empty cells on the rows used",
                    v.column
                ));
            }
        }
        (Some(_), true) => skipped
            .push("battery voltage: not a candidate for a power fit (its y contains V)".into()),
        (None, _) => skipped.push("battery voltage: the file has no vbat or voltage column".into()),
    }
}

/// The vehicle's `vbat` if logged, else the bench `voltage`.
pub(super) fn battery(d: &BenchData) -> Option<&Series> {
    d.get("vbat").or_else(|| d.get("voltage"))
}

/// `time`: a drift along the run.
fn time_term(ctx: &Ctx) -> Extension {
    Extension {
        name: "time".into(),
        unit: format!("{}/{}", ctx.design.y_unit, ctx.t_unit()),
        description: format!(
            "{}: a drift along the run (battery drain, heating, load-cell creep)",
            if ctx.is_time {
                "time"
            } else {
                "the sample number (no time column)"
            }
        ),
        term: Term::Col(centred(&ctx.on_rows(&ctx.t_full))),
    }
}

/// `input_rate`: dg/dt by central differences, unless the input never
/// changes between rows.
fn rate_term(ctx: &Ctx) -> Option<Extension> {
    let (g, t) = (&ctx.g_full, &ctx.t_full);
    let rate_full: Vec<f64> = (0..g.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(g.len() - 1));
            let dtt = t[b] - t[a];
            if dtt > 0.0 {
                (g[b] - g[a]) / dtt
            } else {
                0.0
            }
        })
        .collect();
    let rate = ctx.on_rows(&rate_full);
    if !(rate.iter().all(|v| v.is_finite()) && rate.iter().any(|v| *v != 0.0)) {
        return None;
    }
    let gname = ctx.gname();
    Some(Extension {
        name: "input_rate".into(),
        unit: format!("{}·{}/({gname})", ctx.design.y_unit, ctx.t_unit()),
        description: format!("the rate of change of {gname}: the output lags the input"),
        term: Term::Col(rate),
    })
}

/// `input_lag`: the input through a first-order lag.
fn lag_term(ctx: &Ctx) -> Extension {
    let design = ctx.design;
    let xname = design.input_name.as_str();
    let why = if xname == "pwm" {
        "the rotor follows its command with a delay (the motor_lag effect)".to_string()
    } else {
        format!(
            "the {} reading follows the {xname} reading with a delay (sensor filtering or sample-and-hold)",
            design.y_name
        )
    };
    Extension {
        name: "input_lag".into(),
        unit: ctx.t_unit().into(),
        description: format!("{xname} through a first-order lag: {why}"),
        term: Term::Lag,
    }
}

/// `input_power`: the input's next power for the fit's law.
fn power_term(ctx: &Ctx) -> Extension {
    let design = ctx.design;
    let xname = design.input_name.as_str();
    let x_rows = design.input();
    let square = |x: &Vec<f64>| x.iter().map(|x| x * x).collect();
    let (pname, pcol): (String, Vec<f64>) = match design.base {
        Base::Line | Base::Through | Base::Cube => (format!("{xname}²"), square(&x_rows)),
        Base::Quad => (
            format!("{xname}³"),
            x_rows.iter().map(|x| x * x * x).collect(),
        ),
        Base::Square | Base::Pow15Offset => (format!("{xname} (linear term)"), x_rows),
    };
    Extension {
        name: "input_power".into(),
        unit: String::new(),
        description: format!(
            "the input's next power, {pname}: the law's shape is not {}",
            ctx.gname()
        ),
        term: Term::Col(pcol),
    }
}

/// `column:NAME` for each other numeric column with a value on every row
/// used.
fn column_terms(ctx: &Ctx, exts: &mut Vec<Extension>, skipped: &mut Vec<String>) {
    for o in &ctx.d.others {
        let v = ctx.on_rows(&o.values);
        if v.iter().all(|x| x.is_finite()) {
            exts.push(Extension {
                name: format!("column:{}", o.name),
                unit: String::new(),
                description: format!("column '{}'", o.column),
                term: Term::Col(centred(&v)),
            });
        } else {
            skipped.push(format!(
                "column '{}': empty cells on the rows used",
                o.column
            ));
        }
    }
}
