//! The inertia tensor by calculation, from parts (survey §3.2; the course
//! notes model the vehicle as two crossed thin rods with a point mass at
//! each end).
//!
//! Each part has a mass and a position in the body frame; its own tensor
//! about its centre is
//! - `point` (a motor): 0;
//! - `rod` (an arm, thin, of length L along the unit vector d):
//!   (m·L²/12)·(E − d·dᵀ); given by `from`/`to`, or `center` + `direction`
//!   + `length`;
//! - `box` (body, battery; edges a, b, c along x, y, z):
//!   diag(m(b²+c²), m(a²+c²), m(a²+b²))/12;
//! - `cylinder` (solid, radius r, height h, axis d, default z):
//!   m(3r²+h²)/12 across the axis, m·r²/2 along it;
//! - `sphere` (solid, radius r): (2/5)·m·r²·E.
//!
//! The composite centre of mass is c = Σ m_i·r_i / Σ m_i, and each part is
//! moved to it by the parallel-axis (Huygens–Steiner) theorem (survey
//! eq. 24): I = Σ [I_i + m_i·(|p_i|²·E − p_i·p_iᵀ)], p_i = r_i − c. The
//! result is the full tensor about c: its diagonal (Ixx, Iyy, Izz) and its
//! off-diagonal elements Ixy = −Σ m·x·y etc. (the tensor's entries, the
//! negatives of the products of inertia), with the principal moments.
//!
//! The file is `{"parts": [...]}` (or just the array); every part has
//! `mass` (kg) and `at` (m, the part's centre; default the origin, except for
//! a point mass, which must say where it is), an optional `name`, and the
//! keys of its type. Unknown keys and bad values are errors naming the key.

use crate::error::{Error, Result};
use crate::json::{num, nums, parse_text, Obj};
use nalgebra::{Matrix3, Vector3};
use serde_json::{Map, Value};

/// One part after reading.
#[derive(Clone, Debug)]
pub struct Part {
    pub name: String,
    pub kind: String,
    pub mass: f64,
    pub center: [f64; 3],
    /// Tensor about the part's own centre.
    pub own: [[f64; 3]; 3],
}

/// The composite body.
#[derive(Clone, Debug)]
pub struct Composite {
    pub mass: f64,
    pub com: [f64; 3],
    /// Tensor about the centre of mass, body axes.
    pub tensor: [[f64; 3]; 3],
    /// Principal moments, ascending.
    pub principal: [f64; 3],
    pub parts: Vec<Part>,
}

fn to_arr(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    let mut a = [[0.0; 3]; 3];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[(i, j)];
        }
    }
    a
}

