//! Conflict resolution: the one place where every adaptive robot (`replan`,
//! `goal`, `joint`, `bayes`, `mcts`) checks the action its model chose
//! against the partner, and gives way when the two are in each other's way.
//!
//! [`Resolving`] wraps a model and looks at its decision through these
//! rules, in this order (the first that applies decides). Before them, a
//! move into a wall or off the grid becomes the `Wait` it amounts to.
//!
//! 1. **Giving way** (kept until it is over): walk to the chosen cell off the
//!    partner's predicted path and wait there. It ends once the partner has
//!    moved and is no longer on any shortest path from the robot to its
//!    target (it has passed), once the robot has stood there [`OFFER`]
//!    steps and the partner stood still for [`PATIENCE`] steps (the partner
//!    waits for the robot: go), or after [`MAX_GIVE_WAY`] steps. When the
//!    walk there fails [`MAX_PUSHES`] times in a row (the partner heads for
//!    the same cell), the robot waits instead. When the partner's move into
//!    the cell the robot waits on has just failed, the partner needs that
//!    cell, whatever it was predicted to head for: the robot waits
//!    elsewhere, off the way from the partner through its cell to the cell
//!    beyond.
//! 2. **Goal taken**: holding an item, with the partner standing on the
//!    nearest goal cell for a second step (by choice: one whose move off it
//!    has just failed is leaving it), the robot delivers to the nearest
//!    free goal instead, walking around the partner; after [`MAX_PUSHES`]
//!    failed moves in a row rule 4 decides instead.
//! 3. **Done**: with nothing left on the floor and nothing in hand, the
//!    robot leaves the goal cells, the one-cell passages and the partner's
//!    predicted path, to the nearest cell that is none of these, and waits.
//!
//!    After rule 3 (and rule 4's making room, below), rule 4a, **asking
//!    for the item**: a partner with free hands who stands on the item the
//!    robot heads for, for [`PATIENCE`] steps, without picking it up, is
//!    asked for it: a step up to it, at most
//!    [`MAX_PUSHES`] in a row.
//! 4. **Standoff**: the robot never pushes into its partner more than
//!    [`MAX_PUSHES`] steps in a row. After that many failed moves (or after
//!    one in the last [`HEAD_ON_WINDOW`] steps, head-on in a one-cell
//!    passage, or after as many within [`CONTEST_WINDOW`] steps, when a move
//!    next to the partner counts too) a move that would push again is
//!    replaced: by the way around the partner when one exists (kept while
//!    the partner stays where it stood), else
//!    by giving way (rule 1) to the nearest cell off the partner's predicted
//!    path (backing out of the passage), else by `Wait`. A partner whose
//!    move into the cell the robot stands on has just failed, with no way
//!    around it, needs that cell whatever it was predicted to head for: the
//!    robot gives way at once, off the partner's line through its cell.
//! 5. **Passage**: the robot does not step into a one-cell passage (or dead
//!    end) where the partner needs a cell of the robot's own way through it:
//!    the partner stands on it, or will reach it within [`IMMINENT`] steps
//!    and before the robot can be out again (on the way to its sub-goal,
//!    from its item to the nearest goal, or with nothing left to do, out of
//!    the passage). When the sub-goals of both lie in the passage (one dead
//!    end to a goal, both carrying), the partner's whole way counts, not
//!    only its next [`IMMINENT`] steps: the robot waits for a partner who
//!    reaches its way before the robot is in, done and out again. It
//!    waits, or gives way when it stands on the partner's way. A partner whose last move took it away from the cell it heads
//!    for is not coming (it does not need the passage yet). A partner who
//!    stood still while the robot waited for it waits
//!    for the robot: it is not waited for again for [`MAX_GIVE_WAY`] steps
//!    while it stands still. Inside a passage, when the partner deeper in
//!    has to pass the robot and has nowhere to wait off the robot's way (a
//!    dead end), the robot backs out; with its target outside a passage
//!    that the partner is in or about to enter, it heads out, and holds its
//!    ground (waits) when the partner is in the way: only the partner can
//!    back out. Once both have stood still [`PATIENCE`] steps that way (the
//!    partner waits at the mouth for the robot), it gives way (rule 1):
//!    beside the mouth, or deeper in when that is off the partner's way. A
//!    partner who has pushed [`HOLD_AGAINST`] times in a row is left to the
//!    model. Standing still at the mouth of a passage that the
//!    partner is in and will come out through, the robot gives way (unless
//!    it is about to pick up or deliver there: that takes one step).
//!
//!    Before rule 6, rule 6a, **a clash ahead**: the robot does not step into the cell a walking
//!    partner is about to enter (the first cells of its shortest ways to
//!    where it heads, as the model predicts or as its greedy solo plan has
//!    it, else straight on), nor into its cell while it comes into the
//!    robot's, nor stands in its way: it takes the step nearest to its
//!    target that clashes with none (also on its way out of the way with
//!    nothing to do, rule 3). A partner who did not step where it was
//!    foreseen to is left alone by this rule for [`MAX_GIVE_WAY`] steps.
//! 6. **Both waiting**: when both cooks have stood still for [`PATIENCE`]
//!    steps (one step, [`PATIENCE_AFTER_CLASH`], when the robot's move
//!    failed because of the partner within [`CONTEST_WINDOW`] steps) and
//!    the model would wait again, the robot goes first. A robot
//!    whose model leaves every item left to the partner takes one itself
//!    after [`IDLE_PARTNER`] such steps.
//! 7. **No dithering**: a move that does not bring the robot closer to its
//!    target and would undo the move before last (Left, Right, Left) is a
//!    `Wait`: idle moves are `Wait` or monotone.
//!
//! `joint` follows its exact joint plan, which already schedules both cooks
//! around each other, as long as the partner plays along: the rules apply
//! to it for [`MAX_GIVE_WAY`] steps from a collision or from a step in
//! which the partner did otherwise than the plan predicted, and while the
//! partner stands still in a one-cell passage on the robot's only way or on
//! the goal the robot carries an item to. On the plan, rule 6a still
//! applies once the partner has left the plan at all in the episode (a
//! partner who never has, such as the `joint` human, keeps C = 1).
//!
//! The partner's *predicted path* is every cell on some shortest path from
//! the partner to the cell of its predicted sub-goal (the model's
//! explanation, else the partner's greedy solo sub-goal; with none, the
//! nearest cell out of the passage it is in: [`guessed_cell`]). A *one-cell
//! passage* cell is floor with walls or the grid's edge on both sides
//! across one axis. Whenever a rule changes the action, the explanation's
//! `giving_way` says which rule and why. Under `collisions = "none"` two
//! cooks cannot be in each other's way and nothing changes.

