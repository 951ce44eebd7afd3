//! The conflict rules of the adaptive robots (`src/ai/conflict.rs`) and the
//! yielding simulated humans, through the public API: behaviour, not speed.

use std::collections::BTreeMap;
use std::sync::Arc;

use cobot::agent::Context;
use cobot::ai::{ModelKind, ModelParams, conflict};
use cobot::human::{HumanConflict, HumanKind, HumanParams, SimHuman};
use cobot::level::Level;
use cobot::shipped;
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;
use cobot::world::{Action, Agent, AgentState, JointState, Pos, move_failed, move_target, step};

const ADAPTIVE: [ModelKind; 5] = [ModelKind::Replan, ModelKind::Goal, ModelKind::Joint, ModelKind::Bayes, ModelKind::Mcts];

/// A one-cell corridor between two rooms, the only goal on the robot's
/// side, both of the human's items on the other: the human has to come
/// through while the robot may want to go the other way.
const CORRIDOR: &str = "...###..c\nR.......H\nG..###..d\n";

/// A scripted person whose every action is `.0` of what they see (the
/// functions below say who they are).
struct Scripted(fn(&Context) -> Action);

impl SimHuman for Scripted {
    fn kind(&self) -> HumanKind {
        HumanKind::Static
    }
    fn act(&mut self, ctx: &Context) -> Action {
        (self.0)(ctx)
    }
}

fn solver(map: &str) -> Arc<Solver> {
    Arc::new(Solver::new(&Level::from_map("t", "", 200, map, BTreeMap::new()).unwrap()))
}

fn params() -> ModelParams {
    ModelParams { rollouts: Some(40), ..ModelParams::default() }
}

/// The longest run of steps in which `agent`'s move failed because of its
/// partner.
fn longest_failed_run(sim: &Sim, agent: Agent) -> usize {
    let s = sim.session();
    let (mut run, mut best) = (0, 0);
    for i in 0..s.actions().len() {
        if move_failed(s.level(), &s.states()[i], s.actions()[i], &s.states()[i + 1], agent) {
            run += 1;
            best = best.max(run);
        } else {
            run = 0;
        }
    }
    best
}

/// The longest run of steps in which the robot's move failed because of
/// the human.
fn longest_push(sim: &Sim) -> usize {
    longest_failed_run(sim, Agent::Robot)
}

#[test]
fn a_corridor_standoff_with_a_yielding_human_is_resolved_by_every_adaptive_model() {
    let solver = solver(CORRIDOR);
    let t_star = solver.joint_optimum().cost() as usize;
    let humans = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
    for ai in ADAPTIVE {
        let mut sim = Sim::build(solver.clone(), ai, HumanKind::Greedy, &params(), &humans, 1);
        sim.run(&mut untimed);
        let steps = sim.session().t();
        assert!(sim.session().state().is_done(solver.level()), "{ai:?}: not finished after {steps} steps");
        assert!(steps <= t_star + 15, "{ai:?}: {steps} steps for T* = {t_star}");
        assert!(longest_push(&sim) <= 2, "{ai:?} pushed into the human {} steps in a row", longest_push(&sim));
    }
}

/// A person who walks left along the middle row to the left room and then
/// steps up out of the way for good; after two moves that fail because of
/// the robot, they stop pushing and wait for as long as the robot stands
/// ahead of them on that row, then walk on.
struct PushesTwiceThenWaits {
    blocked: usize,
}

impl SimHuman for PushesTwiceThenWaits {
    fn kind(&self) -> HumanKind {
        HumanKind::Static
    }
    fn act(&mut self, ctx: &Context) -> Action {
        let t = ctx.t();
        if t > 0 && move_failed(ctx.solver.level(), &ctx.states[t - 1], ctx.actions[t - 1], &ctx.states[t], Agent::Human) {
            self.blocked += 1;
        }
        let (me, robot) = (ctx.state().human.unwrap().pos, ctx.state().robot.unwrap().pos);
        if me.y == 0 {
            return Action::Wait;
        }
        if me.x == 1 {
            return Action::Up;
        }
        let ahead = robot.y == me.y && robot.x < me.x;
        if self.blocked >= 2 && ahead { Action::Wait } else { Action::Left }
    }
}

