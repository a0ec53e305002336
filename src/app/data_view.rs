//! The Data view: drop or pick a measurement file, import it in a worker, show the report and the record.

use leptos::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::{spawn_local, JsFuture};
use web_sys::File;

use super::drop_zone::DropZone;
use super::zoom::{ChainageZoom, RangeInputs, ZoomCanvas};
use super::{plot, Shared};
use crate::io::{decode_text, ColumnKind, ColumnQuestion, ColumnRef, Gap, ImportSettings, Record, SectionStart};
use crate::jobs::{Job, JobOutput};
use crate::view_state::import_overrides::ImportOverrides;
use crate::view_state::session::Project;

#[component]
pub fn DataView() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let session = shared.session;
    let canvas = NodeRef::<leptos::html::Canvas>::new();
    let zoom = ChainageZoom::new();

    zoom.draw_with(shared.layout, canvas, move |c, w| {
        session.with(|s| s.record.as_ref().map(|record| plot::draw_record(c, record, w)))
    });
    let readout = move || {
        let x = zoom.hover.get()?;
        session.with(|s| {
            s.record.as_ref().and_then(|r| {
                let i = crate::view_state::plot_data::nearest_sample(r.x0_m, r.dx_m, r.cwi_m.len(), x)?;
                Some(format!("x = {:.2} m, CWI = {:.1} mm", r.x_m(i), r.cwi_m[i] * 1e3))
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
            <DropZone
                testid="dropzone"
                input_testid="file-input"
                label="Drop zone for a measurement file (Enter opens the file picker)"
                picker="or choose a file "
                below=Box::new(move || view! {
                    <p class="samples">
                        "or load a bundled sample (synthetic, made like an inspection car's export): "
                        <button data-testid="sample-line_a" on:click=move |_| load_sample(shared, "line_a.csv")>"line_a.csv (4 km, m and mm)"</button>
                        " "
                        <button data-testid="sample-line_b" on:click=move |_| load_sample(shared, "line_b.tsv")>"line_b.tsv (3 km, km and m, tabs)"</button>
                    </p>
                }.into_any())
            >
                <p>"Drop a contact-wire height file here (CSV, TSV or text: chainage and height columns), or a CWI Lab project file"</p>
                <p class="hint">"The browser takes records of up to 8 388 608 samples (419 km at 0.05 m) and files of up to 402 MB; records over a million samples are cleaned section by section. The CLI takes longer ones."</p>
            </DropZone>
            {move || session.with(|s| s.loading.clone()).map(|f| view! {
                <p class="status" data-testid="import-status">{format!("Reading {f} in a worker…")}</p>
            })}
            {move || session.with(|s| s.error.clone()).map(|e| view! {
                <p class="error" role="alert" data-testid="import-error">{e}</p>
            })}
            {move || session.with(|s| s.question.clone()).map(|q| view! { <ColumnPicker question=q /> })}
            {move || session.with(|s| s.record.as_ref().map(report_view))}
            {move || session.with(|s| s.survey.as_ref().map(survey_view))}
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

/// Overlaps named in a sentence (the rest are counted).
const LISTED: usize = 8;

/// What the import survey found, as `cwi inspect` says it: spikes (the largest few with their places) and
/// overlaps, before any cleaning.
fn survey_view(survey: &crate::signal::survey::Survey) -> impl IntoView {
    let mut spikes: Vec<_> = survey.spikes.iter().collect();
    spikes.sort_by(|a, b| b.jump_m.abs().total_cmp(&a.jump_m.abs()));
    let largest = spikes
        .iter()
        .take(3)
        .map(|s| format!("{:+.1} mm at {:.2} m", s.jump_m * 1e3, s.chainage_m))
        .collect::<Vec<_>>()
        .join(", ");
    let overlaps: Vec<String> = survey.overlaps.iter().map(|o| format!("{:.1}-{:.1} m", o.start_m, o.end_m)).collect();
    let overlaps = crate::view_state::listing::first_of(&overlaps, LISTED);
    let text = format!(
        "Import survey (as cwi inspect, before any cleaning): {} spike(s){}; {} overlap(s){}. Cleaning removes the spikes and cuts the overlaps out.",
        survey.spikes.len(),
        if largest.is_empty() { String::new() } else { format!(", the largest {largest}") },
        survey.overlaps.len(),
        if overlaps.is_empty() { String::new() } else { format!(" at {overlaps}") },
    );
    view! { <p data-testid="report-survey">{text}</p> }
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
    let mut rows = rows;
    let column = |c: usize| {
        let name = r.detected.header.as_ref().and_then(|h| h.get(c)).map_or(String::new(), |n| format!(" '{n}'"));
        format!("{}{name}", c + 1)
    };
    rows.push(("Chainage column", column(r.detected.chainage_column)));
    rows.push(("Height column", column(r.detected.height_column)));
    if !r.gaps.is_empty() {
        let unmeasured: Vec<&Gap> = r.gaps.iter().filter(|g| g.unmeasured).collect();
        let length: f64 = unmeasured.iter().map(|g| g.to_m - g.from_m).sum();
        let filled = r.gaps.len() - unmeasured.len();
        let mut parts = Vec::new();
        if filled > 0 {
            parts.push(format!(
                "{filled} filled and read as measured (each up to {} m, amber on the plot)",
                r.max_gap_m
            ));
        }
        if !unmeasured.is_empty() {
            parts.push(format!(
                "{} not measured ({length:.1} m in all, each over {} m: filled but left out of the envelope and the \
                 diagnosis, grey on the plot)",
                unmeasured.len(),
                r.max_gap_m
            ));
        }
        let text = parts.join("; ");
        rows.push(("Gaps", text));
    }
    if r.sections.len() > 1 {
        rows.push((
            "Sections",
            format!("{} (the chainage restarts or breaks off); section {} imported", r.sections.len(), r.section + 1),
        ));
    }
    let metadata: Vec<(String, String)> = r
        .detected
        .preamble
        .iter()
        .map(|m| {
            (
                m.kind.clone().unwrap_or_else(|| if m.key.is_empty() { "note".to_owned() } else { m.key.clone() }),
                m.value.clone(),
            )
        })
        .collect();
    let channels: Vec<(String, String, String)> = record
        .channels
        .iter()
        .map(|c| {
            let (scale, unit) = match c.unit.as_str() {
                "m" => (1e3, "mm"),
                "m/s" => (3.6, "km/h"),
                _ => (1.0, ""),
            };
            let values = match (c.role.is_mark(), c.range()) {
                (true, _) => format!("{} marks", c.present()),
                (false, Some((lo, hi))) => {
                    format!(
                        "{:.1} to {:.1} {unit} ({} of {} samples)",
                        lo * scale,
                        hi * scale,
                        c.present(),
                        c.values.len()
                    )
                }
                (false, None) => "no values".to_owned(),
            };
            (c.name.clone(), c.role.describe().to_owned(), values)
        })
        .collect();
    let sections = (r.sections.len() > 1).then(|| r.sections.clone());
    let columns = r.detected.columns.clone();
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
                {metadata
                    .into_iter()
                    .map(|(k, v)| view! { <tr data-testid="report-metadata"><th>{k}</th><td>{v}</td></tr> })
                    .collect_view()}
            </table>
            {(!channels.is_empty()).then(|| view! {
                <table class="channels" data-testid="report-channels">
                    <tr><th>"side channel"</th><th>"holds"</th><th>"values"</th></tr>
                    {channels.into_iter().map(|(n, role, v)| view! { <tr><td>{n}</td><td>{role}</td><td>{v}</td></tr> }).collect_view()}
                </table>
            })}
            {sections.map(|sections| view! {
                <table class="sections" data-testid="report-section-table">
                    <tr><th>"section"</th><th>"begins"</th><th>"lines"</th><th>"chainage (m)"</th><th>"rows"</th></tr>
                    {sections.into_iter().enumerate().map(|(k, s)| view! {
                        <tr><td>{k + 1}</td><td>{match s.begins {
                            SectionStart::FileStart => "the file's start".to_owned(),
                            SectionStart::Restart => "the chainage restarts".to_owned(),
                            SectionStart::AfterGap { gap_m } => format!("after {gap_m:.1} m not measured"),
                        }}</td><td>{format!("{}-{}", s.first_line, s.last_line)}</td><td>{format!("{:.2} to {:.2}", s.from_m, s.to_m)}</td><td>{s.rows}</td></tr>
                    }).collect_view()}
                </table>
            })}
            {(!columns.is_empty()).then(|| view! {
                <details data-testid="report-columns">
                    <summary>{format!("Columns of the file ({})", columns.len())}</summary>
                    <table>
                        <tr><th>"#"</th><th>"name"</th><th>"its name says"</th><th>"used as"</th></tr>
                        {columns.into_iter().map(|c| view! {
                            <tr><td>{c.column}</td><td>{c.name}</td><td>{c.role.describe()}</td><td>{c.used_as}</td></tr>
                        }).collect_view()}
                    </table>
                </details>
            })}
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
pub(super) fn load(shared: Shared, file: File) {
    let name = file.name();
    let max = crate::limits::MAX_BROWSER_FILE_BYTES;
    if file.size() > max {
        let message = format!(
            "{name}: {:.1} MB, more than the {:.1} MB a file may have here (48 bytes a row for the browser's \
             {} samples); nothing was read: split the file, or clean it with the CLI",
            file.size() / 1e6,
            max / 1e6,
            crate::limits::MAX_BROWSER_SAMPLES
        );
        return shared.session.update(|s| {
            s.begin_load(&name);
            s.finish_load(Err(message));
        });
    }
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
        shared.forms.import_overrides.set(ImportOverrides::default());
        import(shared, name, text, ImportSettings::default());
    });
}

/// Imports `text` in a worker with `settings`; the session keeps its record until the import succeeds. An
/// import that cannot tell the height column asks (the column picker), and keeps the record too.
fn import(shared: Shared, name: String, text: String, settings: ImportSettings) {
    shared.session.update(|s| s.import_settings = settings.clone());
    let job = Job::Import { file: name, text, settings };
    let session = shared.session;
    let pick = |o| match o {
        JobOutput::Import { record, survey } => Ok(Ok((*record, survey))),
        JobOutput::ImportQuestion { question } => Ok(Err(question)),
        other => Err(other),
    };
    super::run_job(shared, job, "an import", pick, move |r| {
        session.update(|s| match r {
            Ok(Ok((record, survey))) => {
                s.finish_load(Ok(record));
                s.survey = Some(survey);
            }
            Ok(Err(question)) => s.ask(question),
            Err(message) => s.finish_load(Err(message)),
        })
    });
}

/// The import's question: which column is the contact-wire height? Each candidate with its name, unit, range
/// and a sparkline of its first rows; a button reads the file again with that column.
#[component]
pub(super) fn ColumnPicker(question: ColumnQuestion) -> impl IntoView {
    let shared = expect_context::<Shared>();
    let pick = move |column: usize| {
        let Some((name, text)) = shared.session.with_untracked(|s| s.source.clone()) else { return };
        shared.forms.import_overrides.update(|o| o.height_column = column.to_string());
        let settings = ImportSettings {
            height_column: Some(ColumnRef::Index(column - 1)),
            ..shared.session.with_untracked(|s| s.import_settings.clone())
        };
        shared.session.update(|s| s.begin_load(&name));
        import(shared, name, text, settings);
    };
    let rows = question
        .candidates
        .iter()
        .map(|c| {
            let column = c.column;
            let unit = c.unit.clone().unwrap_or_default();
            let range = if c.values == 0 { "no values".to_owned() } else { format!("{} to {} {unit}", c.min, c.max) };
            view! {
                <tr data-testid=format!("candidate-{column}")>
                    <td>{column}</td>
                    <td>{c.name.clone()}</td>
                    <td>{unit.clone()}</td>
                    <td>{range}</td>
                    <td>{sparkline(&c.sparkline)}</td>
                    <td><button data-testid=format!("pick-column-{column}") on:click=move |_| pick(column)>"Use as the height"</button></td>
                </tr>
            }
        })
        .collect_view();
    view! {
        <div class="question" role="alert" data-testid="column-question">
            <p>{format!("{}: which column is the contact-wire height? {}. The import stops rather than guess; pick one:", question.file, question.reason)}</p>
            <table>
                <tr><th>"column"</th><th>"name"</th><th>"unit"</th><th>"range (first rows)"</th><th>"first rows"</th><th></th></tr>
                {rows}
            </table>
        </div>
    }
}

/// A small inline plot of `values` (an SVG polyline scaled to its own range).
fn sparkline(values: &[f64]) -> impl IntoView {
    let (w, h) = (160.0, 28.0);
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let span = if hi > lo { hi - lo } else { 1.0 };
    let last = values.len().saturating_sub(1).max(1) as f64;
    let points: String = values
        .iter()
        .enumerate()
        .map(|(i, v)| format!("{:.1},{:.1} ", i as f64 / last * w, h - 2.0 - (v - lo) / span * (h - 4.0)))
        .collect();
    view! {
        <svg width=w height=h viewBox=format!("0 0 {w} {h}") role="img" aria-label="sparkline">
            <polyline points=points fill="none" stroke="#1f5fa8" stroke-width="1.2" />
        </svg>
    }
}

/// "Override what was detected": every guess of the importer, and every import setting `cwi import` takes, as a
/// control; the same file is read again. The fields are the session's forms (kept across views and reloads,
/// back to "auto" when another file is read).
#[component]
fn Overrides() -> impl IntoView {
    let shared = expect_context::<Shared>();
    let overrides = shared.forms.import_overrides;
    let (error, set_error) = signal(None::<String>);
    let reread = move |_| match (
        overrides.with_untracked(|o| o.settings()),
        shared.session.with_untracked(|s| s.source.clone()),
    ) {
        (Ok(settings), Some((name, text))) => {
            set_error.set(None);
            shared.session.update(|s| s.begin_load(&name));
            import(shared, name, text, settings);
        }
        (Err(e), _) => set_error.set(Some(e.to_string())),
        (_, None) => {}
    };
    let text = move |id: &'static str,
                     size: u32,
                     placeholder: &'static str,
                     field: fn(&mut ImportOverrides) -> &mut String| {
        view! {
            <input type="text" size=size placeholder=placeholder data-testid=format!("override-{id}")
                prop:value=move || field(&mut overrides.get()).clone()
                on:change=move |ev| overrides.update(|o| *field(o) = event_target_value(&ev)) />
        }
    };
    let choice = move |id: &'static str,
                       field: fn(&mut ImportOverrides) -> &mut String,
                       options: &'static [(&'static str, &'static str)]| {
        view! {
            <select data-testid=format!("override-{id}")
                prop:value=move || field(&mut overrides.get()).clone()
                on:change=move |ev| overrides.update(|o| *field(o) = event_target_value(&ev))>
                {options.iter().map(|&(v, label)| view! { <option value=v>{label}</option> }).collect_view()}
            </select>
        }
    };
    view! {
        <details class="overrides" data-testid="import-overrides">
            <summary>"Override what was detected"</summary>
            <div class="controls">
                <label title="a column number (1, 2, ...) or a header name">"chainage column " {text("chainage-column", 12, "auto: number or name", |o| &mut o.chainage_column)}</label>
                <label title="a column number (1, 2, ...) or a header name">"height column " {text("height-column", 12, "auto: number or name", |o| &mut o.height_column)}</label>
                <label title="when the chainage restarts or breaks off: which section to import">"section " {text("section", 3, "longest", |o| &mut o.section)}</label>
                <label>"chainage in " {choice("chainage-unit", |o| &mut o.chainage_unit, &[("", "auto"), ("m", "m"), ("km", "km"), ("mm", "mm")])}</label>
                <label>"heights in " {choice("height-unit", |o| &mut o.height_unit, &[("", "auto"), ("mm", "mm"), ("m", "m")])}</label>
                <label>"column holds " {choice("kind", |o| &mut o.kind, &[("", "auto"), ("height", "heights"), ("irregularity", "irregularity")])}</label>
                <label>"decimal comma " {choice("decimal-comma", |o| &mut o.decimal_comma, &[("", "auto"), ("yes", "yes"), ("no", "no")])}</label>
                <label>"header line " {choice("header", |o| &mut o.header, &[("", "auto"), ("yes", "yes"), ("no", "no")])}</label>
                <label>"nominal height (mm) " {text("nominal", 7, "median", |o| &mut o.nominal_mm)}</label>
                <label title="the grid the record is put on; auto: the file's median chainage step">"sampling (m) " {text("dx", 10, "median step", |o| &mut o.dx_m)}</label>
                <label title="a gap this long or shorter is filled by linear interpolation and read as measured (a dropper interval is 5-10 m: 2 m cannot hide a dropper point)">"gaps read as measured up to (m) " {text("max-gap", 5, "2", |o| &mut o.max_gap_m)}</label>
                <label title="a longer gap up to this length is filled too but marked not measured, and left out of the envelope and the diagnosis; a longer one splits the file into sections">"filled as not measured up to (m) " {text("max-unmeasured", 5, "200", |o| &mut o.max_unmeasured_m)}</label>
                <button data-testid="override-reread" on:click=reread>"Read the file again"</button>
            </div>
            {move || error.get().map(|e| view! { <p class="error" role="alert" data-testid="override-error">{e}</p> })}
        </details>
    }
}
