//! One agent's exact solo cost-to-go ([`Solver::solo_cost`]) read as a
//! policy, plus the small geometric helpers the models and simulated humans
//! share. Every tie is broken by the order of [`Action::ALL`], so the same
//! state always gives the same action.

use rustc_hash::FxHashMap;

use crate::agent::{Context, SubGoal};
use crate::grid::UNREACHABLE;
use crate::solver::Solver;
use crate::world::{Action, Agent, AgentState, ItemSet, JointAction, JointState, Pos, move_target, solo_step, step};

/// One agent alone: its own state and the items on the floor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SoloState {
    pub agent: AgentState,
    pub floor: ItemSet,
}

impl SoloState {
    /// `me` in `state`, the other agent removed; `None` when `me` is absent.
    pub fn of(state: &JointState, me: Agent) -> Option<SoloState> {
        state.agent(me).map(|a| SoloState { agent: *a, floor: state.floor })
    }

    /// The exact solo cost-to-go.
    pub fn cost(&self, solver: &Solver) -> u32 {
        solver.solo_cost(&self.agent, self.floor)
    }

    /// One step alone, through the world's own step function.
    pub fn step(&self, solver: &Solver, action: Action) -> SoloState {
        let (agent, floor, _) = solo_step(solver.level(), Agent::Robot, self.agent, self.floor, action);
        SoloState { agent, floor }
    }

    /// The actions that start a solo-optimal plan, in [`Action::ALL`] order;
    /// empty when nothing is left to do.
    pub fn optimal_actions<'a>(&'a self, solver: &'a Solver) -> impl Iterator<Item = Action> + 'a {
        let c = self.cost(solver);
        Action::ALL.into_iter().filter(move |&a| c > 0 && self.step(solver, a).cost(solver) + 1 == c)
    }

    /// The first action of the solo-optimal plan that greedy descent on the
    /// cost table gives (`Wait` when done).
    pub fn greedy_action(&self, solver: &Solver) -> Action {
        self.optimal_actions(solver).next().unwrap_or(Action::Wait)
    }

    /// A whole solo-optimal plan by greedy descent.
    pub fn greedy_plan(&self, solver: &Solver) -> Vec<Action> {
        let mut s = *self;
        let mut out = Vec::new();
        while s.cost(solver) > 0 {
            let a = s.greedy_action(solver);
            out.push(a);
            s = s.step(solver, a);
        }
        out
    }

    /// The sub-goal the greedy solo plan is on: deliver what it holds, or
    /// the item it will pick up next.
    pub fn next_subgoal(&self, solver: &Solver) -> Option<SubGoal> {
        if self.agent.holding.is_some() {
            return Some(SubGoal::Deliver);
        }
        let mut s = *self;
        while s.cost(solver) > 0 {
            let next = s.step(solver, s.greedy_action(solver));
            if let Some(item) = next.agent.holding {
                return Some(SubGoal::Item(item));
            }
            s = next;
        }
        None
    }
}

/// What an agent with nothing left to do plays: it steps off a goal cell
/// (its partner may need the cell to deliver), else waits.
/// It steps onto free floor, not into its partner's cell.
pub fn clear_goal(solver: &Solver, state: &JointState, me: Agent) -> Action {
    let level = solver.level();
    let Some(pos) = state.agent(me).map(|a| a.pos) else { return Action::Wait };
    if !level.is_goal(pos) {
        return Action::Wait;
    }
    let partner = state.agent(me.other()).map(|a| a.pos);
    Action::MOVES
        .into_iter()
        .find(|&a| {
            let p = move_target(level, pos, a);
            p != pos && !level.is_goal(p) && Some(p) != partner
        })
        .unwrap_or(Action::Wait)
}

/// The greedy solo policy of `me` in a joint state: the first action of
/// its solo-optimal plan, or [`clear_goal`] when it has nothing left to do.
pub fn greedy(solver: &Solver, state: &JointState, me: Agent) -> Action {
    match SoloState::of(state, me) {
        Some(s) if s.cost(solver) > 0 => s.greedy_action(solver),
        Some(_) => clear_goal(solver, state, me),
        None => Action::Wait,
    }
}

/// Counts solo-optimal paths over the next [`PathCounter::HORIZON`] steps
/// (the least-commitment tie-break of thesis 5.4.3.B). A path is a sequence
/// of actions. The horizon keeps a decision cheap: with one goal, every
/// order of the items after the first is optimal, and the full count visits
/// thousands of states at 8 items (milliseconds), while the next steps are
/// what a tie-break chooses between. Counts are `f64` because only their
/// order matters. The memo survives across decisions: a count depends on
/// the solo state and the depth only.
#[derive(Clone, Debug, Default)]
pub struct PathCounter {
    memo: FxHashMap<(Pos, bool, ItemSet, u8), f64>,
}

impl PathCounter {
    pub const HORIZON: u8 = 12;

    /// Optimal paths from `s` over the horizon (a path that finishes sooner
    /// counts once).
    pub fn count(&mut self, solver: &Solver, s: SoloState) -> f64 {
        self.count_to(solver, s, Self::HORIZON)
    }