fn read_part(v: &Value, source: &str, path: &str) -> Result<Part> {
    let o = Obj::new(v, source, path)?;
    let kind = o.opt_str("type")?.ok_or_else(|| {
        o.err(
            "type",
            "missing required key (point, rod, box, cylinder, sphere)",
        )
    })?;
    let common = ["name", "type", "mass", "at"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        common
            .iter()
            .copied()
            .chain(extra.iter().copied())
            .collect()
    };
    let pos = |x: f64| x > 0.0;
    let any = |_: f64| true;
    let mass = o.f64_where("mass", "finite and > 0 (kg)", pos)?;
    let name = o
        .opt_str("name")?
        .map(str::to_string)
        .unwrap_or_else(|| path.to_string());
    let at = |o: &Obj, required: bool| -> Result<[f64; 3]> {
        if o.map.contains_key("at") || required {
            o.vec3_where("at", "a finite number (m)", any)
        } else {
            Ok([0.0; 3])
        }
    };
    let unit = |o: &Obj, key: &str, d: [f64; 3]| -> Result<Vector3<f64>> {
        let v = Vector3::from(d);
        let n = v.norm();
        if !super::positive(n) {
            return Err(o.err(key, "must not be the zero vector"));
        }
        Ok(v / n)
    };
    let (center, own) = match kind {
        "point" => {
            o.only(&with(&[]))?;
            (at(&o, true)?, Matrix3::zeros())
        }
        "rod" => {
            o.only(&with(&["from", "to", "center", "direction", "length"]))?;
            let (c, d, len) = if o.map.contains_key("from") || o.map.contains_key("to") {
                for k in ["center", "direction", "length", "at"] {
                    if o.map.contains_key(k) {
                        return Err(o.err(k, "give a rod either by 'from' and 'to' or by 'center', 'direction' and 'length'"));
                    }
                }
                let a = Vector3::from(o.vec3_where("from", "a finite number (m)", any)?);
                let b = Vector3::from(o.vec3_where("to", "a finite number (m)", any)?);
                let len = (b - a).norm();
                if !super::positive(len) {
                    return Err(o.err("to", "must differ from 'from'"));
                }
                ((a + b) / 2.0, (b - a) / len, len)
            } else {
                let c = if o.map.contains_key("center") {
                    if o.map.contains_key("at") {
                        return Err(o.err("at", "give the rod's centre once: 'center' or 'at'"));
                    }
                    o.vec3_where("center", "a finite number (m)", any)?
                } else {
                    at(&o, false)?
                };
                let d = unit(
                    &o,
                    "direction",
                    o.vec3_where("direction", "a finite number", any)?,
                )?;
                let len = o.f64_where("length", "finite and > 0 (m)", pos)?;
                (Vector3::from(c), d, len)
            };
            let own = (Matrix3::identity() - d * d.transpose()) * (mass * len * len / 12.0);
            ([c.x, c.y, c.z], own)
        }
        "box" => {
            o.only(&with(&["size"]))?;
            let s = o.vec3_where("size", "finite and > 0 (m)", pos)?;
            let (a, b, c) = (s[0] * s[0], s[1] * s[1], s[2] * s[2]);
            let own = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * (mass / 12.0);
            (at(&o, false)?, own)
        }
        "cylinder" => {
            o.only(&with(&["radius", "height", "axis"]))?;
            let r = o.f64_where("radius", "finite and > 0 (m)", pos)?;
            let h = o.f64_where("height", "finite and > 0 (m)", pos)?;
            let d = match o.map.get("axis") {
                None => Vector3::z(),
                Some(Value::String(s)) => match s.as_str() {
                    "x" => Vector3::x(),
                    "y" => Vector3::y(),
                    "z" => Vector3::z(),
                    _ => {
                        return Err(o.err(
                            "axis",
                            format!("must be \"x\", \"y\", \"z\" or a vector, found \"{s}\""),
                        ))
                    }
                },
                Some(_) => unit(&o, "axis", o.vec3_where("axis", "a finite number", any)?)?,
            };
            let across = mass * (3.0 * r * r + h * h) / 12.0;
            let along = mass * r * r / 2.0;
            let own = Matrix3::identity() * across + d * d.transpose() * (along - across);
            (at(&o, false)?, own)
        }
        "sphere" => {
            o.only(&with(&["radius"]))?;
            let r = o.f64_where("radius", "finite and > 0 (m)", pos)?;
            (at(&o, false)?, Matrix3::identity() * (0.4 * mass * r * r))
        }
        other => {
            return Err(o.err(
                "type",
                format!("unknown part type \"{other}\" (types: point, rod, box, cylinder, sphere)"),
            ))
        }
    };
    Ok(Part {
        name,
        kind: kind.to_string(),
        mass,
        center,
        own: to_arr(&own),
    })
}

/// Combine parts given as a JSON value.
pub fn compute(v: &Value, source: &str) -> Result<Composite> {
    let (list, base) = match v {
        Value::Array(a) => (a, String::new()),
        Value::Object(m) => {
            let o = Obj::new(v, source, "")?;
            o.only(&["name", "parts", "description"])?;
            match m.get("parts") {
                Some(Value::Array(a)) => (a, "parts".to_string()),
                Some(_) => return Err(Error::key(source, "parts", "expected an array of parts")),
                None => return Err(Error::key(source, "parts", "missing required key")),
            }
        }
        _ => {
            return Err(Error::in_file(
                source,
                "expected {\"parts\": [...]} or an array of parts",
            ))
        }
    };
    if list.is_empty() {
        return Err(Error::key(
            source,
            if base.is_empty() { "[]" } else { "parts" },
            "no parts",
        ));
    }
    let mut parts = Vec::with_capacity(list.len());
    for (i, p) in list.iter().enumerate() {
        parts.push(read_part(p, source, &format!("{base}[{i}]"))?);
    }
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let com = parts.iter().fold(Vector3::zeros(), |acc, p| {
        acc + Vector3::from(p.center) * p.mass
    }) / mass;
    let mut tensor = Matrix3::zeros();
    for p in &parts {
        let r = Vector3::from(p.center) - com;
        let own = Matrix3::from_fn(|i, j| p.own[i][j]);
        tensor += own + (Matrix3::identity() * r.dot(&r) - r * r.transpose()) * p.mass;
    }
    // Parts too heavy, large or far for f64 (1e200 m, 1e308 kg) would give
    // inf or NaN moments: an error, not a silent NaN (found by fuzzing).
    let overflow = || {
        Error::key(
            source,
            if base.is_empty() { "[]" } else { "parts" },
            format!(
                "the total mass ({mass:e} kg), centre of mass or inertia is beyond floating point: are the units right?"
            ),
        )
    };
    if !(mass.is_finite()
        && com.iter().all(|x| x.is_finite())
        && tensor.iter().all(|x| x.is_finite()))
    {
        return Err(overflow());
    }
    let mut principal: Vec<f64> = nalgebra::SymmetricEigen::new(tensor)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    principal.sort_by(f64::total_cmp);
    if !principal.iter().all(|x| x.is_finite()) {
        return Err(overflow());
    }
    Ok(Composite {
        mass,
        com: [com.x, com.y, com.z],
        tensor: to_arr(&tensor),
        principal: [principal[0], principal[1], principal[2]],
        parts,
    })
}

