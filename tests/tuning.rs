//! The sensitivity sweeps of assets/TUNING.md: `bayes` with each of its four
//! hand-set constants halved and doubled (one at a time), `bayes` with its
//! human model's flags (β, ε, prior) changed, and `mcts` (at a fixed number
//! of simulations, so deterministic) with its own constants and the shared
//! ones changed, on a problem set that is not the reported one.
//! Measurements, not checks, so they are ignored by default:
//!
//! cargo test --release --test tuning -- --ignored --nocapture --test-threads 1

use std::sync::Arc;

use cobot::ai::AiModel;
use cobot::ai::bayes::{Bayes, BeliefParams, Prior, Tuning};
use cobot::ai::conflict::Resolving;
use cobot::ai::mcts::{Leaf, Mcts, MctsParams};
use cobot::bench::problem_set;
use cobot::human::{HumanConflict, HumanKind, HumanParams};
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;

const HUMANS: [HumanKind; 7] =
    [HumanKind::Static, HumanKind::Greedy, HumanKind::Goal, HumanKind::Joint, HumanKind::Boltzmann, HumanKind::Random, HumanKind::Fickle];

/// Makes the model for a level and its seed.
type Build<'a> = &'a dyn Fn(&Arc<Solver>, u64) -> Box<dyn AiModel>;

/// Mean C = T*/T per human of the model `build` makes for a level and its
/// seed, with the conflict rules (as in `bench --matrix`) and yield humans.
fn mean_c_of(set: &[(Arc<Solver>, u64)], build: Build) -> Vec<f64> {
    let human_params = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
    HUMANS
        .iter()
        .map(|&human| {
            let total: f64 = set
                .iter()
                .map(|(solver, seed)| {
                    let human = human.build(solver.clone(), &human_params, seed ^ 0x5eed_0f4b_0b5e_ed00);
                    let mut sim = Sim::new(solver.clone(), Box::new(Resolving::new(build(solver, *seed))), human);
                    sim.run(&mut untimed);
                    sim.summary(solver.joint_optimum().cost()).score
                })
                .sum();
            total / set.len() as f64
        })
        .collect()
}

/// Mean C of `bayes` per human, with `belief`.
fn mean_c_bayes(set: &[(Arc<Solver>, u64)], belief: BeliefParams) -> Vec<f64> {
    mean_c_of(set, &|solver, _| Box::new(Bayes::new(solver.clone(), belief)))
}

/// Mean C of `bayes` per human, with `tuning`.
fn mean_c(set: &[(Arc<Solver>, u64)], tuning: Tuning) -> Vec<f64> {
    mean_c_bayes(set, BeliefParams { tuning, ..BeliefParams::default() })
}

/// The tuning set: 70 random 5x5 levels, seed 7 (not the reported 2026).
fn tuning_set() -> Vec<(Arc<Solver>, u64)> {
    problem_set(5, 5, 2..=8, 10, 7).unwrap().into_iter().map(|p| (Arc::new(Solver::new(&p.level)), p.seed)).collect()
}

/// Prints the table's header and one row per variant.
fn sweep<T>(title: &str, set: &[(Arc<Solver>, u64)], variants: Vec<(String, T)>, mean: impl Fn(&T) -> Vec<f64>) {
    let names: Vec<&str> = HUMANS.iter().map(|h| h.name()).collect();
    println!("| {title}, {} levels (seed 7, --per-n 10) | {} | mean |", set.len(), names.join(" | "));
    println!("|---|{}---|", "---|".repeat(HUMANS.len()));
    for (name, v) in variants {
        let started = std::time::Instant::now();
        let cs = mean(&v);
        let cells: Vec<String> = cs.iter().map(|c| format!("{c:.3}")).collect();
        println!(
            "| {name} | {} | {:.3} |  ({:.1} s)",
            cells.join(" | "),
            cs.iter().sum::<f64>() / cs.len() as f64,
            started.elapsed().as_secs_f64()
        );
    }
}