    fn count_to(&mut self, solver: &Solver, s: SoloState, depth: u8) -> f64 {
        if depth == 0 {
            return 1.0;
        }
        // Only whether an item is held matters to the cost, not which one.
        let key = (s.agent.pos, s.agent.holding.is_some(), s.floor, depth);
        if let Some(&c) = self.memo.get(&key) {
            return c;
        }
        let c = if s.cost(solver) == 0 {
            1.0
        } else {
            let next: Vec<SoloState> = s.optimal_actions(solver).map(|a| s.step(solver, a)).collect();
            next.into_iter().map(|n| self.count_to(solver, n, depth - 1)).sum()
        };
        self.memo.insert(key, c);
        c
    }
}

/// The cell an agent heads for to work on a sub-goal from `pos`: the item's
/// cell, or the nearest goal to deliver.
pub fn subgoal_cell(solver: &Solver, pos: Pos, goal: SubGoal) -> Pos {
    let level = solver.level();
    match goal {
        SubGoal::Item(k) => level.items[k as usize].pos,
        SubGoal::Deliver => {
            *level.goals.iter().min_by_key(|g| (solver.dist(pos, **g).unwrap_or(u32::MAX), **g)).expect("a level has a goal")
        }
    }
}

/// Timesteps for one agent to finish a sub-goal alone: walk there and
/// Interact. 0 once it is done (the item is held, or nothing is held for
/// Deliver). A state in which the sub-goal cannot be reached this way (the
/// agent holds another item) counts as far away.
pub fn subgoal_cost(solver: &Solver, a: &AgentState, goal: SubGoal) -> u32 {
    const FAR: u32 = 1 << 16;
    match goal {
        SubGoal::Item(k) => match a.holding {
            Some(h) if h == k => 0,
            Some(_) => FAR,
            None => solver.dist(a.pos, solver.level().items[k as usize].pos).map_or(FAR, |d| d + 1),
        },
        SubGoal::Deliver => match a.holding {
            None => 0,
            Some(_) => solver.goal_dist(a.pos).map_or(FAR, |d| d + 1),
        },
    }
}

/// The first action (in [`Action::ALL`] order) that brings an agent alone
/// closer to finishing `goal`: a shortest-path move, or Interact on the
/// cell. `Wait` when the sub-goal is done or unreachable.
pub fn toward(solver: &Solver, a: &AgentState, floor: ItemSet, goal: SubGoal) -> Action {
    let c = subgoal_cost(solver, a, goal);
    if c == 0 {
        return Action::Wait;
    }
    let s = SoloState { agent: *a, floor };
    Action::ALL.into_iter().find(|&act| subgoal_cost(solver, &s.step(solver, act).agent, goal) + 1 == c).unwrap_or(Action::Wait)
}

/// The joint action with `mine` for `me` and `other` for the other agent.
pub fn joint(me: Agent, mine: Action, other: Action) -> JointAction {
    match me {
        Agent::Robot => JointAction::new(mine, other),
        Agent::Human => JointAction::new(other, mine),
    }
}

/// Whether `me` playing `mine` stops the other agent's move `other`
/// (it would have moved, and does not). False when the other is absent.
pub fn blocks(solver: &Solver, state: &JointState, me: Agent, mine: Action, other: Action) -> bool {
    let Some(o) = state.agent(me.other()) else { return false };
    let want = move_target(solver.level(), o.pos, other);
    let next = step(solver.level(), state, joint(me, mine, other));
    next.agent(me.other()).is_some_and(|n| n.pos != want)
}

/// Whether `agent` tried a real move in step `t` (into free floor) and was
/// stopped by the other agent.
pub fn was_blocked(ctx: &Context, agent: Agent, t: usize) -> bool {
    t < ctx.actions.len() && crate::world::move_failed(ctx.solver.level(), &ctx.states[t], ctx.actions[t], &ctx.states[t + 1], agent)
}

/// Whether `agent` was stopped by the other in the step just played.
pub fn blocked_last_step(ctx: &Context, agent: Agent) -> bool {
    ctx.t() > 0 && was_blocked(ctx, agent, ctx.t() - 1)
}

/// Whether either agent was stopped by the other in the step just played:
/// the cue for the adaptive models to give way.
pub fn collided_last_step(ctx: &Context) -> bool {
    blocked_last_step(ctx, Agent::Robot) || blocked_last_step(ctx, Agent::Human)
}

/// The partner's action in the step just played, if there was one: after a
/// collision the considerate models expect it to try the same again.
pub fn last_action(ctx: &Context, agent: Agent) -> Option<Action> {
    ctx.actions.last().map(|ja| ja.of(agent))
}

/// The first move from `from` on a shortest path to `to` that goes around
/// the cell `avoid` (a partner standing still); `None` when there is none.
pub fn step_around(solver: &Solver, from: Pos, to: Pos, avoid: Pos) -> Option<Action> {
    let level = solver.level();
    let dist = level.distances(to, Some(avoid));
    let here = dist[level.index(from)];
    Action::MOVES.into_iter().find(|&a| {
        let q = move_target(level, from, a);
        q != from && q != avoid && dist[level.index(q)] != UNREACHABLE && dist[level.index(q)] + 1 == here
    })
}

