//! Files the user gives the page: a file picker (an `<input type=file>` in
//! the page) and drag-and-drop (egui's dropped files), both read as bytes
//! and turned into text by the core's [`quadlab_core::io::file_text`] (so a
//! gzip-compressed `.csv.gz` reads as its content, as in the CLI) into an
//! inbox the panels take from next frame. Nothing leaves the page.

use eframe::egui;
use std::cell::RefCell;
use std::rc::Rc;

/// Largest file read (bytes).
pub const MAX_BYTES: usize = 32 * 1024 * 1024;

/// What a file is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    Bench,
    Log,
    Params,
}

/// A file read: what for, its name, its text (or why it could not be read).
pub type Received = (Purpose, String, Result<String, String>);

/// Files waiting to be taken by the panels.
pub type Inbox = Rc<RefCell<Vec<Received>>>;

fn text_of(name: &str, bytes: &[u8]) -> Result<String, String> {
    if bytes.len() > MAX_BYTES {
        return Err(format!(
            "{name}: {} bytes is too large (at most {MAX_BYTES} are read)",
            bytes.len()
        ));
    }
    quadlab_core::io::file_text(bytes, name).map_err(|e| e.to_string())
}

/// Take the files dropped on the page this frame (`purpose` says where
/// they go; a `.json` file is always a parameters file). On the web the
/// content is read asynchronously and lands in the inbox a little later.
pub fn take_dropped(ctx: &egui::Context, purpose: Purpose, inbox: &Inbox) {
    let dropped = ctx.input(|i| i.raw.dropped_files.clone());
    for f in dropped {
        let name = f
            .path()
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "dropped file".into());
        let p = if name.to_ascii_lowercase().ends_with(".json") {
            Purpose::Params
        } else {
            purpose
        };
        #[cfg(target_arch = "wasm32")]
        {
            let inbox = inbox.clone();
            let ctx = ctx.clone();
            wasm_bindgen_futures::spawn_local(async move {
                let text = f
                    .bytes_async()
                    .await
                    .map_err(|e| format!("{name}: {e}"))
                    .and_then(|b| text_of(&name, &b));
                inbox.borrow_mut().push((p, name, text));
                ctx.request_repaint();
            });
        }
        #[cfg(not(target_arch = "wasm32"))]
        {
            let text = f
                .bytes()
                .map_err(|e| format!("{name}: {e}"))
                .and_then(|b| text_of(&name, &b));
            inbox.borrow_mut().push((p, name, text));
        }
    }
}

/// Whether files are being dragged over the page.
pub fn hovering(ctx: &egui::Context) -> bool {
    ctx.input(|i| !i.raw.hovered_files.is_empty())
}

/// Open the browser's file picker; the file read lands in `inbox`.
#[cfg(target_arch = "wasm32")]
pub fn pick(purpose: Purpose, accept: &str, inbox: &Inbox, ctx: &egui::Context) {
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;
    let Some(doc) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    let Ok(el) = doc.create_element("input") else {
        return;
    };
    let Ok(input) = el.dyn_into::<web_sys::HtmlInputElement>() else {
        return;
    };
    input.set_type("file");
    input.set_accept(accept);
    let inbox = inbox.clone();
    let ctx = ctx.clone();
    let inp = input.clone();
    let on_change = Closure::<dyn FnMut()>::new(move || {
        let Some(file) = inp.files().and_then(|l| l.get(0)) else {
            return;
        };
        let name = file.name();
        let size = file.size() as usize;
        let inbox = inbox.clone();
        let ctx = ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let text = if size > MAX_BYTES {
                Err(format!(
                    "{name}: {size} bytes is too large (at most {MAX_BYTES} are read)"
                ))
            } else {
                match wasm_bindgen_futures::JsFuture::from(file.array_buffer()).await {
                    Ok(buf) => text_of(&name, &js_sys::Uint8Array::new(&buf).to_vec()),
                    Err(_) => Err(format!("{name}: could not be read")),
                }
            };
            inbox.borrow_mut().push((purpose, name, text));
            ctx.request_repaint();
        });
    });
    input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
    on_change.forget();
    input.click();
}

/// Without a browser: drag and drop a file on the window instead.
#[cfg(not(target_arch = "wasm32"))]
pub fn pick(_purpose: Purpose, _accept: &str, inbox: &Inbox, _ctx: &egui::Context) {
    let _ = inbox;
}

/// Whether [`pick`] opens a picker here.
pub const HAS_PICKER: bool = cfg!(target_arch = "wasm32");

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn a_gzipped_log_reads_as_its_content_and_garbage_is_a_message() {
        let csv = "t,w1,w2,w3,w4\n0,600,600,600,600\n";
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        gz.write_all(csv.as_bytes()).unwrap();
        let bytes = gz.finish().unwrap();
        assert_eq!(text_of("log.csv.gz", &bytes).unwrap(), csv);
        let e = text_of("log.csv.gz", &bytes[..bytes.len() / 2]).unwrap_err();
        assert!(e.starts_with("log.csv.gz"), "{e}");
        assert!(text_of("big.csv", &vec![b'a'; MAX_BYTES + 1])
            .unwrap_err()
            .contains("too large"));
    }
}
