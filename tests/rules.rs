//! Every rule of assets/RULES.md ("A timestep" and the end of an episode), through
//! the public API, and invariants of the step function on random levels.

use std::collections::BTreeMap;
use std::sync::Arc;

use cobot::generate::{GenParams, generate};
use cobot::session::{Outcome, Session};
use cobot::world::{Action, Agent, AgentState, Collisions, Event, JointAction, JointState, Pos, move_target, step, step_events};
use cobot::{Level, Solver};
use proptest::prelude::*;

use Action::{Down, Interact, Left, Right, Up, Wait};

fn level_with_steps(map: &str, max_steps: u32) -> Level {
    Level::from_map("test", "", max_steps, map, BTreeMap::new()).unwrap_or_else(|e| panic!("{e}"))
}

fn level(map: &str) -> Level {
    level_with_steps(map, 200)
}

fn ja(robot: Action, human: Action) -> JointAction {
    JointAction::new(robot, human)
}

fn pos(s: &JointState, agent: Agent) -> Pos {
    s.agent(agent).expect("agent present").pos
}

fn p(x: u8, y: u8) -> Pos {
    Pos::new(x, y)
}

/// Plays the joint actions from `s`, returning the last state.
fn play(level: &Level, s: &JointState, actions: &[JointAction]) -> JointState {
    actions.iter().fold(*s, |s, a| step(level, &s, *a))
}

// ---- moves ---------------------------------------------------------------

#[test]
fn a_move_into_a_wall_stays() {
    let l = level("R#.H\n....\nb.G.");
    let s = step(&l, &JointState::start(&l), ja(Right, Left));
    assert_eq!(pos(&s, Agent::Robot), p(0, 0), "the wall at (1,0) blocks the robot");
    assert_eq!(pos(&s, Agent::Human), p(2, 0), "the human moves freely");
}

#[test]
fn a_move_off_the_grid_stays() {
    let l = level("R..H\n....\nb.G.");
    let start = JointState::start(&l);
    for (r, h) in [(Up, Up), (Left, Right)] {
        let s = step(&l, &start, ja(r, h));
        assert_eq!(pos(&s, Agent::Robot), p(0, 0), "robot {r} off the grid");
        assert_eq!(pos(&s, Agent::Human), p(3, 0), "human {h} off the grid");
    }
    // The bottom edge.
    let l = level("b..G\n....\nR..H");
    let s = step(&l, &JointState::start(&l), ja(Down, Down));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 2), p(3, 2)));
}

#[test]
fn moves_in_every_direction_change_the_coordinates_as_documented() {
    // (x, y) = (column, row), (0, 0) top left: Up is y - 1, Right is x + 1.
    let l = level(".....\n..R..\n.....\nb...H\n....G");
    let start = JointState::start(&l);
    for (a, want) in [(Up, p(2, 0)), (Down, p(2, 2)), (Left, p(1, 1)), (Right, p(3, 1)), (Wait, p(2, 1)), (Interact, p(2, 1))] {
        assert_eq!(pos(&step(&l, &start, ja(a, Wait)), Agent::Robot), want, "{a}");
    }
}

#[test]
fn both_stay_when_they_would_enter_the_same_cell() {
    let l = level("R.H\n...\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Right, Left));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(2, 0)));
    // From two sides of a cell at right angles, too.
    let l = level("R..\n.H.\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Right, Up));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(1, 1)));
}

#[test]
fn both_stay_when_they_would_swap_cells() {
    let l = level("RH.\n...\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Right, Left));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(1, 0)));
    let l = level("R..\nH..\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Down, Up));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(0, 1)));
}

#[test]
fn an_agent_may_follow_into_the_cell_the_other_leaves() {
    let l = level("RH.\n...\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Right, Right));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 0), p(2, 0)));
    // The human follows the robot, and the leader may turn.
    let l = level("HR.\n...\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Down, Right));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 1), p(1, 0)));
}

#[test]
fn both_stay_when_one_is_blocked_by_a_wall_and_the_other_moves_into_its_cell() {
    // The human's move hits the wall, so it stays on (1,0), the robot's target.
    let l = level("RH#\n...\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Right, Right));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(1, 0)));
    // The same with the grid's edge.
    let l = level("..b\n.RH\n..G");
    let s = step(&l, &JointState::start(&l), ja(Right, Right));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 1), p(2, 1)));
}

#[test]
fn both_stay_when_one_moves_into_an_agent_that_does_not_move() {
    let l = level("RH.\n...\nb.G");
    for still in [Wait, Interact] {
        let s = step(&l, &JointState::start(&l), ja(Right, still));
        assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(1, 0)), "human {still}");
        let s = step(&l, &JointState::start(&l), ja(still, Left));
        assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(1, 0)), "robot {still}");
    }
}

