//! A render that the calling Python thread waits for in short slices, with
//! the GIL released in between: other Python threads run, Ctrl-C
//! (KeyboardInterrupt) cancels it within one slice plus one row per
//! worker, and the progress callable is called from this thread only.
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Duration;

use pyo3::prelude::*;
use strahl_shade::{Cancelled, Film, RenderRequest, Rendered, render};

use crate::errors::RenderError;
use crate::scene::Loaded;

/// How long the caller waits between looks at signals and progress.
const SLICE: Duration = Duration::from_millis(50);

/// What the render thread hands back: `Err` when it panicked (a bug),
/// `Ok(None)` when it was cancelled.
type Outcome = std::thread::Result<Result<Rendered, Cancelled>>;

/// The render thread's outcome, once there.
#[derive(Default)]
struct Handoff {
    outcome: Mutex<Option<Outcome>>,
    ready: Condvar,
}

impl Handoff {
    fn put(&self, outcome: Outcome) {
        *self.outcome.lock().unwrap_or_else(PoisonError::into_inner) = Some(outcome);
        self.ready.notify_all();
    }

    /// Waits up to `timeout` (forever: `None`) for the outcome.
    fn wait(&self, timeout: Option<Duration>) -> Option<Outcome> {
        let guard = self.outcome.lock().unwrap_or_else(PoisonError::into_inner);
        let mut guard = match timeout {
            Some(t) => {
                self.ready.wait_timeout_while(guard, t, |o| o.is_none()).unwrap_or_else(PoisonError::into_inner).0
            }
            None => self.ready.wait_while(guard, |o| o.is_none()).unwrap_or_else(PoisonError::into_inner),
        };
        guard.take()
    }
}

/// Renders on a worker thread (in a pool of `threads` workers, else
/// rayon's global pool) while this thread waits without the GIL, checking
/// for signals and reporting progress every [`SLICE`]. A Python exception
/// (KeyboardInterrupt, or one raised by `progress`) cancels the render and
/// is raised once the workers have stopped.
pub fn render_interruptible(
    py: Python<'_>,
    loaded: &Loaded,
    request: &RenderRequest,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Film> {
    let pool = match threads {
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| RenderError::new_err(format!("cannot start {n} render threads: {e}")))?,
        ),
        None => None,
    };
    let rows = request.rows().len();
    let rows_done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let handoff = Handoff::default();
    std::thread::scope(|s| {
        s.spawn(|| {
            let job = || {
                let on_row = |done: usize, _: usize| {
                    rows_done.fetch_max(done, Ordering::Relaxed);
                };
                render(&loaded.prepared, request, &on_row, &cancel)
            };
            let outcome = catch_unwind(AssertUnwindSafe(|| match &pool {
                Some(pool) => pool.install(job),
                None => job(),
            }));
            handoff.put(outcome);
        });
        let mut reported = None;
        loop {
            if let Some(outcome) = py.detach(|| handoff.wait(Some(SLICE))) {
                return finish(outcome, progress, reported, rows);
            }
            let mut step = py.check_signals();
            if step.is_ok()
                && let Some(callback) = progress
            {
                // Every slice, changed or not: a caller that cancels from
                // here (Blender's Esc) is heard within a slice even while
                // rows take long.
                let done = rows_done.load(Ordering::Relaxed);
                reported = Some(done);
                step = callback.call1((done as f64 / rows.max(1) as f64,)).map(drop);
            }
            if let Err(e) = step {
                cancel.store(true, Ordering::Relaxed);
                py.detach(|| handoff.wait(None));
                return Err(e);
            }
        }
    })
}

/// The film of a finished render, after a last progress call of 1.0.
fn finish(
    outcome: Outcome,
    progress: Option<&Bound<'_, PyAny>>,
    reported: Option<usize>,
    rows: usize,
) -> PyResult<Film> {
    match outcome {
        Ok(Ok(Rendered { film, .. })) => {
            if let Some(callback) = progress
                && reported != Some(rows)
            {
                callback.call1((1.0f64,))?;
            }
            Ok(film)
        }
        Ok(Err(Cancelled)) => Err(RenderError::new_err("the render was cancelled")),
        Err(_) => Err(RenderError::new_err("internal error in the render (this is a bug; please report it)")),
    }
}
