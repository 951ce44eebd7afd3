//! Par on a worker thread: the game draws a level at once and shows its par
//! as pending (`…`) until the solve is done, while the level is played.
//!
//! One thread solves the levels of the picker in turn, the one being
//! played first, each within the budget the command line gave
//! (`--solve-timeout`, `--solve-memory`). A level whose exact par is in the
//! disk cache ([`crate::solver::cache`]) is not solved at all; an exact
//! solve is stored there. A cache that cannot be written is logged and
//! otherwise ignored: it never stops a game.

use std::collections::VecDeque;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread;
use std::time::{Duration, Instant};

use crate::solver::cache::ParCache;
use crate::solver::{Par, Solve, SolveLimits, Solver};
use crate::world::JointState;

use super::theme::Theme;

/// Where a par came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParSource {
    /// A valid entry of the disk cache: no solve ran.
    Cache,
    /// Solved in this process.
    Solved,
}

/// A level's par, once it is known.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParStatus {
    Pending,
    Ready(Par, ParSource),
}

/// A par that a worker fills in and the screens read; waiting on it blocks
/// until it is there.
#[derive(Clone, Debug)]
pub struct ParCell(Arc<Inner>);

#[derive(Debug)]
struct Inner {
    status: Mutex<ParStatus>,
    known: Condvar,
    /// Someone waits for it now: the solve stops with the bounds it has.
    hurry: AtomicBool,
}

impl ParCell {
    pub fn pending() -> ParCell {
        ParCell::of(ParStatus::Pending)
    }
    pub fn ready(par: Par, source: ParSource) -> ParCell {
        ParCell::of(ParStatus::Ready(par, source))
    }
    fn of(status: ParStatus) -> ParCell {
        ParCell(Arc::new(Inner { status: Mutex::new(status), known: Condvar::new(), hurry: AtomicBool::new(false) }))
    }
    fn lock(&self) -> MutexGuard<'_, ParStatus> {
        self.0.status.lock().unwrap_or_else(|p| p.into_inner())
    }
    pub fn status(&self) -> ParStatus {
        *self.lock()
    }
    /// The par, when it is known.
    pub fn get(&self) -> Option<Par> {
        match self.status() {
            ParStatus::Ready(par, _) => Some(par),
            ParStatus::Pending => None,
        }
    }
    fn set(&self, par: Par, source: ParSource) {
        *self.lock() = ParStatus::Ready(par, source);
        self.0.known.notify_all();
    }
    /// Blocks until the par is known (a worker always sets it: its solve has
    /// a budget, and a solve that panics leaves the admissible bound). With
    /// `hurry`, a solve under way stops at once with the bounds it has
    /// proved (a game left before its par is known).
    pub fn wait(&self, hurry: bool) -> Par {
        if hurry {
            self.0.hurry.store(true, Ordering::Relaxed);
        }
        let mut status = self.lock();
        loop {
            if let ParStatus::Ready(par, _) = *status {
                return par;
            }
            status = self.0.known.wait(status).unwrap_or_else(|p| p.into_inner());
        }
    }

    /// [`ParCell::wait`] for at most `timeout`: `None` if the par is still
    /// not known then (a solve that does not stop, or no worker at all).
    pub fn wait_for(&self, hurry: bool, timeout: Duration) -> Option<Par> {
        if hurry {
            self.0.hurry.store(true, Ordering::Relaxed);
        }
        let deadline = Instant::now() + timeout;
        let mut status = self.lock();
        loop {
            if let ParStatus::Ready(par, _) = *status {
                return Some(par);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return None;
            }
            status = self.0.known.wait_timeout(status, left).unwrap_or_else(|p| p.into_inner()).0;
        }
    }

    /// The par an episode's footer gets without freezing the screen: the
    /// solve is given [`FOOTER_WAIT`] to finish (an episode played to its
    /// end wants the exact T*), then told to stop with the bounds it has and
    /// given [`FOOTER_WAIT`] more; past that, the admissible lower bound of
    /// the level's start, which is always true.
    pub fn for_footer(&self, solver: &Solver, left_early: bool) -> Par {
        let waited = if left_early { None } else { self.wait_for(false, FOOTER_WAIT) };
        waited.or_else(|| self.wait_for(true, FOOTER_WAIT)).unwrap_or_else(|| {
            tracing::warn!(level = solver.level().name, "par not known in time for the footer; its lower bound is recorded");
            Par::Bounds { lower: solver.heuristic(&JointState::start(solver.level())), upper: None }
        })
    }
    fn hurried(&self) -> bool {
        self.0.hurry.load(Ordering::Relaxed)
    }
}

/// How long an episode's end waits for a par still being solved, twice at
/// most ([`ParCell::for_footer`]): the screen is not redrawn meanwhile.
pub const FOOTER_WAIT: Duration = Duration::from_millis(1500);

/// A known T* (a test's, or a study's solved at once).
impl From<u32> for ParCell {
    fn from(t_star: u32) -> ParCell {
        ParCell::ready(Par::Exact(t_star), ParSource::Solved)
    }
}

