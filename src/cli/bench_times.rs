//! `cobot bench --times`: the decision times of every model on every level
//! (pooled over the humans it played with), and over all levels: the
//! median, p99 and maximum, and how many decisions ended past the deadline
//! and, for `mcts`, past its budget plus 1 ms (issue 9's targets).
//!
//! Beside each figure on the decision clock, the same on the deciding
//! thread's processor time, measured around every decision whatever the
//! clock: a decision past a target by its processor time is the model's own
//! work, one past it only on the wall clock waited for a processor (another
//! thread or process had it), which no check of the clock inside the model
//! can stop.

use serde::Serialize;

use cobot::ai::{ModelKind, ModelParams};
use cobot::bench::LevelFigures;
use cobot::stats::percentile;

use super::args::{DecisionTimer, thread_cpu_ns};
use super::bench::Format;
use super::text::render;

/// `timer`, pushing the deciding thread's processor time of each decision
/// onto `work` (read outside the timed part, so the timer's figure is
/// unchanged).
pub fn with_work(timer: DecisionTimer, work: &mut Vec<u64>) -> impl FnMut(&mut dyn FnMut()) -> u64 + '_ {
    move |decide| {
        let started = thread_cpu_ns();
        let ns = timer(decide);
        work.push(thread_cpu_ns().saturating_sub(started));
        ns
    }
}

/// The targets of one set of decision times.
#[derive(Serialize)]
struct Figures {
    p50_us: f64,
    p99_us: f64,
    max_us: f64,
    past_deadline: usize,
    /// `mcts` timed by `--budget-ms`: decisions past the budget + 1 ms.
    past_budget: Option<usize>,
}

impl Figures {
    fn of(mut ns: Vec<u64>, budgeted: bool, params: &ModelParams) -> Figures {
        ns.sort_unstable();
        let past = |ms: f64| ns.iter().filter(|&&t| t as f64 > ms * 1e6).count();
        Figures {
            p50_us: percentile(&ns, 50.0) as f64 / 1e3,
            p99_us: percentile(&ns, 99.0) as f64 / 1e3,
            max_us: ns.last().copied().unwrap_or(0) as f64 / 1e3,
            past_deadline: past(params.deadline_ms),
            past_budget: budgeted.then(|| past(params.budget_ms.min(params.deadline_ms) + 1.0)),
        }
    }
}

/// One model's decision times on one level, or on all (`level` "all"), on
/// the decision clock and on the thread's processor time.
#[derive(Serialize)]
struct Times {
    level: String,
    ai: ModelKind,
    decisions: usize,
    #[serde(flatten)]
    clock: Figures,
    processor: Figures,
}

impl Times {
    fn of(level: String, ai: ModelKind, (ns, work): (Vec<u64>, Vec<u64>), params: &ModelParams) -> Times {
        let budgeted = ai == ModelKind::Mcts && params.rollouts.is_none();
        Times { level, ai, decisions: ns.len(), clock: Figures::of(ns, budgeted, params), processor: Figures::of(work, budgeted, params) }
    }
}

/// One model's decision times on one level and their processor times
/// (`work`: every timed decision of the level, in the order played).
fn of_level(f: &LevelFigures, work: &[u64], ai: ModelKind) -> (Vec<u64>, Vec<u64>) {
    let (mut ns, mut cpu, mut at) = (Vec::new(), Vec::new(), 0);
    for e in &f.episodes {
        let n = e.decide_ns.len();
        if e.ai == ai {
            ns.extend_from_slice(&e.decide_ns);
            cpu.extend_from_slice(&work[at..at + n]);
        }
        at += n;
    }
    (ns, cpu)
}

/// Each model's times per level, in the order played, then over all levels.
fn times(names: &[&str], (figures, work): (&[LevelFigures], &[Vec<u64>]), params: &ModelParams) -> Vec<Times> {
    let mut models: Vec<ModelKind> = Vec::new();
    for e in figures.iter().flat_map(|f| &f.episodes) {
        if !models.contains(&e.ai) {
            models.push(e.ai);
        }
    }
    let mut rows = Vec::new();
    for (name, (f, w)) in names.iter().zip(figures.iter().zip(work)) {
        rows.extend(models.iter().map(|&ai| Times::of(name.to_string(), ai, of_level(f, w, ai), params)));
    }
    for &ai in &models {
        let (ns, cpu) =
            figures.iter().zip(work).map(|(f, w)| of_level(f, w, ai)).fold((Vec::new(), Vec::new()), |(mut a, mut b), (x, y)| {
                a.extend(x);
                b.extend(y);
                (a, b)
            });
        rows.push(Times::of("all".into(), ai, (ns, cpu), params));
    }
    rows
}

/// Prints the times in `format`, after `summary` (on stderr for csv, as
/// the tables do); `played` is the figures of every level and the
/// processor time of each of its timed decisions, in the order played.
pub fn print(names: &[&str], played: (&[LevelFigures], &[Vec<u64>]), params: &ModelParams, format: Format, summary: &str) {
    let rows = times(names, played, params);
    let budget = |f: &Figures| f.past_budget.map_or("-".into(), |n| n.to_string());
    match format {
        Format::Json => println!("{}", serde_json::to_string(&rows).expect("serializes")),
        Format::Csv => {
            println!(
                "level,ai,decisions,p50_us,p99_us,max_us,past_deadline,past_budget_1ms,cpu_p50_us,cpu_p99_us,cpu_max_us,cpu_past_deadline,cpu_past_budget_1ms"
            );
            for r in &rows {
                let figures = |f: &Figures| format!("{:.1},{:.1},{:.1},{},{}", f.p50_us, f.p99_us, f.max_us, f.past_deadline, budget(f));
                println!("{:?},{},{},{},{}", r.level, r.ai.name(), r.decisions, figures(&r.clock), figures(&r.processor));
            }
            eprintln!("{summary}");
        }
        Format::Table | Format::Md => {
            println!("{summary}\n");
            let header = [
                "level",
                "ai",
                "decisions",
                "p50 ms",
                "p99 ms",
                "max ms",
                "past deadline",
                "mcts past budget+1",
                "processor p99 ms",
                "processor past deadline",
                "processor past budget+1",
            ];
            let ms = |us: f64| format!("{:.3}", us / 1e3);
            let cells: Vec<Vec<String>> = rows
                .iter()
                .map(|r| {
                    let (c, p) = (&r.clock, &r.processor);
                    let counts = [ms(c.p50_us), ms(c.p99_us), ms(c.max_us), c.past_deadline.to_string(), budget(c)];
                    let work = [ms(p.p99_us), p.past_deadline.to_string(), budget(p)];
                    [r.level.clone(), r.ai.name().into(), r.decisions.to_string()].into_iter().chain(counts).chain(work).collect()
                })
                .collect();
            print!("{}", render(&header.map(String::from), &cells, format == Format::Md));
        }
    }
}
