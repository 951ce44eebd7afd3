//! The AI models and simulated humans through the public API: every pairing
//! ends on every shipped level, the properties the thesis's models must
//! have, determinism, and no peeking at the human's current action.

use std::sync::Arc;

use cobot::agent::Context;
use cobot::agent::solo::greedy;
use cobot::ai::{Decision, ModelKind, ModelParams};
use cobot::human::boltzmann::Boltzmann;
use cobot::human::{HumanKind, HumanParams, SimHuman};
use cobot::level::Level;
use cobot::session::Outcome;
use cobot::shipped;
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;
use cobot::world::{Action, Agent, JointAction, JointState};

/// A fixed number of MCTS simulations: fast, and independent of the
/// machine's speed.
fn params() -> ModelParams {
    ModelParams { rollouts: Some(16), ..ModelParams::default() }
}

fn shipped_levels() -> Vec<Level> {
    shipped::LEVELS.iter().map(|l| shipped::load(l).unwrap_or_else(|e| panic!("{e}"))).collect()
}

fn play(solver: &Arc<Solver>, ai: ModelKind, human: HumanKind, seed: u64) -> Sim {
    let mut sim = Sim::build(solver.clone(), ai, human, &params(), &HumanParams::default(), seed);
    sim.run(&mut untimed);
    sim
}

#[test]
fn every_model_with_every_human_ends_on_every_shipped_level() {
    for mut level in shipped_levels() {
        // A short horizon keeps the test fast; the property (the episode
        // ends, by success or at max_steps, without panicking) is the same.
        level.max_steps = level.max_steps.min(24);
        let solver = Arc::new(Solver::new(&level));
        for &ai in ModelKind::ALL {
            for &human in HumanKind::ALL {
                let sim = play(&solver, ai, human, 7);
                let s = sim.session();
                let what = format!("{} with {} on {}", ai.name(), human.name(), level.name);
                match s.outcome() {
                    Some(Outcome::Success) => assert!(s.state().is_done(&level), "{what}"),
                    Some(Outcome::OutOfSteps) => assert_eq!(s.t(), level.max_steps as usize, "{what}"),
                    other => panic!("{what}: ended as {other:?}"),
                }
                assert_eq!(sim.decisions().len(), s.t(), "{what}: one decision per step");
                if !human.present() {
                    assert!(s.state().human.is_none(), "{what}: the human stays off the grid");
                }
            }
        }
    }
}

#[test]
fn joint_with_joint_is_perfect_on_every_shipped_level() {
    for level in shipped_levels() {
        let solver = Arc::new(Solver::new(&level));
        let t_star = solver.joint_optimum().cost() as usize;
        let sim = play(&solver, ModelKind::Joint, HumanKind::Joint, 0);
        let summary = sim.summary(t_star as u32);
        assert!(summary.success, "{}", level.name);
        assert_eq!(summary.steps, t_star, "{}: C = {}", level.name, summary.score);
        assert_eq!(summary.score, 1.0);
    }
}

#[test]
fn static_alone_takes_exactly_the_robot_solo_optimum() {
    for level in shipped_levels() {
        let solver = Arc::new(Solver::new(&level));
        let start = JointState::start(&level);
        let solo = solver.solo_cost(start.robot.as_ref().unwrap(), start.floor) as usize;
        assert_eq!(solver.solo_plan_from(&start, Agent::Robot).cost() as usize, solo);
        let sim = play(&solver, ModelKind::Static, HumanKind::None, 0);
        assert_eq!(sim.session().outcome(), Some(Outcome::Success), "{}", level.name);
        assert_eq!(sim.session().t(), solo, "{}", level.name);
    }
}

#[test]
fn the_adaptive_models_finish_with_the_humans_they_were_built_for() {
    // The thesis's pairings on its own example: they all finish, and the
    // adaptive ones at the joint optimum there.
    let level = shipped_levels().into_iter().find(|l| l.name.contains("thesis")).expect("the thesis's example ships");
    let solver = Arc::new(Solver::new(&level));
    let t_star = solver.joint_optimum().cost() as usize;
    for (ai, human) in [(ModelKind::Replan, HumanKind::Greedy), (ModelKind::Goal, HumanKind::Goal), (ModelKind::Joint, HumanKind::Goal)] {
        let sim = play(&solver, ai, human, 0);
        assert_eq!(sim.session().outcome(), Some(Outcome::Success), "{} + {}", ai.name(), human.name());
        assert_eq!(sim.session().t(), t_star, "{} + {}", ai.name(), human.name());
    }
}

#[test]
fn the_same_seed_gives_the_same_episode() {
    let levels = shipped_levels();
    let mut some_seed_mattered = false;
    for level in levels.iter().take(4) {
        let solver = Arc::new(Solver::new(level));
        for &ai in ModelKind::ALL {
            for human in [HumanKind::Boltzmann, HumanKind::Random, HumanKind::Goal] {
                let a = play(&solver, ai, human, 11);
                let b = play(&solver, ai, human, 11);
                assert_eq!(a.session().actions(), b.session().actions(), "{} + {}", ai.name(), human.name());
                assert_eq!(a.decisions(), b.decisions(), "{} + {}", ai.name(), human.name());
                let c = play(&solver, ai, human, 12);
                some_seed_mattered |= c.session().actions() != a.session().actions();
            }
        }
    }
    assert!(some_seed_mattered, "the seed feeds the random humans");
}

