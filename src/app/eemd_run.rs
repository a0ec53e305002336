//! Cleaning the session's record on every worker: the EEMD trials go out in fixed blocks (one job each, the
//! signal beside the request as a typed array), the block sums come back in any order and are added in block
//! order, so the IMFs are the CLI's bit for bit for any number of workers. The EEMD view and the Envelope view
//! (and a restored project) start runs here; at most one is in flight, and a newer run or a cancel makes the
//! older one's replies stale.

use std::cell::RefCell;
use std::rc::Rc;

use leptos::prelude::*;

use super::tracked::TrackedRun;
use super::{next_task, Shared};
use crate::jobs::ensemble::EnsembleAssembly;
use crate::jobs::JobOutput;
use crate::signal::clean::{from_decomposition, from_sections, prepare, section_plan, CleanSettings};
use crate::signal::sections::{noise_amplitude, Section, SectionClean, SectionSettings};
use crate::view_state::session::analyse;

/// How far a run has come: trials (or, for a long record, sections) done of all, and the page clock (ms) at its
/// start and at the last block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
    pub started_ms: f64,
    pub now_ms: f64,
    /// What is counted: "trials" or "sections".
    pub unit: &'static str,
}

impl Progress {
    /// "k of n trials in t s, about s s left".
    pub fn describe(&self) -> String {
        let elapsed = (self.now_ms - self.started_ms) / 1e3;
        let eta = if self.done > 0 && self.done < self.total {
            format!(", about {:.0} s left", elapsed * (self.total - self.done) as f64 / self.done as f64)
        } else {
            String::new()
        };
        format!("{} of {} {} in {elapsed:.1} s{eta}", self.done, self.total, self.unit)
    }
}

/// The cleaning after the decomposition (`clean`), then the CUE's spectra and first fit, then the session
/// update with its redraw, each in a task of its own; a run superseded meanwhile (`current` false) is dropped.
fn finish(
    session: RwSignal<crate::view_state::session::Session>,
    current: impl Fn() -> bool + 'static,
    record: Rc<crate::io::Record>,
    clean: impl FnOnce(&crate::io::Record) -> Result<crate::signal::clean::Cleaned, String> + 'static,
) {
    next_task(move || {
        let cleaned = clean(&record);
        next_task(move || {
            let analysed = cleaned.and_then(|c| analyse(c, record.dx_m));
            next_task(move || {
                if current() {
                    session.update(|s| s.finish_analysed(analysed));
                }
            });
        });
    });
}

/// The shortest time between two progress updates, ms.
const PROGRESS_INTERVAL_MS: f64 = 100.0;

fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now())
}

#[derive(Clone, Copy)]
pub struct EemdRuns {
    /// The latest run's progress (kept after it ends, cleared by a cancel or a failure).
    pub progress: RwSignal<Option<Progress>>,
    run: TrackedRun,
}

impl EemdRuns {
    pub fn new() -> Self {
        EemdRuns { progress: RwSignal::new(None), run: TrackedRun::new() }
    }

    /// Whether a run is in flight (tracked).
    pub fn running(&self) -> bool {
        self.progress.get().is_some_and(|p| p.done < p.total)
    }

    /// Cleans the session's record with `settings` on every worker; the session takes the result (or the
    /// error) when the last block is in. The result is taken in four short tasks: progress, the cleaning that
    /// follows the decomposition, the CUE's spectra and first fit, the session update with its redraw.
    pub fn start(&self, shared: Shared, mut settings: CleanSettings) {
        let session = shared.session;
        let Some(record) = session.with_untracked(|s| s.record.clone()) else {
            return session.update(|s| s.finish_clean(Err("no record to clean".into())));
        };
        if record.cwi_m.len() > crate::limits::MAX_BROWSER_DECOMPOSED {
            settings.sections.get_or_insert_with(SectionSettings::default);
        }
        let (signal, spikes) = prepare(&record, &settings);
        if let Some(plan) = section_plan(signal.len(), record.dx_m, &settings) {
            return self.start_sections(shared, record, settings, signal, spikes, plan);
        }
        let assembly = Rc::new(RefCell::new(EnsembleAssembly::new(&settings.eemd, signal.len())));
        let runs = *self;
        let current = self.run.begin();
        let started = now_ms();
        self.progress.set(Some(Progress {
            done: 0,
            total: settings.eemd.trials,
            started_ms: started,
            now_ms: started,
            unit: "trials",
        }));
        session.update(|s| s.begin_clean_with(settings.clone()));
        let blocks: Vec<usize> = assembly.borrow().blocks().collect();
        let numbers = js_sys::Float64Array::from(signal.as_slice());
        let record = Rc::new(record);
        let spikes = Rc::new(spikes);
        let ids = shared.pool.with_value(|pool| {
            let Ok(pool) = pool else {
                runs.fail(shared, "no workers to run EEMD on".into());
                return Vec::new();
            };
            let mut ids = Vec::with_capacity(blocks.len());
            for block in blocks {
                let (assembly, record, spikes, settings) =
                    (assembly.clone(), record.clone(), spikes.clone(), settings.clone());
                let eemd = settings.eemd;
                let encode = move |id| crate::jobs::eemd_block_request(id, &eemd, block);
                ids.push(pool.run_encoded(encode, Some(numbers.clone()), move |result| {
                    if !current() {
                        return;
                    }
                    let added = result.and_then(|output| match output {
                        JobOutput::EemdBlock { block, sum } => assembly.borrow_mut().add(block, sum),
                        other => Err(format!("the worker answered an EEMD block with {}", other.kind())),
                    });
                    if let Err(e) = added {
                        return runs.fail(shared, e);
                    }
                    // The bar and its ETA move at most ten times a second (each move is a frame to lay out
                    // and paint on a main thread that shares the cores with the workers), and at the end.
                    let (done, total) = assembly.borrow().progress();
                    let now = now_ms();
                    let shown = runs.progress.with_untracked(|p| p.map_or(0.0, |p| p.now_ms));
                    if done == total || now - shown >= PROGRESS_INTERVAL_MS {
                        runs.progress.update(|p| {
                            if let Some(p) = p {
                                (p.done, p.total, p.now_ms) = (done, total, now);
                            }
                        });
                    }
                    let Some(decomposition) = assembly.borrow_mut().finish() else { return };
                    let spikes = Rc::unwrap_or_clone(spikes);
                    finish(session, current, record, move |record| {
                        from_decomposition(record, spikes, decomposition, &settings).map_err(|e| e.to_string())
                    });
                }));
            }
            ids
        });
        self.run.set_jobs(ids);
    }

