//! `quadlab-page`: the page. Trunk builds it for wasm32 from web/index.html;
//! natively, with `--features desktop`, it opens the page as a window
//! (`cargo run --release --features desktop`). The CLI is its own crate,
//! crates/quadlab-cli; both are shells over quadlab-core.

// The page: on wasm32, or natively as a window with `--features desktop`
// (its logic's tests run with that feature: `cargo test --features desktop`).
#[cfg(any(target_arch = "wasm32", feature = "desktop"))]
mod app;

/// The page as a desktop window.
#[cfg(all(not(target_arch = "wasm32"), feature = "desktop"))]
fn main() {
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title("quadlab")
            .with_inner_size([1280.0, 800.0]),
        depth_buffer: app::view3d::DEPTH_BITS,
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let lab = std::rc::Rc::new(std::cell::RefCell::new(app::lab::Lab::default()));
    let run = eframe::run_native(
        "quadlab",
        options,
        Box::new(move |cc| Ok(Box::new(app::App::new(cc, lab, None)))),
    );
    if let Err(e) = run {
        eprintln!("quadlab-page: {e}");
        std::process::exit(1);
    }
}

/// Without the `desktop` feature, the native binary says how to get it.
#[cfg(all(not(target_arch = "wasm32"), not(feature = "desktop")))]
fn main() {
    eprintln!(
        "quadlab-page: built without the desktop window; run \
         `cargo run --release --features desktop`, or open the page (scripts/serve.sh)"
    );
    std::process::exit(2);
}

#[cfg(target_arch = "wasm32")]
fn main() {
    use wasm_bindgen::JsCast;
    console_error_panic_hook::set_once();
    // In the diagnosis's helper worker (web/helper.js) the module only
    // answers messages (app::helper::helper_message): no window, no page.
    if web_sys::window().is_none() {
        return;
    }
    eframe::WebLogger::init(log::LevelFilter::Warn).ok();
    let web_options = eframe::WebOptions {
        depth_buffer: app::view3d::DEPTH_BITS,
        wgpu_options: web_wgpu_options(),
        ..Default::default()
    };
    wasm_bindgen_futures::spawn_local(async {
        let window = web_sys::window().expect("no window");
        let document = window.document().expect("no document");
        let canvas = document
            .get_element_by_id("quadlab_canvas")
            .expect("no canvas #quadlab_canvas")
            .dyn_into::<web_sys::HtmlCanvasElement>()
            .expect("#quadlab_canvas is not a canvas");
        let fragment = window.location().hash().ok();
        app::helper::warm();
        let lab = std::rc::Rc::new(std::cell::RefCell::new(app::lab::Lab::default()));
        let hook_lab = lab.clone();
        let result = eframe::WebRunner::new()
            .start(
                canvas,
                web_options,
                Box::new(move |cc| {
                    let app = app::App::new(cc, lab, fragment);
                    app::hook::install(hook_lab.clone(), cc.egui_ctx.clone());
                    app::hook::on_hash_change(hook_lab, cc.egui_ctx.clone());
                    Ok(Box::new(app))
                }),
            )
            .await;
        let loading = document.get_element_by_id("loading");
        match result {
            Ok(()) => {
                if let Some(l) = loading {
                    l.remove();
                }
            }
            Err(e) => {
                let msg = format!("quadlab could not start: {e:?}");
                log::error!("{msg}");
                if let Some(l) = loading {
                    l.set_text_content(Some(&msg));
                }
            }
        }
    });
}

/// wgpu on the WebGL2 backend: deterministic, and everywhere. The page is
/// built without wgpu's WebGPU backend (Cargo.toml), so GL is the only
/// backend there is.
#[cfg(target_arch = "wasm32")]
fn web_wgpu_options() -> eframe::egui_wgpu::WgpuConfiguration {
    use eframe::egui_wgpu::{wgpu, WgpuConfiguration, WgpuSetup, WgpuSetupCreateNew};
    let mut create = WgpuSetupCreateNew::without_display_handle();
    create.instance_descriptor.backends = wgpu::Backends::GL;
    WgpuConfiguration {
        wgpu_setup: WgpuSetup::CreateNew(create),
        ..Default::default()
    }
}
