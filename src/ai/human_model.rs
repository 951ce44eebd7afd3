//! The Boltzmann-rational human of `bayes` and `mcts`: a human heading for an
//! unknown sub-goal g picks action a with
//! P(a | s, g) ∝ exp(−β · Q_g(s, a)), where Q_g is one timestep plus the
//! exact cost-to-go to g after a (shortest paths of the solver, walls only:
//! the human is not assumed to plan around the robot).
//!
//! Sub-goals: `Item(k)` is "reach item k and pick it up" for every item still
//! on the floor while the human's hands are empty; `Deliver` is "reach a goal
//! cell and interact" while the human carries one.

use crate::agent::SubGoal;
use crate::solver::Solver;
use crate::world::{Action, Agent, AgentState, Event, ItemSet, Pos, solo_step};

/// Large but finite, so that exp(−β·Q) stays a number for unreachable cells.
const UNREACHABLE: u32 = 1 << 12;

/// The default β, the one place it is written: the simulated humans act
/// with it, the robot's models assume it, and `fit` starts from it.
pub const DEFAULT_BETA: f64 = 2.0;

/// The default probability per step that the human switches to another
/// item: the `fickle` human's, and what `bayes` assumes.
pub const DEFAULT_SWITCH: f64 = 0.1;

/// The human's possible sub-goals: the items on the floor (reading order)
/// with empty hands, or the delivery while carrying.
pub fn sub_goals(human: &AgentState, floor: ItemSet) -> Vec<SubGoal> {
    if human.holding.is_some() { vec![SubGoal::Deliver] } else { (0..16u8).filter(|k| floor & (1 << k) != 0).map(SubGoal::Item).collect() }
}

/// Whether `goal` is still a sub-goal the human can have in this state.
pub fn is_open(human: &AgentState, floor: ItemSet, goal: SubGoal) -> bool {
    match goal {
        SubGoal::Deliver => human.holding.is_some(),
        SubGoal::Item(k) => human.holding.is_none() && floor & (1 << k) != 0,
    }
}

/// Exact remaining cost to achieve `goal` from cell `p`, the last Interact
/// included (walls only).
pub fn goal_cost(solver: &Solver, p: Pos, goal: SubGoal) -> u32 {
    match goal {
        SubGoal::Deliver => solver.goal_dist(p).map_or(UNREACHABLE, |d| d + 1),
        SubGoal::Item(k) => solver.dist(p, solver.level().items[k as usize].pos).map_or(UNREACHABLE, |d| d + 1),
    }
}

/// Q_g(s, a): one timestep plus the cost-to-go to `goal` after the human
/// takes `action` from `human` with `floor` on the floor.
pub fn q_value(solver: &Solver, human: &AgentState, floor: ItemSet, goal: SubGoal, action: Action) -> u32 {
    let (next, _, event) = solo_step(solver.level(), Agent::Human, *human, floor, action);
    match (event, goal) {
        (Some(Event::Delivered { .. }), SubGoal::Deliver) => 1,
        (Some(Event::PickedUp { item, .. }), SubGoal::Item(k)) if item == k => 1,
        // Picking up another item: it must be delivered before item k can be
        // picked up, so the detour runs through a goal cell.
        (Some(Event::PickedUp { .. }), SubGoal::Item(k)) => {
            let (here, target) = (human.pos, solver.level().items[k as usize].pos);
            let via = solver
                .level()
                .goals
                .iter()
                .filter_map(|g| Some(solver.dist(here, *g)? + 1 + solver.dist(*g, target)?))
                .min()
                .unwrap_or(UNREACHABLE);
            1 + via + 1
        }
        // A move, or an Interact that does nothing toward the goal.
        _ => 1 + goal_cost(solver, next.pos, goal),
    }
}

/// P(a | s, g) over [`Action::ALL`] for rationality `beta`.
pub fn action_probs(solver: &Solver, human: &AgentState, floor: ItemSet, goal: SubGoal, beta: f64) -> [f64; 6] {
    let q = Action::ALL.map(|a| q_value(solver, human, floor, goal, a) as f64);
    let q_min = q.iter().cloned().fold(f64::INFINITY, f64::min);
    // Shifting by the minimum keeps exp() from underflowing to all zeros.
    let w = q.map(|qa| (-beta * (qa - q_min)).exp());
    let total: f64 = w.iter().sum();
    w.map(|x| x / total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Level;
    use std::collections::BTreeMap;

    fn solver(map: &str) -> Solver {
        Solver::new(&Level::from_map("t", "", 200, map, BTreeMap::new()).unwrap())
    }

    #[test]
    fn moving_toward_the_goal_is_most_likely() {
        // Human at (0,2), carrot at (4,2): Right is the only progressing move.
        let s = solver(".....\n.....\nH...c\n.....\nR...G\n");
        let h = AgentState { pos: s.level().human_start, holding: None };
        let p = action_probs(&s, &h, s.level().all_items(), SubGoal::Item(0), 2.0);
        let right = p[Action::Right.index()];
        assert!(Action::ALL.iter().all(|a| *a == Action::Right || p[a.index()] < right));
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // β = 0 is indifferent.
        let flat = action_probs(&s, &h, s.level().all_items(), SubGoal::Item(0), 0.0);
        assert!(flat.iter().all(|x| (x - 1.0 / 6.0).abs() < 1e-12));
    }

    #[test]
    fn interact_values() {
        let s = solver("H....\nc....\n.....\n.....\nR...G\n");
        let lv = s.level();
        let on_item = AgentState { pos: lv.items[0].pos, holding: None };
        assert_eq!(q_value(&s, &on_item, lv.all_items(), SubGoal::Item(0), Action::Interact), 1);
        assert_eq!(q_value(&s, &on_item, lv.all_items(), SubGoal::Item(0), Action::Wait), 2);
        let carrying = AgentState { pos: lv.goals[0], holding: Some(0) };
        assert_eq!(q_value(&s, &carrying, 0, SubGoal::Deliver, Action::Interact), 1);
        assert_eq!(sub_goals(&carrying, 0), vec![SubGoal::Deliver]);
        assert!(!is_open(&carrying, lv.all_items(), SubGoal::Item(0)));
    }

    #[test]
    fn picking_up_the_wrong_item_is_a_detour_through_the_goal() {
        // Items: carrot (1,0) = 0, lettuce (4,0) = 1; goal at (4,4).
        let s = solver("Hc..l\n.....\n.....\n.....\nR...G\n");
        let lv = s.level();
        let on_carrot = AgentState { pos: lv.items[0].pos, holding: None };
        let q = q_value(&s, &on_carrot, lv.all_items(), SubGoal::Item(1), Action::Interact);
        // (1,0) → goal (4,4): 7, deliver 1, goal → (4,0): 4, pick up 1, plus this step.
        assert_eq!(q, 1 + 7 + 1 + 4 + 1);
    }
}
