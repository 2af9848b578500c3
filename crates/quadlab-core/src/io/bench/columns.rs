//! The columns of a bench file: a header cell split into name and unit,
//! matched to a bench quantity, and the unit's factor to SI (the table of
//! the module notes).

use super::G0;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Q {
    Time,
    Pwm,
    Speed,
    SpeedOptical,
    SpeedElectrical,
    RotorSpeed(usize),
    Thrust,
    Torque,
    Voltage,
    Current,
    Power,
    Vbat,
    Duty,
    Angle(&'static str),
    Rate(&'static str),
    Moment(&'static str),
    Derived,
}

/// Split `Thrust (gf)` / `weight[g]` / `thrust` into normalised name and unit.
pub(super) fn split_name_unit(cell: &str) -> (String, String) {
    let s = cell.trim();
    let (name, unit) = if let Some(open) = s.rfind('(').filter(|_| s.ends_with(')')) {
        (&s[..open], &s[open + 1..s.len() - 1])
    } else if let Some(open) = s.rfind('[').filter(|_| s.ends_with(']')) {
        (&s[..open], &s[open + 1..s.len() - 1])
    } else {
        (s, "")
    };
    let name = name
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_lowercase();
    let unit: String = unit
        .trim()
        .to_lowercase()
        .chars()
        .map(|c| match c {
            'µ' | 'μ' => 'u',
            '·' | '⋅' | '*' | '-' | ' ' | '×' => '.',
            c => c,
        })
        .collect();
    (name, unit)
}

pub(super) fn classify(name: &str, unit: &str) -> Option<Q> {
    if name.contains("efficiency") || unit.contains("/w") {
        return Some(Q::Derived);
    }
    let rotor = |prefix: &str| -> Option<usize> {
        let rest = name.strip_prefix(prefix)?;
        let i: usize = rest.parse().ok()?;
        (1..=16).contains(&i).then_some(i)
    };
    if let Some(i) = rotor("rpm")
        .or_else(|| rotor("omega"))
        .or_else(|| rotor("w"))
    {
        return Some(Q::RotorSpeed(i));
    }
    Some(match name {
        "t" | "time" => Q::Time,
        "pwm" | "esc signal" | "esc" => Q::Pwm,
        "w" | "omega" | "rpm" | "speed" | "rotor speed" | "motor speed" | "rotation speed" => {
            Q::Speed
        }
        "motor optical speed" | "optical speed" => Q::SpeedOptical,
        "motor electrical speed" | "electrical speed" => Q::SpeedElectrical,
        "thrust" | "weight" => Q::Thrust,
        "torque" => Q::Torque,
        "voltage" | "v" => Q::Voltage,
        "current" | "i" => Q::Current,
        "power" | "electrical power" => Q::Power,
        "p" if unit == "w" => Q::Power,
        "vbat" | "battery voltage" => Q::Vbat,
        "duty" => Q::Duty,
        "angle" => Q::Angle("angle"),
        "roll" => Q::Angle("roll"),
        "pitch" => Q::Angle("pitch"),
        "yaw" => Q::Angle("yaw"),
        "rate" => Q::Rate("rate"),
        "p" => Q::Rate("p"),
        "q" => Q::Rate("q"),
        "r" => Q::Rate("r"),
        "moment" => Q::Moment("moment"),
        "mx" => Q::Moment("mx"),
        "my" => Q::Moment("my"),
        "mz" => Q::Moment("mz"),
        _ => return None,
    })
}

/// (canonical name, factor to SI, accepted units) of a quantity and unit.
pub(super) fn convert(
    q: Q,
    name: &str,
    unit: &str,
) -> std::result::Result<(String, f64), &'static str> {
    use std::f64::consts::PI;
    let rpm = PI / 30.0;
    let speed = |u: &str| match u {
        "" if name.starts_with("rpm") => Ok(rpm),
        "" | "rad/s" => Ok(1.0),
        "rpm" | "1/min" => Ok(rpm),
        "hz" | "rps" => Ok(2.0 * PI),
        _ => Err("rad/s, RPM, Hz"),
    };
    let canon = |s: &str| s.to_string();
    Ok(match q {
        Q::Time => (
            canon("t"),
            match unit {
                "" | "s" => 1.0,
                "ms" => 1e-3,
                "us" => 1e-6,
                _ => return Err("s, ms, µs"),
            },
        ),
        Q::Pwm => (
            canon("pwm"),
            match unit {
                "" | "us" => 1.0,
                _ => return Err("µs"),
            },
        ),
        Q::Speed => (canon("w"), speed(unit)?),
        Q::SpeedOptical => (canon("w_optical"), speed(unit)?),
        Q::SpeedElectrical => (canon("w_electrical"), speed(unit)?),
        Q::RotorSpeed(i) => (format!("w{i}"), speed(unit)?),
        Q::Thrust => (
            canon("thrust"),
            match unit {
                "" if name == "thrust" => 1.0,
                // Bitcraze's system-id tools write the load cell's reading
                // as `weight` in grams (their logs say `weight[g]`; a bare
                // `weight` from the same tools is grams too).
                "" if name == "weight" => G0 / 1000.0,
                "n" => 1.0,
                "gf" | "g" => G0 / 1000.0,
                "kgf" | "kg" => G0,
                "lbf" => 4.448_221_615_260_5,
                "ozf" => 0.278_013_850_953_780_9,
                _ => return Err("N, gf, kgf, lbf, ozf"),
            },
        ),
        Q::Torque => (
            canon("torque"),
            match unit {
                "" | "n.m" | "nm" => 1.0,
                "n.mm" | "nmm" => 1e-3,
                "kgf.m" => G0,
                "kgf.cm" => G0 / 100.0,
                "gf.cm" => G0 * 1e-5,
                "ozf.in" => 0.278_013_850_953_780_9 * 0.0254,
                "lbf.in" => 4.448_221_615_260_5 * 0.0254,
                _ => return Err("N·m, N·mm, kgf·m, kgf·cm, gf·cm, ozf·in, lbf·in"),
            },
        ),
        Q::Voltage | Q::Vbat => (
            canon(if q == Q::Vbat { "vbat" } else { "voltage" }),
            match unit {
                "" | "v" => 1.0,
                "mv" => 1e-3,
                _ => return Err("V, mV"),
            },
        ),
        Q::Current => (
            canon("current"),
            match unit {
                "" | "a" => 1.0,
                "ma" => 1e-3,
                _ => return Err("A, mA"),
            },
        ),
        Q::Power => (
            canon("power"),
            match unit {
                "" | "w" => 1.0,
                "mw" => 1e-3,
                _ => return Err("W, mW"),
            },
        ),
        Q::Duty => (
            canon("duty"),
            match unit {
                "" => 1.0,
                "%" => 0.01,
                _ => return Err("a fraction or %"),
            },
        ),
        Q::Angle(n) => (
            canon(n),
            match unit {
                "" | "rad" => 1.0,
                "deg" | "°" => PI / 180.0,
                _ => return Err("rad, deg"),
            },
        ),
        Q::Rate(n) => (
            canon(n),
            match unit {
                "" | "rad/s" => 1.0,
                "deg/s" | "°/s" => PI / 180.0,
                _ => return Err("rad/s, deg/s"),
            },
        ),
        Q::Moment(n) => (
            canon(n),
            match unit {
                "" | "n.m" | "nm" => 1.0,
                _ => return Err("N·m"),
            },
        ),
        Q::Derived => (canon("derived"), 1.0),
    })
}

/// A short human name of a canonical quantity with its unit, for messages.
pub fn describe(name: &str) -> String {
    match name {
        "t" => "t (s)".into(),
        "pwm" => "pwm (µs)".into(),
        "w" => "w (rad/s, or RPM / rpm1..rpm4)".into(),
        "thrust" => "thrust (N, or gf/kgf)".into(),
        "torque" => "torque (N·m)".into(),
        "voltage" => "voltage (V)".into(),
        "current" => "current (A)".into(),
        "power" => "power (W)".into(),
        other => other.into(),
    }
}