/// Read and combine a parts file.
pub fn from_json_str(text: &str, source: &str) -> Result<Composite> {
    compute(&parse_text(text, source)?, source)
}

impl Composite {
    pub fn ixx(&self) -> f64 {
        self.tensor[0][0]
    }
    pub fn iyy(&self) -> f64 {
        self.tensor[1][1]
    }
    pub fn izz(&self) -> f64 {
        self.tensor[2][2]
    }

    /// JSON: mass, com, inertia [Ixx, Iyy, Izz], Ixy/Ixz/Iyz, tensor,
    /// principal moments, parts.
    pub fn to_json(&self) -> Value {
        let mut m = Map::new();
        m.insert("mass".into(), num(self.mass));
        m.insert("com".into(), nums(&self.com));
        m.insert(
            "inertia".into(),
            nums(&[self.ixx(), self.iyy(), self.izz()]),
        );
        for (k, (i, j)) in [
            ("Ixx", (0, 0)),
            ("Iyy", (1, 1)),
            ("Izz", (2, 2)),
            ("Ixy", (0, 1)),
            ("Ixz", (0, 2)),
            ("Iyz", (1, 2)),
        ] {
            m.insert(k.into(), num(self.tensor[i][j]));
        }
        m.insert(
            "tensor".into(),
            Value::Array(self.tensor.iter().map(|r| nums(r)).collect()),
        );
        m.insert("principal".into(), nums(&self.principal));
        m.insert(
            "parts".into(),
            Value::Array(
                self.parts
                    .iter()
                    .map(|p| {
                        let mut o = Map::new();
                        o.insert("name".into(), Value::String(p.name.clone()));
                        o.insert("type".into(), Value::String(p.kind.clone()));
                        o.insert("mass".into(), num(p.mass));
                        o.insert("at".into(), nums(&p.center));
                        Value::Object(o)
                    })
                    .collect(),
            ),
        );
        Value::Object(m)
    }

