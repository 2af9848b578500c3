//! The key path at a position of JSON text, so that a syntax error inside a
//! value (e.g. a number out of range such as `1e999`, which JSON cannot hold
//! as a finite f64) still names its key: `c.json:3:20: key
//! 'attitude.roll.kp': invalid JSON: number out of range`.

use crate::error::{Error, Result};
use crate::json::parse_text;
use serde_json::Value;

enum Frame {
    Object(Option<String>),
    Array(usize),
}

/// The path (`a.b[2].c`) of the value being read at (line, col), both from 1.
pub fn path_at(text: &str, line: usize, col: usize) -> Option<String> {
    let mut stack: Vec<Frame> = Vec::new();
    let mut expect_key = false;
    let mut last_string: Option<String> = None;
    let (mut l, mut c) = (1usize, 0usize);
    let mut chars = text.chars().peekable();
    while let Some(ch) = chars.next() {
        if ch == '\n' {
            l += 1;
            c = 0;
        } else {
            c += 1;
        }
        if l > line || (l == line && c >= col) {
            break;
        }
        match ch {
            '"' => {
                let mut s = String::new();
                while let Some(x) = chars.next() {
                    c += 1;
                    match x {
                        '\\' => {
                            if let Some(y) = chars.next() {
                                c += 1;
                                s.push(y);
                            }
                        }
                        '"' => break,
                        '\n' => {
                            l += 1;
                            c = 0;
                        }
                        _ => s.push(x),
                    }
                }
                last_string = Some(s);
            }
            ':' => {
                if let (Some(Frame::Object(k)), true) = (stack.last_mut(), expect_key) {
                    *k = last_string.take();
                    expect_key = false;
                }
            }
            '{' => {
                stack.push(Frame::Object(None));
                expect_key = true;
            }
            '[' => stack.push(Frame::Array(0)),
            '}' | ']' => {
                stack.pop();
            }
            ',' => match stack.last_mut() {
                Some(Frame::Array(i)) => *i += 1,
                Some(Frame::Object(k)) => {
                    *k = None;
                    expect_key = true;
                }
                None => {}
            },
            _ => {}
        }
    }
    let mut path = String::new();
    for f in &stack {
        match f {
            Frame::Object(Some(k)) => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::Object(None) => return if path.is_empty() { None } else { Some(path) },
            Frame::Array(i) => path.push_str(&format!("[{i}]")),
        }
    }
    if path.is_empty() {
        None
    } else {
        Some(path)
    }
}

/// [`parse_text`], with the key path added to a syntax error's message.
pub fn parse_naming_key(text: &str, source: &str) -> Result<Value> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    match serde_json::from_str::<Value>(text) {
        Ok(v) => Ok(v),
        Err(e) => {
            let base = parse_text(text, source)
                .err()
                .unwrap_or_else(|| Error::msg(e.to_string()));
            match path_at(text, e.line(), e.column()) {
                Some(p) => {
                    let msg = base.message();
                    let head = format!("{source}:{}:{}: ", e.line().max(1), e.column().max(1));
                    let rest = msg.strip_prefix(&head).unwrap_or(msg);
                    Err(Error::msg(format!("{head}key '{p}': {rest}")))
                }
                None => Err(base),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn paths_of_positions() {
        let t = "{\"a\": {\"b\": [1, {\"c\": 1e999}]}}";
        let e = parse_naming_key(t, "f.json").unwrap_err().to_string();
        assert!(
            e.starts_with("f.json:1:")
                && e.contains("key 'a.b[1].c'")
                && e.contains("number out of range"),
            "{e}"
        );
        let t = "{\n  \"rate_hz\": 500,\n  \"attitude\": {\"roll\": {\"kp\": 1e400, \"kd\": 3}}\n}";
        let e = parse_naming_key(t, "c.json").unwrap_err().to_string();
        assert!(
            e.starts_with("c.json:3:") && e.contains("key 'attitude.roll.kp'"),
            "{e}"
        );
        // Errors between keys name no key; valid text parses.
        let e = parse_naming_key("{\"a\": 1,, }", "f.json")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("f.json:1:") && !e.contains("key '"), "{e}");
        assert!(parse_naming_key("{\"s\": \"x\\\"y:{\"}", "f.json").is_ok());
        assert_eq!(
            path_at("{\"s\": \"a,b\", \"t\": [", 1, 20),
            Some("t[0]".into())
        );
    }
}
