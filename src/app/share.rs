//! The Share button's URL fragment: the model, the controller and the
//! scenario, restored exactly when the URL is opened again.
//!
//! Forms read (the fragment without its `#`):
//! - `s=<base64url of JSON>`: what Share writes. The JSON is
//!   `{"v": 1, "params": {parameters file, FORMATS §2}, "rig": "free",
//!   "controller": {..}, "scenario": "hover"}`; f64 values round-trip exactly.
//! - `preset=<name>`: a built-in preset, e.g. `#preset=testbench-1200`.
//! - empty: nothing to restore.
//!
//! A broken or hostile fragment (too long, not base64, not JSON, parameters
//! that do not validate, an unknown rig or scenario) is an error message; the
//! caller shows it and keeps the defaults.
//!
//! The same JSON is the [`Setup`] in eframe storage (its serde form) and in
//! `window.quadlab`: the one place where a setup is JSON.

use super::setup::Setup;
use quadlab_core::control::ControllerConfig;
use quadlab_core::{Params, Rig};
use serde_json::{json, Map, Value};

/// Longest fragment accepted (a parameters file with every effect is < 2 kB).
pub const MAX_FRAGMENT: usize = 16 * 1024;

/// What a fragment asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Restore {
    /// Nothing in the URL.
    Nothing,
    /// A setup to load.
    Setup(Box<Setup>),
}

/// The fragment (without `#`) for a setup.
pub fn encode(setup: &Setup) -> String {
    format!("s={}", b64_encode(to_json(setup).to_string().as_bytes()))
}

/// `{"v": 1, "params": .., "rig": .., "controller": .., "scenario": ..}`;
/// the controller is `{}` while it is the vehicle's defaults.
pub fn to_json(setup: &Setup) -> Value {
    json!({
        "v": 1,
        "params": setup.params.to_value(),
        "rig": setup.rig.name(),
        "controller": setup
            .controller
            .as_ref()
            .map_or_else(|| Value::Object(Map::new()), ControllerConfig::to_value),
        "scenario": setup.scenario.name,
    })
}

/// Read and validate a setup's JSON text; missing keys take their
/// defaults. Errors start with `source`.
pub fn from_json_str(text: &str, source: &str) -> Result<Setup, String> {
    let v = quadlab_core::json::parse_text(text, source).map_err(|e| e.to_string())?;
    from_value(&v, source)
}

/// See [`from_json_str`]. A controller object is laid over the defaults of
/// the setup's vehicle (an empty one is those defaults).
pub fn from_value(v: &Value, source: &str) -> Result<Setup, String> {
    let o = v
        .as_object()
        .ok_or_else(|| format!("{source}: expected a JSON object"))?;
    let mut s = Setup::default();
    match o.get("v") {
        None => {}
        Some(x) if x.as_f64() == Some(1.0) => {}
        Some(x) => {
            return Err(format!(
                "{source}: key 'v': version {x} is not known (expected 1)"
            ))
        }
    }
    if let Some(p) = o.get("params") {
        s.params = Params::from_value(p, &format!("{source} params")).map_err(|e| e.to_string())?;
    }
    if let Some(r) = o.get("rig") {
        let name = r
            .as_str()
            .ok_or_else(|| format!("{source}: key 'rig': expected a string"))?;
        s.rig = Rig::parse(name).map_err(|e| format!("{source}: key 'rig': {e}"))?;
    }
    if let Some(c) = o.get("controller") {
        s.controller =
            controller(c, &s.params).map_err(|e| format!("{source}: key 'controller': {e}"))?;
    }
    if let Some(sc) = o.get("scenario") {
        let name = sc
            .as_str()
            .ok_or_else(|| format!("{source}: key 'scenario': expected a string"))?;
        let names = quadlab_core::control::scenario::names();
        if !names.contains(&name) {
            return Err(format!(
                "{source}: key 'scenario': unknown scenario '{}' (expected one of: {})",
                name.chars().take(40).collect::<String>(),
                names.join(", ")
            ));
        }
        s = s.with_scenario(name)?;
    }
    Ok(s)
}

