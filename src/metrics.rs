//! Per-episode measures computed from an episode's states and actions (no
//! clock, no terminal): how often the two cooks got in each other's way,
//! and the objective fluency metrics of Hoffman (2019), adapted to the grid,
//! with how well the robot predicted the human (definitions in
//! `assets/METRICS.md`). The fluency measures are kept as a numerator and a
//! denominator ([`Ratio`]), so that the attempts of an episode and the
//! episodes of a group pool exactly (the share of all steps, not a mean of
//! shares).
//!
//! A *collision step* is a step in which a cook's move toward a free,
//! in-grid, non-wall cell failed because of the partner: the move had a
//! target other than its own cell, and the cook ended where it started
//! (under the rules a move into a free cell fails only because of the
//! other cook). A *standoff* is a run of [`STANDOFF_RUN`] or more
//! consecutive collision steps.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use crate::agent::{Context, SubGoal};
use crate::ai::{Explanation, ModelKind, ModelParams};
use crate::episode::{Attempt, Episode};
use crate::level::Level;
use crate::solver::Solver;
use crate::world::{Agent, JointAction, JointState, is_collision_step};

/// The number of consecutive collision steps that make a standoff.
pub const STANDOFF_RUN: usize = 3;

/// Collision measures of one episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Collisions {
    /// Steps played.
    pub steps: usize,
    /// Collision steps among them.
    pub collision_steps: usize,
    /// Runs of [`STANDOFF_RUN`] or more consecutive collision steps.
    pub standoffs: usize,
}

impl Collisions {
    /// The measures of an episode: `states[i + 1]` follows `states[i]` by
    /// `actions[i]`.
    pub fn of(level: &Level, states: &[JointState], actions: &[JointAction]) -> Collisions {
        let mut out = Collisions { steps: actions.len(), ..Collisions::default() };
        let mut run = 0;
        for i in 0..actions.len().min(states.len().saturating_sub(1)) {
            if is_collision_step(level, states, actions, i) {
                out.collision_steps += 1;
                run += 1;
                if run == STANDOFF_RUN {
                    out.standoffs += 1;
                }
            } else {
                run = 0;
            }
        }
        out
    }

    /// The share of steps that were collision steps (0 for no steps).
    pub fn rate(&self) -> f64 {
        if self.steps == 0 { 0.0 } else { self.collision_steps as f64 / self.steps as f64 }
    }
}

/// A share: `num` of `den`; `None` when nothing was counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Ratio {
    pub num: f64,
    pub den: f64,
}

impl Ratio {
    pub fn value(self) -> Option<f64> {
        (self.den > 0.0).then(|| self.num / self.den)
    }
    fn add(&mut self, num: f64, den: f64) {
        self.num += num;
        self.den += den;
    }
    fn pool(&mut self, other: Ratio) {
        self.add(other.num, other.den);
    }
}

/// One attempt (or one episode) as the measures read it.
pub struct Trace<'a> {
    pub level: &'a Level,
    /// `states[t]` before step `t`; one more than `actions`.
    pub states: &'a [JointState],
    pub actions: &'a [JointAction],
    /// What the robot explained at each step (empty: nothing recorded).
    pub explanations: &'a [Explanation],
    /// Wall-clock ms of each step (`StepRecord::ms`), when all steps have one.
    pub ms: Option<&'a [u64]>,
    /// When the first step started (ms of the step before it, 0 for an
    /// episode's first attempt): the task time is `ms`'s last minus this.
    pub start_ms: u64,
}

/// The measures of one or more traces, pooled.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measures {
    pub steps: usize,
    pub h_idle: Ratio,
    pub r_idle: Ratio,
    pub c_act: Ratio,
    /// Hoffman's F-DEL: the time one cook waits after completing a
    /// sub-goal for the other's next active step, as a share of the task
    /// time (ms over ms; overlapping waits counted once).
    pub f_del: Ratio,
    /// Sum and count of those waits (ms): the mean wait per hand-over.
    pub handover_ms: Ratio,
    pub collision_rate: Ratio,
    pub action_accuracy: Ratio,
    pub goal_accuracy: Ratio,
    pub belief_on_actual: Ratio,
}

