//! The guided tutorial of the first shipped level: one prompt at a time,
//! read from the episode so far, so it advances as the player does each
//! thing (walk onto a vegetable, pick it up, carry it, deliver it) and
//! starts over with a restart.
//!
//! No terminal code here.

use crate::level::Level;
use crate::world::{Agent, Event, Events, JointState};

/// The steps of the tutorial before it is done.
pub const STAGES: usize = 4;

/// Whether `level` is the tutorial level (the first shipped level, as shipped).
pub fn is_tutorial(level: &Level) -> bool {
    crate::shipped::LEVELS.first().is_some_and(|s| s.text == level.source)
}

/// The tutorial's prompt after the steps played (`states` one longer than
/// `events`): which stage (1-based, of [`STAGES`], or `None` once the player
/// has delivered) and what to do now.
pub fn prompt(level: &Level, states: &[JointState], events: &[Events]) -> (Option<usize>, String) {
    let state = states.last().expect("an episode has a state");
    let delivered = events.iter().flat_map(|e| e.iter()).any(|e| matches!(e, Event::Delivered { agent: Agent::Human, .. }));
    let Some(me) = state.human else { return (None, String::new()) };
    if delivered {
        let left = level.n_items() as u32 - state.delivered.count_ones();
        let text = if left == 0 {
            "Every vegetable is delivered: well done!".to_string()
        } else {
            format!("Delivered! {left} left: fetch one or make way for the robot. Fewer steps score higher.")
        };
        return (None, text);
    }
    if let Some(i) = me.holding {
        let name = level.item_name(i);
        return if level.is_goal(me.pos) {
            (Some(4), format!("You stand on the goal: press Space to deliver the {name}."))
        } else {
            (Some(3), format!("Carry the {name} to the goal G (the green cell)."))
        };
    }
    if let Some(i) = level.item_at(me.pos).filter(|i| state.floor & (1 << i) != 0) {
        return (Some(2), format!("You stand on the {}: press Space (or e) to pick it up.", level.item_name(i)));
    }
    // The nearest vegetable still on the floor and free of the robot, by steps on the grid.
    let dist = level.distances(me.pos, None);
    let robot_at = state.robot.map(|r| r.pos);
    let nearest = (0..level.n_items() as u8)
        .filter(|i| state.floor & (1 << i) != 0 && Some(level.items[*i as usize].pos) != robot_at)
        .min_by_key(|&i| (dist[level.index(level.items[i as usize].pos)], i));
    let what = nearest.map_or("a vegetable".to_string(), |i| {
        format!("a vegetable, e.g. the {} ({})", level.item_name(i), level.items[i as usize].letter)
    });
    (Some(1), format!("You are H. Walk with the arrow keys onto {what}."))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Action, JointAction, step_events};

    /// Plays the human's keys in level 01 with a robot that waits; returns each stage.
    fn stages(keys: &[Action]) -> Vec<Option<usize>> {
        let level = crate::shipped::load(&crate::shipped::LEVELS[0]).unwrap();
        assert!(is_tutorial(&level));
        let mut states = vec![JointState::start(&level)];
        let mut events = Vec::new();
        let mut out = vec![prompt(&level, &states, &events).0];
        for &a in keys {
            let (next, ev) = step_events(&level, states.last().unwrap(), JointAction::new(Action::Wait, a));
            states.push(next);
            events.push(ev);
            out.push(prompt(&level, &states, &events).0);
        }
        out
    }

    #[test]
    fn the_prompts_advance_as_the_player_does_each_thing() {
        use Action::*;
        // 01: H at (4,2), the tomato at (3,1), the goal at (2,4).
        let got = stages(&[Left, Up, Interact, Down, Down, Down, Left, Interact]);
        assert_eq!(got, vec![Some(1), Some(1), Some(2), Some(3), Some(3), Some(3), Some(3), Some(4), None]);
    }

    #[test]
    fn only_the_shipped_first_level_is_the_tutorial() {
        let level = crate::shipped::load(&crate::shipped::LEVELS[1]).unwrap();
        assert!(!is_tutorial(&level));
    }
}
