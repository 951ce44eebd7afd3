//! `stubborn`: a person who pushes on. It fetches the item nearest to it
//! and delivers it to the nearest goal; a move the robot stops it tries
//! again, up to [`PUSH`] times in a row, and only then takes another way
//! for [`AWAY`] steps (round the robot, or backing away from it when there
//! is no way round) before it pushes on again. Deterministic.

use crate::human::HumanKind;
use crate::human::habits::{Choice, PushOn, Walker};

/// Stopped moves in a row before it tries another way.
pub const PUSH: usize = 5;
/// Steps it keeps to the other way.
pub const AWAY: usize = 4;

/// The `stubborn` human.
pub fn new() -> Walker {
    Walker::new(HumanKind::Stubborn, Choice::Nearest, false, PushOn::new(PUSH, AWAY))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::habits::testing::*;
    use crate::world::{Action, Agent, JointState};

    #[test]
    fn it_pushes_five_times_then_backs_away_four_steps_then_pushes_again() {
        // Carrying its item to the goal past a robot that never moves.
        let solver = solver("....H...cG\n#########R\n");
        let mut start = JointState::start(solver.level());
        start.robot.as_mut().unwrap().pos = crate::world::Pos::new(6, 0);
        start.floor = 0;
        start.human.as_mut().unwrap().holding = Some(0);
        let (states, actions) = play(&solver, &mut new(), start, 14, |_, _| Action::Wait);
        let human: Vec<Action> = actions.iter().map(|a| a.human).collect();
        use Action::{Left, Right};
        assert_eq!(human, [Right, Right, Right, Right, Right, Right, Left, Left, Left, Left, Right, Right, Right, Right]);
        let failed =
            (0..actions.len()).filter(|&t| crate::world::move_failed(solver.level(), &states[t], actions[t], &states[t + 1], Agent::Human));
        assert_eq!(failed.collect::<Vec<_>>(), [1, 2, 3, 4, 5]);
    }

    #[test]
    fn it_goes_round_a_robot_in_an_open_room() {
        let solver = solver(".....\nH.R.G\n.....\nc....\n");
        let mut start = JointState::start(solver.level());
        start.floor = 0;
        start.human.as_mut().unwrap().holding = Some(0);
        let (states, _) = play(&solver, &mut new(), start, 30, |_, _| Action::Wait);
        assert!(states.last().unwrap().is_done(solver.level()), "it delivered round the robot");
    }
}