/// Whether `agent` is active in step `t`: its position or what it holds changes.
pub fn active(states: &[JointState], agent: Agent, t: usize) -> bool {
    states[t].agent(agent) != states[t + 1].agent(agent)
}

/// The human's actual next sub-goal before each step: `Deliver` while it
/// holds an item, else the next item it picks up (`None` if it never does).
pub fn actual_subgoals(states: &[JointState]) -> Vec<Option<SubGoal>> {
    let steps = states.len() - 1;
    let mut out = vec![None; steps];
    let mut next_pick: Option<SubGoal> = None;
    for t in (0..steps).rev() {
        let (before, after) = (states[t].human, states[t + 1].human);
        if let (Some(b), Some(a)) = (before, after)
            && b.holding.is_none()
            && let Some(k) = a.holding
        {
            next_pick = Some(SubGoal::Item(k));
        }
        out[t] = match before {
            Some(b) if b.holding.is_some() => Some(SubGoal::Deliver),
            Some(_) => next_pick,
            None => None,
        };
    }
    out
}

impl Measures {
    /// The measures of one trace.
    pub fn of(trace: &Trace) -> Measures {
        let Trace { level, states, actions, explanations, ms, start_ms } = *trace;
        let steps = actions.len();
        let mut m = Measures { steps, ..Measures::default() };
        let human_present = states.first().is_some_and(|s| s.human.is_some());
        let actual = actual_subgoals(states);
        for t in 0..steps {
            let (r, h) = (active(states, Agent::Robot, t), active(states, Agent::Human, t));
            m.r_idle.add(!r as u8 as f64, 1.0);
            if human_present {
                m.h_idle.add(!h as u8 as f64, 1.0);
                m.c_act.add((r && h) as u8 as f64, 1.0);
            }
            m.collision_rate.add(is_collision_step(level, states, actions, t) as u8 as f64, 1.0);
            let Some(e) = explanations.get(t).filter(|_| human_present) else { continue };
            if let Some(p) = e.predicted_action {
                m.action_accuracy.add((p == actions[t].human) as u8 as f64, 1.0);
            }
            if let (Some(p), Some(g)) = (e.predicted_goal, actual[t]) {
                m.goal_accuracy.add((p == g) as u8 as f64, 1.0);
            }
            if let Some(g) = actual[t].filter(|_| !e.belief.is_empty()) {
                let p: f64 = e.belief.iter().filter(|(b, _)| *b == g).map(|(_, p)| p).sum();
                m.belief_on_actual.add(p, 1.0);
            }
        }
        if let Some(ms) = ms.filter(|ms| ms.len() == steps && human_present) {
            (m.f_del, m.handover_ms) = functional_delays(states, ms, start_ms);
        }
        m
    }

    /// The measures of a recorded episode: every attempt, pooled (what
    /// `cobot analyze` and `cobot study report` show).
    pub fn of_episode(ep: &Episode) -> Measures {
        Measures::of_attempts(ep, |a, _| a.steps.iter().map(|s| s.explanation.clone()).collect())
    }

    /// [`Measures::of_episode`] with the predictions `model` would have
    /// made of the human over the recorded history ([`counterfactual`])
    /// in place of the recorded ones: the fluency measures are the
    /// episode's, the prediction measures `model`'s. The model gets the
    /// episode's parameters and seed, with no clock.
    pub fn of_episode_predicted_by(ep: &Episode, model: ModelKind) -> Measures {
        let solver = Arc::new(Solver::new(&ep.level));
        let params = ModelParams { clock: None, ..ep.header.model_params.clone() };
        Measures::of_attempts(ep, |a, actions| counterfactual(&solver, &a.states, actions, model, &params, ep.header.seed))
    }

