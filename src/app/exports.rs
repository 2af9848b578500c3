//! The page's downloads (docs/FORMATS.md §6, `exports()` / `export(name)`):
//! which files the page offers now and what each holds, every one written by
//! the writer the CLI uses (no numerics here). The download buttons of the
//! tabs and `window.quadlab` both ask this file; `download.rs` hands the
//! content to the browser.
//!
//! | name | what | writer |
//! | --- | --- | --- |
//! | `trajectory.csv` | the flight so far, as `quadlab fly --out` | `io::trajectory::write_with_rotors` |
//! | `params.json` | the model, a parameters file | `Params::to_json_pretty` |
//! | `fit.json` | the bench workshop's fit, as `quadlab fit --json` | `FitReport::to_json` |
//! | `diagnosis.json` | the workshop's diagnosis, as `quadlab diagnose --json` | `Report::to_json` |
//! | `extended.json` | its extended model (`diagnose --out-params`) | `Params::to_json_pretty` |
//! | `bands.csv` | the last Monte Carlo bands, as `quadlab fly --bands` | `Bands::csv` |
//! | `plot.png` | the plots under the 3D view | the browser's PNG encoder |
//! | `view.png` | the 3D view | the browser's PNG encoder |
//!
//! The images are taken from the screen at the next frame (egui's
//! screenshot), so their content comes later than a text file's; the rest
//! is plain data, tested here natively.

use super::lab::Lab;

pub const TRAJECTORY: &str = "trajectory.csv";
pub const PARAMS: &str = "params.json";
pub const FIT: &str = "fit.json";
pub const DIAGNOSIS: &str = "diagnosis.json";
pub const EXTENDED: &str = "extended.json";
pub const BANDS: &str = "bands.csv";
pub const PLOT: &str = "plot.png";
pub const VIEW: &str = "view.png";

/// Every download, in the order they are listed.
pub const ALL: [&str; 8] = [
    TRAJECTORY, PARAMS, FIT, DIAGNOSIS, EXTENDED, BANDS, PLOT, VIEW,
];

/// The downloads each tab shows (the 3D view and the plots are beside
/// every tab; their buttons sit with the flight's).
pub fn of_tab(tab: &str) -> &'static [&'static str] {
    match tab {
        "model" => &[PARAMS],
        "flight" => &[TRAJECTORY, BANDS, PLOT, VIEW],
        "bench" => &[FIT, BANDS],
        "diagnosis" => &[DIAGNOSIS, EXTENDED],
        _ => &[],
    }
}

/// Whether a download is an image taken from the screen.
pub fn is_image(name: &str) -> bool {
    name.ends_with(".png")
}

/// The media type of a download.
#[cfg(any(test, target_arch = "wasm32"))]
pub fn mime(name: &str) -> &'static str {
    if is_image(name) {
        "image/png"
    } else if name.ends_with(".json") {
        "application/json"
    } else {
        "text/csv"
    }
}

/// What a button says about a download (its tooltip).
pub fn describe(name: &str) -> &'static str {
    match name {
        TRAJECTORY => "The flight so far as `quadlab fly --out` writes it: t, the state, the commands w1..w4 (one row per controller update; beyond 33 s at 500 Hz every other row is kept, then every fourth, …). `quadlab simulate --inputs` replays it.",
        PARAMS => "The model as a parameters file (`--params`)",
        FIT => "The fit as `quadlab fit --json` writes it (what `fly --monte-carlo N --fit` reads)",
        DIAGNOSIS => "The diagnosis as `quadlab diagnose --json` writes it",
        EXTENDED => "The extended model the diagnosis proposes, a parameters file (`diagnose --out-params`)",
        BANDS => "The Monte Carlo's 5/50/95 % bands as `quadlab fly --bands` writes them: t, then c_p05, c_p50, c_p95 per channel",
        PLOT => "The plots as a PNG image",
        VIEW => "The 3D view as a PNG image",
        _ => "",
    }
}

/// The downloads the page offers now, in [`ALL`]'s order.
pub fn offered(lab: &Lab) -> Vec<&'static str> {
    ALL.into_iter().filter(|n| is_offered(lab, n)).collect()
}

/// Whether `name` is offered now.
pub fn is_offered(lab: &Lab, name: &str) -> bool {
    match name {
        TRAJECTORY => !lab.flight.log.is_empty(),
        PARAMS => true,
        FIT => lab.fit.is_some(),
        DIAGNOSIS | EXTENDED => lab.diagnosis.is_some(),
        BANDS => lab.mc_result.is_some(),
        PLOT => lab.can_capture && lab.plots_rect.is_some(),
        VIEW => lab.can_capture && lab.view3d.is_some(),
        _ => false,
    }
}

/// The error for a name not offered now.
pub fn not_offered(lab: &Lab, name: &str) -> String {
    let name: String = name.chars().take(40).collect();
    let why = if ALL.contains(&name.as_str()) {
        "is not offered now"
    } else {
        "is not a download of the page"
    };
    format!(
        "export: '{name}' {why} (offered now: {})",
        offered(lab).join(", ")
    )
}

