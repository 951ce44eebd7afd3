//! Conflicts a person sharing a narrow kitchen meets, played by every
//! adaptive model against a scripted partner: each must finish, within a
//! few steps of the best finish against that partner (found by searching
//! every robot action against the partner's script), with few failed moves.
//! Behaviour, not rules: how the robot gets there is the conflict
//! handling's (`src/ai/conflict.rs`), whatever replaces it. The
//! scenarios that no conflict handling passes yet are ignored with what
//! they measured (issue 24); `-- --ignored` runs them.

use std::collections::{BTreeMap, HashSet};
use std::sync::Arc;

use cobot::agent::Context;
use cobot::agent::solo::greedy;
use cobot::ai::{ModelKind, ModelParams};
use cobot::human::{HumanKind, SimHuman};
use cobot::level::Level;
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;
use cobot::world::{Action, Agent, JointAction, JointState, Pos, move_failed, move_target, step};

const ADAPTIVE: [ModelKind; 5] = [ModelKind::Replan, ModelKind::Goal, ModelKind::Joint, ModelKind::Bayes, ModelKind::Mcts];

/// A partner whose action depends on the state and the time only, so that
/// the best finish against it can be searched.
type Script = fn(&Solver, &JointState, usize) -> Action;

struct Scripted(Script);

impl SimHuman for Scripted {
    fn kind(&self) -> HumanKind {
        HumanKind::Static
    }
    fn act(&mut self, ctx: &Context) -> Action {
        (self.0)(ctx.solver, ctx.state(), ctx.t())
    }
}

fn solver(map: &str) -> Arc<Solver> {
    Arc::new(Solver::new(&Level::from_map("t", "", 200, map, BTreeMap::new()).unwrap()))
}

fn human(s: &JointState) -> Pos {
    s.human.unwrap().pos
}

/// A step of the partner toward `to` along a shortest path (walls only),
/// waiting when the robot stands on the next cell.
fn walk(solver: &Solver, s: &JointState, to: Pos) -> Action {
    let level = solver.level();
    let here = human(s);
    let d = |p: Pos| solver.dist(p, to).unwrap_or(u32::MAX);
    let Some(a) = Action::MOVES.into_iter().find(|&a| move_target(level, here, a) != here && d(move_target(level, here, a)) + 1 == d(here))
    else {
        return Action::Wait;
    };
    if Some(move_target(level, here, a)) == s.robot.map(|r| r.pos) { Action::Wait } else { a }
}

/// The fewest steps in which the team can finish against `script`: every
/// robot action sequence, breadth first.
fn best_finish(solver: &Solver, script: Script) -> usize {
    let level = solver.level();
    let mut layer: HashSet<JointState> = HashSet::from([JointState::start(level)]);
    for t in 0..200 {
        if layer.iter().any(|s| s.is_done(level)) {
            return t;
        }
        layer = layer
            .iter()
            .flat_map(|s| {
                let b = script(solver, s, t);
                Action::ALL.map(|a| step(level, s, JointAction::new(a, b)))
            })
            .collect();
    }
    panic!("no finish against the script within 200 steps")
}

/// Plays every adaptive model against `script` and asserts: finished,
/// within `k` steps of the best finish, at most `m` failed moves of the
/// robot.
fn holds_up(map: &str, script: Script, k: usize, m: usize) {
    let solver = solver(map);
    let best = best_finish(&solver, script);
    for ai in ADAPTIVE {
        let params = ModelParams { rollouts: Some(40), ..ModelParams::default() };
        let model = ai.build(solver.clone(), &params, 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(script))));
        sim.run(&mut untimed);
        let s = sim.session();
        let trace: Vec<(Action, Action)> = s.actions().iter().map(|a| (a.robot, a.human)).collect();
        let failed =
            (0..s.t()).filter(|&i| move_failed(s.level(), &s.states()[i], s.actions()[i], &s.states()[i + 1], Agent::Robot)).count();
        assert!(s.state().is_done(solver.level()), "{ai:?}: not finished in {} steps: {trace:?}", s.t());
        assert!(s.t() <= best + k, "{ai:?}: {} steps, the best finish against this partner {best}: {trace:?}", s.t());
        assert!(failed <= m, "{ai:?}: {failed} failed moves: {trace:?}");
    }
}