// ---- without collisions (the thesis's world) -------------------------------

fn level_none(map: &str) -> Level {
    level(map).with_collisions(Collisions::None, "test").expect("any level is valid without collisions")
}

#[test]
fn without_collisions_both_enter_the_same_cell() {
    let l = level_none("R.H\n...\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Right, Left));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 0), p(1, 0)), "they share (1,0)");
    // And leave it again, each its own way.
    let s = step(&l, &s, ja(Down, Right));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 1), p(2, 0)));
}

#[test]
fn without_collisions_they_pass_through_each_other() {
    let l = level_none("RH.\n...\nb.G");
    let s = step(&l, &JointState::start(&l), ja(Right, Left));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 0), p(0, 0)), "they swap cells");
}

#[test]
fn without_collisions_one_walks_into_a_partner_that_stays() {
    let l = level_none("RH.\n...\nb.G");
    for still in [Wait, Interact] {
        let s = step(&l, &JointState::start(&l), ja(Right, still));
        assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 0), p(1, 0)), "human {still}");
    }
    // Walls and the grid's edge still stop a move.
    let s = step(&l, &JointState::start(&l), ja(Up, Up));
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 0), p(1, 0)));
}

#[test]
fn without_collisions_the_robot_gets_an_item_both_pick_up_in_one_step() {
    // The tie rule of `Collisions::None`: the robot's interact is resolved first.
    let l = level_none("Rb.H\n....\n..G.");
    let b = l.item_at(p(1, 0)).unwrap();
    let both_on_b = play(&l, &JointState::start(&l), &[ja(Right, Left), ja(Wait, Left)]);
    assert_eq!((pos(&both_on_b, Agent::Robot), pos(&both_on_b, Agent::Human)), (p(1, 0), p(1, 0)));
    let (s, ev) = step_events(&l, &both_on_b, ja(Interact, Interact));
    assert_eq!(s.robot.unwrap().holding, Some(b));
    assert_eq!(s.human.unwrap().holding, None, "the human's interact finds the cell empty");
    assert_eq!(ev.iter().copied().collect::<Vec<_>>(), vec![Event::PickedUp { agent: Agent::Robot, item: b }]);
    // One cook alone on the item still takes it, robot or human.
    let (s, _) = step_events(&l, &both_on_b, ja(Wait, Interact));
    assert_eq!((s.robot.unwrap().holding, s.human.unwrap().holding), (None, Some(b)));
}

#[test]
fn without_collisions_both_deliver_on_one_goal_in_one_step() {
    let l = level_none("Rb.H\n...c\n..G.");
    let (b, c) = (l.item_at(p(1, 0)).unwrap(), l.item_at(p(3, 1)).unwrap());
    let s = play(&l, &JointState::start(&l), &[ja(Right, Down), ja(Interact, Interact), ja(Down, Down), ja(Down, Left), ja(Right, Wait)]);
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(2, 2), p(2, 2)));
    let (s, ev) = step_events(&l, &s, ja(Interact, Interact));
    assert_eq!(s.delivered, (1 << b) | (1 << c));
    assert!(s.is_done(&l));
    assert_eq!(ev.iter().count(), 2);
}

// ---- interact ------------------------------------------------------------

#[test]
fn walking_onto_an_item_does_not_pick_it_up() {
    let l = level("Rb.H\n....\n..G.");
    let s = step(&l, &JointState::start(&l), ja(Right, Wait));
    assert_eq!(pos(&s, Agent::Robot), p(1, 0));
    assert_eq!(s.robot.unwrap().holding, None);
    assert_eq!(s.floor, l.all_items());
}

#[test]
fn interact_with_empty_hands_on_an_item_picks_it_up() {
    let l = level("Rb.H\n.c..\n..G.");
    let on_b = step(&l, &JointState::start(&l), ja(Right, Wait));
    let b = l.item_at(p(1, 0)).unwrap();
    let (s, ev) = step_events(&l, &on_b, ja(Interact, Wait));
    assert_eq!(s.robot.unwrap().holding, Some(b));
    assert_eq!(s.floor, l.all_items() & !(1 << b), "the item leaves the floor");
    assert_eq!(pos(&s, Agent::Robot), p(1, 0), "interact does not move");
    assert_eq!(ev.iter().copied().collect::<Vec<_>>(), vec![Event::PickedUp { agent: Agent::Robot, item: b }]);
    assert_eq!(l.item_name(b), "broccoli");
}