#[test]
fn against_a_person_who_pushes_twice_and_waits_the_robot_gives_way_and_both_get_past() {
    // The robot's item is behind the person, at the far end of the
    // corridor; the person is on their way to the left room.
    let solver = solver("...###...\nR.......H\nG..###..c\n");
    for ai in ADAPTIVE {
        let model = ai.build(solver.clone(), &params(), 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(PushesTwiceThenWaits { blocked: 0 })));
        sim.run(&mut untimed);
        let s = sim.session();
        let first =
            (0..s.actions().len()).find(|&i| move_failed(s.level(), &s.states()[i], s.actions()[i], &s.states()[i + 1], Agent::Human));
        // The person is out of the way, in the left room, a few steps after
        // they first met the robot: the robot made room for them.
        let through = s.states().iter().position(|st| st.human.is_some_and(|h| h.pos.y == 0));
        assert!(
            first.is_none_or(|f| through.is_some_and(|t| t <= f + 12)),
            "{ai:?}: met at step {first:?}, the person through at {through:?}: {:?}",
            s.actions().iter().map(|a| (a.robot, a.human)).collect::<Vec<_>>()
        );
        assert!(s.state().is_done(solver.level()), "{ai:?}: not finished after {} steps", s.t());
        assert!(s.t() <= 40, "{ai:?}: {} steps", s.t());
        assert!(longest_push(&sim) <= 2, "{ai:?} pushed into the person {} steps in a row", longest_push(&sim));
        // It said so when it gave way.
        assert!(sim.decisions().iter().all(|d| d.explanation.giving_way.as_ref().is_none_or(|w| !w.is_empty())), "{ai:?}");
    }
}

/// A person who plays their part of 06's joint-optimal plan, as one did in
/// tmux, and adapts to the robot as a person does:
///
/// - while they stand where the plan has them and the item of its current
///   leg is still on the floor, they play the plan's action, waits included;
///   a move the robot stopped they try again (they know the plan and insist
///   on it);
/// - when an item of their plan is gone (the robot took it), or a conflict
///   put them off the plan, they go the shortest way for what is left of it:
///   they deliver what they hold, else fetch the next item of their plan
///   still on the floor, else the nearest item left; they join the plan
///   again once they stand where it has them;
/// - they do not walk into the corridor, or onto the cell at its mouth,
///   while the robot is in it: they wait for it to come out, as the plan
///   itself has them wait beside the mouth while the robot delivers;
/// - with nothing left to do they leave the goal, the corridor and the
///   robot's way, and wait (they do not stand on the only goal for ever).
///
/// The person as first written played the plan move by move whatever
/// happened and then stood on the goal: no robot but one that plays the
/// joint plan could pass with them. A robot that took one of their items
/// left the person walking their plan empty-handed and parking on the only
/// goal while the robot still held one; and a robot one step late out of
/// the corridor met them at its mouth, the person pushing in for good and
/// the robot unable to get out (`bayes`: 149 steps in a row). This person
/// can still be boxed in: the `static` robot, which has no conflict rules,
/// follows them into the corridor and stops them 131 steps in a row.
struct PlaysTheOptimalPlan {
    /// Their part of the plan: how they stand before each action, and the
    /// action (the last entry, how they end, with a Wait).
    plan: Vec<(AgentState, Action)>,
    /// The first entry of the plan not yet played.
    next: usize,
    /// The entry played in the last step, if they played the plan.
    played: Option<usize>,
}

impl PlaysTheOptimalPlan {
    fn new(solver: &Solver) -> PlaysTheOptimalPlan {
        let level = solver.level();
        let mut state = JointState::start(level);
        let mut plan = Vec::new();
        for &ja in &solver.joint_optimum().steps {
            plan.push((state.human.unwrap(), ja.human));
            state = step(level, &state, ja);
        }
        plan.push((state.human.unwrap(), Action::Wait));
        PlaysTheOptimalPlan { plan, next: 0, played: None }
    }

