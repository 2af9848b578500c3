//! The steps of [`BenchData::from_table`](super::BenchData::from_table):
//! which exporter wrote the file, its columns in SI, which speed is `w`, a
//! thrust measured the other way round, and the rotors per load cell.

use super::columns::{classify, convert, describe, split_name_unit, Q};
use super::{Format, Series};
use crate::error::{Error, Result};
use crate::io::table::Table;

/// Which exporter wrote the file, from its header.
pub(super) fn format_of(table: &Table) -> Format {
    let lower: Vec<String> = table.header.iter().map(|h| h.to_lowercase()).collect();
    if lower
        .iter()
        .any(|h| h.starts_with("weight[g]") || h == "weight")
        && lower.iter().any(|h| h.starts_with("rpm1"))
    {
        Format::Crazyflie
    } else if lower.iter().any(|h| {
        h.starts_with("esc signal")
            || h.starts_with("motor electrical speed")
            || h.starts_with("motor optical speed")
    }) {
        Format::RcBenchmark
    } else {
        Format::Canonical
    }
}

/// The file's columns: recognised quantities, per-rotor speeds (in rotor
/// order) and other numeric columns.
pub(super) struct Columns {
    pub series: Vec<Series>,
    pub w_rotors: Vec<Series>,
    pub others: Vec<Series>,
}

/// Every header cell classified and its column converted to SI; a unit not
/// understood, a conversion beyond floating point or a quantity given
/// twice is an error at its place.
pub(super) fn columns(table: &Table, notes: &mut Vec<String>) -> Result<Columns> {
    let src = table.source.as_str();
    let mut series: Vec<Series> = Vec::new();
    let mut w_rotors: Vec<(usize, Series)> = Vec::new();
    let mut others = Vec::new();
    for (j, cell) in table.header.iter().enumerate() {
        let (name, unit) = split_name_unit(cell);
        let Some(q) = classify(&name, &unit) else {
            // Unknown: kept by name if it holds numbers only.
            if !cell.is_empty() && table.is_numeric(j) {
                if let Some(Ok(v)) = table.column_sparse(cell) {
                    others.push(Series {
                        name: cell.clone(),
                        column: cell.clone(),
                        col: j + 1,
                        values: v.to_vec(),
                    });
                }
            }
            continue;
        };
        if q == Q::Derived {
            continue;
        }
        let Some(s) = column_in_si(table, j, q, (&name, &unit), notes)? else {
            continue;
        };
        let twice = |prev: &Series, what: String| {
            Error::at(
                src,
                table.header_line,
                j + 1,
                format!("columns '{}' and '{cell}' both give {what}", prev.column),
            )
        };
        if let Q::RotorSpeed(i) = q {
            if let Some((_, prev)) = w_rotors.iter().find(|(k, _)| *k == i) {
                return Err(twice(prev, format!("the speed of rotor {i}")));
            }
            w_rotors.push((i, s));
            continue;
        }
        if let Some(prev) = series.iter().find(|p| p.name == s.name) {
            return Err(twice(prev, describe(&s.name)));
        }
        series.push(s);
    }
    w_rotors.sort_by_key(|(i, _)| *i);
    Ok(Columns {
        series,
        w_rotors: w_rotors.into_iter().map(|(_, s)| s).collect(),
        others,
    })
}

/// Column `j` (quantity `q`, header split into `name` and `unit`) in SI
/// units; `None` for a column the table does not hold or an empty one (with
/// a note).
fn column_in_si(
    table: &Table,
    j: usize,
    q: Q,
    (name, unit): (&str, &str),
    notes: &mut Vec<String>,
) -> Result<Option<Series>> {
    let src = table.source.as_str();
    let cell = &table.header[j];
    let (canon, factor) = convert(q, name, unit).map_err(|accepted| {
        Error::at(
            src,
            table.header_line,
            j + 1,
            format!("column '{cell}': unit '{unit}' not understood (accepted: {accepted})"),
        )
    })?;
    if name == "weight" && unit.is_empty() {
        notes.push(format!(
            "'{cell}' has no unit: read as grams(-force), as Bitcraze's tools write it"
        ));
    }
    let raw = match table.column_sparse(cell) {
        Some(r) => r?,
        None => return Ok(None),
    };
    if raw.iter().all(|v| v.is_nan()) {
        notes.push(format!("column '{cell}' is empty: ignored"));
        return Ok(None);
    }
    let values: Vec<f64> = raw.iter().map(|v| v * factor).collect();
    // A finite cell whose conversion overflows (1e308 kgf): an error at its
    // place, not an inf for the fits.
    if let Some(i) = values.iter().position(|v| v.is_infinite()) {
        return Err(Error::at(
            src,
            table.row_lines[i],
            j + 1,
            format!(
                "column '{cell}': {:e} is beyond floating point in SI units",
                raw[i]
            ),
        ));
    }
    Ok(Some(Series {
        name: canon,
        column: cell.clone(),
        col: j + 1,
        values,
    }))
}