use std::collections::VecDeque;

use crate::agent::solo::{SoloState, joint, last_action, step_around, subgoal_cell, was_blocked};
use crate::agent::{Context, SubGoal};
use crate::ai::{AiModel, Decision, ModelKind};
use crate::grid::Collisions;
use crate::solver::Solver;
use crate::world::{Action, Agent, JointState, Pos, move_target, step};

/// The most consecutive failed moves into the partner before the robot
/// stops pushing.
pub const MAX_PUSHES: usize = 2;
/// The longest the robot keeps giving way, in steps.
pub const MAX_GIVE_WAY: usize = 10;
/// Steps the robot waits at its give-way cell for a partner who stands
/// still before it goes on (the partner is waiting for it).
pub const PATIENCE: usize = 2;
/// Steps both cooks have stood still after which the robot goes first
/// when its move has just failed because of the partner: one step less
/// than a yielding human waits for a waiting robot
/// ([`crate::human::yielding::ROBOT_WAITS`]). Both going after
/// [`PATIENCE`] steps, they met in the same cell every third step.
pub const PATIENCE_AFTER_CLASH: usize = 1;
/// Steps the robot stands at its give-way cell, offering the way, before a
/// partner who stood still meanwhile is taken to wait for the robot: one
/// more than a yielding human waits for a robot that waits for it
/// ([`crate::human::yielding::ROBOT_WAITS`]), so that the two do not both
/// go at the same step (they met again and again at a goal).
pub const OFFER: usize = 3;
/// Steps both cooks stand still, the robot with nothing to do and items
/// left, before the robot takes one itself (rule 6): twice [`OFFER`], long
/// enough for a person to show that they are not about to take it.
pub const IDLE_PARTNER: usize = 2 * OFFER;
/// Failed moves of the partner into the robot in a row after which the
/// robot, holding its ground in a passage, stops waiting for it to back out.
pub const HOLD_AGAINST: usize = 4;
/// Steps back over which [`MAX_PUSHES`] failed moves, not in a row, also
/// make a standoff.
pub const CONTEST_WINDOW: usize = 6;
/// Failed moves of the robot within [`BACK_OFF_WINDOW`] steps after which,
/// both waiting, it lets the partner go first (rule 6).
pub const BACK_OFF_CLASHES: usize = 3;
/// The steps over which [`BACK_OFF_CLASHES`] are counted.
pub const BACK_OFF_WINDOW: usize = 4 * CONTEST_WINDOW;
/// Steps back in which one failed move head-on in a passage counts.
pub const HEAD_ON_WINDOW: usize = 2;
/// A partner this many steps or fewer from a passage is about to enter it:
/// the robot waits for it.
pub const IMMINENT: u32 = 3;

/// Why the robot gives way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    /// Head-on with the partner, or pushing into it with no way around.
    Standoff,
    /// The partner stands on the nearest goal: another goal is used.
    GoalTaken,
    /// Nothing left to do: out of the partner's way.
    Done,
    /// The partner needs a one-cell passage the robot was about to enter.
    Passage,
    /// The partner stands in the way: the robot walks around it (`cell` is
    /// the partner's cell) for as long as it stays there.
    Around,
}

/// A move the robot has committed to: walk to `cell` and wait there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct GiveWay {
    cell: Pos,
    reason: Reason,
    started: usize,
}

/// Whether `p` is floor in a one-cell passage: walls or the edge on both
/// sides across one axis (a dead end counts).
pub fn is_passage(solver: &Solver, p: Pos) -> bool {
    let level = solver.level();
    if level.is_wall(p) {
        return false;
    }
    let shut = |a: Action| move_target(level, p, a) == p;
    (shut(Action::Left) && shut(Action::Right)) || (shut(Action::Up) && shut(Action::Down))
}

/// Whether `c` lies on some shortest path from `from` to `to`.
pub fn on_path(solver: &Solver, from: Pos, to: Pos, c: Pos) -> bool {
    match (solver.dist(from, c), solver.dist(c, to), solver.dist(from, to)) {
        (Some(a), Some(b), Some(d)) => a + b == d,
        _ => false,
    }
}

/// Breadth-first from `from` around the cell `avoid`: the nearest cell that
/// satisfies `good` (ties: first found in [`Action::MOVES`] order) and the
/// first move toward it (`Wait` when `from` itself is good).
pub fn nearest(solver: &Solver, from: Pos, avoid: Pos, good: impl Fn(Pos) -> bool) -> Option<(Pos, Action)> {
    let level = solver.level();
    if good(from) {
        return Some((from, Action::Wait));
    }
    let mut first = vec![None; level.cells()];
    let mut seen = vec![false; level.cells()];
    seen[level.index(from)] = true;
    let mut queue = VecDeque::from([from]);
    while let Some(p) = queue.pop_front() {
        for a in Action::MOVES {
            let q = move_target(level, p, a);
            if q == avoid || seen[level.index(q)] {
                continue;
            }
            seen[level.index(q)] = true;
            let f = if p == from { a } else { first[level.index(p)].expect("set when queued") };
            first[level.index(q)] = Some(f);
            if good(q) {
                return Some((q, f));
            }
            queue.push_back(q);
        }
    }
    None
}

/// The nearest cell for `me` at `from` to wait in off the partner's path
/// (from `partner` to `partner_to`), reached around the partner: not on
/// that path, and not a goal when that can be helped; and the first move
/// there. (An alcove off the path will do: the partner passes it by.)
pub fn refuge(solver: &Solver, from: Pos, partner: Pos, partner_to: Pos) -> Option<(Pos, Action)> {
    let level = solver.level();
    let clear = |c: Pos| c != partner && !on_path(solver, partner, partner_to, c);
    nearest(solver, from, partner, |c| clear(c) && !level.is_goal(c)).or_else(|| nearest(solver, from, partner, clear))
}

/// Where to wait beside the partner's way when every cell near is on some
/// shortest path of the partner (an open room it crosses diagonally, so
/// [`refuge`] finds nothing): the nearest cell, reached around the partner,
/// that is no goal and no one-cell passage and that the partner can pass
/// by, keeping a shortest way around it; and the first move there.
pub fn refuge_beside(solver: &Solver, from: Pos, partner: Pos, partner_to: Pos) -> Option<(Pos, Action)> {
    let level = solver.level();
    let direct = solver.dist(partner, partner_to)?;
    let passable = |c: Pos| level.distances(partner_to, Some(c))[level.index(partner)] == direct;
    nearest(solver, from, partner, |c| c != partner && !level.is_goal(c) && !is_passage(solver, c) && passable(c))
}