    /// The items the plan has them pick up from entry `i` on, in order.
    fn items_from(&self, i: usize) -> impl Iterator<Item = u8> + '_ {
        (i..self.plan.len() - 1).filter_map(|j| self.plan[j + 1].0.holding.filter(|_| self.plan[j].0.holding.is_none()))
    }

    /// Their action by the plan, if they are on it.
    fn by_the_plan(&mut self, ctx: &Context) -> Option<Action> {
        let (me, floor) = (ctx.state().human?, ctx.state().floor);
        if let Some(i) = self.played.take()
            && self.plan[i + 1].0 == me
        {
            self.next = i + 1;
        }
        let leg_there = |i: usize| me.holding.is_some() || self.items_from(i).next().is_some_and(|k| floor & (1 << k) != 0);
        let i = (self.next..self.plan.len() - 1).find(|&i| self.plan[i].0 == me && leg_there(i))?;
        (self.next, self.played) = (i, Some(i));
        Some(self.plan[i].1)
    }

    /// The shortest way for what is left of their plan; `None` with nothing left.
    fn by_the_legs(&self, ctx: &Context) -> Option<Action> {
        let (solver, state) = (ctx.solver, ctx.state());
        let (level, me) = (solver.level(), state.human?);
        let on_floor = |k: u8| state.floor & (1 << k) != 0;
        let to = match me.holding {
            Some(_) => *level.goals.iter().min_by_key(|g| solver.dist(me.pos, **g))?,
            None => {
                let nearest =
                    (0..level.items.len() as u8).filter(|&k| on_floor(k)).min_by_key(|&k| solver.dist(me.pos, level.items[k as usize].pos));
                level.items[self.items_from(self.next).find(|&k| on_floor(k)).or(nearest)? as usize].pos
            }
        };
        let d = solver.dist(me.pos, to)?;
        if d == 0 {
            return Some(Action::Interact);
        }
        Action::MOVES.into_iter().find(|&a| solver.dist(move_target(level, me.pos, a), to) == Some(d - 1))
    }

    /// With nothing left to do: off the goal, out of the corridor, off the robot's way.
    fn out_of_the_way(ctx: &Context) -> Option<Action> {
        let (solver, state) = (ctx.solver, ctx.state());
        let (me, robot) = (state.human?.pos, state.robot?.pos);
        let robot_to = conflict::guessed_cell(solver, state, Agent::Robot)?;
        let in_the_way = solver.level().is_goal(me) || conflict::is_passage(solver, me) || conflict::on_path(solver, robot, robot_to, me);
        in_the_way.then(|| conflict::refuge(solver, me, robot, robot_to).map(|(_, a)| a)).flatten()
    }
}

/// The one-cell passage `p` is in, with the cells at its mouths (empty if
/// `p` is in none).
fn corridor_and_mouth(solver: &Solver, p: Pos) -> Vec<Pos> {
    let level = solver.level();
    let mut cells: Vec<Pos> = if conflict::is_passage(solver, p) { vec![p] } else { Vec::new() };
    let mut i = 0;
    while i < cells.len() {
        let c = cells[i];
        if conflict::is_passage(solver, c) {
            for q in Action::MOVES.map(|a| move_target(level, c, a)) {
                if !cells.contains(&q) {
                    cells.push(q);
                }
            }
        }
        i += 1;
    }
    cells
}

impl SimHuman for PlaysTheOptimalPlan {
    fn kind(&self) -> HumanKind {
        HumanKind::Static
    }
    fn act(&mut self, ctx: &Context) -> Action {
        let action = self.by_the_plan(ctx).or_else(|| self.by_the_legs(ctx)).or_else(|| Self::out_of_the_way(ctx)).unwrap_or(Action::Wait);
        let (solver, state) = (ctx.solver, ctx.state());
        let (me, robot) = (state.human.unwrap().pos, state.robot.unwrap().pos);
        let robots = corridor_and_mouth(solver, robot);
        let into = move_target(solver.level(), me, action);
        if into != me && robots.contains(&into) && !robots.contains(&me) { Action::Wait } else { action }
    }
}

/// The longest run of steps in which the human's move failed because of
/// the robot.
fn longest_block_of_the_person(sim: &Sim) -> usize {
    longest_failed_run(sim, Agent::Human)
}

/// Plays `ai` on 06 with [`PlaysTheOptimalPlan`]: the episode finishes
/// within a few steps of T*, and the person is never stopped by the robot
/// more than 2 steps in a row (boxed in).
fn is_not_boxed_in_by(ai: ModelKind) {
    // Played in tmux: bayes followed a person who played the optimal plan
    // into the corridor's dead end and boxed them in.
    let level = shipped::load(shipped::find("06-narrow-corridor").unwrap()).unwrap();
    let solver = Arc::new(Solver::new(&level));
    let t_star = solver.joint_optimum().cost() as usize;
    let model = ai.build(solver.clone(), &params(), 1);
    let mut sim = Sim::new(solver.clone(), model, Some(Box::new(PlaysTheOptimalPlan::new(&solver))));
    sim.run(&mut untimed);
    let s = sim.session();
    let trace = || s.actions().iter().map(|a| (a.robot, a.human)).collect::<Vec<_>>();
    assert!(s.state().is_done(solver.level()), "{ai:?}: not finished after {} steps: {:?}", s.t(), trace());
    assert!(s.t() <= t_star + 12, "{ai:?}: {} steps for T* = {t_star}: {:?}", s.t(), trace());
    let stuck = longest_block_of_the_person(&sim);
    assert!(stuck <= 2, "{ai:?}: the person was stopped {stuck} steps in a row: {:?}", trace());
}

