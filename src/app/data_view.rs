//! The Data view: drop or pick a measurement file, import it in a worker, show the report and the record.

use leptos::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::{spawn_local, JsFuture};
use web_sys::{DragEvent, File, HtmlInputElement};

use super::zoom::{ChainageZoom, RangeInputs, ZoomCanvas};
use super::{plot, Shared};
use crate::io::{decode_text, ColumnKind, ImportSettings, LengthUnit, NominalHeight, Record};
use crate::jobs::{Job, JobOutput};
use crate::session::Project;

#[component]
pub fn DataView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let (hover, set_hover) = signal(false);
    let canvas = NodeRef::<leptos::html::Canvas>::new();
    let zoom = ChainageZoom::new();

    let on_drop = move |ev: DragEvent| {
        ev.prevent_default();
        set_hover.set(false);
        if let Some(file) = ev.data_transfer().and_then(|dt| dt.files()).and_then(|f| f.get(0)) {
            load(shared, file);
        }
    };
    let on_pick = move |ev: leptos::ev::Event| {
        let input: HtmlInputElement = ev.target().expect("change has a target").unchecked_into();
        if let Some(file) = input.files().and_then(|f| f.get(0)) {
            load(shared, file);
        }
        input.set_value("");
    };

    zoom.draw_with(shared.layout, canvas, move |c, w| {
        session.with(|s| s.record.as_ref().map(|record| plot::draw_record(c, record, w)))
    });
    let readout = move || {
        let x = zoom.hover.get()?;
        session.with(|s| {
            s.record.as_ref().map(|r| {
                let i = (((x - r.x0_m) / r.dx_m).round().max(0.0) as usize).min(r.cwi_m.len() - 1);
                format!("x = {:.2} m, CWI = {:.1} mm", r.x_m(i), r.cwi_m[i] * 1e3)
            })
        })
    };
    let local = move |_| {
        // 70 m a tenth of the way in, like the paper's Fig. 3 b.
        if let Some(a) = session.with_untracked(|s| s.record.as_ref().map(|r| r.x0_m + 0.1 * r.length_m())) {
            zoom.set(Some((a, a + 70.0)));
        }
    };

    view! {
        <section class="view" data-testid="view-data">
            <h2>"Data"</h2>
            <div
                class="dropzone"
                class:hover=hover
                data-testid="dropzone"
                on:dragover=move |ev: DragEvent| {
                    ev.prevent_default();
                    set_hover.set(true);
                }
                on:dragleave=move |_| set_hover.set(false)
                on:drop=on_drop
            >
                <p>"Drop a contact-wire height file here (CSV, TSV or text: chainage and height columns), or a CWI Lab project file"</p>
                <label class="picker">
                    "or choose a file "
                    <input type="file" accept=".csv,.tsv,.txt,.dat,text/plain" data-testid="file-input" on:change=on_pick />
                </label>
                <p class="samples">
                    "or load a bundled sample (synthetic, made like an inspection car's export): "
                    <button data-testid="sample-line_a" on:click=move |_| load_sample(shared, "line_a.csv")>"line_a.csv (4 km, m and mm)"</button>
                    " "
                    <button data-testid="sample-line_b" on:click=move |_| load_sample(shared, "line_b.tsv")>"line_b.tsv (3 km, km and m, tabs)"</button>
                </p>
            </div>
            {move || session.with(|s| s.loading.clone()).map(|f| view! {
                <p class="status" data-testid="import-status">{format!("Reading {f} in a worker…")}</p>
            })}
            {move || session.with(|s| s.error.clone()).map(|e| view! {
                <p class="error" role="alert" data-testid="import-error">{e}</p>
            })}
            {move || session.with(|s| s.record.as_ref().map(report_view))}
            <Show when=move || session.with(|s| s.source.is_some())>
                <Overrides />
            </Show>
            <div class="controls" class:hidden=move || session.with(|s| s.record.is_none())>
                <RangeInputs zoom=zoom testid="data" />
                <button data-testid="data-local" on:click=local>"Local view (70 m)"</button>
                <button data-testid="data-whole" on:click=move |_| zoom.set(None)>"Whole record"</button>
                <button data-testid="data-png" on:click=move |_| super::export::save_plot(canvas, "record.png")>"Plot as PNG"</button>
                <span class="readout" data-testid="data-readout">{move || readout().unwrap_or_default()}</span>
            </div>
            <ZoomCanvas
                zoom=zoom
                canvas=canvas
                testid="record-plot"
                width=1100
                height=340
                hidden=Signal::derive(move || session.with(|s| s.record.is_none()))
            />
        </section>
    }
}

