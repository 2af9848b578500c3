//! Downloads handed to the user: the buttons of each tab, the browser's
//! `Blob` and `<a download>` that save a file, and the images taken from the
//! screen (egui's screenshot, cropped to the plots or the 3D view, encoded
//! as PNG by the browser's 2D canvas). What is offered and what each file
//! holds is [`super::exports`]'s; natively (the desktop window) a text file
//! is written to the current folder instead.

use super::exports;
use super::lab::Lab;
use eframe::egui;
use std::sync::{Arc, Mutex};

/// Screen images arrived from egui: (shot id, image).
pub type Arrived = Arc<Mutex<Vec<(u64, Arc<egui::ColorImage>)>>>;

/// The download buttons of a tab, for the files offered now.
pub fn buttons(ui: &mut egui::Ui, lab: &mut Lab, tab: &str) {
    let names: Vec<&'static str> = exports::of_tab(tab)
        .iter()
        .copied()
        .filter(|n| exports::is_offered(lab, n))
        .collect();
    if names.is_empty() {
        return;
    }
    ui.horizontal_wrapped(|ui| {
        ui.label("Download");
        for name in names {
            let r = ui
                .button(format!("↓ {name}"))
                .on_hover_text(exports::describe(name));
            let b = r.rect;
            lab.download_buttons
                .push((name, [b.min.x, b.min.y, b.width(), b.height()]));
            if r.clicked() {
                start(lab, name);
            }
        }
    });
}

/// Save `name`: a text file now, an image at the next frame.
pub fn start(lab: &mut Lab, name: &'static str) {
    if exports::is_image(name) {
        lab.shots.ask(name, true);
        return;
    }
    match exports::text(lab, name).and_then(|t| save_text(name, &t)) {
        Ok(msg) => lab.info(msg),
        Err(e) => lab.error(e),
    }
}

/// Once a frame: ask egui for the images asked for, and turn the ones
/// that arrived into PNG (saved, or kept for the hook).
pub fn frame(ctx: &egui::Context, lab: &mut Lab, arrived: &Arrived) {
    for (id, name, save) in std::mem::take(&mut lab.shots.asked) {
        let got = arrived.clone();
        let c = ctx.clone();
        ctx.request_screenshot(move |image| {
            if let Ok(mut v) = got.lock() {
                v.push((id, image));
            }
            c.request_repaint();
        });
        lab.shots.taking.push((id, name, save));
    }
    let images: Vec<_> = match arrived.lock() {
        Ok(mut v) => v.drain(..).collect(),
        Err(_) => return,
    };
    for (id, image) in images {
        let Some(i) = lab.shots.taking.iter().position(|(j, _, _)| *j == id) else {
            continue;
        };
        let (_, name, save) = lab.shots.taking.swap_remove(i);
        let png = png_of(lab, name, &image, ctx.pixels_per_point());
        if save {
            match png.and_then(|url| save_png(name, &url)) {
                Ok(msg) => lab.info(msg),
                Err(e) => lab.error(e),
            }
        } else {
            lab.shots.done.push((id, png));
        }
    }
}

/// The PNG data URL of a download's region of the screen image.
fn png_of(lab: &Lab, name: &str, image: &egui::ColorImage, ppp: f32) -> Result<String, String> {
    let rect = exports::image_rect(lab, name)
        .ok_or_else(|| format!("{name}: nothing to take on the screen"))?;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let (w, h, px) = exports::crop(&rgba, image.size, rect, ppp)?;
    png_data_url(w, h, &px)
}

#[cfg(target_arch = "wasm32")]
mod web {
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;

    fn js(e: JsValue) -> String {
        e.as_string()
            .or_else(|| {
                e.dyn_ref::<js_sys::Error>()
                    .map(|e| String::from(e.message()))
            })
            .unwrap_or_else(|| format!("{e:?}"))
    }

    fn document() -> Result<web_sys::Document, String> {
        web_sys::window()
            .and_then(|w| w.document())
            .ok_or_else(|| "download: no document".to_string())
    }