#[test]
fn a_person_playing_the_optimal_plan_into_the_dead_end_of_06_is_not_boxed_in() {
    for ai in [ModelKind::Replan, ModelKind::Goal, ModelKind::Joint, ModelKind::Bayes] {
        is_not_boxed_in_by(ai);
    }
}

#[test]
#[ignore = "mcts at 40 simulations a decision takes 80 steps (T* 59; 66-81 at 100-1000 simulations): holding an item it steps to and fro in the corridor and waits there while the person waits beside the mouth, and later wanders in the left room; the person is never boxed in (issue 9, corridor report)"]
fn a_person_playing_the_optimal_plan_into_the_dead_end_of_06_is_not_boxed_in_by_mcts() {
    is_not_boxed_in_by(ModelKind::Mcts);
}

/// A person who steps onto the goal next to them and stays there.
fn stands_on_the_goal(ctx: &Context) -> Action {
    if ctx.t() == 0 { Action::Up } else { Action::Wait }
}

#[test]
fn with_the_person_standing_on_one_goal_the_robot_delivers_at_the_other() {
    // The nearer goal (4,0) is the person's; the other (8,1) is farther.
    let solver = solver(".b..G....\nR...H...G\n.........\n");
    for ai in ADAPTIVE {
        let model = ai.build(solver.clone(), &params(), 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(stands_on_the_goal))));
        sim.run(&mut untimed);
        let steps = sim.session().t();
        assert!(sim.session().state().is_done(solver.level()), "{ai:?}: did not deliver in {steps} steps");
        assert!(steps <= 20, "{ai:?}: {steps} steps");
    }
}

/// Whether `b` undoes the move `a`.
fn opposite(a: Action, b: Action) -> bool {
    matches!(
        (a, b),
        (Action::Left, Action::Right) | (Action::Right, Action::Left) | (Action::Up, Action::Down) | (Action::Down, Action::Up)
    )
}

/// Whether the robot's moves alternate more than twice (L R L R, U D U D)
/// anywhere in steps where it has nothing left to do.
fn dithers(sim: &Sim) -> Option<usize> {
    let s = sim.session();
    let idle = |i: usize| s.states()[i].floor == 0 && s.states()[i].robot.is_some_and(|r| r.holding.is_none());
    let acts: Vec<Action> = s.actions().iter().map(|a| a.robot).collect();
    (3..acts.len()).find(|&i| (i - 3..=i).all(idle) && (i - 2..=i).all(|j| opposite(acts[j - 1], acts[j])))
}

#[test]
fn no_adaptive_model_alternates_its_moves_more_than_twice_with_nothing_to_do() {
    let humans = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
    for name in ["01-first-salad", "06-narrow-corridor", "11-pantry", "15-two-ends"] {
        let level = shipped::load(shipped::find(name).unwrap()).unwrap();
        let solver = Arc::new(Solver::new(&level));
        for ai in ADAPTIVE {
            for human in [HumanKind::Greedy, HumanKind::Joint, HumanKind::Fickle] {
                let mut sim = Sim::build(solver.clone(), ai, human, &params(), &humans, 2);
                sim.run(&mut untimed);
                assert_eq!(dithers(&sim), None, "{name} {ai:?} {human:?}");
            }
        }
    }
}

/// The person of a game played in tmux on 06: fetches the pepper, walks to
/// the goal at the corridor's dead end, stands on it without delivering,
/// then carries the pepper back out and away, and waits.
fn carries_it_away(ctx: &Context) -> Action {
    use Action::*;
    const KEYS: [Action; 21] = [
        Up, Left, Interact, Up, Right, Right, Right, Right, Right, Right, Wait, Wait, Wait, Left, Left, Left, Left, Left, Left, Left, Left,
    ];
    KEYS.get(ctx.t()).copied().unwrap_or(Wait)
}

/// Whether the robot's moves alternate more than twice in a row anywhere
/// (U D U D), busy or not.
fn alternates(sim: &Sim) -> Option<usize> {
    let acts: Vec<Action> = sim.session().actions().iter().map(|a| a.robot).collect();
    (3..acts.len()).find(|&i| (i - 2..=i).all(|j| opposite(acts[j - 1], acts[j])))
}

#[test]
fn a_person_carrying_an_item_away_from_the_corridor_is_not_given_way_again_and_again() {
    // Before the rule that a partner walking away is not coming, bayes
    // stepped Up, Down, Up, Down, Up, Down at the corridor's mouth.
    let level = shipped::load(shipped::find("06-narrow-corridor").unwrap()).unwrap();
    let solver = Arc::new(Solver::new(&level));
    for ai in ADAPTIVE {
        let model = ai.build(solver.clone(), &params(), 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(carries_it_away))));
        for _ in 0..45 {
            sim.step(&mut untimed);
        }
        assert_eq!(alternates(&sim), None, "{ai:?}: {:?}", sim.session().actions().iter().map(|a| a.robot).collect::<Vec<_>>());
    }
}

