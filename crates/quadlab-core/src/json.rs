//! Reading JSON objects key by key, with errors that name the key.

use crate::error::{Error, Result};
use serde_json::{Map, Value};

/// Parse JSON text, turning a syntax error into `source:line:col: ...`.
pub fn parse_text(text: &str, source: &str) -> Result<Value> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    serde_json::from_str(text).map_err(|e| {
        let msg = e.to_string();
        // serde_json appends " at line L column C"; keep only the reason.
        let reason = msg.split(" at line ").next().unwrap_or(&msg).to_string();
        Error::at(
            source,
            e.line().max(1),
            e.column().max(1),
            format!("invalid JSON: {reason}"),
        )
    })
}

/// An object being read: its file name and its key path, for messages.
pub struct Obj<'a> {
    pub map: &'a Map<String, Value>,
    pub source: &'a str,
    pub path: String,
}

impl<'a> Obj<'a> {
    /// View `v` as an object, or fail naming `path`.
    pub fn new(v: &'a Value, source: &'a str, path: &str) -> Result<Obj<'a>> {
        match v.as_object() {
            Some(map) => Ok(Obj {
                map,
                source,
                path: path.to_string(),
            }),
            None if path.is_empty() => Err(Error::in_file(source, "expected a JSON object")),
            None => Err(Error::key(source, path, "expected an object")),
        }
    }

    /// The full path of a key of this object.
    pub fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// An error about `key`.
    pub fn err(&self, key: &str, msg: impl std::fmt::Display) -> Error {
        Error::key(self.source, &self.key_path(key), msg)
    }

    /// Fail on any key not in `allowed`.
    pub fn only(&self, allowed: &[&str]) -> Result<()> {
        for k in self.map.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(self.err(
                    k,
                    format!("unknown key (expected one of: {})", allowed.join(", ")),
                ));
            }
        }
        Ok(())
    }

    /// A finite number, if present.
    pub fn opt_f64(&self, key: &str) -> Result<Option<f64>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => match v.as_f64() {
                Some(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(self.err(key, format!("expected a finite number, found {v}"))),
            },
        }
    }

    /// A required finite number.
    pub fn f64(&self, key: &str) -> Result<f64> {
        self.opt_f64(key)?
            .ok_or_else(|| self.err(key, "missing required key"))
    }

    /// A required number checked by `ok`, `what` saying what is wanted.
    pub fn f64_where(&self, key: &str, what: &str, ok: impl Fn(f64) -> bool) -> Result<f64> {
        let v = self.f64(key)?;
        if !ok(v) {
            return Err(self.err(key, format!("must be {what}, found {v}")));
        }
        Ok(v)
    }

    /// A required array of three finite numbers, each checked by `ok`.
    pub fn vec3_where(&self, key: &str, what: &str, ok: impl Fn(f64) -> bool) -> Result<[f64; 3]> {
        let v = self
            .map
            .get(key)
            .ok_or_else(|| self.err(key, "missing required key"))?;
        let arr = v
            .as_array()
            .filter(|a| a.len() == 3)
            .ok_or_else(|| self.err(key, format!("expected an array of 3 numbers, found {v}")))?;
        let mut out = [0.0; 3];
        for (i, x) in arr.iter().enumerate() {
            match x.as_f64() {
                Some(f) if f.is_finite() && ok(f) => out[i] = f,
                _ => {
                    return Err(
                        self.err(&format!("{key}[{i}]"), format!("must be {what}, found {x}"))
                    )
                }
            }
        }
        Ok(out)
    }

    /// An optional string.
    pub fn opt_str(&self, key: &str) -> Result<Option<&'a str>> {
        match self.map.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(self.err(key, format!("expected a string, found {v}"))),
        }
    }
}

/// A JSON number from an f64 (non-finite values become null, which no reader
/// accepts, so they cannot pass silently).
pub fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// A JSON array of numbers.
pub fn nums(xs: &[f64]) -> Value {
    Value::Array(xs.iter().map(|&x| num(x)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn numbers_read_back_exactly_as_written() {
        // Found by tests/properties.rs: without serde_json's float_roundtrip
        // this shortest form of an f64 read back one ulp off.
        let x = 1.6911568343942847e-7_f64;
        let text = serde_json::to_string(&num(x)).unwrap();
        assert_eq!(text, "1.6911568343942847e-7");
        assert_eq!(parse_text(&text, "n.json").unwrap().as_f64(), Some(x));
    }
}