/// A controller object (the form of `quadlab fly --controller C.json`) laid
/// over the defaults of `params`; `{}` is those defaults (`None`).
pub fn controller(v: &Value, params: &Params) -> Result<Option<ControllerConfig>, String> {
    if v.as_object().is_some_and(Map::is_empty) {
        return Ok(None);
    }
    let base = ControllerConfig::for_params(params).map_err(|e| e.to_string())?;
    ControllerConfig::from_value(v, "controller", &base)
        .map(Some)
        .map_err(|e| e.to_string())
}

impl serde::Serialize for Setup {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        to_json(self).serialize(s)
    }
}

impl<'de> serde::Deserialize<'de> for Setup {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Value::deserialize(d)?;
        // A stored state that no longer validates falls back to the defaults.
        Ok(from_value(&v, "stored state").unwrap_or_default())
    }
}

/// A full URL: `base` (any fragment of it removed) with the setup's fragment.
#[cfg(any(test, target_arch = "wasm32"))]
pub fn url(base: &str, setup: &Setup) -> String {
    let base = base.split('#').next().unwrap_or(base);
    format!("{base}#{}", encode(setup))
}

/// Read a fragment (with or without its leading `#`).
pub fn decode(fragment: &str) -> Result<Restore, String> {
    let f = fragment.strip_prefix('#').unwrap_or(fragment).trim();
    if f.is_empty() {
        return Ok(Restore::Nothing);
    }
    if f.len() > MAX_FRAGMENT {
        return Err(format!(
            "shared link: the fragment is {} bytes long (at most {MAX_FRAGMENT} are read)",
            f.len()
        ));
    }
    if let Some(data) = f.strip_prefix("s=") {
        let bytes = b64_decode(data).map_err(|e| format!("shared link: {e}"))?;
        let text =
            String::from_utf8(bytes).map_err(|_| "shared link: not UTF-8 text".to_string())?;
        let setup = from_json_str(&text, "shared link")?;
        return Ok(Restore::Setup(Box::new(setup)));
    }
    if let Some(name) = f.strip_prefix("preset=") {
        let name = percent_decode(name);
        let params = Params::preset(&name).map_err(|e| format!("shared link: {e}"))?;
        return Ok(Restore::Setup(Box::new(Setup {
            params,
            ..Setup::default()
        })));
    }
    let shown: String = f.chars().take(40).collect();
    Err(format!(
        "shared link: '#{shown}' is not a quadlab link (expected #s=... or #preset=NAME)"
    ))
}

/// Decode `%XX` escapes (invalid ones are kept as they are).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3]).ok();
            if let Some(v) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

/// base64url without padding (RFC 4648 §5).
pub fn b64_encode(data: &[u8]) -> String {
    let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
    for chunk in data.chunks(3) {
        let n = match chunk.len() {
            3 => (chunk[0] as u32) << 16 | (chunk[1] as u32) << 8 | chunk[2] as u32,
            2 => (chunk[0] as u32) << 16 | (chunk[1] as u32) << 8,
            _ => (chunk[0] as u32) << 16,
        };
        let chars = chunk.len() + 1;
        for k in 0..chars {
            out.push(B64[((n >> (18 - 6 * k)) & 63) as usize] as char);
        }
    }
    out
}