    /// Save a Blob as `name` through an `<a download>` (its URL is revoked
    /// once the browser has had time to start the download).
    pub fn save_blob(name: &str, blob: &web_sys::Blob) -> Result<(), String> {
        let url = web_sys::Url::create_object_url_with_blob(blob).map_err(js)?;
        let doc = document()?;
        let a: web_sys::HtmlAnchorElement = doc
            .create_element("a")
            .map_err(js)?
            .dyn_into()
            .map_err(|_| "download: not an anchor".to_string())?;
        a.set_href(&url);
        a.set_download(name);
        let body = doc.body().ok_or("download: no body")?;
        body.append_child(&a).map_err(js)?;
        a.click();
        let _ = body.remove_child(&a);
        let revoke = Closure::once_into_js(move || {
            let _ = web_sys::Url::revoke_object_url(&url);
        });
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(
                revoke.unchecked_ref(),
                10_000,
            );
        }
        Ok(())
    }

    fn bag(mime: &str) -> web_sys::BlobPropertyBag {
        let b = web_sys::BlobPropertyBag::new();
        b.set_type(mime);
        b
    }

    pub fn text_blob(text: &str, mime: &str) -> Result<web_sys::Blob, String> {
        let parts = js_sys::Array::of1(&JsValue::from_str(text));
        web_sys::Blob::new_with_str_sequence_and_options(&parts, &bag(mime)).map_err(js)
    }

    /// The bytes of a base64 data URL as a Blob.
    pub fn data_url_blob(url: &str, mime: &str) -> Result<web_sys::Blob, String> {
        let b64 = url
            .split_once(',')
            .map(|(_, b)| b)
            .ok_or("download: not a data URL")?;
        let w = web_sys::window().ok_or("download: no window")?;
        let bin = w.atob(b64).map_err(js)?;
        let bytes: Vec<u8> = bin.chars().map(|c| c as u32 as u8).collect();
        let arr = js_sys::Uint8Array::from(bytes.as_slice());
        let parts = js_sys::Array::of1(&arr);
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &bag(mime)).map_err(js)
    }

    /// RGBA rows as a PNG data URL, by the browser's encoder.
    pub fn png_data_url(w: usize, h: usize, rgba: &[u8]) -> Result<String, String> {
        let canvas: web_sys::HtmlCanvasElement = document()?
            .create_element("canvas")
            .map_err(js)?
            .dyn_into()
            .map_err(|_| "png: not a canvas".to_string())?;
        canvas.set_width(w as u32);
        canvas.set_height(h as u32);
        let ctx: web_sys::CanvasRenderingContext2d = canvas
            .get_context("2d")
            .map_err(js)?
            .ok_or("png: no 2D context")?
            .dyn_into()
            .map_err(|_| "png: not a 2D context".to_string())?;
        let data = web_sys::ImageData::new_with_u8_clamped_array_and_sh(
            wasm_bindgen::Clamped(rgba),
            w as u32,
            h as u32,
        )
        .map_err(js)?;
        ctx.put_image_data(&data, 0.0, 0.0).map_err(js)?;
        canvas.to_data_url_with_type("image/png").map_err(js)
    }
}

/// Save a text file; returns what was done.
#[cfg(target_arch = "wasm32")]
pub fn save_text(name: &str, text: &str) -> Result<String, String> {
    web::save_blob(name, &web::text_blob(text, exports::mime(name))?)?;
    Ok(format!("saved {name} ({} bytes)", text.len()))
}

/// Save a PNG given as a data URL; returns what was done.
#[cfg(target_arch = "wasm32")]
fn save_png(name: &str, url: &str) -> Result<String, String> {
    web::save_blob(name, &web::data_url_blob(url, exports::mime(name))?)?;
    Ok(format!("saved {name}"))
}

#[cfg(target_arch = "wasm32")]
fn png_data_url(w: usize, h: usize, rgba: &[u8]) -> Result<String, String> {
    web::png_data_url(w, h, rgba)
}

/// Natively: the file is written to the current folder.
#[cfg(not(target_arch = "wasm32"))]
pub fn save_text(name: &str, text: &str) -> Result<String, String> {
    std::fs::write(name, text).map_err(|e| format!("{name}: {e}"))?;
    Ok(format!("wrote {name} in the current folder"))
}

#[cfg(not(target_arch = "wasm32"))]
fn save_png(name: &str, _url: &str) -> Result<String, String> {
    Err(format!("{name}: images are saved in the page only"))
}

#[cfg(not(target_arch = "wasm32"))]
fn png_data_url(_w: usize, _h: usize, _rgba: &[u8]) -> Result<String, String> {
    Err("png: images are encoded in the page only".into())
}