/// Where `agent` is going as its partner can guess it: the cell of its
/// greedy solo sub-goal; with nothing left to do, out of the passage it is
/// in (the nearest cell outside, not a goal), else where it stands.
pub fn guessed_cell(solver: &Solver, state: &JointState, agent: Agent) -> Option<Pos> {
    let a = state.agent(agent)?;
    if let Some(g) = SoloState::of(state, agent).and_then(|s| s.next_subgoal(solver)) {
        return Some(subgoal_cell(solver, a.pos, g));
    }
    let level = solver.level();
    Some(nearest(solver, a.pos, a.pos, |c| !is_passage(solver, c) && !level.is_goal(c)).map_or(a.pos, |(c, _)| c))
}

/// The cell a sub-goal is worked on from `pos`, else `pos`.
fn cell_of(solver: &Solver, pos: Pos, goal: Option<SubGoal>) -> Pos {
    goal.map_or(pos, |g| subgoal_cell(solver, pos, g))
}

/// Consecutive steps, up to the last one, in which `agent`'s move failed
/// because of its partner.
pub fn blocked_run(ctx: &Context, agent: Agent) -> usize {
    (0..ctx.t()).rev().take_while(|&t| was_blocked(ctx, agent, t)).count()
}

/// Whether `agent` has stood where it is for the last `steps` steps by
/// choice (no move of it failed): it waits.
pub fn stood_still(ctx: &Context, agent: Agent, steps: usize) -> bool {
    let t = ctx.t();
    let now = ctx.state().agent(agent).map(|a| a.pos);
    t >= steps && (t - steps..t).all(|i| ctx.states[i].agent(agent).map(|a| a.pos) == now && !was_blocked(ctx, agent, i))
}

/// How many of the last `window` steps `agent`'s move failed because of
/// its partner.
pub fn blocked_within(ctx: &Context, agent: Agent, window: usize) -> usize {
    (ctx.t().saturating_sub(window)..ctx.t()).filter(|&t| was_blocked(ctx, agent, t)).count()
}

/// The cells of the one-cell passage that contains `p` (empty if none).
fn passage_of(solver: &Solver, p: Pos) -> Vec<Pos> {
    if !is_passage(solver, p) {
        return Vec::new();
    }
    let level = solver.level();
    let mut cells = vec![p];
    let mut i = 0;
    while i < cells.len() {
        for a in Action::MOVES {
            let q = move_target(level, cells[i], a);
            if is_passage(solver, q) && !cells.contains(&q) {
                cells.push(q);
            }
        }
        i += 1;
    }
    cells
}

/// The robot's conflict rules around a model (see the module docs).
pub struct Resolving {
    model: Box<dyn AiModel>,
    me: Agent,
    give_way: Option<GiveWay>,
    /// When the partner last stood still while the robot waited for it: it
    /// waits for the robot, and is not waited for again for
    /// [`MAX_GIVE_WAY`] steps while it keeps standing still.
    declined: Option<usize>,
    /// The partner's action the model predicted at the last decision, and
    /// when: whether the partner plays along.
    expected: Option<(usize, Action)>,
    /// When the partner last did otherwise than the model predicted.
    left_the_plan: Option<usize>,
    /// The cells rule 6a last foresaw the partner stepping into, and when.
    foreseen: Option<(usize, Vec<Pos>)>,
    /// When the partner last did not step where rule 6a foresaw.
    misjudged: Option<usize>,
    /// Rule 6 took what is left at the last step.
    taking: bool,
}

impl Resolving {
    pub fn new(model: Box<dyn AiModel>) -> Resolving {
        Resolving {
            model,
            me: Agent::Robot,
            give_way: None,
            declined: None,
            expected: None,
            left_the_plan: None,
            foreseen: None,
            misjudged: None,
            taking: false,
        }
    }

    /// Notes whether the partner's last action had the effect of the one
    /// predicted for it (a wall bump for a Wait matches), and keeps this
    /// decision's prediction.
    fn track_prediction(&mut self, ctx: &Context, predicted: Option<Action>) {
        let t = ctx.t();
        if let Some((t0, a)) = self.expected
            && t0 + 1 == t
        {
            let expected = joint(self.me, ctx.actions[t0].of(self.me), a);
            if step(ctx.solver.level(), &ctx.states[t0], expected).agent(self.me.other()) != ctx.state().agent(self.me.other()) {
                self.left_the_plan = Some(t0);
            }
        }
        self.expected = predicted.map(|a| (t, a));
    }
}

impl AiModel for Resolving {
    fn kind(&self) -> ModelKind {
        self.model.kind()
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        let decision = self.model.decide(ctx);
        self.resolve(ctx, decision)
    }
}

/// What the rules look at in one decision.
struct Scene<'a> {
    ctx: &'a Context<'a>,
    solver: &'a Solver,
    state: &'a JointState,
    me: Pos,
    partner: Pos,
    /// The cell the partner heads for.
    partner_to: Pos,
    /// The cell the robot heads for.
    my_to: Pos,
    /// The item the partner heads for, after which it delivers.
    partner_item: Option<Pos>,
    /// The model heads for nothing (`goal` leaving the items to the partner).
    idle: bool,
}