/// Decode base64url (padding and the `+/` alphabet accepted too).
pub fn b64_decode(s: &str) -> Result<Vec<u8>, String> {
    let s = s.trim_end_matches('=');
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc: u32 = 0;
    let mut bits = 0;
    for (i, c) in s.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'-' | b'+' => 62,
            b'_' | b'/' => 63,
            _ => {
                return Err(format!(
                    "not base64: character {} at position {}",
                    if c.is_ascii_graphic() {
                        format!("'{}'", c as char)
                    } else {
                        format!("0x{c:02x}")
                    },
                    i + 1
                ))
            }
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if s.len() % 4 == 1 {
        return Err("not base64: truncated".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips() {
        for n in 0..40 {
            let data: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
            assert_eq!(b64_decode(&b64_encode(&data)).unwrap(), data);
        }
        assert_eq!(b64_encode(b"foobar"), "Zm9vYmFy");
        assert_eq!(b64_encode(b"fo"), "Zm8");
        assert!(b64_decode("ab$d").unwrap_err().contains("'$'"));
        assert!(b64_decode("abcde").is_err());
    }

    #[test]
    fn a_shared_setup_restores_exactly() {
        let mut s = Setup::default();
        s.params = Params::preset("testbench-1200").unwrap();
        s.params.mass = 1.0 / 3.0;
        s.params.inertia[2] = 0.1 + 0.2;
        s.params
            .effects
            .set_json("motor_lag", &serde_json::json!({"tau_m": 0.049}))
            .unwrap();
        s.rig = quadlab_core::Rig::Gimbal;
        s = s.with_scenario("step-z").unwrap();
        let u = url("http://127.0.0.1:8765/index.html#old", &s);
        assert!(u.starts_with("http://127.0.0.1:8765/index.html#s="), "{u}");
        let frag = u.split('#').nth(1).unwrap();
        match decode(frag).unwrap() {
            Restore::Setup(back) => assert_eq!(*back, s),
            other => panic!("{other:?}"),
        }
    }

    /// A link in the form the page wrote before the setup was typed (v1,
    /// the controller a partial JSON map laid over the vehicle's gains):
    /// base64url of `{"v":1,"params":<presets/testbench-1200.json with
    /// mass 1.25>,"rig":"hinge-x","controller":{"attitude":{"roll":
    /// {"kp":7.5}}},"scenario":"step-roll"}`.
    const OLD_LINK: &str = "s=eyJ2IjoxLCJwYXJhbXMiOnsibmFtZSI6InRlc3RiZW5jaC0xMjAwIiwiZGVzY3JpcHRpb24iOiJUaGUgMS4yIGtnIHZlaGljbGUgb2YgdGhlIHRlc3QtYmVuY2hlcyBwYXBlcjogbSA9IDEuMjAga2csIGhhbGYgd2luZ3NwYW4gMC4yMjUgbSwgSXh4ID0gSXl5ID0gMC4wMTUgYW5kIEl6eiA9IDAuMDMxIGtnIG1eMiwgdGhydXN0IHZzIHB1bHNlIHdpZHRoIEYgPSBrSGEqcHdtICsga0hiLCB0b3JxdWUvdGhydXN0IFJfSCA9IDAuMDE4NSBtLiBUaGUgcGFwZXIgZ2l2ZXMgbm8gazogayA9IDEuMThlLTUgTiBzXjIgaXMgYXNzdW1lZCAoaG92ZXIgbmVhciA1MDAgcmFkL3MgYXQgMTM5NiB1cyk7IGIgPSBSX0gqay4iLCJnIjo5LjgxLCJtYXNzIjoxLjI1LCJhcm0iOjAuMjI1LCJrIjoxLjE4ZS0wNSwiYiI6Mi4xODNlLTA3LCJpbmVydGlhIjpbMC4wMTUsMC4wMTUsMC4wMzFdLCJsYXlvdXQiOiJwbHVzIiwicHdtIjp7ImtIYSI6MC4wMDk5LCJrSGIiOi0xMC44NzY2fSwiUl9IIjowLjAxODUsImVmZmVjdHMiOnt9fSwicmlnIjoiaGluZ2UteCIsImNvbnRyb2xsZXIiOnsiYXR0aXR1ZGUiOnsicm9sbCI6eyJrcCI6Ny41fX19LCJzY2VuYXJpbyI6InN0ZXAtcm9sbCJ9";

    #[test]
    fn a_link_written_before_the_setup_was_typed_still_opens() {
        let old = OLD_LINK;
        let Restore::Setup(s) = decode(old).unwrap() else {
            panic!("a setup")
        };
        assert_eq!((s.params.mass, s.rig), (1.25, Rig::HingeX));
        assert_eq!(s.scenario.name, "step-roll");
        let mut want = ControllerConfig::for_params(&s.params).unwrap();
        want.roll.kp = 7.5;
        assert_eq!(s.controller, Some(want));
        // And what it opens is shared again as the same setup.
        match decode(&encode(&s)).unwrap() {
            Restore::Setup(back) => assert_eq!(back, s),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn setup_round_trips_through_storage() {
        let mut s = Setup::default().with_scenario("manual").unwrap();
        s.rig = Rig::HingeX;
        s.controller = Some(ControllerConfig::for_params(&s.params).unwrap());
        let text = serde_json::to_string(&s).unwrap();
        let back: Setup = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s);
        // A stored state that does not validate gives the defaults.
        let back: Setup = serde_json::from_str(r#"{"params": {"mass": 0}}"#).unwrap();
        assert_eq!(back, Setup::default());
    }

    #[test]
    fn unknown_scenario_and_rig_are_errors() {
        assert!(from_json_str(r#"{"scenario": "x"}"#, "s")
            .unwrap_err()
            .contains("unknown scenario 'x'"));
        assert!(from_json_str(r#"{"rig": 3}"#, "s")
            .unwrap_err()
            .contains("key 'rig'"));
    }

    #[test]
    fn presets_by_name() {
        match decode("#preset=testbench-1200").unwrap() {
            Restore::Setup(s) => assert_eq!(s.params, Params::preset("testbench-1200").unwrap()),
            other => panic!("{other:?}"),
        }
        assert!(decode("preset=nope")
            .unwrap_err()
            .contains("no preset named 'nope'"));
        assert_eq!(decode("").unwrap(), Restore::Nothing);
        assert_eq!(decode("#").unwrap(), Restore::Nothing);
    }

    #[test]
    fn random_fragments_never_panic() {
        // A small xorshift: random bytes, random base64 of random bytes, and
        // mutations of a good link.
        let mut x: u64 = 0x9e3779b97f4a7c15;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let good = encode(&Setup::default());
        for i in 0..3000 {
            let n = (next() % 300) as usize;
            let bytes: Vec<u8> = (0..n).map(|_| (next() % 256) as u8).collect();
            let frag = match i % 3 {
                0 => String::from_utf8_lossy(&bytes).into_owned(),
                1 => format!("s={}", b64_encode(&bytes)),
                _ => {
                    let mut g = good.clone().into_bytes();
                    for _ in 0..(1 + next() % 4) {
                        let k = (next() as usize) % g.len();
                        g[k] = B64[(next() % 64) as usize];
                    }
                    String::from_utf8(g).unwrap()
                }
            };
            let _ = decode(&frag);
        }
    }

    #[test]
    fn hostile_fragments_are_messages_not_panics() {
        let cases: Vec<String> = vec![
            "s=".into(),
            "s=!!!!".into(),
            "s=AAAA".into(),
            format!("s={}", b64_encode(b"[1,2,3]")),
            format!("s={}", b64_encode(b"{\"params\": {\"mass\": -1}}")),
            format!("s={}", b64_encode(b"{\"params\": 5}")),
            format!("s={}", b64_encode(&[0xff, 0xfe, 0x00])),
            format!("s={}", b64_encode(b"{\"v\": 99}")),
            format!("s={}", b64_encode(b"{\"rig\": \"hinge-z\"}")),
            format!("s={}", b64_encode(b"{\"scenario\": \"moon\"}")),
            format!("s={}", b64_encode(&b"[".repeat(5000))),
            "x".repeat(MAX_FRAGMENT + 1),
            "<script>alert(1)</script>".into(),
            "preset=%zz%".into(),
            "preset=%".into(),
            "preset=a%2".into(),
        ];
        for c in cases {
            let r = decode(&c);
            assert!(r.is_err(), "{c}: {r:?}");
            let e = r.unwrap_err();
            assert!(e.starts_with("shared link"), "{e}");
        }
    }
}