/// The text of a download that is not an image.
pub fn text(lab: &Lab, name: &str) -> Result<String, String> {
    if !is_offered(lab, name) || is_image(name) {
        return Err(not_offered(lab, name));
    }
    let pretty = |v: &serde_json::Value| {
        serde_json::to_string_pretty(v)
            .map(|s| s + "\n")
            .map_err(|e| format!("export: {e}"))
    };
    match name {
        TRAJECTORY => lab
            .flight
            .trajectory_csv()
            .ok_or_else(|| not_offered(lab, name)),
        PARAMS => Ok(lab.params_json()),
        FIT => lab
            .fit
            .as_ref()
            .map(pretty)
            .unwrap_or_else(|| Err(not_offered(lab, name))),
        DIAGNOSIS => lab
            .diagnosis
            .as_ref()
            .map(|d| pretty(&d.report.to_json()))
            .unwrap_or_else(|| Err(not_offered(lab, name))),
        EXTENDED => lab
            .diagnosis
            .as_ref()
            .map(|d| d.report.extended_params.to_json_pretty())
            .ok_or_else(|| not_offered(lab, name)),
        BANDS => lab
            .mc_result
            .as_ref()
            .map(|r| r.bands.csv())
            .ok_or_else(|| not_offered(lab, name)),
        _ => Err(not_offered(lab, name)),
    }
}

/// Where an image download is on the screen (CSS px: x, y, w, h).
pub fn image_rect(lab: &Lab, name: &str) -> Option<[f32; 4]> {
    match name {
        PLOT => lab.plots_rect,
        VIEW => lab.view3d,
        _ => None,
    }
}