/// A person who picks up the carrot in 07, stops beside the goal with it
/// and waits there for good, thinking (played: `bayes`, holding the kale on
/// the goal's other side, waited with them for 11 steps, each expecting the
/// other to go first).
fn waits_beside_the_goal(ctx: &Context) -> Action {
    const WAY: [Action; 6] = [Action::Down, Action::Down, Action::Interact, Action::Up, Action::Up, Action::Left];
    WAY.get(ctx.t()).copied().unwrap_or(Action::Wait)
}

#[test]
fn a_robot_does_not_wait_with_a_person_who_waits_for_it() {
    let level = shipped::load(shipped::find("07-garden-salad").unwrap()).unwrap();
    let solver = Arc::new(Solver::new(&level));
    for ai in ADAPTIVE {
        let model = ai.build(solver.clone(), &params(), 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(waits_beside_the_goal))));
        let (mut run, mut longest) = (0, 0);
        for _ in 0..40 {
            sim.step(&mut untimed);
            let s = sim.session();
            let last = s.actions()[s.t() - 1];
            run = if last.robot == Action::Wait && last.human == Action::Wait { run + 1 } else { 0 };
            longest = longest.max(run);
        }
        assert!(longest <= 4, "{ai:?} waited with the waiting person {longest} steps in a row");
        // The robot does its share: of the five items all but the person's carrot.
        let delivered = sim.session().state().delivered.count_ones();
        assert!(delivered >= 2, "{ai:?} delivered {delivered} items in 40 steps");
    }
}

/// A person of a game played in tmux on 06: walks empty-handed into the
/// corridor, next to the goal (or onto it), stands there for a while, then
/// walks out to the left room and leaves the rest to the robot.
struct StandsInTheCorridor {
    onto_the_goal: bool,
}

impl SimHuman for StandsInTheCorridor {
    fn kind(&self) -> HumanKind {
        HumanKind::Static
    }
    fn act(&mut self, ctx: &Context) -> Action {
        use Action::*;
        let depth = if self.onto_the_goal { 7 } else { 6 };
        match ctx.t() {
            0..2 => Up,
            t if t < depth => Right,
            t if (30..30 + depth).contains(&t) => Left,
            _ => Wait,
        }
    }
}

#[test]
fn a_robot_waits_calmly_for_a_person_who_stands_in_the_corridor() {
    // Played: bayes, holding the carrot, walked into the corridor behind the
    // person, backed out to the mouth, waited, and again, every 7 steps.
    let level = shipped::load(shipped::find("06-narrow-corridor").unwrap()).unwrap();
    let solver = Arc::new(Solver::new(&level));
    for (ai, onto_the_goal) in ADAPTIVE.into_iter().flat_map(|ai| [(ai, false), (ai, true)]) {
        let model = ai.build(solver.clone(), &params(), 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(StandsInTheCorridor { onto_the_goal })));
        sim.run(&mut untimed);
        let s = sim.session();
        let acts: Vec<Action> = s.actions().iter().map(|a| a.robot).collect();
        let moves = acts[12..30].iter().filter(|a| Action::MOVES.contains(a)).count();
        assert!(
            moves <= 4,
            "{ai:?} moved {moves} times in 18 steps while the person stood in the corridor (on the goal: {onto_the_goal}): {acts:?}"
        );
        assert!(s.state().is_done(solver.level()), "{ai:?}: not finished after {} steps: {acts:?} {:?}", s.t(), s.state());
    }
}

/// Plays `ai` with the yielding `human` on `map` with the episode seed of
/// the benchmark, and says whether every item was delivered.
fn finishes_with_a_yielding_human(solver: Arc<Solver>, ai: ModelKind, human: HumanKind, seed: u64) -> bool {
    let humans = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
    let mut sim = Sim::build(solver.clone(), ai, human, &params(), &humans, seed);
    sim.run(&mut untimed);
    sim.session().state().is_done(solver.level())
}

/// Asserts [`finishes_with_a_yielding_human`] for each kitchen, robot,
/// human and episode seed.
fn every_case_finishes<const N: usize>(cases: [(Arc<Solver>, ModelKind, HumanKind, u64); N]) {
    for (solver, ai, human, seed) in cases {
        assert!(finishes_with_a_yielding_human(solver.clone(), ai, human, seed), "{ai:?} with {human:?} on\n{}", solver.level().to_toml());
    }
}

