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
use crate::signal::clean::{from_decomposition, prepare, CleanSettings};
use crate::view_state::session::analyse;

/// How far a run has come: trials done of all, and the page clock (ms) at its start and at the last block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
    pub started_ms: f64,
    pub now_ms: f64,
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
        format!("{} of {} trials in {elapsed:.1} s{eta}", self.done, self.total)
    }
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
    pub fn start(&self, shared: Shared, settings: CleanSettings) {
        let session = shared.session;
        let Some(record) = session.with_untracked(|s| s.record.clone()) else {
            return session.update(|s| s.finish_clean(Err("no record to clean".into())));
        };
        let (signal, spikes) = prepare(&record, &settings);
        let assembly = Rc::new(RefCell::new(EnsembleAssembly::new(&settings.eemd, signal.len())));
        let runs = *self;
        let current = self.run.begin();
        let started = now_ms();
        self.progress.set(Some(Progress {
            done: 0,
            total: settings.eemd.trials,
            started_ms: started,
            now_ms: started,
        }));
        session.update(|s| s.begin_clean());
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
                    next_task(move || {
                        let spikes = Rc::unwrap_or_clone(spikes);
                        let cleaned =
                            from_decomposition(&record, spikes, decomposition, &settings).map_err(|e| e.to_string());
                        next_task(move || {
                            let analysed = cleaned.and_then(|c| analyse(c, record.dx_m));
                            next_task(move || {
                                if current() {
                                    session.update(|s| s.finish_analysed(analysed));
                                }
                            });
                        });
                    });
                }));
            }
            ids
        });
        self.run.set_jobs(ids);
    }

    /// Stops the run in flight, keeping the previous result; returns the trials it had done.
    pub fn cancel(&self, shared: Shared) -> Option<usize> {
        if self.progress.get_untracked().is_none_or(|p| p.done >= p.total) {
            return None;
        }
        self.run.cancel(shared);
        let done = self.progress.get_untracked().map_or(0, |p| p.done);
        self.progress.set(None);
        shared.session.update(|s| {
            s.finish_clean(Err("EEMD cancelled".into()));
            s.clean_error = None;
        });
        Some(done)
    }

    fn fail(&self, shared: Shared, message: String) {
        self.run.stop();
        self.progress.set(None);
        shared.session.update(|s| s.finish_clean(Err(message)));
    }
}