#[test]
fn an_agent_holds_at_most_one_item() {
    let l = level("Rb.H\n.c..\n..G.");
    let holding_b = play(&l, &JointState::start(&l), &[ja(Right, Wait), ja(Interact, Wait), ja(Down, Wait)]);
    assert_eq!(pos(&holding_b, Agent::Robot), p(1, 1), "on the carrot");
    let (s, ev) = step_events(&l, &holding_b, ja(Interact, Wait));
    assert_eq!(s, holding_b, "interact with full hands off a goal does nothing");
    assert!(ev.is_empty());
}

#[test]
fn interact_holding_an_item_on_a_goal_delivers_it() {
    let l = level("Rb.H\n....\n.G..");
    let b = 0;
    let on_goal = play(&l, &JointState::start(&l), &[ja(Right, Wait), ja(Interact, Wait), ja(Down, Wait), ja(Down, Wait)]);
    assert_eq!(pos(&on_goal, Agent::Robot), p(1, 2));
    assert_eq!(on_goal.robot.unwrap().holding, Some(b));
    let (s, ev) = step_events(&l, &on_goal, ja(Interact, Wait));
    assert_eq!(s.robot.unwrap().holding, None);
    assert_eq!(s.delivered, 1 << b);
    assert_eq!(s.floor, 0, "a delivered item leaves the game");
    assert!(s.is_done(&l));
    assert_eq!(ev.iter().copied().collect::<Vec<_>>(), vec![Event::Delivered { agent: Agent::Robot, item: b }]);
}

#[test]
fn interact_holding_an_item_off_the_goal_does_nothing() {
    // Items can be put down only on a goal cell: not on floor, not on another item's cell.
    let l = level("Rb.H\n....\n..G.");
    let holding = play(&l, &JointState::start(&l), &[ja(Right, Wait), ja(Interact, Wait)]);
    for s in [holding, step(&l, &holding, ja(Down, Wait))] {
        let (next, ev) = step_events(&l, &s, ja(Interact, Wait));
        assert_eq!(next, s);
        assert!(ev.is_empty());
    }
}

#[test]
fn interact_on_an_empty_cell_does_nothing() {
    let l = level("R..H\n.b..\n..G.");
    let start = JointState::start(&l);
    let (s, ev) = step_events(&l, &start, ja(Interact, Interact));
    assert_eq!(s, start, "empty floor");
    assert!(ev.is_empty());
    // A goal with empty hands, and the cell of an item already taken.
    let on_goal = play(&l, &start, &[ja(Down, Wait), ja(Right, Wait), ja(Interact, Wait), ja(Down, Wait), ja(Right, Wait)]);
    assert_eq!(pos(&on_goal, Agent::Robot), p(2, 2));
    let delivered = step(&l, &on_goal, ja(Interact, Wait));
    assert!(delivered.is_done(&l));
    let back = play(&l, &delivered, &[ja(Up, Wait), ja(Left, Wait)]);
    assert_eq!(pos(&back, Agent::Robot), p(1, 1), "the broccoli's cell");
    assert_eq!(step(&l, &back, ja(Interact, Wait)), back);
    let at_goal_empty = play(&l, &back, &[ja(Right, Wait), ja(Down, Wait)]);
    assert_eq!(step(&l, &at_goal_empty, ja(Interact, Wait)), at_goal_empty);
}

#[test]
fn both_agents_interact_in_the_same_step() {
    let l = level("RbcH\n....\nG..G");
    let s = play(&l, &JointState::start(&l), &[ja(Right, Left)]);
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(1, 0), p(2, 0)));
    let (s, ev) = step_events(&l, &s, ja(Interact, Interact));
    assert_eq!((s.robot.unwrap().holding, s.human.unwrap().holding), (Some(0), Some(1)));
    assert_eq!(ev.iter().count(), 2);
    // Both deliver at once, on the two goals.
    let s = play(&l, &s, &[ja(Left, Right), ja(Down, Down), ja(Down, Down)]);
    assert_eq!((pos(&s, Agent::Robot), pos(&s, Agent::Human)), (p(0, 2), p(3, 2)));
    let (s, ev) = step_events(&l, &s, ja(Interact, Interact));
    assert!(s.is_done(&l));
    assert_eq!(
        ev.iter().copied().collect::<Vec<_>>(),
        vec![Event::Delivered { agent: Agent::Robot, item: 0 }, Event::Delivered { agent: Agent::Human, item: 1 }]
    );
}