/// Which speed is `w`: a `w` column, else the optical speed where it reads
/// (not zero throughout), else the electrical one, else the mean of the
/// per-rotor speeds (over `rows` rows); returns where `w` came from, in
/// words.
pub(super) fn choose_speed(
    series: &mut Vec<Series>,
    w_rotors: &[Series],
    rows: usize,
) -> Option<String> {
    let mut speed_source = None;
    let optical = series.iter().position(|s| s.name == "w_optical");
    let electrical = series.iter().position(|s| s.name == "w_electrical");
    let has_w = series.iter().any(|s| s.name == "w");
    let optical_used =
        optical.filter(|&i| series[i].values.iter().any(|v| v.is_finite() && *v != 0.0));
    let chosen = if has_w {
        None
    } else if let Some(i) = optical_used {
        speed_source = Some(format!("'{}'", series[i].column));
        Some(i)
    } else if let Some(i) = electrical {
        speed_source = Some(match optical {
            Some(o) => format!(
                "'{}' (mechanical RPM as RCbenchmark exports it; '{}' is zero throughout)",
                series[i].column, series[o].column
            ),
            None => format!("'{}'", series[i].column),
        });
        Some(i)
    } else {
        if let Some(i) = optical {
            speed_source = Some(format!("'{}' (zero throughout)", series[i].column));
        }
        optical
    };
    if let Some(i) = chosen {
        series[i].name = "w".into();
    }
    series.retain(|s| s.name != "w_optical" && s.name != "w_electrical");
    if has_w {
        if let Some(s) = series.iter().find(|s| s.name == "w") {
            speed_source = Some(format!("'{}'", s.column));
        }
    }
    if !series.iter().any(|s| s.name == "w") && !w_rotors.is_empty() {
        let values = (0..rows)
            .map(|r| {
                let sum: f64 = w_rotors.iter().map(|s| s.values[r]).sum();
                sum / w_rotors.len() as f64
            })
            .collect();
        let names: Vec<&str> = w_rotors.iter().map(|s| s.column.as_str()).collect();
        speed_source = Some(format!("mean of {}", names.join(", ")));
        series.push(Series {
            name: "w".into(),
            column: format!("mean of {}", names.join(", ")),
            col: w_rotors[0].col,
            values,
        });
    }
    speed_source
}

/// A thrust that is negative while the rotor turns: the load cell is
/// mounted the other way round, or the propeller pushes; the magnitude is
/// what the fits want, so its sign is reversed (with a note).
pub(super) fn turn_thrust_round(series: &mut [Series], notes: &mut Vec<String>) {
    let spinning: Option<Vec<bool>> = series
        .iter()
        .find(|s| s.name == "w")
        .map(|w| w.values.iter().map(|v| *v > 0.0).collect());
    let Some(th) = series.iter_mut().find(|s| s.name == "thrust") else {
        return;
    };
    let sum: f64 = th
        .values
        .iter()
        .enumerate()
        .filter(|(i, v)| v.is_finite() && spinning.as_ref().is_none_or(|sp| sp[*i]))
        .map(|(_, v)| v)
        .sum();
    if sum < 0.0 {
        for v in th.values.iter_mut() {
            *v = -*v;
        }
        notes.push(format!(
            "'{}' is negative while the rotor turns (load cell mounted the other way, or a pusher \
             propeller): its sign is reversed",
            th.column
        ));
    }
}

/// Rotors measured together: 4 for a Crazyflie log, else the per-rotor
/// speed columns, else 1; `# rotors: N` overrides it.
pub(super) fn rotors_of(table: &Table, format: Format, per_rotor_speeds: usize) -> Result<usize> {
    if let Some(v) = table.meta("rotors") {
        return v.parse::<usize>().ok().filter(|&r| r >= 1).ok_or_else(|| {
            Error::key(
                &table.source,
                "# rotors",
                format!("must be a whole number >= 1, found '{v}'"),
            )
        });
    }
    Ok(match format {
        Format::Crazyflie => 4,
        _ if per_rotor_speeds > 0 => per_rotor_speeds,
        _ => 1,
    })
}
