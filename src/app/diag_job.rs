//! The diagnosis run in the page, in chunks across frames.

use super::ui::Shared;

/// Run a diagnosis of `csv` against `params_json` to its end.
pub async fn run_to_end(
    _lab: &Shared,
    _ctx: &eframe::egui::Context,
    _csv: String, _params_json: String) -> Result<String, String> {
    Err("diagnose: the diagnosis is not in this build yet (quadlab-core has no diagnosis API yet)".into())
}