    /// The readable report.
    pub fn to_text(&self) -> String {
        use super::sig;
        let mut s = format!(
            "{} parts, mass {} kg, centre of mass ({}, {}, {}) m\n",
            self.parts.len(),
            sig(self.mass),
            sig(self.com[0]),
            sig(self.com[1]),
            sig(self.com[2])
        );
        s.push_str("inertia about the centre of mass (kg·m²), body axes:\n");
        s.push_str(&format!(
            "  Ixx {}   Iyy {}   Izz {}\n  Ixy {}   Ixz {}   Iyz {}  (tensor elements, −Σm·x·y ...)\n",
            sig(self.ixx()),
            sig(self.iyy()),
            sig(self.izz()),
            sig(self.tensor[0][1]),
            sig(self.tensor[0][2]),
            sig(self.tensor[1][2])
        ));
        s.push_str(&format!(
            "  principal moments {} {} {}\n",
            sig(self.principal[0]),
            sig(self.principal[1]),
            sig(self.principal[2])
        ));
        s.push_str(&format!(
            "for a parameters file: \"mass\": {}, \"inertia\": [{}, {}, {}]\n",
            self.mass,
            self.ixx(),
            self.iyy(),
            self.izz()
        ));
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn values_beyond_floating_point_are_errors_not_nan() {
        for text in [
            r#"{"parts": [{"type": "point", "mass": 1e308, "at": [1, 0, 0]}, {"type": "point", "mass": 1e308, "at": [0, 1, 0]}]}"#,
            r#"{"parts": [{"type": "rod", "mass": 1, "from": [-1e200, 0, 0], "to": [1e200, 0, 0]}]}"#,
            r#"[{"type": "sphere", "mass": 1e300, "radius": 1e300}]"#,
        ] {
            let e = from_json_str(text, "p.json").unwrap_err().to_string();
            assert!(
                e.starts_with("p.json: key '") && e.contains("beyond floating point"),
                "{e}"
            );
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-12)
    }

    #[test]
    fn crossed_rods_with_end_masses_match_the_closed_form() {
        // Two rods of length 2L crossed at the centre, a motor of mass M at
        // each end (course notes): Ixx = Iyy = m_r(2L)²/12 + 2ML²,
        // Izz = 2·m_r(2L)²/12 + 4ML².
        let (l, mr, mm) = (0.225_f64, 0.05, 0.06);
        let text = format!(
            r#"{{"parts": [
              {{"type": "rod", "mass": {mr}, "from": [-{l}, 0, 0], "to": [{l}, 0, 0]}},
              {{"type": "rod", "mass": {mr}, "center": [0, 0, 0], "direction": [0, 2, 0], "length": {}}},
              {{"type": "point", "mass": {mm}, "at": [{l}, 0, 0]}},
              {{"type": "point", "mass": {mm}, "at": [0, {l}, 0]}},
              {{"type": "point", "mass": {mm}, "at": [-{l}, 0, 0]}},
              {{"type": "point", "mass": {mm}, "at": [0, -{l}, 0]}}
            ]}}"#,
            2.0 * l
        );
        let c = from_json_str(&text, "q.json").unwrap();
        let rod = mr * (2.0 * l).powi(2) / 12.0;
        assert!(close(c.ixx(), rod + 2.0 * mm * l * l), "{}", c.ixx());
        assert!(close(c.iyy(), rod + 2.0 * mm * l * l));
        assert!(close(c.izz(), 2.0 * rod + 4.0 * mm * l * l));
        assert!(c.tensor[0][1].abs() < 1e-15 && c.com.iter().all(|v| v.abs() < 1e-15));
        assert!(close(c.mass, 2.0 * mr + 4.0 * mm));
    }

    #[test]
    fn parallel_axis_about_the_composite_centre() {
        // Two equal points at x = 0 and x = 1: centre at 0.5, Iyy = Izz = 2·m·0.25.
        let c = from_json_str(
            r#"[{"type":"point","mass":2,"at":[0,0,0]},{"type":"point","mass":2,"at":[1,0,0]}]"#,
            "p",
        )
        .unwrap();
        assert!(
            close(c.com[0], 0.5) && close(c.iyy(), 1.0) && close(c.izz(), 1.0) && c.ixx() == 0.0
        );
        // An offset point gives products: Ixy = −m·x·y about the centre.
        let c = from_json_str(
            r#"[{"type":"box","mass":1,"size":[0.2,0.1,0.05],"at":[0,0,0]},{"type":"sphere","mass":1,"radius":0.01,"at":[0.1,0.1,0]}]"#,
            "b",
        )
        .unwrap();
        // Each part is 0.05·√2 from the centre (0.05, 0.05, 0) along (1,1,0).
        let want_xy = -2.0 * 0.05 * 0.05;
        assert!(close(c.tensor[0][1], want_xy), "{}", c.tensor[0][1]);
        let box_zz = (0.04 + 0.01) / 12.0;
        let sph = 0.4 * 1e-4;
        assert!(close(c.izz(), box_zz + sph + 2.0 * 0.005), "{}", c.izz());
        // A cylinder along x: m r²/2 about x.
        let c = from_json_str(
            r#"[{"type":"cylinder","mass":2,"radius":0.1,"height":0.3,"axis":"x"}]"#,
            "c",
        )
        .unwrap();
        assert!(close(c.ixx(), 0.01) && close(c.iyy(), 2.0 * (0.03 + 0.09) / 12.0));
    }

    #[test]
    fn errors_name_the_key() {
        let cases = [
            (
                r#"{"parts":[{"type":"point","mass":-1,"at":[0,0,0]}]}"#,
                "key 'parts[0].mass': must be finite and > 0",
            ),
            (
                r#"{"parts":[{"type":"point","mass":1}]}"#,
                "key 'parts[0].at': missing",
            ),
            (
                r#"{"parts":[{"type":"rod","mass":1,"from":[0,0,0],"to":[0,0,0]}]}"#,
                "key 'parts[0].to'",
            ),
            (
                r#"{"parts":[{"type":"box","mass":1,"size":[1,0,1]}]}"#,
                "key 'parts[0].size[1]'",
            ),
            (
                r#"{"parts":[{"type":"cone","mass":1}]}"#,
                "key 'parts[0].type': unknown part type",
            ),
            (
                r#"{"parts":[{"type":"sphere","mass":1,"radius":1,"colour":2}]}"#,
                "key 'parts[0].colour': unknown key",
            ),
            (r#"{"parts":[]}"#, "key 'parts': no parts"),
            (r#"{"part":[]}"#, "key 'part': unknown key"),
        ];
        for (text, want) in cases {
            let e = from_json_str(text, "P.json").unwrap_err().to_string();
            assert!(
                e.starts_with("P.json: ") && e.contains(want),
                "{e} / {want}"
            );
        }
    }
}
