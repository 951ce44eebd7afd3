//! A decision every frame: the time a model may take for one decision, on a
//! clock the caller injects (the core has no clock of its own: the binary
//! passes one built on `Instant`, tests a fake one).
//!
//! Every model answers within `deadline_ms` ([`super::ModelParams`],
//! default [`DEFAULT_DEADLINE_MS`], one frame at 60 Hz). The fast models
//! need nothing for it; `mcts` counts its search budget inside the deadline;
//! `joint` keeps its exact replan when it finishes in time and otherwise
//! falls back ([`super::joint`]); `bayes` weighs the human's possible
//! sub-goals likeliest first and leaves out those past the deadline
//! ([`super::bayes::decide_by_expectation`]). Without a clock a model runs as it
//! always did, to the end of its search.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::Arc;

use crate::solver::Budget;

/// The default deadline of a decision, in milliseconds: one frame at 60 Hz.
pub const DEFAULT_DEADLINE_MS: f64 = 16.0;

/// A monotonic clock in microseconds, injected by the caller.
#[derive(Clone)]
pub struct Clock(Arc<dyn Fn() -> u64 + Send + Sync>);

impl Clock {
    pub fn new(micros: impl Fn() -> u64 + Send + Sync + 'static) -> Clock {
        Clock(Arc::new(micros))
    }
    /// Microseconds since some fixed origin.
    pub fn micros(&self) -> u64 {
        (self.0)()
    }
    /// The clock as the solver's [`Budget`] reads it.
    pub fn as_fn(&self) -> &(dyn Fn() -> u64 + Send + Sync) {
        &*self.0
    }
}

impl fmt::Debug for Clock {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Clock")
    }
}

impl PartialEq for Clock {
    fn eq(&self, other: &Clock) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// How a decision fell back when its exact computation did not fit the
/// deadline (the explanation and the episode file say so).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fallback {
    /// `joint`: the exact replan did not finish in time; it plays a plan
    /// at most [`FALLBACK_WEIGHT`] times the optimum (weighted A*).
    Bounded,
    /// `joint`: no plan in time at all; one step toward the robot's own
    /// next sub-goal.
    Solo,
    /// `bayes`: only the likeliest of the human's possible sub-goals were
    /// weighed in time; the action is the best under those.
    Likeliest,
}

/// The bound of `joint`'s fallback plan: at most 1.5 times the optimum.
/// Measured from the start of 13-banquet: 52 steps for T* = 50 in 0.5 ms
/// (the exact search: 118 ms); of the 16x3 long counter, 115 for T* = 113
/// in 1.1 ms (exact: 24 ms).
pub const FALLBACK_WEIGHT: f64 = 1.5;

impl Fallback {
    /// What the game's panel says.
    pub fn describe(self) -> String {
        match self {
            Fallback::Bounded => format!("short of time: a plan at most {FALLBACK_WEIGHT}x the best"),
            Fallback::Solo => "short of time: no plan yet, heads for its own next item".into(),
            Fallback::Likeliest => "short of time: weighed only your likeliest goals".into(),
        }
    }
}

/// Whether `ms` is a deadline a model can keep: a finite number of
/// milliseconds above zero.
pub fn valid_deadline_ms(ms: f64) -> bool {
    ms.is_finite() && ms > 0.0
}

/// One decision's deadline, from the moment the decision started.
#[derive(Clone, Copy)]
pub struct Deadline<'a> {
    clock: &'a Clock,
    started: u64,
    limit_us: u64,
}

impl<'a> Deadline<'a> {
    /// A deadline of `ms` milliseconds from now on `clock`.
    pub fn start(clock: &'a Clock, ms: f64) -> Deadline<'a> {
        Deadline { clock, started: clock.micros(), limit_us: (ms.max(0.0) * 1000.0) as u64 }
    }
    /// Microseconds since the decision started.
    pub fn elapsed_us(&self) -> u64 {
        self.clock.micros().saturating_sub(self.started)
    }
    /// The whole deadline, in microseconds.
    pub fn limit_us(&self) -> u64 {
        self.limit_us
    }
    /// Microseconds until `share` (0 to 1) of the deadline is spent.
    pub fn until(&self, share: f64) -> u64 {
        ((self.limit_us as f64 * share) as u64).saturating_sub(self.elapsed_us())
    }
    /// Whether `share` of the deadline is spent.
    pub fn spent(&self, share: f64) -> bool {
        self.until(share) == 0
    }
    /// A solver budget of `states` kept states that ends when `share` of the
    /// deadline is spent.
    pub fn budget(&self, states: usize, share: f64) -> Budget<'a> {
        Budget::states(states).with_time(self.until(share), self.clock.as_fn())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    #[test]
    fn a_deadline_counts_from_its_start_on_the_injected_clock() {
        let now = Arc::new(AtomicU64::new(5_000));
        let n = now.clone();
        let clock = Clock::new(move || n.load(Ordering::Relaxed));
        let d = Deadline::start(&clock, 16.0);
        assert_eq!((d.elapsed_us(), d.until(0.5)), (0, 8_000));
        now.store(13_000, Ordering::Relaxed);
        assert_eq!((d.elapsed_us(), d.until(0.5), d.until(1.0)), (8_000, 0, 8_000));
        assert!(d.spent(0.5) && !d.spent(1.0));
    }

    #[test]
    fn only_a_positive_finite_deadline_is_valid() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(!valid_deadline_ms(bad), "{bad}");
        }
        assert!(valid_deadline_ms(0.5) && valid_deadline_ms(16.0));
    }
}