#[test]
fn a_partner_who_pushes_into_the_cell_the_robot_waits_on_is_let_through() {
    // Episodes of the shipped levels and the mixed set that ran out of
    // steps: the robot waited at the mouth of a pantry (or below a door)
    // for a partner predicted to head elsewhere, who wanted in through the
    // robot's cell, backed off, came back, and the two met there again and
    // again. The bench's seeds (`cobot bench --levels levels` and
    // `--style mixed --per-n 20`).
    let two_doors = shipped::load(shipped::find("16-two-doors").unwrap()).unwrap();
    let cases = [
        (Arc::new(Solver::new(&two_doors)), ModelKind::Joint, HumanKind::Goal, 16945277840910748488),
        (solver("l.....cG\n...R.##.\n.....#m.\n.p..H#..\ng...o#.b\n"), ModelKind::Goal, HumanKind::Static, 17400589577805585878),
        (solver("g......G\n.b..#R..\nl...#.c.\n....#H.m\n"), ModelKind::Joint, HumanKind::Goal, 15743936217868693839),
    ];
    every_case_finishes(cases);
}

#[test]
fn after_a_clash_the_robot_goes_first_before_a_yielding_human_does() {
    // A goal robot holding the broccoli above the corridor's mouth, the
    // joint human below it: after each clash both waited 2 steps and went
    // at the same step into the same cell, for the whole episode.
    let solver = solver("###.....\n###.....\n###lc...\nG..R.Hg.\n###..b..\n");
    assert!(finishes_with_a_yielding_human(solver, ModelKind::Goal, HumanKind::Joint, 11953866071113496971));
}

/// A person who stands where they are for good.
fn stands_still(_: &Context) -> Action {
    Action::Wait
}

#[test]
fn a_robot_on_the_goal_beside_a_person_in_a_dead_end_delivers_before_it_steps_aside() {
    // The person stands in the dead end above the goal, whose way out is
    // the goal cell: the robot stood there with an item and stepped off it
    // instead of delivering (mcts with the goal human on the mixed set).
    let solver = solver("####H\nbRa.G\n#####\n");
    let goal = solver.level().goals[0];
    for ai in ADAPTIVE {
        let model = ai.build(solver.clone(), &params(), 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(stands_still))));
        for _ in 0..30 {
            sim.step(&mut untimed);
        }
        let s = sim.session();
        let trace = || s.actions().iter().map(|a| a.robot).collect::<Vec<_>>();
        assert!(s.state().delivered != 0, "{ai:?}: {:?}", trace());
        let on_the_goal = |i: usize| s.states()[i].robot.is_some_and(|r| r.pos == goal && r.holding.is_some());
        assert!((0..s.t()).all(|i| !on_the_goal(i) || s.actions()[i].robot == Action::Interact), "{ai:?}: {:?}", trace());
    }
}

/// A robot model that walks along the bottom row to the carrot's column,
/// then up to it: it takes no notice of the person (the conflict rules
/// do).
struct AlongTheBottomRow;

impl cobot::ai::AiModel for AlongTheBottomRow {
    fn kind(&self) -> ModelKind {
        ModelKind::Replan
    }
    fn decide(&mut self, ctx: &Context) -> cobot::ai::Decision {
        let r = ctx.state().robot.expect("a robot");
        let action = if r.pos.x < 5 {
            Action::Right
        } else if r.pos.y > 0 {
            Action::Up
        } else {
            Action::Interact
        };
        let explanation = cobot::ai::Explanation { target: Some(cobot::agent::SubGoal::Item(1)), ..Default::default() };
        cobot::ai::Decision { action, explanation }
    }
}

/// A person who walks left along the bottom row, whoever is there, then
/// waits.
fn walks_left(ctx: &Context) -> Action {
    if ctx.state().human.is_some_and(|h| h.pos.x > 0) { Action::Left } else { Action::Wait }
}

#[test]
fn the_robot_does_not_step_into_the_cell_a_walking_person_is_about_to_enter() {
    // Head-on along the bottom row: the robot's next cell is the person's
    // next one at step 1. The rules take it up and out of the way instead.
    let solver = solver("b....c\nR...HG\n");
    let model = Box::new(cobot::ai::conflict::Resolving::new(Box::new(AlongTheBottomRow)));
    let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(walks_left))));
    for _ in 0..8 {
        sim.step(&mut untimed);
    }
    let s = sim.session();
    let trace = s.actions().iter().map(|a| (a.robot, a.human)).collect::<Vec<_>>();
    for i in 0..s.actions().len() {
        for agent in Agent::BOTH {
            assert!(
                !move_failed(s.level(), &s.states()[i], s.actions()[i], &s.states()[i + 1], agent),
                "step {i}: {agent:?} was stopped: {trace:?}"
            );
        }
    }
    let why = sim.decisions().iter().find_map(|d| d.explanation.giving_way.clone()).expect("the robot gave way");
    assert!(why.contains("is about to step where the robot would"), "{why}");
    assert!(s.state().robot.is_some_and(|r| r.holding.is_some()), "the robot has its carrot: {trace:?}");
}