impl Scene<'_> {
    /// When the partner is predicted to be at `c`: on its way to its
    /// sub-goal, or after picking its item up, on the way to the nearest
    /// goal; `None` when `c` is on neither way.
    fn route_time(&self, c: Pos) -> Option<u32> {
        let d = |a: Pos, b: Pos| self.solver.dist(a, b);
        if self.partner_to == self.partner && self.partner_item.is_none() {
            // Nothing to do: it needs no cell.
            return None;
        }
        if on_path(self.solver, self.partner, self.partner_to, c) {
            return d(self.partner, c);
        }
        let item = self.partner_item?;
        let goal = subgoal_cell(self.solver, item, SubGoal::Deliver);
        on_path(self.solver, item, goal, c).then(|| Some(d(self.partner, item)? + 1 + d(item, c)?)).flatten()
    }

    /// Whether the partner's last move brought it closer to the cell it is
    /// predicted to head for. A partner walking away from it is not coming,
    /// whatever it holds: without this the robot stepped aside and back at a
    /// corridor's mouth, Up, Down, Up, while a person carried an item away.
    /// One that the robot has stopped within [`HEAD_ON_WINDOW`] steps is
    /// taken to be coming (it steps back to make room, and returns).
    fn approaching(&self) -> bool {
        let t = self.ctx.t();
        if blocked_within(self.ctx, Agent::Human, HEAD_ON_WINDOW) > 0 {
            // Backing off from the robot is not leaving: it comes back.
            return true;
        }
        let Some(before) = t.checked_sub(1).and_then(|i| self.ctx.states[i].human).map(|a| a.pos) else {
            return true;
        };
        let d = |p: Pos| self.solver.dist(p, self.partner_to).unwrap_or(u32::MAX);
        d(self.partner) < d(before)
    }

    /// Whether the robot stands on the partner's only way: the partner has
    /// to pass the robot's cell and has nowhere to wait off the robot's
    /// path (it is deeper in a dead end), so only the robot can make room.
    fn boxed_in(&self) -> bool {
        on_path(self.solver, self.partner, self.partner_to, self.me)
            && step_around(self.solver, self.partner, self.partner_to, self.me).is_none()
            && refuge(self.solver, self.partner, self.me, self.my_to).is_none()
    }

    /// Whether the partner stands still (by choice, for [`PATIENCE`] steps)
    /// in a one-cell passage, between the robot and its target in that
    /// passage: the partner can only come out toward the robot, and until it
    /// does the robot cannot get there, so it is not waiting for the robot
    /// (the robot that took it so went in, boxed it in, backed out, and
    /// again). One that pushes to come out is not standing; one with a way
    /// on out of the passage's other end is left to the other rules.
    fn blocks_the_passage(&self) -> bool {
        // A partner with nothing left to do stands there for no reason of
        // its own: it waits for the robot, which goes up to it.
        let idle = self.state.floor == 0 && self.state.human.is_some_and(|h| h.holding.is_none());
        !idle
            && stood_still(self.ctx, Agent::Human, PATIENCE)
            && on_path(self.solver, self.me, self.my_to, self.partner)
            && passage_of(self.solver, self.partner).contains(&self.my_to)
            && (self.partner == self.my_to || step_around(self.solver, self.me, self.my_to, self.partner).is_none())
    }

    /// Whether the partner stands on an item still on the floor.
    fn partner_on_item(&self) -> bool {
        self.solver.level().item_at(self.partner).is_some_and(|k| self.state.floor & (1 << k) != 0)
    }

    /// The cells the partner may head for: where the model predicts it
    /// goes, and its greedy solo sub-goal's cell.
    fn partner_targets(&self) -> [Option<Pos>; 2] {
        [Some(self.partner_to), guessed_cell(self.solver, self.state, Agent::Human)]
    }

    /// Whether the partner stood where it is for the last [`PATIENCE`] steps
    /// by choice (not pushing into the robot): it waits for the robot.
    fn partner_still(&self, other: Agent) -> bool {
        stood_still(self.ctx, other, PATIENCE)
    }
}

impl Resolving {
    /// The decision to play: the model's, or what a rule puts in its place.
    pub fn resolve(&mut self, ctx: &Context, mut decision: Decision) -> Decision {
        let state = ctx.state();
        // A move into a wall or off the grid changes nothing, as a Wait does,
        // but the screen would show the robot moving (`replan` and `goal`
        // chose one in about 2% of their steps where moves tie with Wait).
        if let Some(me) = state.agent(self.me)
            && Action::MOVES.contains(&decision.action)
            && move_target(ctx.solver.level(), me.pos, decision.action) == me.pos
        {
            decision.action = Action::Wait;
        }
        let (Some(me), Some(partner)) = (state.agent(self.me).copied(), state.agent(self.me.other()).copied()) else {
            return decision;
        };
        if ctx.solver.level().collisions == Collisions::None {
            return decision;
        }
        self.track_prediction(ctx, decision.explanation.predicted_action);
        let solver = ctx.solver;
        let partner_goal =
            decision.explanation.predicted_goal.or_else(|| SoloState::of(state, self.me.other()).and_then(|s| s.next_subgoal(solver)));
        let my_goal = decision.explanation.target.or_else(|| SoloState::of(state, self.me).and_then(|s| s.next_subgoal(solver)));
        let scene = Scene {
            ctx,
            solver,
            state,
            me: me.pos,
            partner: partner.pos,
            // A partner with nothing predicted is guessed to leave the
            // passage it is in: it needs that way out.
            partner_to: match partner_goal {
                Some(g) => subgoal_cell(solver, partner.pos, g),
                None => guessed_cell(solver, state, self.me.other()).unwrap_or(partner.pos),
            },
            my_to: cell_of(solver, me.pos, my_goal),
            idle: decision.explanation.target.is_none(),
            partner_item: match partner_goal {
                Some(SubGoal::Item(k)) => Some(solver.level().items[k as usize].pos),
                _ => None,
            },
        };
        if let Some((action, why)) = self.rules(&scene, decision.action)
            && action != decision.action
        {
            decision.action = action;
            decision.explanation.giving_way = Some(why);
        }
        decision
    }

    fn rules(&mut self, s: &Scene, proposed: Action) -> Option<(Action, String)> {
        // An exact joint plan already schedules both cooks around each other:
        // while the partner plays along (no collision), it is followed...
        let t = s.ctx.t();
        // ... and while it plays along: a partner who has lately done
        // otherwise than planned walks into clashes the plan does not foresee.
        let recent = (t.saturating_sub(MAX_GIVE_WAY)..t)
            .any(|i| was_blocked(s.ctx, Agent::Robot, i) || was_blocked(s.ctx, Agent::Human, i))
            || self.left_the_plan.is_some_and(|d| t < d + 1 + MAX_GIVE_WAY);
        // A partner standing still where the robot's only way goes is not
        // playing along either (the plan has it move).
        let holding = s.state.agent(self.me).is_some_and(|a| a.holding.is_some());
        let on_my_goal = holding && s.partner == s.my_to && s.solver.level().is_goal(s.partner) && s.partner_still(self.me.other());
        let stands_in_the_way = s.blocks_the_passage() || on_my_goal;
        let planned = self.model.kind() == ModelKind::Joint && !recent && !stands_in_the_way;
        if planned {
            self.give_way = None;
            // A partner who has left the plan before may leave it again,
            // into the robot.
            return if self.left_the_plan.is_some() { self.clash_ahead(s, proposed, s.my_to) } else { None };
        }
        // Once it takes what is left (rule 6), it keeps at it while the
        // partner stands still: its model, idle, walked it back each time.
        let taking = self.taking && stood_still(s.ctx, Agent::Human, 1);
        let r = if taking { take_what_is_left(s, true) } else { None };
        let r = r.or_else(|| {
            self.keep_giving_way(s)
                .or_else(|| self.goal_taken(s))
                .or_else(|| self.done(s))
                .or_else(|| self.make_room(s, proposed))
                .or_else(|| ask_for_the_item(s))
                .or_else(|| self.standoff(s, proposed))
                .or_else(|| self.passage(s, proposed))
                .or_else(|| self.clash_ahead(s, proposed, s.my_to))
                .or_else(|| both_waiting(s, proposed))
                .or_else(|| dither(s, proposed))
        });
        self.taking = r.as_ref().is_some_and(|(_, why)| why.ends_with(TAKING));
        r
    }