#[test]
#[ignore = "a measurement for assets/TUNING.md (about a minute in release)"]
fn bayes_constants_sensitivity() {
    let set = tuning_set();
    let d = Tuning::default();
    let variants: Vec<(String, Tuning)> = [
        ("defaults".to_string(), d),
        (format!("IDLE_PRIOR {}", d.idle_prior / 2.0), Tuning { idle_prior: d.idle_prior / 2.0, ..d }),
        (format!("IDLE_PRIOR {}", d.idle_prior * 2.0), Tuning { idle_prior: d.idle_prior * 2.0, ..d }),
        ("IDLE_PRIOR 0".to_string(), Tuning { idle_prior: 0.0, ..d }),
        (format!("PERSISTENCE {}", d.persistence / 2.0), Tuning { persistence: d.persistence / 2.0, ..d }),
        ("PERSISTENCE 0.99".to_string(), Tuning { persistence: 0.99, ..d }),
        ("PERSISTENCE 0".to_string(), Tuning { persistence: 0.0, ..d }),
        (format!("STANDOFF {}", d.standoff / 2.0), Tuning { standoff: d.standoff / 2.0, ..d }),
        (format!("STANDOFF {}", d.standoff * 2.0), Tuning { standoff: d.standoff * 2.0, ..d }),
        ("STANDOFF 0".to_string(), Tuning { standoff: 0.0, ..d }),
        (format!("WORK_WEIGHT {}", d.work_weight / 10.0), Tuning { work_weight: d.work_weight / 10.0, ..d }),
        (format!("WORK_WEIGHT {}", d.work_weight * 10.0), Tuning { work_weight: d.work_weight * 10.0, ..d }),
        ("WORK_WEIGHT 0".to_string(), Tuning { work_weight: 0.0, ..d }),
    ]
    .into_iter()
    .collect();
    sweep("bayes", &set, variants, |t| mean_c(&set, *t));
}

#[test]
#[ignore = "a measurement for assets/TUNING.md (about 10 s in release)"]
fn bayes_human_model_flags_sensitivity() {
    let set = tuning_set();
    let d = BeliefParams::default();
    let variants = vec![
        ("defaults (β 2, ε 0.1, uniform)".to_string(), d),
        ("β 1".to_string(), BeliefParams { beta: 1.0, ..d }),
        ("β 4".to_string(), BeliefParams { beta: 4.0, ..d }),
        ("ε 0.05".to_string(), BeliefParams { switch: 0.05, ..d }),
        ("ε 0.3".to_string(), BeliefParams { switch: 0.3, ..d }),
        ("prior nearest".to_string(), BeliefParams { prior: Prior::Nearest, ..d }),
    ];
    sweep("bayes", &set, variants, |b| mean_c_bayes(&set, *b));
}

#[test]
#[ignore = "a measurement for assets/TUNING.md (minutes in release)"]
fn mcts_constants_sensitivity() {
    let set = tuning_set();
    // A fixed number of simulations: the figures do not depend on the clock.
    let d = MctsParams { rollouts: Some(100), ..MctsParams::default() };
    let t = Tuning::default();
    let with_tuning = |tuning: Tuning| MctsParams { belief: BeliefParams { tuning, ..d.belief }, ..d.clone() };
    let variants = vec![
        ("defaults (100 simulations)".to_string(), d.clone()),
        ("400 simulations".to_string(), MctsParams { rollouts: Some(400), ..d.clone() }),
        ("exploration 0.5".to_string(), MctsParams { exploration: 0.5, ..d.clone() }),
        ("exploration 2".to_string(), MctsParams { exploration: 2.0, ..d.clone() }),
        ("depth 6".to_string(), MctsParams { depth: 6, ..d.clone() }),
        ("depth 24".to_string(), MctsParams { depth: 24, ..d.clone() }),
        ("leaf rollout".to_string(), MctsParams { leaf: Leaf::Rollout, ..d.clone() }),
        ("IDLE_PRIOR 0".to_string(), with_tuning(Tuning { idle_prior: 0.0, ..t })),
        ("STANDOFF 0".to_string(), with_tuning(Tuning { standoff: 0.0, ..t })),
        ("STANDOFF 4".to_string(), with_tuning(Tuning { standoff: 4.0, ..t })),
    ];
    sweep("mcts", &set, variants, |p| mean_c_of(&set, &|solver, seed| Box::new(Mcts::new(solver.clone(), p.clone(), None, seed))));
}