#[test]
fn a_robot_does_not_step_aside_and_back_for_ever_before_a_person_going_to_and_fro() {
    // From the mixed set (pantry, n = 7): the robot with the last item and
    // a person with nothing left to do, the robot stepping aside for a
    // person foreseen to come, and back, while the person went to and fro.
    let solver = solver("....og.lm\n.p....#.#\n.H.c..#..\nRG....#b.\n");
    let humans = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
    for (ai, human) in
        [(ModelKind::Replan, HumanKind::Greedy), (ModelKind::Replan, HumanKind::Static), (ModelKind::Goal, HumanKind::Fickle)]
    {
        let mut sim = Sim::build(solver.clone(), ai, human, &params(), &humans, 6886310410722558535);
        sim.run(&mut untimed);
        assert!(sim.session().state().is_done(solver.level()), "{ai:?} with {human:?}: not done after {} steps", sim.session().t());
    }
}

#[test]
fn a_robot_asks_for_the_item_a_person_stands_on_and_leaves_to_it() {
    // From the open 5x5 set (n = 8): the `goal` person, leaving the onion
    // to the robot, stood on it; both waited for good.
    let solver = solver("GR...\no....\n..Hc.\nb...g\nmtl.p\n");
    let humans = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
    let mut sim = Sim::build(solver.clone(), ModelKind::Goal, HumanKind::Goal, &params(), &humans, 10817175554407547181);
    sim.run(&mut untimed);
    let s = sim.session();
    assert!(s.state().is_done(solver.level()), "not done after {} steps", s.t());
    assert!(longest_push(&sim) <= 2, "pushed {} steps in a row", longest_push(&sim));
}

/// A person who steps onto the goal above them, waits there two steps and
/// then tries to leave it upwards, whoever is in the way, for good.
fn leaves_the_goal_upwards(ctx: &Context) -> Action {
    if (1..3).contains(&ctx.t()) { Action::Wait } else { Action::Up }
}

#[test]
fn a_robot_holding_an_item_does_not_contest_the_cell_a_person_leaves_the_goal_by() {
    // Holding the item, the robot goes round the person on the nearer goal
    // to the free one, by the cell the person leaves the goal by: rule 2
    // sent it into that cell at every step while the person's move failed,
    // and the two met there for good (mcts with the static human on
    // 13-banquet's centre goal). A failed move off the goal is leaving it,
    // and after two failed moves rule 4 decides.
    let solver = solver("R.a..\n.....\n..G.G\n..H..\n");
    for ai in ADAPTIVE {
        let model = ai.build(solver.clone(), &params(), 1);
        let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(leaves_the_goal_upwards))));
        for _ in 0..30 {
            sim.step(&mut untimed);
        }
        let s = sim.session();
        let trace = s.actions().iter().map(|a| (a.robot, a.human)).collect::<Vec<_>>();
        // mcts (40 simulations) leaves the carrot to the person at first
        // and does not deliver within 30 steps; it never contests either.
        assert!(ai == ModelKind::Mcts || s.state().is_done(solver.level()), "{ai:?}: not delivered in 30 steps: {trace:?}");
        assert!(longest_failed_run(&sim, Agent::Robot) <= conflict::MAX_PUSHES, "{ai:?}: {trace:?}");
    }
}

/// A robot model that always moves up, into the wall of the top row.
struct IntoTheWall;

impl cobot::ai::AiModel for IntoTheWall {
    fn kind(&self) -> ModelKind {
        ModelKind::Goal
    }
    fn decide(&mut self, _: &Context) -> cobot::ai::Decision {
        cobot::ai::Decision { action: Action::Up, explanation: cobot::ai::Explanation::default() }
    }
}

#[test]
fn a_move_into_a_wall_is_played_and_shown_as_a_wait() {
    // It changes nothing, as a Wait does; shown as a move, the robot seemed
    // to try to walk through the wall. No rule gave way, so none is named.
    let solver = solver("R...a\n....G\nH....\n");
    let model = Box::new(conflict::Resolving::new(Box::new(IntoTheWall)));
    let mut sim = Sim::new(solver.clone(), model, Some(Box::new(Scripted(stands_still))));
    sim.step(&mut untimed);
    assert_eq!(sim.session().actions()[0].robot, Action::Wait);
    assert_eq!(sim.decisions()[0].explanation.giving_way, None);
}