    /// Rule 1: the give-way in progress, or `None` once it is over.
    fn keep_giving_way(&mut self, s: &Scene) -> Option<(Action, String)> {
        let g = self.give_way?;
        let t = s.ctx.t();
        if g.reason == Reason::Around {
            return self.keep_going_around(s, g);
        }
        let partner_still = s.partner_still(self.me.other());
        // It offers the way for longer than a person takes to accept it.
        let waited = s.me == g.cell && stood_still(s.ctx, self.me, OFFER);
        // A partner that has not moved since has passed nothing: it may be
        // waiting for the robot, which PATIENCE then finds out.
        let moved = s.ctx.states[g.started].agent(self.me.other()).is_some_and(|a| a.pos != s.partner);
        let passed = g.reason != Reason::Done && moved && !on_path(s.solver, s.me, s.my_to, s.partner);
        let blocks = s.blocks_the_passage();
        let declined = waited && partner_still && g.reason != Reason::Done && !blocks;
        if declined {
            self.declined = Some(t);
        }
        let over = (t >= g.started + MAX_GIVE_WAY && !blocks) || passed || declined;
        let in_the_way = g.reason == Reason::Done && on_path(s.solver, s.partner, s.partner_to, g.cell);
        if over || in_the_way || s.me == s.partner {
            self.give_way = None;
            return None;
        }
        if let Some(r) = self.pushed_where_it_waits(s, g) {
            return Some(r);
        }
        if blocked_run(s.ctx, self.me) >= MAX_PUSHES {
            // The partner heads for the same cell (its own way out of the
            // robot's way): no more pushing, the robot lets it go first.
            self.give_way = None;
            return Some((Action::Wait, format!("the partner at ({},{}) heads for the same cell: waiting", s.partner.x, s.partner.y)));
        }
        let action = if s.me == g.cell { Action::Wait } else { step_around(s.solver, s.me, g.cell, s.partner).unwrap_or(Action::Wait) };
        // Out of the way with nothing to do, it keeps out of the partner's
        // next step too.
        if g.reason == Reason::Done
            && let Some(r) = self.clash_ahead(s, action, g.cell)
        {
            return Some(r);
        }
        Some((action, self.describe(s, g)))
    }

    /// Rule 1, at the give-way cell: a partner whose move into it has just
    /// failed needs that cell (its way leads on through it, whatever it was
    /// predicted to head for), so the robot waits elsewhere, off the way
    /// from the partner through its cell to the cell beyond. (It waited at
    /// the mouth of a pantry for a partner predicted to fetch an item
    /// outside, who wanted in, and the two swapped places at the mouth
    /// for the whole episode.)
    fn pushed_where_it_waits(&mut self, s: &Scene, g: GiveWay) -> Option<(Action, String)> {
        let t = s.ctx.t();
        let level = s.solver.level();
        let push = last_action(s.ctx, self.me.other()).filter(|&a| move_target(level, s.partner, a) == s.me)?;
        if s.me != g.cell || !was_blocked(s.ctx, self.me.other(), t - 1) {
            return None;
        }
        let beyond = move_target(level, s.me, push);
        let (cell, action) = refuge(s.solver, s.me, s.partner, beyond).filter(|&(c, _)| c != s.me)?;
        self.give_way = Some(GiveWay { cell, started: t, ..g });
        let p = s.partner;
        Some((action, format!("the partner at ({},{}) needs the cell the robot waits on: waiting at ({},{})", p.x, p.y, cell.x, cell.y)))
    }

    /// The way around a partner who stays where it stood, until the robot
    /// is at its target or the partner moves.
    fn keep_going_around(&mut self, s: &Scene, g: GiveWay) -> Option<(Action, String)> {
        let level = s.solver.level();
        // A partner stopped by the robot does not stand still: it contests the cell.
        let contested = blocked_within(s.ctx, Agent::Robot, 1) + blocked_within(s.ctx, Agent::Human, 1) > 0;
        let on = s.partner == g.cell && s.me != s.my_to && !contested && s.ctx.t() < g.started + level.cells();
        let step = step_around(s.solver, s.me, s.my_to, g.cell).filter(|&a| on && move_target(level, s.me, a) != s.partner);
        if step.is_none() {
            self.give_way = None;
        }
        step.map(|a| (a, self.describe(s, g)))
    }

    fn start(&mut self, s: &Scene, reason: Reason) -> Option<(Action, String)> {
        let (cell, action) = refuge(s.solver, s.me, s.partner, s.partner_to)?;
        let g = GiveWay { cell, reason, started: s.ctx.t() };
        self.give_way = Some(g);
        Some((action, self.describe(s, g)))
    }

    fn describe(&self, s: &Scene, g: GiveWay) -> String {
        let (c, p) = (g.cell, s.partner);
        match g.reason {
            Reason::Standoff => format!("standoff with the partner at ({},{}): waiting at ({},{}) off its path", p.x, p.y, c.x, c.y),
            Reason::Done => format!("nothing left to do: out of the way at ({},{})", c.x, c.y),
            Reason::Passage => format!("the partner needs the passage: waiting at ({},{})", c.x, c.y),
            Reason::GoalTaken => format!("the partner stands on the goal ({},{}): delivering at ({},{})", p.x, p.y, c.x, c.y),
            Reason::Around => format!("the partner stands in the way at ({},{}): going around it", c.x, c.y),
        }
    }

    /// Rule 2: deliver to a free goal when the partner stands on the nearest.
    fn goal_taken(&mut self, s: &Scene) -> Option<(Action, String)> {
        let level = s.solver.level();
        let me = s.state.agent(self.me)?;
        let t = s.ctx.t();
        // A partner whose move off the goal failed is leaving it, and one
        // contested cell after another is a standoff (rule 4): the two met
        // in the cell below the goal for good (mcts on 13-banquet).
        let stays = t > 0
            && s.ctx.states[t - 1].agent(self.me.other()).map(|a| a.pos) == Some(s.partner)
            && !was_blocked(s.ctx, self.me.other(), t - 1);
        if me.holding.is_none() || !level.is_goal(s.partner) || s.my_to != s.partner || !stays || blocked_run(s.ctx, self.me) >= MAX_PUSHES
        {
            return None;
        }
        // With no other goal the model decides: a Wait instead of the bump
        // into a partner on the only goal cost 0.014-0.046 C on the open 5x5
        // set, where a yielding human steps off a goal when bumped.
        let free = level.goals.iter().copied().filter(|&g| g != s.partner).min_by_key(|&g| (s.solver.dist(s.me, g), g))?;
        let action = if s.me == free { Action::Interact } else { step_around(s.solver, s.me, free, s.partner)? };
        Some((action, self.describe(s, GiveWay { cell: free, reason: Reason::GoalTaken, started: t })))
    }