/// A human who plays its greedy policy, except one chosen action at step `k`.
struct Scripted {
    k: usize,
    at_k: Action,
}

impl SimHuman for Scripted {
    fn kind(&self) -> HumanKind {
        HumanKind::Greedy
    }
    fn act(&mut self, ctx: &Context) -> Action {
        if ctx.t() == self.k { self.at_k } else { greedy(ctx.solver, ctx.state(), Agent::Human) }
    }
}

#[test]
fn the_ai_never_sees_the_human_action_it_is_deciding_against() {
    // Six episodes that differ only in the human's action at step k. Every
    // decision up to and including step k must be the same in all six: the
    // robot decides step k before (and without) the human's action of step
    // k. The decisions after k do differ for some model, which shows the
    // models read the history: an AI (or a runner) that let it see the
    // current action would already differ at step k.
    let levels = shipped_levels();
    let mut reacts = false;
    for level in levels.iter().take(5) {
        let solver = Arc::new(Solver::new(level));
        for &ai in ModelKind::ALL {
            for k in [0usize, 2, 3] {
                let runs: Vec<(Vec<Decision>, Vec<JointAction>)> = Action::ALL
                    .iter()
                    .map(|&at_k| {
                        let model = ai.build(solver.clone(), &params(), 3);
                        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted { k, at_k })));
                        for _ in 0..k + 4 {
                            sim.step(&mut untimed);
                        }
                        (sim.decisions().to_vec(), sim.session().actions().to_vec())
                    })
                    .collect();
                let upto = (k + 1).min(runs[0].0.len());
                for (d, _) in &runs[1..] {
                    assert_eq!(
                        d[..upto],
                        runs[0].0[..upto],
                        "{} on {}: decision at step {k} depends on the human's action",
                        ai.name(),
                        level.name
                    );
                }
                reacts |= runs.iter().any(|(d, _)| d[upto..] != runs[0].0[upto..]);
            }
        }
    }
    assert!(reacts, "some model reacts to the human's past actions");
}

#[test]
fn boltzmann_prefers_optimal_actions_and_flattens_at_beta_zero() {
    let level = shipped_levels().remove(0);
    let solver = Solver::new(&level);
    let states = [JointState::start(&level)];
    let ctx = Context { solver: &solver, states: &states, actions: &[] };
    let p = Boltzmann::new(2.0, 0).probabilities(&ctx);
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    let s = cobot::agent::solo::SoloState::of(&states[0], Agent::Human).unwrap();
    let optimal: Vec<Action> = s.optimal_actions(&solver).collect();
    assert!(!optimal.is_empty());
    for a in Action::ALL {
        let pa = p[a.index()];
        if optimal.contains(&a) {
            // exp(2) times any action that makes no progress.
            assert!(pa > 0.2, "{a}: {pa}");
        } else {
            assert!(pa < 0.1, "{a}: {pa}");
        }
    }
    let flat = Boltzmann::new(0.0, 0).probabilities(&ctx);
    assert!(flat.iter().all(|&x| (x - 1.0 / 6.0).abs() < 1e-12));
}

// ---- the thesis's models as written ------------------------------------------