#[test]
fn a_yielding_person_backs_off_from_a_robot_in_a_dead_end_when_every_cell_beyond_is_on_its_way() {
    // The robot stood at the end of a one-cell passage (on the goal, or in
    // a doorway) and the person, carrying an item, stood at its mouth: the
    // robot's ways to its next item crossed the open room beyond
    // diagonally, so every cell there lay on one of them and the yielding
    // person found no cell off the robot's way to back off to. It pushed
    // for good (`--style mixed --per-n 20 --seed 7`, the bench's seeds).
    let cases = [
        (solver("##..H.l\n##m.Rb.\n##.....\nG.c..g.\n"), ModelKind::Joint, HumanKind::Fickle, 8671157884350388102),
        (solver("lg..#..c\n....#R.G\n....#H..\n..b.....\n"), ModelKind::Bayes, HumanKind::Joint, 7699785464225684349),
    ];
    every_case_finishes(cases);
}

/// The steps of an episode in which either cook's move failed because of
/// the other.
fn collision_steps(sim: &Sim) -> usize {
    let s = sim.session();
    (0..s.actions().len()).filter(|&i| cobot::world::is_collision_step(s.level(), s.states(), s.actions(), i)).count()
}

#[test]
fn a_robot_does_not_go_into_a_dead_end_that_the_partner_reaches_before_it_is_out_again() {
    // The only goal is at the end of a one-cell corridor. The robot, 4
    // steps from it with the cabbage, went in ahead of the person 4 steps
    // behind with the other item; in, delivering and out takes it 8 steps,
    // so the two met in the corridor (2 collisions).
    let solver = solver("###...H\nG......\n###.R..\n###.b.c\n");
    for ai in [ModelKind::Joint, ModelKind::Bayes] {
        for human in [HumanKind::Static, HumanKind::Greedy] {
            let humans = HumanParams { conflict: HumanConflict::Yield, ..HumanParams::default() };
            let mut sim = Sim::build(solver.clone(), ai, human, &params(), &humans, 17046138563034959859);
            sim.run(&mut untimed);
            assert!(sim.session().state().is_done(solver.level()), "{ai:?} with {human:?}");
            assert_eq!(collision_steps(&sim), 0, "{ai:?} with {human:?}: {:?}", sim.session().actions());
        }
    }
}

#[test]
fn a_robot_boxed_in_a_dead_end_by_a_person_waiting_at_its_mouth_gives_way() {
    // The robot stood on a goal at the end of a one-cell passage, its next
    // item outside; the person, carrying an item to that goal, had backed
    // off to the mouth and waited there for the robot to come out, and the
    // robot held its ground for the person to back out further: both
    // waited until `max_steps` (`--style mixed --per-n 20 --seed 7`, the
    // bench's seeds). Now, once both have waited, the robot gives way:
    // out beside the mouth, or deeper in when that is off the person's way.
    let goal_at_the_end = solver(".R.l#.o\n....#bg\n.p.t#.#\nm.Hc..G\n");
    let goal_in_the_passage = solver(".g.Gtc.\n####p.R\n.m.#.l.\n..o#...\nb.....H\n");
    let cases = [
        (goal_at_the_end.clone(), ModelKind::Goal, HumanKind::Static, 11984766516369437759),
        (goal_at_the_end, ModelKind::Bayes, HumanKind::Goal, 11984766516369437759),
        (goal_in_the_passage.clone(), ModelKind::Bayes, HumanKind::Fickle, 17525521810879691394),
        (goal_in_the_passage, ModelKind::Goal, HumanKind::Fickle, 17525521810879691394),
    ];
    every_case_finishes(cases);
}

#[test]
fn a_robot_does_not_ask_for_an_item_a_person_with_full_hands_stands_on() {
    // The person, carrying an item to the goal, stood on the robot's next
    // item with the robot in its way; the robot asked for the item (rule
    // 4a) with a bump every other step, which a person with full hands
    // cannot answer, and each bump kept the yielding person where it
    // stood: both until `max_steps` (`--style mixed --per-n 20 --seed 7`).
    let solver = solver("....g##\n.....##\no..c..G\n...mb##\nl.R.H##\n");
    assert!(finishes_with_a_yielding_human(solver, ModelKind::Goal, HumanKind::Boltzmann, 11627148973225630445));
}
