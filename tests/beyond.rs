//! Beyond the thesis (issue 6): the `bayes` belief follows a rational human
//! and a fickle one, `mcts` is deterministic with `rollouts`, and both models
//! finish every shipped level with every simulated human.

use std::collections::BTreeMap;
use std::sync::Arc;

use cobot::agent::{Context, SubGoal};
use cobot::ai::bayes::{Belief, BeliefParams, Prior};
use cobot::ai::human_model::is_open;
use cobot::ai::{ModelKind, ModelParams};
use cobot::human::fickle::Fickle;
use cobot::human::{HumanKind, HumanParams};
use cobot::level::Level;
use cobot::shipped;
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;
use cobot::world::{Action, JointAction, JointState, move_target, step};

fn shipped_levels() -> Vec<Level> {
    shipped::LEVELS.iter().map(|l| shipped::load(l).unwrap_or_else(|e| panic!("{e}"))).collect()
}

/// The first move (in `Action::MOVES` order) on a shortest path to `to`.
fn toward(solver: &Solver, from: cobot::Pos, to: cobot::Pos) -> Action {
    let d = solver.dist(from, to).expect("validated levels are connected");
    Action::MOVES.into_iter().find(|&a| solver.dist(move_target(solver.level(), from, a), to) == Some(d - 1)).expect("a step closer exists")
}

/// The human alone (robot off the grid) walks a shortest path to item `k`;
/// returns the belief when it stands on the item, before picking it up.
fn walk_to(solver: &Solver, k: u8, params: BeliefParams) -> Belief {
    let level = solver.level();
    let mut state = JointState::start_solo(level, cobot::Agent::Human);
    let mut belief = Belief::new(solver, &state, params);
    let target = level.items[k as usize].pos;
    while state.human.unwrap().pos != target {
        let a = toward(solver, state.human.unwrap().pos, target);
        let next = step(level, &state, JointAction::new(Action::Wait, a));
        belief.observe(solver, &state, a, &next);
        state = next;
    }
    belief
}

#[test]
fn the_posterior_concentrates_on_a_rational_humans_goal_on_every_shipped_level() {
    let (mut cases, mut strict) = (0, 0);
    for level in shipped_levels() {
        let solver = Solver::new(&level);
        for k in 0..level.n_items() as u8 {
            let belief = walk_to(&solver, k, BeliefParams::default());
            let p = belief.p(SubGoal::Item(k));
            let best = belief.probs().iter().map(|(_, p)| *p).fold(0.0, f64::max);
            // An item farther along the same shortest paths is as consistent
            // with what was seen; it may tie, never win.
            assert!(p >= best - 1e-9, "{}: walking to item {k}, belief {:?}", level.name, belief.probs());
            // Ties only with items the walk could still be heading for: k
            // lies on a shortest path from the start to them.
            let (start, at) = (level.human_start, level.items[k as usize].pos);
            for &(g, q) in belief.probs() {
                if let (SubGoal::Item(j), true) = (g, g != SubGoal::Item(k) && q >= p - 1e-9) {
                    let there = level.items[j as usize].pos;
                    let on_the_way =
                        solver.dist(start, at).unwrap() + solver.dist(at, there).unwrap() == solver.dist(start, there).unwrap();
                    assert!(on_the_way, "{}: walking to item {k}, item {j} is as likely: {:?}", level.name, belief.probs());
                }
            }
            cases += 1;
            strict += (belief.most_likely() == Some(SubGoal::Item(k))) as usize;
        }
    }
    assert!(cases >= 50, "{cases}");
    assert!(strict * 10 >= cases * 8, "the true goal is the single most likely in only {strict} of {cases} walks");
}

#[test]
fn the_posterior_recovers_after_a_change_of_mind() {
    // Carrot far left, lettuce far right; the human first heads for the
    // carrot, then turns to the lettuce.
    let level = Level::from_map("t", "", 200, "c.....l\n.......\n...H...\n.......\nR.....G\n", BTreeMap::new()).unwrap();
    let solver = Solver::new(&level);
    let (carrot, lettuce) = (SubGoal::Item(0), SubGoal::Item(1));
    let walk = |switch: f64, prior: Prior| -> Vec<Belief> {
        let mut state = JointState::start_solo(&level, cobot::Agent::Human);
        let mut belief = Belief::new(&solver, &state, BeliefParams { switch, prior, ..BeliefParams::default() });
        let mut trace = Vec::new();
        for a in [Action::Left, Action::Left, Action::Right, Action::Right, Action::Right, Action::Right] {
            let next = step(&level, &state, JointAction::new(Action::Wait, a));
            belief.observe(&solver, &state, a, &next);
            state = next;
            trace.push(belief.clone());
        }
        trace
    };
    for prior in [Prior::Nearest, Prior::Uniform] {
        let (rigid, fickle) = (walk(0.0, prior), walk(0.1, prior));
        for trace in [&rigid, &fickle] {
            assert_eq!(trace[1].most_likely(), Some(carrot), "{prior:?}: {:?}", trace[1].probs());
            assert_eq!(trace[5].most_likely(), Some(lettuce), "{prior:?}: {:?}", trace[5].probs());
            assert!(trace[5].p(lettuce) > 0.9, "{prior:?}: {:?}", trace[5].probs());
            let recovered = trace.iter().skip(2).position(|b| b.most_likely() == Some(lettuce)).map(|i| i + 1);
            assert!(recovered.is_some_and(|steps| steps <= 3), "{prior:?}: {recovered:?}");
        }
        if prior == Prior::Uniform {
            // Mixing toward the prior is what lets the belief leave a goal
            // it was sure of: right after the turn it believes the new goal
            // sooner. (With the `nearest` prior the mixing target is
            // about the belief itself, so there it changes little.)
            for t in 2..4 {
                assert!(fickle[t].p(lettuce) > rigid[t].p(lettuce), "step {t}: {} vs {}", fickle[t].p(lettuce), rigid[t].p(lettuce));
            }
        }
    }
}