fn report_view(record: &Record) -> impl IntoView {
    let r = &record.report;
    let rows = vec![
        ("File", r.file.clone()),
        ("Rows read", r.rows.to_string()),
        ("Samples", r.samples.to_string()),
        ("Spacing", format!("{} m", r.dx_m)),
        ("Length", format!("{:.2} m", r.length_m)),
        ("First chainage", format!("{:.3} m", r.first_chainage_m)),
        ("Nominal height removed", format!("{:.1} mm", record.nominal_height_m * 1e3)),
        (
            "Units",
            format!(
                "chainage {}, height {} ({})",
                r.chainage_unit.symbol(),
                r.height_unit.symbol(),
                match r.height_kind {
                    ColumnKind::Height => "absolute height",
                    ColumnKind::Irregularity => "irregularity",
                }
            ),
        ),
    ];
    let notes = r.detected.notes.clone();
    let warnings = r.warnings.clone();
    view! {
        <div class="report" data-testid="import-report">
            <table>
                {rows
                    .into_iter()
                    .map(|(k, v)| {
                        let id = format!("report-{}", k.to_lowercase().replace(' ', "-"));
                        view! { <tr><th>{k}</th><td data-testid=id>{v}</td></tr> }
                    })
                    .collect_view()}
            </table>
            <details>
                <summary>"How the file was read"</summary>
                <ul>{notes.into_iter().map(|n| view! { <li>{n}</li> }).collect_view()}</ul>
            </details>
            <ul class="warnings" data-testid="import-warnings">
                {warnings.into_iter().map(|w| view! { <li>{w}</li> }).collect_view()}
            </ul>
        </div>
    }
}

/// Reads the file's bytes, checks they are text, and imports them in a worker. The session keeps the
/// previous record until the import succeeds.
fn load(shared: Shared, file: File) {
    let name = file.name();
    let what = name.clone();
    let bytes = async move {
        JsFuture::from(file.array_buffer())
            .await
            .map_err(|e| format!("{what}: the browser could not read the file: {e:?}"))
    };
    read_and_import(shared, name, bytes);
}

/// Loads a sample record bundled with the dashboard (`assets/samples/`), as if it had been dropped.
fn load_sample(shared: Shared, name: &'static str) {
    let bytes = async move {
        let fail = |e: wasm_bindgen::JsValue| format!("{name}: the bundled sample could not be fetched: {e:?}");
        let window = web_sys::window().ok_or_else(|| format!("{name}: no window to fetch the sample from"))?;
        let response: web_sys::Response =
            JsFuture::from(window.fetch_with_str(&format!("samples/{name}"))).await.map_err(fail)?.unchecked_into();
        if !response.ok() {
            return Err(format!("{name}: the bundled sample could not be fetched (HTTP {})", response.status()));
        }
        JsFuture::from(response.array_buffer().map_err(fail)?).await.map_err(fail)
    };
    read_and_import(shared, name.to_owned(), bytes);
}

/// Imports the text of `name` once `bytes` (an `ArrayBuffer`) arrive; a project file restores the session.
fn read_and_import(
    shared: Shared,
    name: String,
    bytes: impl std::future::Future<Output = Result<wasm_bindgen::JsValue, String>> + 'static,
) {
    shared.session.update(|s| s.begin_load(&name));
    spawn_local(async move {
        let text = match bytes.await {
            Ok(buffer) => decode_text(&name, &js_sys::Uint8Array::new(&buffer).to_vec()).map_err(|e| e.to_string()),
            Err(message) => Err(message),
        };
        let text = match text {
            Ok(text) => text,
            Err(message) => return shared.session.update(|s| s.finish_load(Err(message))),
        };
        if Project::is_project(&text) {
            return match Project::from_json(&name, &text) {
                Ok(project) => super::persist::restore(shared, project),
                Err(message) => shared.session.update(|s| s.finish_load(Err(message))),
            };
        }
        shared.session.update(|s| s.source = Some((name.clone(), text.clone())));
        import(shared, name, text, ImportSettings::default());
    });
}

/// Imports `text` in a worker with `settings`; the session keeps its record until the import succeeds.
fn import(shared: Shared, name: String, text: String, settings: ImportSettings) {
    let job = Job::Import { file: name, text, settings };
    let session = shared.session;
    let pick = |o| match o {
        JobOutput::Import { record } => Ok(*record),
        other => Err(other),
    };
    super::run_job(shared, job, "an import", pick, move |r| session.update(|s| s.finish_load(r)));
}