fn level_of(map: &str) -> Level {
    Level::from_map("t", "", 60, map, Default::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn simple_multi_agent_plays_its_t0_plan_literally_even_when_the_item_is_gone() {
    // The human takes the garlic first, which the robot's own plan picks up
    // second (`cobot gen --items 4 --size 5x4 --seed 3`). Without collisions
    // nobody blocks anybody.
    let level = level_of("H....\ng....\nbRc..\n.G..l").with_collisions(cobot::world::Collisions::None, "t").unwrap();
    let solver = Arc::new(Solver::new(&level));
    let start = JointState::start(&level);
    let plan = cobot::agent::solo::SoloState::of(&start, Agent::Robot).unwrap().greedy_plan(&solver);
    for (ai, literal) in [(ModelKind::Static, true), (ModelKind::StaticSkip, false)] {
        let sim = play(&solver, ai, HumanKind::Static, 0);
        assert_eq!(sim.session().outcome(), Some(Outcome::Success), "{}", ai.name());
        let robot: Vec<Action> = sim.session().actions().iter().map(|a| a.robot).collect();
        let n = robot.len().min(plan.len());
        assert_eq!(robot[..n] == plan[..n], literal, "{}: robot {robot:?}, its T=0 plan {plan:?}", ai.name());
    }
}

#[test]
fn simple_multi_agent_does_not_retry_a_blocked_move() {
    // Under block, a move into the partner fails and the literal plan goes on
    // from the wrong cell: the robot's actions are still its T=0 plan.
    let level = level_of("R.H..\n.....\nb...G");
    let solver = Arc::new(Solver::new(&level));
    let start = JointState::start(&level);
    let plan = cobot::agent::solo::SoloState::of(&start, Agent::Robot).unwrap().greedy_plan(&solver);
    let sim = play(&solver, ModelKind::Static, HumanKind::Static, 0);
    let robot: Vec<Action> = sim.session().actions().iter().map(|a| a.robot).collect();
    let n = robot.len().min(plan.len());
    assert_eq!(robot[..n], plan[..n]);
    assert!(robot[n..].iter().all(|&a| a == Action::Wait), "then it waits");
}

#[test]
fn replan_predicts_by_least_commitment_unless_told_to_use_the_first_plan() {
    use cobot::ai::replan::{ReplanPrediction, Replanning};
    // The human (bottom right) can reach the carrot (top left) going Up or
    // Left first: both start optimal plans.
    let level = level_of("c...R\n.....\n....H\nG....");
    let solver = Solver::new(&level);
    let start = JointState::start(&level);
    let ctx = Context { solver: &solver, states: &[start], actions: &[] };
    let lc = Replanning::new(Agent::Robot, ReplanPrediction::LeastCommitment).predict(&ctx, false);
    let actions: Vec<Action> = lc.iter().map(|(a, _)| *a).collect();
    assert!(actions.contains(&Action::Up) && actions.contains(&Action::Left), "{lc:?}");
    assert!((lc.iter().map(|(_, p)| p).sum::<f64>() - 1.0).abs() < 1e-9);
    assert!(lc.iter().all(|(_, p)| *p > 0.0 && *p < 1.0));
    let first = Replanning::new(Agent::Robot, ReplanPrediction::FirstPlan).predict(&ctx, false);
    assert_eq!(first, vec![(greedy(&solver, &start, Agent::Human), 1.0)]);
    // The recorded prediction is the most likely action.
    let d = Replanning::new(Agent::Robot, ReplanPrediction::LeastCommitment).decide(&ctx);
    let mode = lc.iter().fold((Action::Wait, 0.0), |b, &(a, p)| if p > b.1 { (a, p) } else { b }).0;
    assert_eq!(d.explanation.predicted_action, Some(mode));
}

#[test]
fn joint_takes_over_the_item_its_plan_gave_a_partner_who_waits() {
    // Robot and human are as far from the carrot: the joint plan gives it to
    // the human, the `goal` human leaves it to the robot, and both used to
    // wait until max_steps. The last three are the failures of `cobot bench
    // --per-n 300` (seeds 15063478033673310263, 1383818118529485399,
    // 7612562080118821124 of `cobot gen --items N`).
    let maps = [
        ".....\n.....\n.....\n...H.\n..RGc",
        ".....\nR....\n.....\nHb...\n...Gc",
        "H....\nG..R.\nl.c..\n.....\ng...b",
        "cG.HR\n.....\n...b.\n.....\n.....",
    ];
    for map in maps {
        let level = level_of(map);
        let solver = Arc::new(Solver::new(&level));
        for resolve_conflicts in [false, true] {
            let model = ModelParams { resolve_conflicts, ..params() };
            let mut sim = Sim::build(solver.clone(), ModelKind::Joint, HumanKind::Goal, &model, &HumanParams::default(), 0);
            sim.run(&mut untimed);
            let s = sim.session();
            assert_eq!(s.outcome(), Some(Outcome::Success), "{map:?}, resolve_conflicts {resolve_conflicts}: {:?}", s.actions());
            assert!(s.t() <= 2 * solver.joint_optimum().cost() as usize + 2, "{map:?}: {} steps", s.t());
        }
    }
}

#[test]
fn joint_says_what_it_heads_for_and_expects_at_every_step_of_a_conflict() {
    // On 06 and 16 the greedy human walks into the robot again and again:
    // every step off the plan (a collision answered, a detour, a step of
    // its own) still names the robot's target and the human's sub-goal
    // (before, such steps named nothing).
    for name in ["06-narrow-corridor", "16-two-doors"] {
        let solver = Arc::new(Solver::new(&shipped::load(shipped::find(name).unwrap()).unwrap()));
        let sim = play(&solver, ModelKind::Joint, HumanKind::Greedy, 0);
        let session = sim.session();
        let (states, actions) = (session.states(), session.actions());
        let mut failed_moves = 0;
        for (t, d) in sim.decisions().iter().enumerate() {
            let s = &states[t];
            let (r, h) = (s.robot.unwrap(), s.human.unwrap());
            let e = &d.explanation;
            if s.floor != 0 || r.holding.is_some() {
                assert!(e.target.is_some(), "{name} T={t}: {e:?}");
            }
            if s.floor != 0 || h.holding.is_some() {
                assert!(e.predicted_goal.is_some(), "{name} T={t}: {e:?}");
            }
            if t > 0 && states[t - 1].human.unwrap().pos == h.pos && Action::MOVES.contains(&actions[t - 1].human) {
                failed_moves += 1;
            }
        }
        assert!(failed_moves > 0, "{name}: no conflict to explain");
    }
}
