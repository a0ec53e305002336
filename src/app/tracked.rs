//! One run of many worker jobs at a time (the EEMD's blocks, a campaign's runs): a newer run or a cancel makes
//! the older run's replies stale, and a cancel takes its jobs off the workers.

use leptos::prelude::*;

use super::Shared;

#[derive(Clone, Copy)]
pub struct TrackedRun {
    /// Counts runs started and stopped; a reply whose run is not the current one is dropped.
    token: StoredValue<u64>,
    /// The current run's job ids, to cancel them.
    jobs: StoredValue<Vec<u64>>,
}

impl TrackedRun {
    pub fn new() -> Self {
        TrackedRun { token: StoredValue::new(0), jobs: StoredValue::new(Vec::new()) }
    }

    /// Starts a new run (the older one goes stale); the check is true while it is still the current run.
    pub fn begin(&self) -> impl Fn() -> bool + Copy + 'static {
        self.token.update_value(|t| *t += 1);
        let (run, mine) = (*self, self.token.get_value());
        move || run.token.get_value() == mine
    }

    /// The jobs of the current run.
    pub fn set_jobs(&self, ids: Vec<u64>) {
        self.jobs.set_value(ids);
    }

    /// The current run goes stale: its late replies are dropped (its jobs finish on the workers).
    pub fn stop(&self) {
        self.token.update_value(|t| *t += 1);
    }

    /// The current run goes stale and its jobs still queued or running are cancelled.
    pub fn cancel(&self, shared: Shared) {
        self.stop();
        let jobs = std::mem::take(&mut *self.jobs.write_value());
        shared.pool.with_value(|pool| {
            if let Ok(pool) = pool {
                pool.cancel(&jobs);
            }
        });
    }
}