    /// A record over [`crate::limits::MAX_BROWSER_DECOMPOSED`] samples: one job per section, its stretch beside
    /// the request; the sections' cores come back in any order and are joined in section order (the CLI's
    /// `cwi envelope --section-samples 262144`, bit for bit). A worker holds one section's decomposition, the
    /// page the cores and the first section's IMFs (for the EEMD view).
    fn start_sections(
        &self,
        shared: Shared,
        record: crate::io::Record,
        settings: CleanSettings,
        signal: Vec<f64>,
        spikes: Vec<usize>,
        plan: Vec<Section>,
    ) {
        let session = shared.session;
        let runs = *self;
        let current = self.run.begin();
        let started = now_ms();
        let total = plan.len();
        self.progress.set(Some(Progress { done: 0, total, started_ms: started, now_ms: started, unit: "sections" }));
        session.update(|s| s.begin_clean_with(settings.clone()));
        let amplitude = noise_amplitude(&signal, &settings);
        let parts: Rc<RefCell<Vec<SectionClean>>> = Rc::new(RefCell::new(Vec::with_capacity(total)));
        let record = Rc::new(record);
        let spikes = Rc::new(RefCell::new(Some(spikes)));
        let ids = shared.pool.with_value(|pool| {
            let Ok(pool) = pool else {
                runs.fail(shared, "no workers to clean the record on".into());
                return Vec::new();
            };
            let mut ids = Vec::with_capacity(total);
            for section in plan {
                let (parts, record, spikes, settings) =
                    (parts.clone(), record.clone(), spikes.clone(), settings.clone());
                let stretch = js_sys::Float64Array::from(&signal[section.decomposed.0..section.decomposed.1]);
                let keep = section.index == 0;
                let dx_m = record.dx_m;
                let request = settings.clone();
                let encode =
                    move |id| crate::jobs::clean_section_request(id, &section, amplitude, dx_m, &request, keep);
                ids.push(pool.run_encoded(encode, Some(stretch), move |result| {
                    if !current() {
                        return;
                    }
                    let part = result.and_then(|output| match output {
                        JobOutput::CleanSection { part } => Ok(*part),
                        other => Err(format!("the worker answered a section with {}", other.kind())),
                    });
                    match part {
                        Ok(part) => parts.borrow_mut().push(part),
                        Err(e) => return runs.fail(shared, e),
                    }
                    let done = parts.borrow().len();
                    runs.progress.update(|p| {
                        if let Some(p) = p {
                            (p.done, p.now_ms) = (done, now_ms());
                        }
                    });
                    if done < total {
                        return;
                    }
                    let parts = std::mem::take(&mut *parts.borrow_mut());
                    let spikes = spikes.borrow_mut().take().unwrap_or_default();
                    finish(session, current, record, move |record| {
                        from_sections(record, spikes, parts, &settings).map_err(|e| e.to_string())
                    });
                }));
            }
            ids
        });
        self.run.set_jobs(ids);
    }

    /// Stops the run in flight, keeping the previous result; returns how far it had come ("12 trials",
    /// "3 sections").
    pub fn cancel(&self, shared: Shared) -> Option<String> {
        if self.progress.get_untracked().is_none_or(|p| p.done >= p.total) {
            return None;
        }
        self.run.cancel(shared);
        let done = self.progress.get_untracked().map(|p| format!("{} {}", p.done, p.unit));
        self.progress.set(None);
        shared.session.update(|s| {
            s.finish_clean(Err("EEMD cancelled".into()));
            s.clean_error = None;
        });
        done
    }

    fn fail(&self, shared: Shared, message: String) {
        self.run.stop();
        self.progress.set(None);
        shared.session.update(|s| s.finish_clean(Err(message)));
    }
}
