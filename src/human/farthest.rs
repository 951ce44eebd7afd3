//! `farthest`: a person who takes the farthest item first. While its hands
//! are empty it heads for the item farthest from it (walking distance),
//! and delivers to the nearest goal. A move the robot stops it tries again
//! up to [`PUSH`] times in a row, then takes another way for [`AWAY`]
//! steps. Deterministic.

use crate::human::HumanKind;
use crate::human::habits::{Choice, PushOn, Walker};

/// Stopped moves in a row before it tries another way.
pub const PUSH: usize = 3;
/// Steps it keeps to the other way.
pub const AWAY: usize = 3;

/// The `farthest` human.
pub fn new() -> Walker {
    Walker::new(HumanKind::Farthest, Choice::Farthest, true, PushOn::new(PUSH, AWAY))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::human::habits::testing::*;

    #[test]
    fn it_fetches_the_items_farthest_first() {
        // From H: l is 2 away, c 4, m 6.
        let solver = solver("c...H.l\n.......\nm.....G\nR......\n");
        let (states, _) = play(&solver, &mut new(), alone(&solver), 100, |_, _| crate::world::Action::Wait);
        assert!(states.last().unwrap().is_done(solver.level()));
        let mut order = Vec::new();
        for w in states.windows(2) {
            if let (None, Some(k)) = (w[0].human.unwrap().holding, w[1].human.unwrap().holding) {
                order.push(solver.level().items[k as usize].pos);
            }
        }
        use crate::world::Pos;
        // m first; then, from the goal, c (8 away) before l (2).
        assert_eq!(order, [Pos::new(0, 2), Pos::new(0, 0), Pos::new(6, 0)]);
    }
}
