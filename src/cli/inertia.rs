//! `quadlab inertia PARTS.json [--json]`: the inertia tensor from parts
//! (point masses, thin rods, boxes, cylinders, spheres) by the
//! parallel-axis theorem; see quadlab_core::identification::inertia_parts.

use super::{read_file, Args};
use quadlab_core::identification::inertia_parts;
use quadlab_core::{Error, Result};

pub fn run(args: &[String]) -> Result<()> {
    let a = Args::parse(args, &["json"])?;
    let json = a.flag("json");
    a.finish()?;
    let path = match a.positional.as_slice() {
        [p] => p,
        [] => {
            return Err(Error::msg(
                "inertia: missing PARTS.json (usage: quadlab inertia PARTS.json [--json])",
            ))
        }
        [_, extra, ..] => {
            return Err(Error::msg(format!(
                "inertia: unexpected argument '{extra}'"
            )))
        }
    };
    let c = inertia_parts::from_json_str(&read_file(path)?, path)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&c.to_json()).map_err(|e| Error::msg(e.to_string()))?
        );
    } else {
        print!("{}", c.to_text());
    }
    Ok(())
}