    /// Every attempt of `ep`, pooled, with the explanations `explain` gives
    /// for an attempt and its joint actions.
    fn of_attempts(ep: &Episode, mut explain: impl FnMut(&Attempt, &[JointAction]) -> Vec<Explanation>) -> Measures {
        let mut total = Measures::default();
        // `ms` counts from the episode's start, across restarts.
        let mut start_ms = 0;
        for a in &ep.attempts {
            let actions: Vec<_> = a.steps.iter().map(|s| s.action()).collect();
            let explanations = explain(a, &actions);
            let ms: Option<Vec<u64>> = a.steps.iter().map(|s| s.ms).collect();
            let trace =
                Trace { level: &ep.level, states: &a.states, actions: &actions, explanations: &explanations, ms: ms.as_deref(), start_ms };
            total.pool(&Measures::of(&trace));
            start_ms = a.steps.last().and_then(|s| s.ms).unwrap_or(start_ms);
        }
        total
    }

    /// Pools another trace's measures into these.
    pub fn pool(&mut self, o: &Measures) {
        self.steps += o.steps;
        for (a, b) in [
            (&mut self.h_idle, o.h_idle),
            (&mut self.r_idle, o.r_idle),
            (&mut self.c_act, o.c_act),
            (&mut self.f_del, o.f_del),
            (&mut self.handover_ms, o.handover_ms),
            (&mut self.collision_rate, o.collision_rate),
            (&mut self.action_accuracy, o.action_accuracy),
            (&mut self.goal_accuracy, o.goal_accuracy),
            (&mut self.belief_on_actual, o.belief_on_actual),
        ] {
            a.pool(b);
        }
    }
}

/// What `model` would have predicted before each step of a recorded
/// history: one explanation per step (its `predicted_action`,
/// `predicted_goal` and `belief`), the model seeing at step `t` the recorded
/// states and joint actions up to `t`, whatever the robot then did (a
/// counterfactual: which model predicts this human best). The model is
/// built once for the history, as a session builds it from `params` and
/// `seed`; without a clock in `params` its predictions depend on the
/// history alone.
pub fn counterfactual(
    solver: &Arc<Solver>,
    states: &[JointState],
    actions: &[JointAction],
    model: ModelKind,
    params: &ModelParams,
    seed: u64,
) -> Vec<Explanation> {
    let mut predictor = model.build(solver.clone(), params, seed);
    (0..actions.len().min(states.len().saturating_sub(1)))
        .map(|t| predictor.decide(&Context { solver, states: &states[..=t], actions: &actions[..t] }).explanation)
        .collect()
}