/// The pixels of `rect` (CSS px: x, y, w, h) in a screen image of `size`
/// (physical px, RGBA rows) drawn at `ppp` physical px per CSS px: (width,
/// height, opaque RGBA rows). The rectangle is clipped to the screen.
pub fn crop(
    rgba: &[u8],
    size: [usize; 2],
    rect: [f32; 4],
    ppp: f32,
) -> Result<(usize, usize, Vec<u8>), String> {
    let [w, h] = size;
    if rgba.len() != w * h * 4 {
        return Err(format!(
            "screenshot: {} bytes for {w}×{h} pixels",
            rgba.len()
        ));
    }
    let ppp = if ppp.is_finite() && ppp > 0.0 {
        ppp
    } else {
        1.0
    };
    let px = |v: f32, max: usize| ((v * ppp).round().max(0.0) as usize).min(max);
    let (x0, y0) = (px(rect[0], w), px(rect[1], h));
    let (x1, y1) = (px(rect[0] + rect[2], w), px(rect[1] + rect[3], h));
    if x1 <= x0 || y1 <= y0 {
        return Err("screenshot: the region is not on the screen".into());
    }
    let (cw, ch) = (x1 - x0, y1 - y0);
    let mut out = Vec::with_capacity(cw * ch * 4);
    for y in y0..y1 {
        let row = &rgba[(y * w + x0) * 4..(y * w + x1) * 4];
        for p in row.chunks_exact(4) {
            out.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
    }
    Ok((cw, ch, out))
}

/// Images asked for (by a button or by `window.quadlab.export`), taken at
/// the next frame, and the ones done, waiting to be collected by the hook.
#[derive(Debug, Default)]
pub struct Shots {
    next: u64,
    /// (id, name, save as a download), not yet asked of egui.
    pub asked: Vec<(u64, &'static str, bool)>,
    /// Asked of egui, the image not yet arrived.
    pub taking: Vec<(u64, &'static str, bool)>,
    /// (id, PNG data URL or why not), for the hook to take.
    pub done: Vec<(u64, Result<String, String>)>,
}

impl Shots {
    /// Ask for an image; returns its id.
    pub fn ask(&mut self, name: &'static str, download: bool) -> u64 {
        self.next += 1;
        self.asked.push((self.next, name, download));
        self.next
    }

    /// Take the result of `id`, if it is done.
    #[cfg(any(test, target_arch = "wasm32"))]
    pub fn take(&mut self, id: u64) -> Option<Result<String, String>> {
        let i = self.done.iter().position(|(j, _)| *j == id)?;
        Some(self.done.swap_remove(i).1)
    }
}

/// `name` as the `&'static` name of a download, if it is one.
#[cfg(any(test, target_arch = "wasm32"))]
pub fn known(name: &str) -> Option<&'static str> {
    ALL.into_iter().find(|n| *n == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::lab::Diagnosed;
    use quadlab_core::Params;

    #[test]
    fn a_fresh_page_offers_its_model_and_nothing_it_does_not_have() {
        let lab = Lab::default();
        assert_eq!(offered(&lab), vec![PARAMS]);
        let e = text(&lab, FIT).unwrap_err();
        assert!(
            e.contains("'fit.json' is not offered now") && e.contains("params.json"),
            "{e}"
        );
        let e = text(&lab, "secrets.txt").unwrap_err();
        assert!(e.contains("not a download"), "{e}");
        let back = Params::from_json_str(&text(&lab, PARAMS).unwrap(), "params.json").unwrap();
        assert_eq!(back, lab.setup.params);
    }

    #[test]
    fn the_trajectory_reads_back_as_inputs_with_the_commands() {
        let mut lab = Lab::default();
        lab.frame(0.5);
        assert!(offered(&lab).contains(&TRAJECTORY));
        let csv = text(&lab, TRAJECTORY).unwrap();
        let inputs = quadlab_core::io::inputs::read_inputs(&csv, TRAJECTORY, None).unwrap();
        assert!(inputs.t.len() > 200, "{} rows", inputs.t.len());
        let hover = lab.setup.params.hover_speed();
        assert!(inputs
            .w
            .iter()
            .all(|w| w.iter().all(|x| (x / hover - 1.0).abs() < 0.2)));
    }

    #[test]
    fn a_fit_a_diagnosis_and_bands_are_offered_once_the_page_has_them() {
        let mut lab = Lab::default();
        let fit = quadlab_core::identification::fit_csv_json(
            "pwm,thrust\n1100,1\n1200,2\n1300,3.1\n",
            "csv",
            "thrust-pwm",
        )
        .unwrap();
        lab.fit = Some(serde_json::from_str(&fit).unwrap());
        let back: serde_json::Value = serde_json::from_str(&text(&lab, FIT).unwrap()).unwrap();
        assert_eq!(
            back,
            serde_json::from_str::<serde_json::Value>(&fit).unwrap()
        );

        let (name, log) =
            crate::app::diag_job::example_log(&lab.setup.params, quadlab_core::Rig::Gimbal)
                .unwrap();
        let mut run =
            crate::app::diag_job::DiagRun::new(&log, &name, &lab.setup.params, None).unwrap();
        while !run.step() {}
        lab.diagnosis = Some(Diagnosed {
            source: name,
            report: run.report().unwrap().clone(),
            took_ms: None,
            helper: (0, None),
        });
        let d: serde_json::Value = serde_json::from_str(&text(&lab, DIAGNOSIS).unwrap()).unwrap();
        assert_eq!(d["verdict"], "motor_lag");
        let ext = Params::from_json_str(&text(&lab, EXTENDED).unwrap(), "extended.json").unwrap();
        assert!(ext.effects.get_json("motor_lag").is_some());

        lab.frame(0.1);
        assert!(!offered(&lab).contains(&BANDS), "no Monte Carlo has run");
        assert_eq!(
            offered(&lab),
            vec![TRAJECTORY, PARAMS, FIT, DIAGNOSIS, EXTENDED]
        );
    }

    #[test]
    fn images_are_offered_where_the_page_can_take_them() {
        let mut lab = Lab::default();
        lab.view3d = Some([10.0, 10.0, 100.0, 80.0]);
        assert!(
            !offered(&lab).contains(&VIEW),
            "not without a screen to take"
        );
        lab.can_capture = true;
        lab.plots_rect = Some([0.0, 90.0, 100.0, 50.0]);
        assert!(offered(&lab).ends_with(&[PLOT, VIEW]));
        assert!(text(&lab, VIEW).is_err(), "an image is not text");
        assert_eq!(mime(VIEW), "image/png");
        assert_eq!(mime(BANDS), "text/csv");
        assert_eq!(mime(EXTENDED), "application/json");
    }

    #[test]
    fn a_crop_takes_the_region_in_physical_pixels_and_makes_it_opaque() {
        // 4×3 pixels, each pixel's red = its index, alpha 0.
        let rgba: Vec<u8> = (0..12u8).flat_map(|i| [i, 0, 0, 0]).collect();
        let (w, h, px) = crop(&rgba, [4, 3], [0.5, 0.5, 1.0, 1.0], 2.0).unwrap();
        assert_eq!((w, h), (2, 2));
        let reds: Vec<u8> = px.chunks(4).map(|p| p[0]).collect();
        assert_eq!(reds, vec![5, 6, 9, 10]);
        assert!(px.chunks(4).all(|p| p[3] == 255));
        // Clipped to the screen; nothing on screen is an error.
        assert_eq!(
            crop(&rgba, [4, 3], [2.0, 1.0, 50.0, 50.0], 1.0).unwrap().0,
            2
        );
        assert!(crop(&rgba, [4, 3], [9.0, 9.0, 5.0, 5.0], 1.0).is_err());
        assert!(crop(&rgba, [5, 3], [0.0, 0.0, 1.0, 1.0], 1.0).is_err());
    }

    #[test]
    fn shots_are_collected_once_by_their_id() {
        let mut s = Shots::default();
        let a = s.ask(VIEW, false);
        let b = s.ask(PLOT, true);
        assert_ne!(a, b);
        s.done.push((a, Ok("data:image/png;base64,".into())));
        assert!(s.take(b).is_none());
        assert!(s.take(a).unwrap().is_ok());
        assert!(s.take(a).is_none());
        assert_eq!(known("view.png"), Some(VIEW));
        assert_eq!(known("x.png"), None);
    }
}
