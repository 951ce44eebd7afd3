//! `cobot bench --times`: the decision times of every model on every level
//! (pooled over the humans it played with), and over all levels: the
//! median, p99 and maximum, and how many decisions ended past the deadline
//! and, for `mcts`, past its budget plus 1 ms (issue 9's targets).

use serde::Serialize;

use cobot::ai::{ModelKind, ModelParams};
use cobot::bench::{LevelFigures, Problem};
use cobot::stats::percentile;

use super::bench::Format;
use super::text::render;

/// One model's decision times on one level, or on all (`level` "all").
#[derive(Serialize)]
struct Times {
    level: String,
    ai: ModelKind,
    decisions: usize,
    p50_us: f64,
    p99_us: f64,
    max_us: f64,
    past_deadline: usize,
    /// `mcts` timed by `--budget-ms`: decisions past the budget + 1 ms.
    past_budget: Option<usize>,
}

impl Times {
    fn of(level: String, ai: ModelKind, mut ns: Vec<u64>, params: &ModelParams) -> Times {
        ns.sort_unstable();
        let past = |ms: f64| ns.iter().filter(|&&t| t as f64 > ms * 1e6).count();
        let budgeted = ai == ModelKind::Mcts && params.rollouts.is_none();
        Times {
            level,
            ai,
            decisions: ns.len(),
            p50_us: percentile(&ns, 50.0) as f64 / 1e3,
            p99_us: percentile(&ns, 99.0) as f64 / 1e3,
            max_us: ns.last().copied().unwrap_or(0) as f64 / 1e3,
            past_deadline: past(params.deadline_ms),
            past_budget: budgeted.then(|| past(params.budget_ms.min(params.deadline_ms) + 1.0)),
        }
    }
}

/// Each model's times per level, in the order played, then over all levels.
fn times(problems: &[(Problem, u32)], figures: &[LevelFigures], params: &ModelParams) -> Vec<Times> {
    let mut models: Vec<ModelKind> = Vec::new();
    for e in figures.iter().flat_map(|f| &f.episodes) {
        if !models.contains(&e.ai) {
            models.push(e.ai);
        }
    }
    let of = |f: &LevelFigures, ai: ModelKind| -> Vec<u64> {
        f.episodes.iter().filter(|e| e.ai == ai).flat_map(|e| e.decide_ns.iter().copied()).collect()
    };
    let mut rows = Vec::new();
    for ((p, _), f) in problems.iter().zip(figures) {
        rows.extend(models.iter().map(|&ai| Times::of(p.level.name.clone(), ai, of(f, ai), params)));
    }
    rows.extend(models.iter().map(|&ai| Times::of("all".into(), ai, figures.iter().flat_map(|f| of(f, ai)).collect(), params)));
    rows
}

/// Prints the times in `format`, after `summary` (on stderr for csv, as
/// the tables do).
pub fn print(problems: &[(Problem, u32)], figures: &[LevelFigures], params: &ModelParams, format: Format, summary: &str) {
    let rows = times(problems, figures, params);
    let budget = |r: &Times| r.past_budget.map_or("-".into(), |n| n.to_string());
    match format {
        Format::Json => println!("{}", serde_json::to_string(&rows).expect("serializes")),
        Format::Csv => {
            println!("level,ai,decisions,p50_us,p99_us,max_us,past_deadline,past_budget_1ms");
            for r in &rows {
                let Times { level, ai, decisions, p50_us, p99_us, max_us, past_deadline, .. } = r;
                println!("{level:?},{},{decisions},{p50_us:.1},{p99_us:.1},{max_us:.1},{past_deadline},{}", ai.name(), budget(r));
            }
            eprintln!("{summary}");
        }
        Format::Table | Format::Md => {
            println!("{summary}\n");
            let header = ["level", "ai", "decisions", "p50 ms", "p99 ms", "max ms", "past deadline", "mcts past budget+1"];
            let ms = |us: f64| format!("{:.3}", us / 1e3);
            let cells: Vec<Vec<String>> = rows
                .iter()
                .map(|r| {
                    let counts =
                        [r.decisions.to_string(), ms(r.p50_us), ms(r.p99_us), ms(r.max_us), r.past_deadline.to_string(), budget(r)];
                    [r.level.clone(), r.ai.name().into()].into_iter().chain(counts).collect()
                })
                .collect();
            print!("{}", render(&header.map(String::from), &cells, format == Format::Md));
        }
    }
}