/// Functional delay (Hoffman 2019): after a step in which one cook
/// completes a sub-goal (picks up or delivers), the wall-clock time until
/// the other cook's next active step starts (step `t` ends at `ms[t]` and
/// the next starts there). Returns F-DEL, the union of those waits over the
/// task time (`start_ms` to the last step's end), and the waits' sum and
/// count (the mean per hand-over).
fn functional_delays(states: &[JointState], ms: &[u64], start_ms: u64) -> (Ratio, Ratio) {
    let mut per_handover = Ratio::default();
    let mut waits: Vec<(u64, u64)> = Vec::new();
    let completes = |agent: Agent, t: usize| {
        let (b, a) = (states[t].agent(agent), states[t + 1].agent(agent));
        b.zip(a).is_some_and(|(b, a)| b.holding != a.holding)
    };
    for t in 0..ms.len() {
        for agent in Agent::BOTH {
            if !completes(agent, t) {
                continue;
            }
            let other = agent.other();
            if let Some(t2) = (t + 1..ms.len()).find(|&u| active(states, other, u)) {
                let (from, to) = (ms[t], ms[t2 - 1].max(ms[t]));
                per_handover.add((to - from) as f64, 1.0);
                waits.push((from, to));
            }
        }
    }
    // Both cooks may wait at once: a share of time counts that time once.
    waits.sort_unstable();
    let (mut covered, mut until) = (0u64, 0u64);
    for (from, to) in waits {
        let from = from.max(until);
        if to > from {
            covered += to - from;
        }
        until = until.max(to);
    }
    let task = ms.last().map_or(0, |end| end.saturating_sub(start_ms));
    let f_del = if task > 0 { Ratio { num: covered as f64, den: task as f64 } } else { Ratio::default() };
    (f_del, per_handover)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Action, step};
    use std::collections::BTreeMap;

    #[test]
    fn head_on_pushes_are_collisions_and_three_make_a_standoff() {
        let level = Level::from_map("t", "", 50, "R.H\nb.G\n", BTreeMap::new()).unwrap();
        let mut states = vec![JointState::start(&level)];
        let mut actions = Vec::new();
        let mut play = |ja: JointAction| {
            let next = step(&level, states.last().unwrap(), ja);
            states.push(next);
            actions.push(ja);
        };
        // Both step into the middle cell: both stay, four times; then a wall
        // bump (not a collision) and one more collision.
        for _ in 0..4 {
            play(JointAction::new(Action::Right, Action::Left));
        }
        play(JointAction::new(Action::Up, Action::Wait));
        play(JointAction::new(Action::Right, Action::Left));
        let c = Collisions::of(&level, &states, &actions);
        assert_eq!(c, Collisions { steps: 6, collision_steps: 5, standoffs: 1 });
        assert!((c.rate() - 5.0 / 6.0).abs() < 1e-12);
        assert_eq!(Collisions::of(&level, &states[..1], &[]).rate(), 0.0);
    }
}

#[cfg(test)]
mod fluency_tests {
    use super::*;
    use crate::level::Level;
    use crate::world::Action::{self, Down, Interact, Left, Right, Wait};
    use crate::world::step;

    /// A hand-made episode whose every measure is known: both walk to an
    /// item and pick it up, walk into the same cell (a collision, both
    /// idle), then only the human moves.
    fn episode() -> (Level, Vec<JointState>, Vec<JointAction>, Vec<Explanation>) {
        let level = Level::from_map("m", "", 20, "Rb.cH\n....G", Default::default()).unwrap();
        let actions: Vec<JointAction> =
            [(Right, Left), (Interact, Interact), (Right, Left), (Wait, Down)].into_iter().map(|(r, h)| JointAction::new(r, h)).collect();
        let mut states = vec![JointState::start(&level)];
        for a in &actions {
            states.push(step(&level, states.last().unwrap(), *a));
        }
        let (b, c) = (SubGoal::Item(0), SubGoal::Item(1));
        let e = |a: Action, g: Option<SubGoal>, belief: Vec<(SubGoal, f64)>| Explanation {
            predicted_action: Some(a),
            predicted_goal: g,
            belief,
            ..Explanation::default()
        };
        let explanations = vec![
            e(Left, Some(c), vec![(c, 0.5), (b, 0.5)]),
            e(Interact, Some(b), vec![(c, 1.0)]),
            e(Left, Some(SubGoal::Deliver), vec![]),
            e(Wait, None, vec![]),
        ];
        (level, states, actions, explanations)
    }

