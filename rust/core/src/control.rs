//! Progress and cancellation shared between a running kernel and its caller.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Shared between the thread(s) that run and the thread that watches: the runner adds the steps it
/// has done; the watcher may ask it to stop.
#[derive(Debug, Default)]
pub struct Control {
    cancel: AtomicBool,
    steps_done: AtomicU64,
}

impl Control {
    pub fn new() -> Control {
        Control::default()
    }

    /// Ask every run sharing this control to stop at its next check.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    pub(crate) fn add_steps(&self, steps: u64) {
        self.steps_done.fetch_add(steps, Ordering::Relaxed);
    }

    /// Ring-steps completed so far, summed over the batch.
    pub fn steps_done(&self) -> u64 {
        self.steps_done.load(Ordering::Relaxed)
    }
}