    /// Rule 3: nothing left to do: leave the goal, the passages and the
    /// partner's path.
    fn done(&mut self, s: &Scene) -> Option<(Action, String)> {
        let me = s.state.agent(self.me)?;
        if s.state.floor != 0 || me.holding.is_some() {
            return None;
        }
        let level = s.solver.level();
        let in_the_way = level.is_goal(s.me) || is_passage(s.solver, s.me) || on_path(s.solver, s.partner, s.partner_to, s.me);
        if !in_the_way {
            return None;
        }
        if let Some(r) = self.start(s, Reason::Done) {
            return Some(r);
        }
        // No way around the partner (in a dead end behind it): head out
        // anyway, holding when the partner is in the way.
        let (cell, a) = nearest(s.solver, s.me, s.me, |c| !is_passage(s.solver, c) && !level.is_goal(c) && c != s.partner)?;
        let a = if move_target(level, s.me, a) == s.partner { Action::Wait } else { a };
        Some((a, format!("nothing left to do: leaving for ({},{})", cell.x, cell.y)))
    }

    /// Rule 4: no more than [`MAX_PUSHES`] pushes in a row.
    fn standoff(&mut self, s: &Scene, proposed: Action) -> Option<(Action, String)> {
        let level = s.solver.level();
        let target = move_target(level, s.me, proposed);
        // Two cooks who step aside and come back in step keep meeting at the
        // same cell: after MAX_PUSHES failed moves within CONTEST_WINDOW
        // steps, a cell next to the partner counts as in its way too.
        let contested = blocked_within(s.ctx, self.me, CONTEST_WINDOW) >= MAX_PUSHES;
        let next_to = target.x.abs_diff(s.partner.x) + target.y.abs_diff(s.partner.y) == 1;
        let in_the_way = target == s.partner || on_path(s.solver, s.partner, s.partner_to, target) || (contested && next_to);
        if target == s.me || !in_the_way {
            return None;
        }
        let run = blocked_run(s.ctx, self.me);
        // Head-on in a passage, one failed move is enough, also when a Wait
        // came between (two cooks who push and wait in step never pass).
        let head_on = blocked_within(s.ctx, self.me, HEAD_ON_WINDOW) > 0 && (is_passage(s.solver, s.me) || is_passage(s.solver, s.partner));
        if run < MAX_PUSHES && !head_on && !contested {
            return None;
        }
        // Around a partner who stands still; one who tries to move is given way.
        let still = blocked_within(s.ctx, self.me.other(), HEAD_ON_WINDOW) == 0;
        if s.my_to != s.partner
            && still
            && let Some(a) = step_around(s.solver, s.me, s.my_to, s.partner)
            && move_target(level, s.me, a) != s.partner
            && a != proposed
        {
            // Committed to until the partner moves: the model, expecting it
            // to move, would turn back into it at the next step.
            self.give_way = Some(GiveWay { cell: s.partner, reason: Reason::Around, started: s.ctx.t() });
            return Some((a, format!("pushed {run} times into the partner at ({},{}): going around it", s.partner.x, s.partner.y)));
        }
        self.start(s, Reason::Standoff).or_else(|| Some((Action::Wait, "standoff: waiting".into())))
    }

    /// Rule 5: do not enter a passage the partner needs first; inside one
    /// that the partner needs, do not go deeper.
    fn passage(&mut self, s: &Scene, proposed: Action) -> Option<(Action, String)> {
        let target = move_target(s.solver.level(), s.me, proposed);
        let here = is_passage(s.solver, s.me);
        if target == s.me && !here {
            // An Interact on its target (picking up, delivering) takes one
            // step and is in nobody's way.
            if proposed == Action::Interact && s.me == s.my_to {
                return None;
            }
            return self.clear_the_mouth(s);
        }
        let cells = passage_of(s.solver, if here { s.me } else { target });
        if cells.is_empty() {
            return None;
        }
        let inside = cells.contains(&s.partner);
        // Only the cells the robot walks through count: a partner elsewhere
        // in the passage (e.g. on its way out at the other end) is no conflict.
        let mine = |c: &&Pos| on_path(s.solver, target, s.my_to, **c);
        let arrival = cells.iter().filter(mine).filter_map(|&c| if c == s.partner { Some(0) } else { s.route_time(c) }).min();
        let other = self.me.other();
        if here && inside && s.boxed_in() {
            return self.start(s, Reason::Passage).or_else(|| Some((Action::Wait, "the partner needs the passage: waiting".into())));
        }
        if here {
            // The partner needs the passage and the robot's target is outside:
            // it gets out first, holding its ground when the partner is in the
            // way (only the partner can back out).
            let needs = inside || arrival.is_some_and(|a| a <= IMMINENT);
            let pushing = blocked_run(s.ctx, other) >= HOLD_AGAINST;
            let closer = s.solver.dist(target, s.my_to) < s.solver.dist(s.me, s.my_to);
            if !needs || pushing || closer || cells.contains(&s.my_to) {
                return None;
            }
            // Not into the cell the partner is about to step into either.
            let next = next_cells(s);
            let free = |a: &Action| {
                let q = move_target(s.solver.level(), s.me, *a);
                q != s.partner && !next.contains(&q)
            };
            if let Some(out) = step_around(s.solver, s.me, s.my_to, s.partner).filter(free) {
                return Some((out, "in the passage the partner needs: getting out first".into()));
            }
            // No way out past the partner, and both have waited: the
            // partner waits at the mouth for the robot, which waited for it
            // to back out. The robot gives way (deeper in, when that is off
            // the partner's way).
            let deadlock = stood_still(s.ctx, self.me, PATIENCE) && s.partner_still(other);
            if deadlock && let Some(r) = self.start(s, Reason::Passage) {
                return Some(r);
            }
            return Some((Action::Wait, "in the passage the partner needs: getting out first".into()));
        }
        // In first, served first: the robot leaves the passage to a partner
        // about to enter it, not to one still on its way.
        let depth = if cells.contains(&s.my_to) { 2 * s.solver.dist(target, s.my_to).unwrap_or(0) + 2 } else { cells.len() as u32 + 1 };
        let still = s.partner_still(other);
        let waits_for_me = still && self.declined.is_some_and(|d| s.ctx.t() < d + MAX_GIVE_WAY) && !s.blocks_the_passage();
        let horizon = if cells.contains(&s.my_to) && cells.contains(&s.partner_to) { depth } else { depth.min(IMMINENT) };
        let coming = arrival.is_some_and(|a| a <= horizon) && (inside || (!still && s.approaching())) && !waits_for_me;
        let leaving = inside && on_path(s.solver, s.partner, s.partner_to, s.me) && !waits_for_me;
        if !(coming || leaving) {
            return None;
        }
        if s.route_time(s.me).is_some()
            && let Some(r) = self.start(s, Reason::Passage)
        {
            return Some(r);
        }
        Some((Action::Wait, "the partner needs the passage: waiting".into()))
    }
}