#[test]
fn interact_uses_the_position_at_the_start_of_the_step() {
    // The human steps off the carrot while the robot interacts: the human's
    // own Interact is what counts for the human, never a move.
    let l = level("R.cH\n....\n..G.");
    let on_c = step(&l, &JointState::start(&l), ja(Wait, Left));
    assert_eq!(pos(&on_c, Agent::Human), p(2, 0));
    let (s, ev) = step_events(&l, &on_c, ja(Right, Interact));
    assert_eq!(s.human.unwrap().holding, Some(0), "picked up from (2,0)");
    assert_eq!(pos(&s, Agent::Robot), p(1, 0), "the robot moved beside it");
    assert_eq!(ev.iter().count(), 1);
}

// ---- absent agent ----------------------------------------------------------

#[test]
fn an_absent_agent_is_off_the_grid() {
    let l = level("RH.\n...\nb.G");
    let solo = JointState::start_solo(&l, Agent::Robot);
    assert!(solo.human.is_none());
    // The robot walks into the human's start cell; the human's action is ignored.
    let s = step(&l, &solo, ja(Right, Interact));
    assert_eq!(pos(&s, Agent::Robot), p(1, 0));
    assert!(s.human.is_none());
    let solo = JointState::start_solo(&l, Agent::Human);
    let s = step(&l, &solo, ja(Down, Left));
    assert!(s.robot.is_none());
    assert_eq!(pos(&s, Agent::Human), p(0, 0), "into the robot's start cell");
    // A session without the human.
    let session = Session::new(Arc::new(Solver::new(&l)), false);
    assert!(session.state().human.is_none());
    assert!(session.state().robot.is_some());
}

// ---- the end of an episode -------------------------------------------------

#[test]
fn every_action_costs_a_timestep() {
    let l = level("R.bH\n....\n..G.");
    let mut session = Session::new(Arc::new(Solver::new(&l)), true);
    for (k, a) in Action::ALL.into_iter().enumerate() {
        session.step(ja(a, Wait)).expect("the episode goes on");
        assert_eq!(session.t(), k + 1, "{a}");
    }
}

#[test]
fn an_episode_succeeds_when_every_item_is_delivered() {
    let l = level_with_steps("R.bH\n....\n..G.", 50);
    let plan = Solver::new(&l).joint_optimum();
    let mut session = Session::new(Arc::new(Solver::new(&l)), true);
    for (t, a) in plan.steps.iter().enumerate() {
        assert_eq!(session.outcome(), None, "still going at T={t}");
        session.step(*a).expect("the episode goes on");
    }
    assert_eq!(session.outcome(), Some(Outcome::Success));
    assert_eq!(session.t(), plan.cost() as usize);
    assert!(session.step(ja(Wait, Wait)).is_none(), "nothing happens after the end");
    assert_eq!(session.t(), plan.cost() as usize);
}

#[test]
fn an_episode_fails_after_max_steps() {
    let l = level_with_steps("R.bH\n....\n..G.", 3);
    let mut session = Session::new(Arc::new(Solver::new(&l)), true);
    for _ in 0..2 {
        session.step(ja(Wait, Wait));
        assert_eq!(session.outcome(), None);
    }
    session.step(ja(Wait, Wait));
    assert_eq!(session.outcome(), Some(Outcome::OutOfSteps));
    assert!(session.step(ja(Wait, Wait)).is_none());
    assert_eq!(session.t(), 3);
}

#[test]
fn delivering_the_last_item_on_the_last_step_is_a_success() {
    let l = level("R.bH\n....\n..G.");
    let t_star = Solver::new(&l).joint_optimum().cost();
    let tight = level_with_steps("R.bH\n....\n..G.", t_star);
    let solver = Arc::new(Solver::new(&tight));
    let plan = solver.joint_optimum();
    let mut session = Session::new(solver, true);
    for a in &plan.steps {
        session.step(*a);
    }
    assert_eq!(session.outcome(), Some(Outcome::Success));
}

#[test]
fn quitting_ends_an_episode_but_not_a_finished_one() {
    let l = level("R.bH\n....\n..G.");
    let mut session = Session::new(Arc::new(Solver::new(&l)), true);
    session.step(ja(Wait, Wait));
    session.quit();
    assert_eq!(session.outcome(), Some(Outcome::Quit));
    assert!(session.step(ja(Wait, Wait)).is_none());
    let solver = Arc::new(Solver::new(&l));
    let plan = solver.joint_optimum();
    let mut done = Session::new(solver, true);
    for a in &plan.steps {
        done.step(*a);
    }
    done.quit();
    assert_eq!(done.outcome(), Some(Outcome::Success));
}