/// Head-on in a one-cell corridor: the partner walks through it to its
/// item on the robot's side and waits (never backs off) when the robot is
/// in its way.
#[test]
#[ignore = "fails today: replan 37 steps for a best finish of 26 (k = 6), with the rule cascade and with the planner of branch planner-wip (issue 24)"]
fn head_on_in_a_corridor() {
    fn through(solver: &Solver, s: &JointState, _: usize) -> Action {
        let h = s.human.unwrap();
        match h.holding {
            None if solver.level().item_at(h.pos).is_some_and(|k| s.floor & (1 << k) != 0) && h.pos.x < 4 => Action::Interact,
            None if s.floor & 1 != 0 => walk(solver, s, solver.level().items[0].pos),
            Some(_) if solver.level().is_goal(h.pos) => Action::Interact,
            Some(_) => walk(solver, s, solver.level().goals[0]),
            // Done: off the way, above the goal.
            None => walk(solver, s, Pos { x: 1, y: 0 }),
        }
    }
    holds_up("c..###...\nR.......H\nG..###..d\n", through, 6, 2);
}

/// Both carry to the goal at the end of a dead end: they cannot both be in
/// it at once.
#[test]
fn both_carrying_to_a_dead_end_goal() {
    fn carry(solver: &Solver, s: &JointState, _: usize) -> Action {
        let h = s.human.unwrap();
        let level = solver.level();
        match h.holding {
            None if h.pos == level.items[1].pos && s.floor & 2 != 0 => Action::Interact,
            None if s.floor & 2 != 0 => walk(solver, s, level.items[1].pos),
            Some(_) if level.is_goal(h.pos) => Action::Interact,
            Some(_) => walk(solver, s, level.goals[0]),
            // Done: out of the dead end, to where it started.
            None => walk(solver, s, Pos { x: 5, y: 2 }),
        }
    }
    holds_up("#####.R\nG.....c\n#####dH\n", carry, 6, 2);
}

/// The partner walks to the only goal, at the end of a dead end, and stands
/// on it until step 12; then it walks out to where it started.
#[test]
#[ignore = "fails today: replan 28 steps for a best finish of 19 (k = 6), with the rule cascade and with the planner of branch planner-wip (issue 24)"]
fn partner_parked_on_the_only_goal() {
    fn park(solver: &Solver, s: &JointState, t: usize) -> Action {
        let goal = solver.level().goals[0];
        if t < 12 { walk(solver, s, goal) } else { walk(solver, s, Pos { x: 5, y: 0 }) }
    }
    holds_up("#####H\nG....R\n#####c\n", park, 6, 2);
}

/// The partner stands on the item the robot would take first until step
/// 10, then walks away: the robot takes the other item first.
#[test]
#[ignore = "fails today: replan 29 steps for a best finish of 24 (k = 4), with the rule cascade and with the planner of branch planner-wip (issue 24)"]
fn partner_standing_on_the_item_the_robot_wants() {
    fn stand(solver: &Solver, s: &JointState, t: usize) -> Action {
        if t < 10 { walk(solver, s, solver.level().items[0].pos) } else { walk(solver, s, Pos { x: 4, y: 0 }) }
    }
    holds_up(".c..H\n.....\nR...d\n.....\nG....\n", stand, 4, 2);
}

/// The partner steps into the doorway between two rooms and back, again
/// and again, until step 10; then it goes through for its item and
/// delivers it.
#[test]
#[ignore = "fails today: replan 56 steps for a best finish of 46 (k = 6), with the rule cascade; goal 62 with the planner of branch planner-wip (issue 24)"]
fn partner_dithering_at_a_doorway() {
    fn dither(solver: &Solver, s: &JointState, t: usize) -> Action {
        let level = solver.level();
        let h = s.human.unwrap();
        if t < 10 {
            return if t.is_multiple_of(2) { walk(solver, s, Pos { x: 3, y: 1 }) } else { walk(solver, s, Pos { x: 4, y: 1 }) };
        }
        match h.holding {
            None if s.floor & 1 != 0 && h.pos == level.items[0].pos => Action::Interact,
            None if s.floor & 1 != 0 => walk(solver, s, level.items[0].pos),
            Some(_) if level.is_goal(h.pos) => Action::Interact,
            Some(_) => walk(solver, s, level.goals[0]),
            None => walk(solver, s, Pos { x: 1, y: 0 }),
        }
    }
    holds_up("c..#..d\nR.....H\nG..#..e\n", dither, 6, 2);
}

/// The partner plays its greedy solo plan and pushes on whatever the robot
/// does: only the robot can make room.
#[test]
#[ignore = "fails today: replan does not finish in 200 steps, with the rule cascade and with the planner of branch planner-wip (issue 24)"]
fn partner_who_never_gives_way() {
    fn push(solver: &Solver, s: &JointState, _: usize) -> Action {
        greedy(solver, s, Agent::Human)
    }
    holds_up("...###..c\nR.......H\nG..###..d\n", push, 8, 4);
}
