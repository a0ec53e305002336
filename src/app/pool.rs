//! A pool of web workers that run engine jobs. Scheduling and retries are `jobs::JobQueue`'s; this file only
//! spawns workers and moves messages.

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{Blob, BlobPropertyBag, ErrorEvent, MessageEvent, Url, Worker};

use super::worker::READY;
use crate::jobs::{Failure, Job, JobOutput, JobQueue, JobReply, JobRequest};

type Done = Box<dyn FnOnce(Result<JobOutput, String>)>;

/// How often a job is tried before its worker's crash is reported as the job's failure.
const MAX_ATTEMPTS: u32 = 2;

/// A request as posted: its JSON text, and numbers that travel beside it as a typed array (not as JSON text,
/// which a worker would have to parse).
#[derive(Clone)]
struct Outgoing {
    text: String,
    numbers: Option<js_sys::Float64Array>,
}

/// A handle to the pool; clones share it.
#[derive(Clone)]
pub struct WorkerPool {
    inner: Rc<RefCell<Inner>>,
}

struct Inner {
    workers: Vec<Option<Worker>>,
    ready: Vec<bool>,
    queue: JobQueue<Outgoing>,
    done: HashMap<u64, Done>,
    next_id: u64,
    loader_url: String,
}

impl WorkerPool {
    /// A pool of `navigator.hardwareConcurrency` workers (at least one).
    pub fn with_hardware_concurrency() -> Result<Self, String> {
        let cores = web_sys::window().map_or(1.0, |w| w.navigator().hardware_concurrency());
        Self::new((cores as usize).clamp(1, 16))
    }

    pub fn new(size: usize) -> Result<Self, String> {
        let loader_url = loader_url()?;
        let pool = WorkerPool {
            inner: Rc::new(RefCell::new(Inner {
                workers: vec![None; size],
                ready: vec![false; size],
                queue: JobQueue::new(size, MAX_ATTEMPTS),
                done: HashMap::new(),
                next_id: 1,
                loader_url,
            })),
        };
        for w in 0..size {
            pool.spawn(w)?;
        }
        Ok(pool)
    }

    pub fn size(&self) -> usize {
        self.inner.borrow().workers.len()
    }

    /// Runs `job` on the next free worker; `done` gets its result on the main thread.
    pub fn run(&self, job: Job, done: impl FnOnce(Result<JobOutput, String>) + 'static) {
        self.run_tracked(job, done);
    }

    /// [`WorkerPool::run`], returning the job's id (for [`WorkerPool::cancel`]).
    pub fn run_tracked(&self, job: Job, done: impl FnOnce(Result<JobOutput, String>) + 'static) -> u64 {
        self.run_encoded(
            move |id| serde_json::to_string(&JobRequest { id, job }).map_err(|e| e.to_string()),
            None,
            done,
        )
    }

    /// Runs a job whose request text `encode(id)` writes (a [`JobRequest`] in JSON), with `numbers` posted beside
    /// it (see [`crate::jobs::join_request_payload`]): for many jobs that share one large signal.
    pub fn run_encoded(
        &self,
        encode: impl FnOnce(u64) -> Result<String, String>,
        numbers: Option<js_sys::Float64Array>,
        done: impl FnOnce(Result<JobOutput, String>) + 'static,
    ) -> u64 {
        let id = {
            let mut inner = self.inner.borrow_mut();
            let id = inner.next_id;
            inner.next_id += 1;
            id
        };
        match encode(id) {
            Ok(payload) => {
                let mut inner = self.inner.borrow_mut();
                inner.queue.submit(id, Outgoing { text: payload, numbers });
                inner.done.insert(id, Box::new(done));
            }
            Err(e) => {
                done(Err(format!("could not encode the job: {e}")));
                return id;
            }
        }
        if self.inner.borrow().workers.iter().all(Option::is_none) {
            self.finish(id, Err("no web worker could start; see the browser console".to_owned()));
            return id;
        }
        self.dispatch();
        id
    }

    fn spawn(&self, w: usize) -> Result<(), String> {
        let url = self.inner.borrow().loader_url.clone();
        let worker = Worker::new(&url).map_err(|e| format!("cannot start a web worker: {e:?}"))?;
        let pool = self.clone();
        let on_message = Closure::<dyn Fn(MessageEvent)>::new(move |event: MessageEvent| {
            let data = event.data();
            if let Some(text) = data.as_string() {
                pool.on_message(w, &text, None);
            } else if js_sys::Array::is_array(&data) {
                // [json, Float64Array]: a reply whose large payload travelled as a transferred array.
                let parts: js_sys::Array = data.unchecked_into();
                let text = parts.get(0).as_string().unwrap_or_default();
                let numbers = parts.get(1).unchecked_into::<js_sys::Float64Array>().to_vec();
                pool.on_message(w, &text, Some(numbers));
            }
        });
        let pool = self.clone();
        let on_error = Closure::<dyn Fn(ErrorEvent)>::new(move |event: ErrorEvent| {
            event.prevent_default();
            pool.on_crash(w, event.message());
        });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        on_message.forget();
        on_error.forget();
        let mut inner = self.inner.borrow_mut();
        inner.workers[w] = Some(worker);
        inner.ready[w] = false;
        Ok(())
    }

