//! `quadlab inertia PARTS.json [--json]`: the inertia tensor from parts
//! (point masses, thin rods, boxes, cylinders, spheres) by the
//! parallel-axis theorem; see quadlab_core::identification::inertia_parts.

use super::{print_json, read_file, usage, Outcome};
use quadlab_core::identification::inertia_parts;

/// The inertia tensor of a vehicle from its parts (parallel-axis theorem).
#[derive(clap::Args)]
#[command(
    override_usage = "quadlab inertia PARTS.json [--json]",
    after_help = "PARTS.json: {\"parts\": [{\"type\": \"box\", \"mass\": 0.1, \"size\": [0.05, 0.05, 0.02], \"at\": [0, 0, 0]}, ...]}\n\
(types: point, rod, box, cylinder, sphere; masses in kg, lengths in m).\n\n\
Example:\n  quadlab inertia parts.json --json"
)]
pub struct Opts {
    /// The parts: a JSON file of masses, shapes and positions (kg, m)
    #[arg(value_name = "PARTS.json")]
    parts: Vec<String>,
    /// Print the result as JSON (mass, centre of mass, inertia in kg·m²) instead of text
    #[arg(long)]
    json: bool,
}

pub fn run(o: Opts) -> Outcome {
    let path = match o.parts.as_slice() {
        [p] => p,
        [] => {
            return Err(usage(
                "inertia: missing PARTS.json (usage: quadlab inertia PARTS.json [--json])",
            ))
        }
        [_, extra, ..] => return Err(usage(format!("inertia: unexpected argument '{extra}'"))),
    };
    let c = inertia_parts::from_json_str(&read_file(path)?, path)?;
    if o.json {
        print_json(&c.to_json())?;
    } else {
        print!("{}", c.to_text());
    }
    Ok(())
}
