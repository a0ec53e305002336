//! Scheduling of jobs over a pool of workers: which job goes where, and what happens when a worker dies.
//!
//! Plain state with methods, so it is tested natively; the web pool only moves messages and calls these.

use std::collections::VecDeque;

/// A job's fate after its worker died.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Failure {
    /// Put back at the front of the queue.
    Retried { id: u64, attempt: u32 },
    /// Tried `attempts` times; the caller reports it as failed.
    GaveUp { id: u64, attempts: u32 },
    /// The worker was idle: nothing lost.
    Idle,
}

#[derive(Debug, Clone)]
struct Entry<P> {
    id: u64,
    payload: P,
    attempts: u32,
}

/// Jobs waiting and jobs running, one running job per worker at most.
#[derive(Debug, Clone)]
pub struct JobQueue<P> {
    pending: VecDeque<Entry<P>>,
    running: Vec<Option<Entry<P>>>,
    max_attempts: u32,
}

impl<P: Clone> JobQueue<P> {
    /// A queue for `workers` workers; a job is tried at most `max_attempts` times.
    pub fn new(workers: usize, max_attempts: u32) -> Self {
        JobQueue { pending: VecDeque::new(), running: vec![None; workers], max_attempts: max_attempts.max(1) }
    }

    pub fn submit(&mut self, id: u64, payload: P) {
        self.pending.push_back(Entry { id, payload, attempts: 0 });
    }

    /// The next job for an idle `worker`, marked as running there.
    pub fn assign(&mut self, worker: usize) -> Option<(u64, P)> {
        if self.running[worker].is_some() {
            return None;
        }
        let mut entry = self.pending.pop_front()?;
        entry.attempts += 1;
        let out = (entry.id, entry.payload.clone());
        self.running[worker] = Some(entry);
        Some(out)
    }

    /// `worker` finished the job `id`; returns whether that was the job it was running.
    pub fn complete(&mut self, worker: usize, id: u64) -> bool {
        match &self.running[worker] {
            Some(e) if e.id == id => {
                self.running[worker] = None;
                true
            }
            _ => false,
        }
    }

    /// `worker` died; its job is retried or given up.
    pub fn fail(&mut self, worker: usize) -> Failure {
        match self.running[worker].take() {
            None => Failure::Idle,
            Some(e) if e.attempts >= self.max_attempts => Failure::GaveUp { id: e.id, attempts: e.attempts },
            Some(e) => {
                let failure = Failure::Retried { id: e.id, attempt: e.attempts + 1 };
                self.pending.push_front(e);
                failure
            }
        }
    }

    /// Drops every waiting job (running ones finish or die on their own); returns their ids.
    pub fn cancel_pending(&mut self) -> Vec<u64> {
        self.pending.drain(..).map(|e| e.id).collect()
    }

    /// Drops the waiting jobs whose id `pick` chooses; returns their ids.
    pub fn cancel_where(&mut self, pick: impl Fn(u64) -> bool) -> Vec<u64> {
        let (dropped, kept): (VecDeque<_>, VecDeque<_>) = self.pending.drain(..).partition(|e| pick(e.id));
        self.pending = kept;
        dropped.into_iter().map(|e| e.id).collect()
    }

    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    pub fn running(&self) -> usize {
        self.running.iter().filter(|r| r.is_some()).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cancelling_some_waiting_jobs_keeps_the_others_and_the_running_ones() {
        let mut q = JobQueue::new(1, 2);
        for id in 1..=4 {
            q.submit(id, ());
        }
        assert_eq!(q.assign(0).map(|j| j.0), Some(1));
        assert_eq!(q.cancel_where(|id| id % 2 == 1 || id == 2), vec![2, 3]);
        assert_eq!((q.pending(), q.running()), (1, 1));
        assert!(q.complete(0, 1));
        assert_eq!(q.assign(0).map(|j| j.0), Some(4));
    }

    #[test]
    fn jobs_go_to_idle_workers_in_order() {
        let mut q = JobQueue::new(2, 2);
        for id in 1..=3 {
            q.submit(id, id * 10);
        }
        assert_eq!(q.assign(0), Some((1, 10)));
        assert_eq!(q.assign(0), None, "worker 0 is busy");
        assert_eq!(q.assign(1), Some((2, 20)));
        assert!(q.complete(0, 1));
        assert!(!q.complete(0, 1), "already done");
        assert_eq!(q.assign(0), Some((3, 30)));
        assert_eq!((q.pending(), q.running()), (0, 2));
    }

    #[test]
    fn a_crashed_workers_job_is_retried_then_given_up() {
        let mut q = JobQueue::new(1, 2);
        q.submit(5, "job");
        q.submit(6, "next");
        assert_eq!(q.assign(0), Some((5, "job")));
        assert_eq!(q.fail(0), Failure::Retried { id: 5, attempt: 2 });
        assert_eq!(q.assign(0), Some((5, "job")), "the retried job goes first");
        assert_eq!(q.fail(0), Failure::GaveUp { id: 5, attempts: 2 });
        assert_eq!(q.fail(0), Failure::Idle);
        assert_eq!(q.assign(0), Some((6, "next")));
    }

    #[test]
    fn cancel_drops_only_waiting_jobs() {
        let mut q = JobQueue::new(1, 1);
        q.submit(1, ());
        q.submit(2, ());
        q.submit(3, ());
        q.assign(0);
        assert_eq!(q.cancel_pending(), vec![2, 3]);
        assert_eq!(q.running(), 1);
    }
}