    #[test]
    fn every_measure_on_a_hand_made_episode() {
        let (level, states, actions, explanations) = episode();
        let ms = [100, 250, 400, 1000];
        let m = Measures::of(&Trace {
            level: &level,
            states: &states,
            actions: &actions,
            explanations: &explanations,
            ms: Some(&ms),
            start_ms: 0,
        });
        assert_eq!(m.steps, 4);
        assert_eq!(m.r_idle.value(), Some(0.5), "the robot is idle in the collision and while waiting");
        assert_eq!(m.h_idle.value(), Some(0.25), "the human only in the collision");
        assert_eq!(m.c_act.value(), Some(0.5), "both active in the first two steps");
        assert_eq!(m.collision_rate.value(), Some(0.25));
        assert_eq!(m.action_accuracy.value(), Some(0.75), "Left, Interact, Left right; Wait for Down wrong");
        assert_eq!(m.goal_accuracy.value(), Some(2.0 / 3.0), "the carrot and deliver right, broccoli wrong; no goal at t=3");
        assert_eq!(m.belief_on_actual.value(), Some(0.75), "0.5 then 1.0 on the carrot");
        // The robot picks up at t=1 (ends at 250 ms); the human's next active
        // step is t=3, which starts when t=2 ends (400 ms). The robot never
        // moves after the human's pick-up.
        assert_eq!(m.handover_ms.value(), Some(150.0));
        assert_eq!(m.f_del.value(), Some(0.15), "150 ms of waiting in a 1000 ms task");
        assert_eq!(
            actual_subgoals(&states),
            vec![Some(SubGoal::Item(1)), Some(SubGoal::Item(1)), Some(SubGoal::Deliver), Some(SubGoal::Deliver)]
        );
    }

    /// Both pick up at once, bump into each other, then both move: each
    /// waited for the other over the same 150 ms. Two hand-overs of 150 ms
    /// each, but F-DEL counts that time once, a share of the attempt's
    /// time from its start (`start_ms`, here a restart at 500 ms).
    #[test]
    fn waits_at_once_count_once_in_f_del() {
        let level = Level::from_map("m", "", 20, "Rb.cH\n....G", Default::default()).unwrap();
        let actions: Vec<JointAction> =
            [(Right, Left), (Interact, Interact), (Right, Left), (Down, Down)].into_iter().map(|(r, h)| JointAction::new(r, h)).collect();
        let mut states = vec![JointState::start(&level)];
        for a in &actions {
            states.push(step(&level, states.last().unwrap(), *a));
        }
        let ms = [600, 750, 900, 1500];
        let m = Measures::of(&Trace { level: &level, states: &states, actions: &actions, explanations: &[], ms: Some(&ms), start_ms: 500 });
        assert_eq!(m.handover_ms, Ratio { num: 300.0, den: 2.0 }, "two hand-overs of 150 ms");
        assert_eq!(m.f_del.value(), Some(0.15), "150 ms of waiting (both at once) in a 1000 ms attempt");
    }

    #[test]
    fn no_times_no_functional_delay_and_pooling_adds_steps() {
        let (level, states, actions, explanations) = episode();
        let m =
            Measures::of(&Trace { level: &level, states: &states, actions: &actions, explanations: &explanations, ms: None, start_ms: 0 });
        assert_eq!(m.handover_ms.value(), None);
        assert_eq!(m.f_del.value(), None);
        let mut both = m;
        both.pool(&m);
        assert_eq!(both.steps, 8);
        assert_eq!(both.collision_rate.value(), Some(0.25), "pooled shares are shares of all steps");
        // Without the partner there is nothing to collide with or to predict.
        let solo = level.clone().with_collisions(crate::world::Collisions::None, "m").unwrap();
        let m = Measures::of(&Trace { level: &solo, states: &states[..1], actions: &[], explanations: &[], ms: None, start_ms: 0 });
        assert_eq!((m.steps, m.h_idle.value(), m.action_accuracy.value()), (0, None, None));
    }

    #[test]
    fn without_collisions_a_shared_cell_is_no_collision() {
        let (level, _, actions, _) = episode();
        let none = level.with_collisions(crate::world::Collisions::None, "m").unwrap();
        let mut states = vec![JointState::start(&none)];
        for a in &actions {
            states.push(step(&none, states.last().unwrap(), *a));
        }
        assert!((0..actions.len()).all(|t| !is_collision_step(&none, &states, &actions, t)));
    }
}

#[cfg(test)]
mod counterfactual_tests {
    use super::*;
    use crate::human::{HumanKind, HumanParams};
    use crate::sim::{Sim, untimed};
    use crate::world::Action::{Interact, Right, Wait};
    use crate::world::step;