/// The name of the par thread; the game's panic hook knows it.
pub const THREAD_NAME: &str = "cobot-par";

/// Par as the screens show it: `59`, `≥ 877 ≤ 986` ([`Par`]'s Display),
/// `…` while it is being solved; `>=`, `<=` and `...` under `--ascii`.
pub fn show(par: Option<Par>, theme: &Theme) -> String {
    let text = par.map_or_else(|| "…".to_string(), |p| p.to_string());
    if theme.ascii { text.replace('≥', ">=").replace('≤', "<=").replace('…', "...") } else { text }
}

/// Par in a narrow column: `59`, `≥877` (the proved lower bound), `…`.
pub fn show_short(par: Option<Par>, theme: &Theme) -> String {
    match par {
        Some(Par::Bounds { lower, .. }) => show(Some(Par::Bounds { lower, upper: None }), theme).replace(' ', ""),
        _ => show(par, theme),
    }
}

/// Par within `limits` on the wall clock, at once: for a screen that needs
/// it before it opens (a study trial, the replay of a file cut short).
pub fn solve_now(solver: &Solver, limits: SolveLimits) -> Par {
    let started = Instant::now();
    limits.solve(solver, &|| started.elapsed().as_micros() as u64, &|| false).par
}

/// How a level is solved: the command line's budget on the wall clock; the
/// solve stops early (with bounds) once the second argument says so.
pub type SolveFn = Arc<dyn Fn(&Solver, &dyn Fn() -> bool) -> Solve + Send + Sync>;

type SharedWaker = Arc<Mutex<Option<Arc<dyn Fn() + Send + Sync>>>>;

/// The handle of the par thread. Dropping it stops the thread after the
/// solve it is in.
pub struct ParWorker {
    queue: Arc<Mutex<VecDeque<usize>>>,
    waker: SharedWaker,
}

impl ParWorker {
    /// Solves `levels` (level `first` first) on a new thread, filling in
    /// their cells; a cell already known is skipped.
    pub fn spawn(levels: Vec<(Arc<Solver>, ParCell)>, first: usize, solve: SolveFn, cache: Option<ParCache>) -> ParWorker {
        let mut order: VecDeque<usize> = (0..levels.len()).collect();
        if first < levels.len() {
            order.retain(|&i| i != first);
            order.push_front(first);
        }
        let queue = Arc::new(Mutex::new(order));
        let waker: SharedWaker = Arc::default();
        let (q, w) = (queue.clone(), waker.clone());
        let spawned = thread::Builder::new().name(THREAD_NAME.into()).spawn(move || {
            while let Some(i) = q.lock().ok().and_then(|mut q| q.pop_front()) {
                let (solver, cell) = &levels[i];
                if cell.get().is_none() {
                    let (par, source) = par_of(solver, cell, &solve, cache.as_ref());
                    cell.set(par, source);
                    if let Some(wake) = w.lock().ok().and_then(|w| w.clone()) {
                        wake();
                    }
                }
            }
        });
        if let Err(e) = spawned {
            tracing::error!("cannot start the par thread: {e}");
        }
        ParWorker { queue, waker }
    }

    /// Level `i` is solved next (a game on it starts).
    pub fn prioritise(&self, i: usize) {
        if let Ok(mut q) = self.queue.lock()
            && let Some(at) = q.iter().position(|&j| j == i)
        {
            q.remove(at);
            q.push_front(i);
        }
    }

    /// Called after each par is known, to wake the event loop.
    pub fn set_waker(&self, waker: Arc<dyn Fn() + Send + Sync>) {
        if let Ok(mut w) = self.waker.lock() {
            *w = Some(waker);
        }
    }
}

impl Drop for ParWorker {
    fn drop(&mut self) {
        if let Ok(mut q) = self.queue.lock() {
            q.clear();
        }
    }
}

/// The cached par, or a solve within the budget (stored when exact).
fn par_of(solver: &Solver, cell: &ParCell, solve: &SolveFn, cache: Option<&ParCache>) -> (Par, ParSource) {
    let name = &solver.level().name;
    if let Some(hit) = cache.and_then(|c| c.load(solver)) {
        tracing::info!(level = name, par = %hit.par, "par from the cache");
        return (hit.par, ParSource::Cache);
    }
    let solved = match catch_unwind(AssertUnwindSafe(|| solve(solver, &|| cell.hurried()))) {
        Ok(s) => s,
        Err(_) => {
            tracing::error!(level = name, "the solve of par panicked; par is the admissible bound");
            let lower = solver.heuristic(&JointState::start(solver.level()));
            return (Par::Bounds { lower, upper: None }, ParSource::Solved);
        }
    };
    tracing::info!(level = name, par = %solved.par, expanded = solved.expanded, "par solved");
    if let Some(c) = cache
        && let Err(e) = c.store(solver, &solved)
    {
        tracing::warn!(level = name, dir = %c.dir().display(), "par not cached: {e}");
    }
    (solved.par, ParSource::Solved)
}