/// "Override what was detected": every guess of the importer as a control; the same file is read again.
#[component]
fn Overrides() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let (error, set_error) = signal(None::<String>);
    let (chain_col, set_chain_col) = signal(String::new());
    let (height_col, set_height_col) = signal(String::new());
    let (chain_unit, set_chain_unit) = signal(String::new());
    let (height_unit, set_height_unit) = signal(String::new());
    let (kind, set_kind) = signal(String::new());
    let (comma, set_comma) = signal(String::new());
    let (header, set_header) = signal(String::new());
    let (nominal, set_nominal) = signal(String::new());
    let reread = move |_| {
        let settings = (|| -> Result<ImportSettings, String> {
            let column = |what: &str, t: String| -> Result<Option<usize>, String> {
                match t.trim() {
                    "" => Ok(None),
                    v => v
                        .parse::<usize>()
                        .ok()
                        .filter(|&c| c >= 1)
                        .map(|c| Some(c - 1))
                        .ok_or(format!("{what}: '{v}' is not a column number (1, 2, ...)")),
                }
            };
            let unit = |t: String| match t.as_str() {
                "mm" => Some(LengthUnit::Mm),
                "m" => Some(LengthUnit::M),
                "km" => Some(LengthUnit::Km),
                _ => None,
            };
            let yes_no = |t: String| match t.as_str() {
                "yes" => Some(true),
                "no" => Some(false),
                _ => None,
            };
            let nominal_height = match nominal.get_untracked().trim() {
                "" => NominalHeight::Median,
                v => NominalHeight::Given(
                    v.parse::<f64>().map_err(|_| format!("nominal height: '{v}' is not a number of mm"))? * 1e-3,
                ),
            };
            Ok(ImportSettings {
                chainage_column: column("chainage column", chain_col.get_untracked())?,
                height_column: column("height column", height_col.get_untracked())?,
                chainage_unit: unit(chain_unit.get_untracked()),
                height_unit: unit(height_unit.get_untracked()),
                height_kind: match kind.get_untracked().as_str() {
                    "height" => Some(ColumnKind::Height),
                    "irregularity" => Some(ColumnKind::Irregularity),
                    _ => None,
                },
                decimal_comma: yes_no(comma.get_untracked()),
                has_header: yes_no(header.get_untracked()),
                nominal_height,
                ..ImportSettings::default()
            })
        })();
        match (settings, shared.session.with_untracked(|s| s.source.clone())) {
            (Ok(settings), Some((name, text))) => {
                set_error.set(None);
                shared.session.update(|s| s.begin_load(&name));
                import(shared, name, text, settings);
            }
            (Err(e), _) => set_error.set(Some(e)),
            (_, None) => {}
        }
    };
    let choice = move |id: &'static str, set: WriteSignal<String>, options: &'static [(&'static str, &'static str)]| {
        view! {
            <select data-testid=format!("override-{id}") on:change=move |ev| set.set(event_target_value(&ev))>
                {options.iter().map(|&(v, label)| view! { <option value=v>{label}</option> }).collect_view()}
            </select>
        }
    };
    view! {
        <details class="overrides" data-testid="import-overrides">
            <summary>"Override what was detected"</summary>
            <div class="controls">
                <label>"chainage column " <input type="text" size="3" placeholder="auto" data-testid="override-chainage-column" on:change=move |ev| set_chain_col.set(event_target_value(&ev)) /></label>
                <label>"height column " <input type="text" size="3" placeholder="auto" data-testid="override-height-column" on:change=move |ev| set_height_col.set(event_target_value(&ev)) /></label>
                <label>"chainage in " {choice("chainage-unit", set_chain_unit, &[("", "auto"), ("m", "m"), ("km", "km"), ("mm", "mm")])}</label>
                <label>"heights in " {choice("height-unit", set_height_unit, &[("", "auto"), ("mm", "mm"), ("m", "m")])}</label>
                <label>"column holds " {choice("kind", set_kind, &[("", "auto"), ("height", "heights"), ("irregularity", "irregularity")])}</label>
                <label>"decimal comma " {choice("decimal-comma", set_comma, &[("", "auto"), ("yes", "yes"), ("no", "no")])}</label>
                <label>"header line " {choice("header", set_header, &[("", "auto"), ("yes", "yes"), ("no", "no")])}</label>
                <label>"nominal height (mm) " <input type="text" size="7" placeholder="median" data-testid="override-nominal" on:change=move |ev| set_nominal.set(event_target_value(&ev)) /></label>
                <button data-testid="override-reread" on:click=reread>"Read the file again"</button>
            </div>
            {move || error.get().map(|e| view! { <p class="error" role="alert" data-testid="override-error">{e}</p> })}
        </details>
    }
}