/// What `me` is heading for when it plays `action` from `state` (predicted
/// `other` for its partner): the item it picks up now, else the next
/// sub-goal of its greedy solo plan from the state that follows.
pub fn heading(solver: &Solver, state: &JointState, me: Agent, action: Action, other: Action) -> Option<SubGoal> {
    let next = step(solver.level(), state, joint(me, action, other));
    let (before, after) = (state.agent(me)?, next.agent(me)?);
    match (before.holding, after.holding) {
        (None, Some(k)) => Some(SubGoal::Item(k)),
        (Some(_), _) => Some(SubGoal::Deliver),
        _ => SoloState::of(&next, me)?.next_subgoal(solver),
    }
}

/// How one of `me`'s actions plays out against the partner's predicted
/// action: the considerate models rank their actions with this.
#[derive(Clone, Copy, Debug)]
pub struct Appraisal {
    pub next: JointState,
    /// It stops the partner's predicted move.
    pub stops: bool,
    /// `me` ends where it was, holding what it held: no change at all.
    pub unchanged: bool,
    /// `me` goes back to the cell it came from in the last step (ranked
    /// down to keep detours from oscillating).
    pub back: bool,
}

pub fn appraise(ctx: &Context, me: Agent, mine: Action, other: Action) -> Appraisal {
    let state = ctx.state();
    let next = step(ctx.solver.level(), state, joint(me, mine, other));
    let (before, after) = (state.agent(me), next.agent(me));
    let prev = ctx.t().checked_sub(1).and_then(|t| ctx.states[t].agent(me)).map(|a| a.pos);
    let moved = after.map(|a| a.pos) != before.map(|a| a.pos);
    Appraisal {
        next,
        stops: blocks(ctx.solver, state, me, mine, other),
        unchanged: before == after,
        back: moved && after.map(|a| a.pos) == prev,
    }
}

/// Walking around a partner who stands still in the way (a finished human
/// waits where it is): the considerate models head for their sub-goal along
/// a shortest path that avoids the partner's cell, until the partner moves
/// or the sub-goal is done.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Detour {
    pub avoid: Pos,
    pub target: SubGoal,
}

impl Detour {
    /// Carries on with `current`, or starts a new detour, and gives its
    /// step; `None` (and no detour) when there is none to walk.
    pub fn follow(current: &mut Option<Detour>, ctx: &Context, me: Agent, target: Option<SubGoal>) -> Option<Action> {
        // A collision on the way ends a detour: the partner is moving after all.
        if let Some(a) = current.filter(|_| !collided_last_step(ctx)).and_then(|d| d.step(ctx, me)) {
            return Some(a);
        }
        *current = Detour::start(ctx, me, target);
        let a = current.and_then(|d| d.step(ctx, me));
        if a.is_none() {
            *current = None;
        }
        a
    }

    /// A detour when `me` just walked into a partner who stood still by
    /// choice (it was not itself stopped on its way somewhere).
    pub fn start(ctx: &Context, me: Agent, target: Option<SubGoal>) -> Option<Detour> {
        let t = ctx.t();
        let other = me.other();
        let partner = ctx.state().agent(other)?;
        let still = t > 0 && ctx.states[t - 1].agent(other) == Some(partner) && !was_blocked(ctx, other, t - 1);
        (still && blocked_last_step(ctx, me)).then_some(Detour { avoid: partner.pos, target: target? })
    }

    /// A detour around the partner where it stands now, with its first
    /// step, when the partner is predicted to stay there (`other`): for an
    /// agent whose best action would change nothing.
    pub fn around(ctx: &Context, me: Agent, other: Action, target: Option<SubGoal>) -> Option<(Detour, Action)> {
        let partner = ctx.state().agent(me.other())?;
        // Without collisions a partner standing still is in nobody's way.
        if ctx.solver.level().collisions == crate::world::Collisions::None {
            return None;
        }
        if move_target(ctx.solver.level(), partner.pos, other) != partner.pos {
            return None;
        }
        let d = Detour { avoid: partner.pos, target: target? };
        d.step(ctx, me).map(|a| (d, a))
    }

    /// The next step, or `None` when the detour is over.
    pub fn step(&self, ctx: &Context, me: Agent) -> Option<Action> {
        let state = ctx.state();
        let a = state.agent(me)?;
        if state.agent(me.other()).map(|p| p.pos) != Some(self.avoid) || subgoal_cost(ctx.solver, a, self.target) == 0 {
            return None;
        }
        if let SubGoal::Item(k) = self.target
            && state.floor & (1 << k) == 0
            && a.holding.is_none()
        {
            return None;
        }
        let cell = subgoal_cell(ctx.solver, a.pos, self.target);
        if a.pos == cell { Some(Action::Interact) } else { step_around(ctx.solver, a.pos, cell, self.avoid) }
    }
}
