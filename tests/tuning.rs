//! The sensitivity sweep of assets/TUNING.md: `bayes` with each of its four
//! hand-set constants halved and doubled (one at a time), on a problem set
//! that is not the reported one. A measurement, not a check, so it is
//! ignored by default:
//!
//! cargo test --release --test tuning -- --ignored --nocapture

use std::sync::Arc;

use cobot::ai::bayes::{Bayes, BeliefParams, Tuning};
use cobot::ai::conflict::Resolving;
use cobot::bench::problem_set;
use cobot::human::{HumanConflict, HumanKind, HumanParams};
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;

const HUMANS: [HumanKind; 7] =
    [HumanKind::Static, HumanKind::Greedy, HumanKind::Goal, HumanKind::Joint, HumanKind::Boltzmann, HumanKind::Random, HumanKind::Fickle];

/// Mean C = T*/T of `bayes` (with the conflict rules, as in `bench --matrix`)
/// per human, with `tuning`.
fn mean_c(set: &[(Arc<Solver>, u64)], tuning: Tuning) -> Vec<f64> {
    let human_params = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
    HUMANS
        .iter()
        .map(|&human| {
            let total: f64 = set
                .iter()
                .map(|(solver, seed)| {
                    let model = Box::new(Bayes::new(solver.clone(), BeliefParams { tuning, ..BeliefParams::default() }));
                    let human = human.build(solver.clone(), &human_params, seed ^ 0x5eed_0f4b_0b5e_ed00);
                    let mut sim = Sim::new(solver.clone(), Box::new(Resolving::new(model)), human);
                    sim.run(&mut untimed);
                    sim.summary(solver.joint_optimum().cost()).score
                })
                .sum();
            total / set.len() as f64
        })
        .collect()
}

#[test]
#[ignore = "a measurement for assets/TUNING.md (about a minute in release)"]
fn bayes_constants_sensitivity() {
    let set: Vec<(Arc<Solver>, u64)> =
        problem_set(5, 5, 2..=8, 10, 7).unwrap().into_iter().map(|p| (Arc::new(Solver::new(&p.level)), p.seed)).collect();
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
    let names: Vec<&str> = HUMANS.iter().map(|h| h.name()).collect();
    println!("| bayes, {} levels (seed 7, --per-n 10) | {} | mean |", set.len(), names.join(" | "));
    println!("|---|{}---|", "---|".repeat(HUMANS.len()));
    for (name, tuning) in variants {
        let cs = mean_c(&set, tuning);
        let cells: Vec<String> = cs.iter().map(|c| format!("{c:.3}")).collect();
        println!("| {name} | {} | {:.3} |", cells.join(" | "), cs.iter().sum::<f64>() / cs.len() as f64);
    }
}