impl Resolving {
    /// Rule 6a: no step into a clash the robot can see coming ([`next_cells`]).
    /// With the partner walking, a move into the cell it is about to enter,
    /// or into its cell while it comes into the robot's, fails for both; so
    /// does standing still in the cell it is about to enter. The robot takes
    /// instead the step (or Wait) nearest to `toward` that meets none of
    /// these and does not back into a passage along the partner's way, when
    /// one exists.
    fn clash_ahead(&mut self, s: &Scene, proposed: Action, toward: Pos) -> Option<(Action, String)> {
        let level = s.solver.level();
        let t = s.ctx.t();
        // A partner who did not step where it was foreseen to is not read
        // well enough for this rule: it is left alone for a while (a robot
        // stepping aside and back, and a partner to and fro, kept it going).
        if let Some((at, cells)) = self.foreseen.take()
            && at + 1 == t
            && !cells.contains(&s.partner)
        {
            self.misjudged = Some(t);
        }
        if self.misjudged.is_some_and(|m| t < m + MAX_GIVE_WAY) {
            return None;
        }
        let next = next_cells(s);
        if next.is_empty() {
            return None;
        }
        let coming = next.contains(&s.me);
        let clashes = |a: Action| {
            let q = move_target(level, s.me, a);
            if q == s.me { coming && a != Action::Interact } else { next.contains(&q) || (q == s.partner && coming) }
        };
        if !clashes(proposed) || (proposed == Action::Interact && s.me == toward) {
            return None;
        }
        let far = |a: Action| s.solver.dist(move_target(level, s.me, a), toward).unwrap_or(u32::MAX);
        // Backing off along the partner's way into a passage boxes the robot in
        // (it walked ahead of the partner to the dead end's goal).
        let targets = s.partner_targets();
        let aside = |q: Pos| !targets.into_iter().flatten().any(|to| on_path(s.solver, s.partner, to, q));
        let ok = |a: Action| {
            let q = move_target(level, s.me, a);
            !clashes(a) && q != s.partner && (q == s.me || aside(q) || !is_passage(s.solver, q))
        };
        let a = [Action::Wait].into_iter().chain(Action::MOVES).filter(|&a| ok(a)).min_by_key(|&a| far(a))?;
        self.foreseen = Some((t, next.clone()));
        let p = s.partner;
        let why = if next.contains(&move_target(level, s.me, proposed)) {
            "is about to step where the robot would"
        } else {
            "is coming this way"
        };
        Some((a, format!("the partner at ({},{}) {why}: out of its way", p.x, p.y)))
    }

    /// Rule 5, standing still next to a passage the partner is in: a robot
    /// that waits at its mouth, where the partner has to come out, waits
    /// off the partner's way instead (it stood in the way of a partner
    /// coming out of a dead end, which backed off for the robot to come in,
    /// and the two took turns to step aside and back).
    fn clear_the_mouth(&mut self, s: &Scene) -> Option<(Action, String)> {
        let level = s.solver.level();
        let inside = Action::MOVES
            .into_iter()
            .map(|a| move_target(level, s.me, a))
            .any(|q| q != s.me && passage_of(s.solver, q).contains(&s.partner));
        let waits_for_me = s.partner_still(self.me.other()) && self.declined.is_some_and(|d| s.ctx.t() < d + MAX_GIVE_WAY);
        if !inside || waits_for_me || s.route_time(s.me).is_none() {
            return None;
        }
        self.start(s, Reason::Passage)
    }
}

impl Resolving {
    /// Rule 4, for a robot that stood still: a partner whose move into the
    /// robot's cell has just failed, with no way around that cell, needs
    /// it, whatever it was predicted to head for. The robot makes room: it
    /// gives way (rule 1) to the nearest cell off the partner's line
    /// through its cell (from the partner on in the direction of that move,
    /// to the wall), unless it is about to pick up or deliver there. With
    /// no such cell (deeper in a dead end) the other rules decide.
    /// (`bayes` waited for good at a corridor's mouth for a person who had
    /// pushed into it twice and then waited for it: it predicted them to
    /// turn back for the only item, behind them, so rule 5 held its ground
    /// against its own step back, and it never pushed, so no standoff
    /// began, nor a give-way for the person to need the cell of.)
    fn make_room(&mut self, s: &Scene, proposed: Action) -> Option<(Action, String)> {
        let t = s.ctx.t();
        let level = s.solver.level();
        let other = self.me.other();
        let push = last_action(s.ctx, other).filter(|&a| move_target(level, s.partner, a) == s.me && s.partner != s.me)?;
        let stood = s.ctx.states[t - 1].agent(self.me).is_some_and(|a| a.pos == s.me) && !was_blocked(s.ctx, self.me, t - 1);
        let interact = proposed == Action::Interact && s.me == s.my_to;
        if interact || !stood || !was_blocked(s.ctx, other, t - 1) {
            return None;
        }
        let beyond = move_target(level, s.me, push);
        if beyond == s.me || step_around(s.solver, s.partner, beyond, s.me).is_some() {
            return None;
        }
        let mut end = beyond;
        while move_target(level, end, push) != end {
            end = move_target(level, end, push);
        }
        let (cell, action) = refuge(s.solver, s.me, s.partner, end).filter(|&(c, _)| c != s.me)?;
        self.give_way = Some(GiveWay { cell, reason: Reason::Standoff, started: t });
        let p = s.partner;
        Some((
            action,
            format!("the partner at ({},{}) needs the cell the robot stands on: making room at ({},{})", p.x, p.y, cell.x, cell.y),
        ))
    }
}

