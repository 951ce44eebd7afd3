//! The rules the models and humans ask (`world::solo_step` and what is built
//! on it) agree with the step function, on every shipped level, every cell
//! and every action.

use cobot::Solver;
use cobot::agent::SubGoal;
use cobot::ai::bayes::distinct_robot_actions;
use cobot::ai::human_model::{goal_cost, q_value};
use cobot::shipped;
use cobot::world::{Action, Agent, AgentState, Event, JointAction, JointState, solo_step, step, step_events};

/// Every agent state on a level's floor: empty hands or holding item 0.
fn agent_states(solver: &Solver) -> Vec<AgentState> {
    let level = solver.level();
    (0..level.cells())
        .map(|i| level.pos_of(i))
        .filter(|&p| !level.is_wall(p))
        .flat_map(|pos| [AgentState { pos, holding: None }, AgentState { pos, holding: Some(0) }])
        .collect()
}

fn solvers() -> Vec<Solver> {
    shipped::LEVELS.iter().map(|l| Solver::new(&shipped::load(l).expect("shipped levels load"))).collect()
}

/// The joint state with only `me` on the grid.
fn alone(me: Agent, a: AgentState, floor: u16) -> JointState {
    let (robot, human) = match me {
        Agent::Robot => (Some(a), None),
        Agent::Human => (None, Some(a)),
    };
    JointState { robot, human, floor, delivered: 0 }
}

#[test]
fn solo_step_is_the_step_of_an_agent_whose_partner_waits_out_of_the_way() {
    for solver in solvers() {
        let level = solver.level();
        let states = agent_states(&solver);
        for me in Agent::BOTH {
            for a in &states {
                let floor = if a.holding.is_some() { level.all_items() & !1 } else { level.all_items() };
                for action in Action::ALL {
                    let (next, next_floor, event) = solo_step(level, me, *a, floor, action);
                    // The partner waits on a floor cell that is neither the
                    // agent's cell nor its target: the joint step then moves
                    // the agent exactly as the solo step does.
                    let target = cobot::world::move_target(level, a.pos, action);
                    let partner = states.iter().find(|o| o.pos != a.pos && o.pos != target && o.holding.is_none());
                    let Some(partner) = partner else { continue };
                    let mut joint = alone(me, *a, floor);
                    match me {
                        Agent::Robot => joint.human = Some(*partner),
                        Agent::Human => joint.robot = Some(*partner),
                    }
                    let ja = match me {
                        Agent::Robot => JointAction::new(action, Action::Wait),
                        Agent::Human => JointAction::new(Action::Wait, action),
                    };
                    let (after, events) = step_events(level, &joint, ja);
                    assert_eq!(*after.agent(me).unwrap(), next, "{me} {action} from {:?} in {}", a, level.name);
                    assert_eq!(after.floor, next_floor);
                    assert_eq!(events.0[me.index()], event);
                }
            }
        }
    }
}

#[test]
fn the_robot_actions_bayes_and_mcts_consider_are_those_that_change_the_robot_under_step() {
    for solver in solvers() {
        let level = solver.level();
        for r in agent_states(&solver) {
            let floor = if r.holding.is_some() { level.all_items() & !1 } else { level.all_items() };
            let state = alone(Agent::Robot, r, floor);
            let changes: Vec<Action> = Action::ALL
                .into_iter()
                .filter(|&a| a == Action::Wait || step(level, &state, JointAction::new(a, Action::Wait)).robot != Some(r))
                .collect();
            assert_eq!(distinct_robot_actions(&solver, &state), changes, "robot {r:?} in {}", level.name);
        }
    }
}

#[test]
fn the_human_models_q_value_is_one_step_plus_the_cost_to_go_after_step() {
    for solver in solvers() {
        let level = solver.level();
        for h in agent_states(&solver) {
            let floor = if h.holding.is_some() { level.all_items() & !1 } else { level.all_items() };
            let goals = if h.holding.is_some() { vec![SubGoal::Deliver] } else { (0..level.n_items() as u8).map(SubGoal::Item).collect() };
            let state = alone(Agent::Human, h, floor);
            for goal in goals {
                for a in Action::ALL {
                    let (next, events) = step_events(level, &state, JointAction::new(Action::Wait, a));
                    let q = q_value(&solver, &h, floor, goal, a);
                    match (events.0[Agent::Human.index()], goal) {
                        (Some(Event::Delivered { .. }), SubGoal::Deliver) => assert_eq!(q, 1),
                        (Some(Event::PickedUp { item, .. }), SubGoal::Item(k)) if item == k => assert_eq!(q, 1),
                        // Picking up another item costs at least the walk through a goal.
                        (Some(Event::PickedUp { .. }), SubGoal::Item(_)) => assert!(q > 2),
                        _ => assert_eq!(q, 1 + goal_cost(&solver, next.human.unwrap().pos, goal), "{a} toward {goal:?} from {h:?}"),
                    }
                }
            }
        }
    }
}
