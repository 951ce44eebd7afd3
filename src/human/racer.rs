//! `racer`: a person who races the robot. While its hands are empty it
//! heads for the item nearest to the robot, switching whenever the robot
//! comes nearer to another, and delivers to the nearest goal. A move the
//! robot stops it tries again up to [`PUSH`] times in a row, then takes
//! another way for [`AWAY`] steps. Deterministic.

use crate::human::HumanKind;
use crate::human::habits::{Choice, PushOn, Walker};

/// Stopped moves in a row before it tries another way.
pub const PUSH: usize = 3;
/// Steps it keeps to the other way.
pub const AWAY: usize = 2;

/// The `racer` human.
pub fn new() -> Walker {
    Walker::new(HumanKind::Racer, Choice::NearestToRobot, false, PushOn::new(PUSH, AWAY))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::habits::testing::*;
    use crate::world::{Action, JointState};

    #[test]
    fn it_heads_for_the_item_nearest_the_robot_and_switches_when_the_robot_turns() {
        // l is the robot's nearest at first; as the robot walks left along
        // the middle row, c becomes its nearest, and the human turns back.
        let solver = solver("c....H........l.\n...............R\n.......G........\n");
        let (states, actions) = play(&solver, &mut new(), JointState::start(solver.level()), 12, |_, _| Action::Left);
        let human: Vec<Action> = actions.iter().map(|a| a.human).collect();
        assert_eq!(human[..8], [Action::Right; 8], "toward l, the robot's nearest");
        assert_eq!(human[8..], [Action::Left; 4], "toward c once the robot is nearer it");
        for t in 0..actions.len() {
            let target = Choice::NearestToRobot.item(&solver, &states[t]).unwrap();
            let at = solver.level().items[target as usize].pos;
            let d = |s: &JointState| solver.dist(s.human.unwrap().pos, at).unwrap();
            assert_eq!(d(&states[t + 1]) + 1, d(&states[t]), "step {t}: a step toward the robot's nearest item");
        }
    }
}