#[test]
fn action_names_are_the_six_of_the_rules() {
    let names: Vec<&str> = Action::ALL.iter().map(|a| a.name()).collect();
    assert_eq!(names, ["Up", "Down", "Left", "Right", "Wait", "Interact"]);
    for a in Action::ALL {
        assert_eq!(a.name().parse::<Action>(), Ok(a));
        assert_eq!(serde_json::to_string(&a).unwrap(), format!("\"{}\"", a.name()));
    }
    assert!("Jump".parse::<Action>().is_err());
}

// ---- invariants on random levels -------------------------------------------

/// A random valid level (or `None` when the generator finds no valid layout).
fn random_level(width: u8, height: u8, items: usize, walls: usize, seed: u64) -> Option<Level> {
    let cells = width as usize * height as usize;
    let items = 1 + items % (cells - 3).min(6);
    let walls = walls % (cells - 3 - items + 1);
    generate(GenParams { width, height, items, walls, seed }).ok()
}

fn check_invariants(l: &Level, s: &JointState) -> Result<(), TestCaseError> {
    check_items_and_cells(l, s)?;
    if let (Some(r), Some(h), Collisions::Block) = (s.robot, s.human, l.collisions) {
        prop_assert_ne!(r.pos, h.pos, "agents share a cell");
    }
    Ok(())
}

fn check_items_and_cells(l: &Level, s: &JointState) -> Result<(), TestCaseError> {
    let n = l.n_items() as u32;
    let agents: Vec<&AgentState> = [s.robot.as_ref(), s.human.as_ref()].into_iter().flatten().collect();
    let held: Vec<u8> = agents.iter().filter_map(|a| a.holding).collect();
    let held_mask = held.iter().fold(0u16, |m, i| m | (1 << i));
    prop_assert_eq!(s.floor.count_ones() + held.len() as u32 + s.delivered.count_ones(), n, "item count conserved");
    prop_assert_eq!(s.floor | held_mask | s.delivered, l.all_items(), "every item is somewhere");
    prop_assert!(s.floor & held_mask == 0 && s.floor & s.delivered == 0 && held_mask & s.delivered == 0, "nowhere twice");
    for a in &agents {
        prop_assert!(l.in_bounds(a.pos), "agent off the grid at {}", a.pos);
        prop_assert!(!l.is_wall(a.pos), "agent on a wall at {}", a.pos);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn random_play_keeps_the_invariants(
        width in 2u8..=6, height in 2u8..=6, items in 0usize..8, walls in 0usize..6, seed in any::<u64>(),
        presence in 0usize..3, none in any::<bool>(),
        actions in prop::collection::vec((0usize..6, 0usize..6), 0..120),
    ) {
        let Some(l) = random_level(width, height, items, walls, seed) else {
            return Err(TestCaseError::reject("no valid level for these parameters"));
        };
        let l = if none { l.with_collisions(Collisions::None, "random").expect("valid without collisions") } else { l };
        let mut s = match presence {
            0 => JointState::start(&l),
            1 => JointState::start_solo(&l, Agent::Robot),
            _ => JointState::start_solo(&l, Agent::Human),
        };
        check_invariants(&l, &s)?;
        for (r, h) in actions {
            let action = JointAction::new(Action::ALL[r], Action::ALL[h]);
            let next = step(&l, &s, action);
            if none {
                // Without collisions every move is made: each agent ends where it alone would.
                for agent in Agent::BOTH {
                    if let (Some(a), Some(b)) = (s.agent(agent), next.agent(agent)) {
                        prop_assert_eq!(b.pos, move_target(&l, a.pos, action.of(agent)), "{} did not make its move", agent);
                    }
                }
            }
            check_invariants(&l, &next)?;
            prop_assert_eq!(next.delivered & s.delivered, s.delivered, "a delivery is never undone");
            prop_assert_eq!(next.floor & !s.floor, 0, "nothing returns to the floor");
            prop_assert_eq!(next.robot.is_some(), s.robot.is_some(), "an agent never appears or leaves");
            prop_assert_eq!(next.human.is_some(), s.human.is_some(), "an agent never appears or leaves");
            for agent in Agent::BOTH {
                if let (Some(a), Some(b)) = (s.agent(agent), next.agent(agent)) {
                    let d = a.pos.x.abs_diff(b.pos.x) + a.pos.y.abs_diff(b.pos.y);
                    prop_assert!(d <= 1, "{agent} jumped from {} to {}", a.pos, b.pos);
                }
            }
            s = next;
        }
    }
}