#[test]
fn the_posterior_follows_the_fickle_human_on_every_shipped_level() {
    // The fickle human alone; each time it is about to pick up its item, is
    // that item the belief's most likely goal?
    let (mut pickups, mut predicted) = (0, 0);
    for level in shipped_levels() {
        let solver = Arc::new(Solver::new(&level));
        for seed in 0..3 {
            let mut human = Fickle::new(solver.clone(), 0.1, seed);
            let mut states = vec![JointState::start_solo(&level, cobot::Agent::Human)];
            let mut actions: Vec<JointAction> = Vec::new();
            let mut belief = Belief::new(&solver, &states[0], BeliefParams::default());
            while !states.last().unwrap().is_done(&level) && actions.len() < level.max_steps as usize {
                let ctx = Context { solver: &solver, states: &states, actions: &actions };
                let a = human.act_with(&ctx);
                let s = *ctx.state();
                let h = s.human.unwrap();
                if a == Action::Interact
                    && h.holding.is_none()
                    && level.item_at(h.pos).is_some_and(|k| is_open(&h, s.floor, SubGoal::Item(k)))
                {
                    pickups += 1;
                    predicted += (belief.most_likely() == human.target()) as usize;
                }
                let ja = JointAction::new(Action::Wait, a);
                let next = step(&level, &s, ja);
                belief.observe(&solver, &s, a, &next);
                states.push(next);
                actions.push(ja);
            }
            assert!(states.last().unwrap().is_done(&level), "{}: the fickle human alone did not finish", level.name);
        }
    }
    assert!(pickups > 100, "{pickups}");
    assert!(predicted * 10 >= pickups * 8, "the fickle human's item was predicted at only {predicted} of {pickups} pick-ups");
}

fn play(level: &Level, ai: ModelKind, human: HumanKind, params: &ModelParams, seed: u64) -> Sim {
    let solver = Arc::new(Solver::new(level));
    let mut sim = Sim::build(solver, ai, human, params, &HumanParams::default(), seed);
    sim.run(&mut untimed);
    sim
}

#[test]
fn mcts_with_rollouts_is_deterministic_for_a_seed() {
    let params = ModelParams { rollouts: Some(150), ..ModelParams::default() };
    let levels = shipped_levels();
    for level in levels.iter().take(4) {
        let a = play(level, ModelKind::Mcts, HumanKind::Boltzmann, &params, 11);
        let b = play(level, ModelKind::Mcts, HumanKind::Boltzmann, &params, 11);
        assert_eq!(a.session().actions(), b.session().actions(), "{}", level.name);
        assert_eq!(a.decisions(), b.decisions(), "{}", level.name);
        let visits: u32 = a.decisions()[0].explanation.action_values.iter().map(|v| v.visits).sum();
        assert_eq!(visits, 150);
    }
    // A different seed draws different simulations (visit counts differ
    // somewhere), though it may well play the same moves.
    let level = &levels[2];
    let a = play(level, ModelKind::Mcts, HumanKind::Boltzmann, &params, 11);
    let c = play(level, ModelKind::Mcts, HumanKind::Boltzmann, &params, 12);
    assert_ne!(a.decisions(), c.decisions());
}

/// The level where simulated partners deadlock. In its one-wide corridor
/// two cooks cannot pass; the relaxed value of `bayes` and `mcts` cannot
/// see that, and neither can the simulated humans, so the pair meets head
/// to head until `max_steps` (the thesis models do the same there; only
/// `joint` with the `joint` human plays it through).
const DEADLOCK_LEVEL: &str = "Narrow corridor";

#[test]
fn bayes_and_mcts_finish_every_shipped_level_with_every_simulated_human() {
    // Every episode ends without a panic, with a belief that sums to 1 and a
    // prediction. Each delivers everything, except with the `random` human
    // (who may hold an item forever), the `static` human (a literal T=0
    // plan: once a move is blocked it may end holding an item off the goal)
    // and on the deadlock level.
    let params = ModelParams { rollouts: Some(30), ..ModelParams::default() };
    let mut failures = Vec::new();
    for level in shipped_levels() {
        for &human in HumanKind::ALL {
            for ai in [ModelKind::Bayes, ModelKind::Mcts] {
                let sim = play(&level, ai, human, &params, 3);
                let d = &sim.decisions()[0].explanation;
                if human.present() {
                    let total: f64 = d.belief.iter().map(|(_, p)| p).sum();
                    assert!((total - 1.0).abs() < 1e-9, "{} {ai:?} {human:?}: belief sums to {total}", level.name);
                    assert!(d.predicted_goal.is_some() && d.predicted_action.is_some());
                }
                let excused = matches!(human, HumanKind::Random | HumanKind::Static) || (level.name == DEADLOCK_LEVEL && human.present());
                if !excused && !sim.session().state().is_done(&level) {
                    failures.push(format!("{} {} {}", level.name, ai.name(), human.name()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "did not deliver everything: {failures:#?}");
}