    /// A hand-made history whose best predictions are known: the human has
    /// one optimal way (along the top row to the broccoli, then to the
    /// goal) and follows it but for one Wait on the broccoli; the robot,
    /// far away, waits throughout.
    fn history() -> (Arc<Solver>, Vec<JointState>, Vec<JointAction>) {
        let level = Level::from_map("c", "", 30, "Hb..G\n.###.\nR....", Default::default()).unwrap();
        let human = [Right, Wait, Interact, Right, Right, Right, Interact];
        let actions: Vec<JointAction> = human.into_iter().map(|h| JointAction::new(Wait, h)).collect();
        let mut states = vec![JointState::start(&level)];
        for a in &actions {
            states.push(step(&level, states.last().unwrap(), *a));
        }
        assert!(states.last().unwrap().floor == 0 && states.last().unwrap().human.unwrap().holding.is_none(), "delivered");
        (Arc::new(Solver::new(&level)), states, actions)
    }

    fn measures(model: ModelKind) -> Measures {
        let (solver, states, actions) = history();
        let explanations = counterfactual(&solver, &states, &actions, model, &ModelParams::default(), 7);
        assert_eq!(explanations.len(), actions.len());
        Measures::of(&Trace {
            level: solver.level(),
            states: &states,
            actions: &actions,
            explanations: &explanations,
            ms: None,
            start_ms: 0,
        })
    }

    #[test]
    fn each_model_predicts_a_hand_made_history() {
        // replan, goal and bayes expect the one optimal way: every action
        // but the Wait (6 of 7), and every sub-goal (the broccoli, then
        // deliver).
        for model in [ModelKind::Replan, ModelKind::Goal, ModelKind::Bayes] {
            let m = measures(model);
            assert_eq!(m.action_accuracy.value(), Some(6.0 / 7.0), "{model:?}");
            assert_eq!(m.goal_accuracy.value(), Some(1.0), "{model:?}");
        }
        // joint too, but after the Wait (a partner waiting in a repeated
        // state) it takes the broccoli over and predicts nothing for a step.
        let m = measures(ModelKind::Joint);
        assert_eq!((m.action_accuracy.value(), m.goal_accuracy.value()), (Some(5.0 / 6.0), Some(1.0)));
        assert_eq!(m.belief_on_actual.value(), None, "joint has no belief");
        // The plan followers predict nothing.
        for model in [ModelKind::Static, ModelKind::StaticSkip] {
            let m = measures(model);
            assert_eq!((m.action_accuracy.value(), m.goal_accuracy.value()), (None, None), "{model:?}");
        }
        // bayes's belief: with one item, all on it, then all on delivering.
        let m = measures(ModelKind::Bayes);
        assert_eq!(m.belief_on_actual.value(), Some(1.0));
        // The fluency measures are the history's, whoever predicts.
        assert_eq!(m.r_idle.value(), Some(1.0));
        assert_eq!(m.h_idle.value(), Some(1.0 / 7.0));
    }

    #[test]
    fn a_model_re_run_over_its_own_episode_predicts_what_it_recorded() {
        let level = Level::parse(crate::shipped::LEVELS[2].text, "03").unwrap();
        let solver = Arc::new(Solver::new(&level));
        let params = ModelParams { rollouts: Some(30), ..ModelParams::default() };
        for model in [ModelKind::Replan, ModelKind::Goal, ModelKind::Joint, ModelKind::Bayes, ModelKind::Mcts] {
            let mut sim = Sim::build(solver.clone(), model, HumanKind::Fickle, &params, &HumanParams::default(), 11);
            sim.run(&mut untimed);
            let (states, actions) = (sim.session().states().to_vec(), sim.session().actions().to_vec());
            let again = counterfactual(&solver, &states, &actions, model, &params, 11);
            let recorded: Vec<Explanation> = sim.decisions().iter().map(|d| d.explanation.clone()).collect();
            assert_eq!(again, recorded, "{model:?}");
        }
    }
}