    fn on_message(&self, w: usize, text: &str, payload: Option<Vec<f64>>) {
        if text == READY {
            self.inner.borrow_mut().ready[w] = true;
        } else {
            let mut reply: Result<JobReply, _> = serde_json::from_str(text);
            if let (Ok(r), Some(numbers)) = (reply.as_mut(), payload) {
                crate::jobs::join_payload(r, numbers);
            }
            let done = {
                let mut inner = self.inner.borrow_mut();
                match &reply {
                    Ok(r) if inner.queue.complete(w, r.id) => inner.done.remove(&r.id),
                    _ => None,
                }
            };
            match (reply, done) {
                (Ok(r), Some(done)) => done(r.result),
                (Err(e), _) => web_sys::console::error_1(&format!("worker {w} sent an unreadable reply: {e}").into()),
                _ => {}
            }
        }
        self.dispatch();
    }

    /// A worker that dies during a job is replaced and its job retried; one that dies before it was ready
    /// could not load, so it is not restarted (that would loop), and when none is left every job fails.
    fn on_crash(&self, w: usize, message: String) {
        web_sys::console::warn_1(&format!("worker {w} crashed: {message}").into());
        let (failure, was_ready) = {
            let mut inner = self.inner.borrow_mut();
            if let Some(worker) = inner.workers[w].take() {
                worker.terminate();
            }
            (inner.queue.fail(w), inner.ready[w])
        };
        if let Failure::GaveUp { id, attempts } = failure {
            self.finish(id, Err(format!("the worker crashed on this job {attempts} times ({message})")));
        }
        if was_ready {
            if let Err(e) = self.spawn(w) {
                web_sys::console::error_1(&e.into());
            }
        } else if self.inner.borrow().workers.iter().all(Option::is_none) {
            let ids = self.inner.borrow_mut().queue.cancel_pending();
            for id in ids {
                self.finish(id, Err(format!("no web worker could start ({message})")));
            }
        }
        self.dispatch();
    }

    /// Drops the jobs among `ids` that have not started; each gets `Err("cancelled")`. Running ones finish, and
    /// their callers ignore them.
    pub fn cancel(&self, ids: &[u64]) {
        let dropped = self.inner.borrow_mut().queue.cancel_where(|id| ids.contains(&id));
        for id in dropped {
            self.finish(id, Err("cancelled".to_owned()));
        }
    }

    fn finish(&self, id: u64, result: Result<JobOutput, String>) {
        let done = self.inner.borrow_mut().done.remove(&id);
        if let Some(done) = done {
            done(result);
        }
    }

    fn dispatch(&self) {
        let mut inner = self.inner.borrow_mut();
        for w in 0..inner.workers.len() {
            if !inner.ready[w] {
                continue;
            }
            if let Some((_, payload)) = inner.queue.assign(w) {
                if let Some(worker) = &inner.workers[w] {
                    let message = match &payload.numbers {
                        None => JsValue::from_str(&payload.text),
                        // Copied by the structured clone (the same array serves every block of a run).
                        Some(numbers) => js_sys::Array::of2(&JsValue::from_str(&payload.text), numbers).into(),
                    };
                    if let Err(e) = worker.post_message(&message) {
                        web_sys::console::error_1(&format!("cannot post to worker {w}: {e:?}").into());
                    }
                }
            }
        }
    }
}

/// A tiny script that loads the worker's wasm-bindgen glue (built by Trunk as `worker.js` next to the page).
fn loader_url() -> Result<String, String> {
    let document = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
    let base = document.base_uri().ok().flatten().ok_or("no base URI")?;
    let resolve = |name: &str| {
        Url::new_with_base(name, &base).map(|u| u.href()).map_err(|e| format!("bad worker URL {name}: {e:?}"))
    };
    let (glue, wasm) = (resolve("worker.js")?, resolve("worker_bg.wasm")?);
    let script = format!("importScripts({glue:?}); wasm_bindgen({wasm:?});");
    let parts = js_sys::Array::of1(&JsValue::from_str(&script));
    let options = BlobPropertyBag::new();
    options.set_type("text/javascript");
    let blob = Blob::new_with_str_sequence_and_options(&parts, &options).map_err(|e| format!("{e:?}"))?;
    Url::create_object_url_with_blob(&blob).map_err(|e| format!("{e:?}"))
}
