//! The session across reloads: the project (record and choices) kept in the browser's local storage, and the
//! project file download.

use leptos::prelude::*;

use super::{export, Shared};
use crate::view_state::session::Project;

const KEY: &str = "cwi-lab-project";

fn storage() -> Result<web_sys::Storage, String> {
    web_sys::window()
        .and_then(|w| w.local_storage().ok().flatten())
        .ok_or_else(|| "this browser keeps no local storage".to_owned())
}

/// The project kept by the last visit, if any (a copy that does not parse is dropped with a console note).
pub fn load() -> Option<Project> {
    let text = storage().ok()?.get_item(KEY).ok().flatten()?;
    match Project::from_json("the saved session", &text) {
        Ok(p) => Some(p),
        Err(e) => {
            web_sys::console::warn_1(&format!("{e}; starting afresh").into());
            None
        }
    }
}

/// Keeps the project for the next visit. Fails (with the reason) when the browser refuses, e.g. over its quota;
/// then the copy an earlier save kept is removed too, so that a reload never brings back an older session in
/// this one's place.
pub fn save(project: &Project) -> Result<(), String> {
    let text = serde_json::to_string(project).map_err(|e| e.to_string())?;
    let storage = storage()?;
    storage.set_item(KEY, &text).map_err(|_| {
        let removed = storage.remove_item(KEY).is_ok();
        format!(
            "the session ({:.1} MB) does not fit in this browser's local storage: save a project file to keep it \
             ({})",
            text.len() as f64 / 1e6,
            if removed {
                "the copy kept before was removed: a reload starts afresh rather than from an older session"
            } else {
                "the copy kept before could not be removed: a reload may bring back an older session"
            }
        )
    })
}

/// The project to keep: the session's, with the campaign's results.
pub fn project(shared: Shared) -> Project {
    let mut project = shared.session.with_untracked(|s| s.project());
    project.kept.campaign = shared.campaign.kept();
    project
}

/// Offers the project as a file that the Data view's drop zone reads back.
pub fn download(shared: Shared) -> Result<(), String> {
    let project = project(shared);
    let name = project
        .record
        .as_ref()
        .map(|r| format!("{}.cwi-project.json", r.report.file.rsplit_once('.').map_or(r.report.file.as_str(), |p| p.0)))
        .unwrap_or_else(|| "session.cwi-project.json".to_owned());
    let text = serde_json::to_string(&project).map_err(|e| e.to_string())?;
    export::download_text(&name, "application/json", &text)
}

/// Restores a project into the session: starts cleaning its record again if it had been cleaned, runs the
/// Samples, Catenary and Dynamics views' last requests again (each gives its result bit for bit) and shows the
/// campaign's results as they were.
pub fn restore(shared: Shared, project: Project) {
    let kept = project.kept.clone();
    let mut clean = false;
    shared.session.update(|s| clean = s.restore(project));
    if clean {
        super::envelope_view::run_clean(shared);
    }
    if let Some(request) = kept.samples {
        super::samples_view::generate(shared, request);
    }
    if let Some(request) = kept.shape {
        super::catenary_view::find_shape(shared, request);
    }
    if let Some(request) = kept.run {
        super::dynamics_view::simulate(shared, request, |_| {});
    }
    match kept.campaign {
        Some(campaign) => shared.campaign.restore(campaign),
        None => shared.campaign.state.set(Default::default()),
    }
}