/// The cells a partner who walks is about to step into: the first cells of
/// its shortest ways to the cell it heads for (as the model predicts it, or
/// as its greedy solo plan has it) when its last move was on one of them (it
/// keeps going), else the cell straight on (it keeps its heading); none
/// when it has arrived where it can pick up or deliver (it does). A partner
/// who stood still is taken to stay; one whose move failed, to try it
/// again.
fn next_cells(s: &Scene) -> Vec<Pos> {
    let level = s.solver.level();
    let t = s.ctx.t();
    let Some(last) = last_action(s.ctx, Agent::Human) else { return Vec::new() };
    let before = s.ctx.states[t - 1].human.map(|a| a.pos);
    if was_blocked(s.ctx, Agent::Human, t - 1) {
        return vec![move_target(level, s.partner, last)];
    }
    let Some(before) = before.filter(|&b| b != s.partner) else { return Vec::new() };
    // Arrived where it can pick up or deliver, it does.
    let at_work = s.state.human.is_some_and(|h| if h.holding.is_some() { level.is_goal(s.partner) } else { s.partner_on_item() });
    if s.partner_to == s.partner || at_work {
        return Vec::new();
    }
    let mut cells = Vec::new();
    for to in s.partner_targets().into_iter().flatten().filter(|&to| to != s.partner) {
        let d = |p: Pos| s.solver.dist(p, to);
        if d(before).zip(d(s.partner)).is_none_or(|(x, y)| y + 1 != x) {
            continue;
        }
        let here = d(s.partner);
        for q in Action::MOVES.into_iter().map(|a| move_target(level, s.partner, a)) {
            if q != s.partner && d(q).zip(here).is_some_and(|(a, b)| a + 1 == b) && !cells.contains(&q) {
                cells.push(q);
            }
        }
    }
    let straight = move_target(level, s.partner, last);
    if cells.is_empty() && straight != s.partner {
        return vec![straight];
    }
    cells
}

/// Rule 4a: a partner with free hands who stands on the item the robot
/// heads for and does not pick it up (for [`PATIENCE`] steps) leaves it to
/// the robot, which cannot take it from there: the robot asks for it, with a step up to the
/// partner, [`MAX_PUSHES`] times in a row at most (a partner who had left
/// the last item to the robot stood on it, and both waited for good).
fn ask_for_the_item(s: &Scene) -> Option<(Action, String)> {
    let level = s.solver.level();
    let robot = s.state.robot?;
    // A partner holding an item cannot take this one: it is on its way
    // elsewhere, and asking keeps it yielding where it stands.
    let free_hands = s.state.human.is_some_and(|a| a.holding.is_none());
    if robot.holding.is_some() || s.my_to != s.partner || !s.partner_on_item() || !free_hands {
        return None;
    }
    let run = blocked_run(s.ctx, Agent::Robot);
    let asked = (1..MAX_PUSHES).contains(&run) && s.ctx.t() >= run + PATIENCE && {
        let t = s.ctx.t();
        (t - run - PATIENCE..t).all(|i| s.ctx.states[i].human.map(|h| h.pos) == Some(s.partner))
    };
    if !(asked || (run == 0 && stood_still(s.ctx, Agent::Human, PATIENCE))) {
        return None;
    }
    let d = |p: Pos| s.solver.dist(p, s.my_to);
    let a = Action::MOVES.into_iter().find(|&a| d(move_target(level, s.me, a)).zip(d(s.me)).is_some_and(|(x, y)| x + 1 == y))?;
    Some((a, "the partner stands on the robot's item: asking for it".into()))
}

/// Rule 6: when both cooks have stood still for [`PATIENCE`] steps and the
/// model would wait again, each waits for the other: the robot goes first,
/// a step toward its target around the partner. (A partner who had backed
/// off the item it stood on waited for the robot to take it, while the
/// robot, predicting it to come back, waited for it.)
fn both_waiting(s: &Scene, proposed: Action) -> Option<(Action, String)> {
    let level = s.solver.level();
    if proposed == Action::Interact || move_target(level, s.me, proposed) != s.me {
        return None;
    }
    // A model that heads for nothing does not go first: it takes what is
    // left after a while (it went first and its model walked it back, for
    // good).
    if s.my_to == s.me || s.idle {
        return take_what_is_left(s, false);
    }
    // After a clash the robot goes sooner than the partner would: the two
    // waited as long and went at the same step, again and again.
    // After clash upon clash (a partner who goes again after as long a
    // wait: both went at the same step for good), it lets the partner go.
    let patience = if blocked_within(s.ctx, Agent::Robot, BACK_OFF_WINDOW) >= BACK_OFF_CLASHES {
        PATIENCE + 1
    } else if blocked_within(s.ctx, Agent::Robot, CONTEST_WINDOW) > 0 {
        PATIENCE_AFTER_CLASH
    } else {
        PATIENCE
    };
    if !stood_still(s.ctx, Agent::Robot, patience) || !stood_still(s.ctx, Agent::Human, patience) {
        return None;
    }
    let a = step_around(s.solver, s.me, s.my_to, s.partner).filter(|&a| move_target(level, s.me, a) != s.partner)?;
    Some((a, "both waiting for the other: going first".into()))
}

/// How rule 6 says that the robot takes what is left.
const TAKING: &str = "taking what is left";

/// Rule 6, for a robot with no target of its own that leaves the items
/// to the partner (`goal` does): after [`IDLE_PARTNER`] steps in which
/// neither moved, it takes its own greedy sub-goal. (A person who stopped
/// beside the last item was left it for good.)
fn take_what_is_left(s: &Scene, taking: bool) -> Option<(Action, String)> {
    let robot = s.state.robot?;
    if s.state.floor == 0 || robot.holding.is_some() {
        return None;
    }
    let waited = stood_still(s.ctx, Agent::Robot, IDLE_PARTNER) && stood_still(s.ctx, Agent::Human, IDLE_PARTNER);
    if !(taking || waited) {
        return None;
    }
    let goal = SoloState::of(s.state, Agent::Robot)?.next_subgoal(s.solver)?;
    let cell = subgoal_cell(s.solver, s.me, goal);
    let level = s.solver.level();
    let a = if cell == s.me {
        Action::Interact
    } else {
        step_around(s.solver, s.me, cell, s.partner).filter(|&a| move_target(level, s.me, a) != s.partner)?
    };
    Some((a, format!("the partner has stood still for {IDLE_PARTNER} steps: {TAKING}")))
}

/// Rule 7: an idle move that undoes the move before last is a `Wait`.
fn dither(s: &Scene, proposed: Action) -> Option<(Action, String)> {
    let t = s.ctx.t();
    if t < 2 {
        return None;
    }
    let target = move_target(s.solver.level(), s.me, proposed);
    let at = |i: usize| s.ctx.states[i].robot.map(|a| a.pos);
    let closer = s.solver.dist(target, s.my_to) < s.solver.dist(s.me, s.my_to);
    let undo = target != s.me && at(t - 1) == Some(target) && at(t - 2) == Some(s.me);
    (undo && !closer).then(|| (Action::Wait, "no dithering: waits instead of stepping back again".into()))
}
