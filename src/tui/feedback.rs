//! What a step did to each cook, read from the step's result (never
//! re-derived: the state after `world::step_events` says whether a cook
//! moved), and said in plain words for the status line and the move log.
//!
//! No terminal code here.

use crate::grid::Grid;
use crate::world::{Action, Agent, Event, Events, ItemId, JointAction, JointState, Pos, move_target};

/// Why a move left a cook where it was.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blocked {
    Wall,
    /// Off the kitchen's edge.
    Edge,
    /// Both cooks aimed at the same cell, or one at the other's (who stayed).
    SameCell,
    /// The cooks tried to swap cells.
    Swap,
}

/// What one cook's action came to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CookOutcome {
    Moved,
    Waited,
    Blocked {
        by: Blocked,
        target: Pos,
    },
    PickedUp(ItemId),
    Delivered(ItemId),
    /// Interact with empty hands where no item lies.
    NothingToPickUp,
    /// Interact holding an item, off every goal cell.
    HandsFull(ItemId),
}

impl CookOutcome {
    /// The action did nothing that the player could not have had by waiting.
    pub fn is_noop(self) -> bool {
        matches!(self, CookOutcome::Blocked { .. } | CookOutcome::NothingToPickUp | CookOutcome::HandsFull(_))
    }
}

/// What a step did to both cooks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepFeedback {
    pub robot: CookOutcome,
    pub human: CookOutcome,
}

impl StepFeedback {
    pub fn of(&self, agent: Agent) -> CookOutcome {
        match agent {
            Agent::Robot => self.robot,
            Agent::Human => self.human,
        }
    }
}

/// The cell next to `p` in the direction of a move, wall or not; `None` off the grid.
fn cell_toward(grid: &Grid, p: Pos, action: Action) -> Option<Pos> {
    let (dx, dy) = action.delta();
    let (x, y) = (p.x as i16 + dx as i16, p.y as i16 + dy as i16);
    let inside = x >= 0 && y >= 0 && x < grid.width as i16 && y < grid.height as i16;
    inside.then(|| Pos::new(x as u8, y as u8))
}

fn outcome(grid: &Grid, agent: Agent, before: &JointState, ja: JointAction, after: &JointState, events: &Events) -> CookOutcome {
    let (Some(b), Some(a)) = (before.agent(agent), after.agent(agent)) else { return CookOutcome::Waited };
    let action = ja.of(agent);
    match action {
        Action::Wait => CookOutcome::Waited,
        Action::Interact => match events.0[agent.index()] {
            Some(Event::PickedUp { item, .. }) => CookOutcome::PickedUp(item),
            Some(Event::Delivered { item, .. }) => CookOutcome::Delivered(item),
            None => b.holding.map_or(CookOutcome::NothingToPickUp, CookOutcome::HandsFull),
        },
        _ if a.pos != b.pos => CookOutcome::Moved,
        _ => {
            let target = move_target(grid, b.pos, action);
            let by = if target != b.pos {
                let other = agent.other();
                let other_target = before.agent(other).map(|o| move_target(grid, o.pos, ja.of(other)));
                let swap = before.agent(other).is_some_and(|o| o.pos == target) && other_target == Some(b.pos);
                if swap { Blocked::Swap } else { Blocked::SameCell }
            } else {
                match cell_toward(grid, b.pos, action) {
                    Some(_) => Blocked::Wall,
                    None => Blocked::Edge,
                }
            };
            CookOutcome::Blocked { by, target: cell_toward(grid, b.pos, action).unwrap_or(b.pos) }
        }
    }
}

/// What the step `ja` from `before` (leading to `after` with `events`) did.
pub fn explain(grid: &Grid, before: &JointState, ja: JointAction, after: &JointState, events: &Events) -> StepFeedback {
    StepFeedback {
        robot: outcome(grid, Agent::Robot, before, ja, after, events),
        human: outcome(grid, Agent::Human, before, ja, after, events),
    }
}

/// The short mark of a no-op in the move log, e.g. "✗ robot" or "✗ wall".
pub fn noop_mark(o: CookOutcome, ascii: bool) -> Option<String> {
    let x = if ascii { "x" } else { "✗" };
    let why = match o {
        CookOutcome::Blocked { by: Blocked::Wall, .. } => "wall",
        CookOutcome::Blocked { by: Blocked::Edge, .. } => "edge",
        CookOutcome::Blocked { by: Blocked::SameCell | Blocked::Swap, .. } => "bump",
        CookOutcome::NothingToPickUp => "nothing",
        CookOutcome::HandsFull(_) => "full",
        _ => return None,
    };
    Some(format!("{x} {why}"))
}

/// The status line of a step, in plain words: what happened to the
/// player first, then what the robot did that matters.
/// Who the status line speaks of as the human: the player ("you"), or a
/// simulated human watched in a replay ("the human").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Voice {
    Person,
    Simulated,
}

impl Voice {
    /// The voice for a scene's human: "you" is the person playing.
    pub fn of(human: &str) -> Voice {
        if human == "you" { Voice::Person } else { Voice::Simulated }
    }
    /// The subject at the start of a sentence, and its verb forms.
    fn you(self) -> &'static str {
        match self {
            Voice::Person => "You",
            Voice::Simulated => "The human",
        }
    }
    /// `verb` for "you" and `verb_s` for "the human".
    fn verb(self, verb: &'static str, verb_s: &'static str) -> &'static str {
        match self {
            Voice::Person => verb,
            Voice::Simulated => verb_s,
        }
    }
    /// The human as an object or after a colon: "you" / "the human".
    fn object(self) -> &'static str {
        match self {
            Voice::Person => "you",
            Voice::Simulated => "the human",
        }
    }
}

pub fn sentence(grid: &Grid, after: &JointState, f: &StepFeedback, voice: Voice) -> String {
    let count = format!("{}/{}", after.delivered.count_ones(), grid.n_items());
    let goal_taken = |target: Pos| grid.is_goal(target);
    let both_bumped = matches!(
        (f.human, f.robot),
        (
            CookOutcome::Blocked { by: Blocked::SameCell | Blocked::Swap, .. },
            CookOutcome::Blocked { by: Blocked::SameCell | Blocked::Swap, .. }
        )
    );
    let mut parts: Vec<String> = Vec::new();
    if both_bumped {
        let swap = matches!(f.human, CookOutcome::Blocked { by: Blocked::Swap, .. });
        parts.push(if swap {
            format!("{} and the robot tried to swap places: both stay", voice.you())
        } else {
            format!("{} and the robot tried to enter the same cell: both stay", voice.you())
        });
    } else {
        for agent in [Agent::Human, Agent::Robot] {
            let o = f.of(agent);
            let who = match agent {
                Agent::Human => voice.you(),
                Agent::Robot => "The robot",
            };
            let stays = match agent {
                Agent::Human => format!("{} {}", voice.object(), voice.verb("stay", "stays")),
                Agent::Robot => "it stays".into(),
            };
            let s = match o {
                CookOutcome::PickedUp(i) => format!("{who} picked up the {}", grid.item_name(i)),
                CookOutcome::Delivered(i) => format!("{who} delivered the {} ({count})", grid.item_name(i)),
                CookOutcome::Blocked { by: Blocked::Wall, .. } => format!("A wall: {stays}"),
                CookOutcome::Blocked { by: Blocked::Edge, .. } => format!("The edge of the kitchen: {stays}"),
                CookOutcome::Blocked { target, .. } if goal_taken(target) => match agent {
                    Agent::Human => "The goal is taken: the robot stands on it".into(),
                    Agent::Robot => format!("The robot waits: {} {} on the goal", voice.object(), voice.verb("stand", "stands")),
                },
                CookOutcome::Blocked { .. } => match agent {
                    Agent::Human => format!("The robot is in the way: {stays}"),
                    Agent::Robot => format!("The robot bumped into {}: it stays", voice.object()),
                },
                CookOutcome::NothingToPickUp if agent == Agent::Human => "Nothing to pick up here".into(),
                CookOutcome::HandsFull(i) if agent == Agent::Human => {
                    let hold = voice.verb("hold", "holds");
                    format!("{} already {hold} the {}: one item per hand, deliver it on a goal", voice.you(), grid.item_name(i))
                }
                CookOutcome::Moved if agent == Agent::Human => format!("{who} moved"),
                CookOutcome::Waited if agent == Agent::Human => format!("{who} waited"),
                CookOutcome::Moved => "The robot moved".into(),
                CookOutcome::Waited => "The robot waited".into(),
                _ => continue,
            };
            parts.push(s);
        }
    }
    parts.join(". ")
}

/// How a status line (and the cells it lights) reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tone {
    /// A rule stopped something (a bump, a wall, an interact that did nothing).
    Bad,
    /// Something was picked up or delivered.
    Good,
    Plain,
}

/// The status of the last step: its sentence, and the cells to light.
#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    pub text: String,
    pub tone: Tone,
    pub cells: Vec<(Pos, Tone)>,
}

/// Steps in a row without any change, from which the status says who waits.
pub const STILL_STEPS: usize = 3;

/// The status after the steps played so far (`states` has one more entry
/// than `actions` and `events`); `None` before the first step.
pub fn status(grid: &Grid, states: &[JointState], actions: &[JointAction], events: &[Events], voice: Voice) -> Option<Status> {
    let t = actions.len();
    if t == 0 || states.len() <= t || events.len() < t {
        return None;
    }
    let (before, after) = (&states[t - 1], &states[t]);
    let f = explain(grid, before, actions[t - 1], after, &events[t - 1]);
    let mut cells = Vec::new();
    let mut tone = Tone::Plain;
    for agent in Agent::BOTH {
        match f.of(agent) {
            CookOutcome::Blocked { target, .. } => {
                cells.push((target, Tone::Bad));
                tone = if tone == Tone::Good { tone } else { Tone::Bad };
            }
            CookOutcome::PickedUp(_) | CookOutcome::Delivered(_) => {
                if let Some(s) = before.agent(agent) {
                    cells.push((s.pos, Tone::Good));
                }
                tone = Tone::Good;
            }
            CookOutcome::NothingToPickUp | CookOutcome::HandsFull(_) if agent == Agent::Human => {
                if let Some(s) = before.agent(agent) {
                    cells.push((s.pos, Tone::Bad));
                }
                tone = if tone == Tone::Good { tone } else { Tone::Bad };
            }
            _ => {}
        }
    }
    let mut text = sentence(grid, after, &f, voice);
    if let Some(w) = waiting(states, actions, voice).filter(|_| !after.is_done(grid)) {
        text = if text.is_empty() { w } else { format!("{text}. {w}") };
    }
    Some(Status { text, tone, cells })
}

/// Who waits for whom, once neither cook has moved or interacted for
/// [`STILL_STEPS`] steps or more.
fn waiting(states: &[JointState], actions: &[JointAction], voice: Voice) -> Option<String> {
    let still = (0..actions.len()).rev().take_while(|&i| states[i] == states[i + 1]).count();
    if still < STILL_STEPS {
        return None;
    }
    let recent = &actions[actions.len() - still..];
    let all = |agent: Agent| recent.iter().all(|ja| ja.of(agent) == Action::Wait);
    Some(match (all(Agent::Robot), all(Agent::Human)) {
        (true, true) => format!("Nobody has moved for {still} steps"),
        // Advice is for the person playing; a replay of a simulated human only says what happened.
        (true, false) if voice == Voice::Person => format!("The robot has waited {still} steps for you: make way or go ahead"),
        (false, true) if voice == Voice::Person => format!("You have waited {still} steps: the robot is stuck too, move to let it pass"),
        (false, false) if voice == Voice::Person => format!("You and the robot have blocked each other for {still} steps: step aside"),
        (true, false) => format!("The robot has waited {still} steps for the human"),
        (false, true) => format!("The human has waited {still} steps, and the robot is stuck"),
        (false, false) => format!("The human and the robot have blocked each other for {still} steps"),
    })
}

/// Where an episode's steps went, for the end screen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PostMortem {
    /// Steps in which a cook's move failed because of the other (a bump or a swap).
    pub collisions: usize,
    /// Steps in which one cook stood on a goal cell while the other waited or bumped.
    pub goal_blocking: usize,
    /// Steps each cook did nothing (waited, or its action did nothing): (robot, human).
    pub idle: (usize, usize),
}

/// The post-mortem of the steps played (`states` one longer than `actions`).
pub fn post_mortem(grid: &Grid, states: &[JointState], actions: &[JointAction], events: &[Events]) -> PostMortem {
    let mut pm = PostMortem::default();
    for (i, ja) in actions.iter().enumerate() {
        let (Some(before), Some(after), Some(ev)) = (states.get(i), states.get(i + 1), events.get(i)) else { break };
        let f = explain(grid, before, *ja, after, ev);
        let bumped = |o: CookOutcome| matches!(o, CookOutcome::Blocked { by: Blocked::SameCell | Blocked::Swap, .. });
        let idle = |o: CookOutcome| o == CookOutcome::Waited || o.is_noop();
        if bumped(f.robot) || bumped(f.human) {
            pm.collisions += 1;
        }
        let on_goal = |a: Agent| before.agent(a).is_some_and(|s| grid.is_goal(s.pos)) && after.agent(a) == before.agent(a);
        if (on_goal(Agent::Human) && idle(f.robot)) || (on_goal(Agent::Robot) && idle(f.human)) {
            pm.goal_blocking += 1;
        }
        pm.idle.0 += usize::from(idle(f.robot));
        pm.idle.1 += usize::from(idle(f.human));
    }
    pm
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Level;
    use crate::world::step_events;

    #[test]
    fn a_bump_is_said_marked_and_counted() {
        let level = Level::parse("name = \"x\"\nmap = \"\"\"\nR.H\n...\nG.a\n\"\"\"\n", "x").unwrap();
        let mut states = vec![JointState::start(&level)];
        let mut events = Vec::new();
        let actions = [JointAction::new(Action::Right, Action::Left), JointAction::new(Action::Wait, Action::Up)];
        for ja in actions {
            let (next, ev) = step_events(&level, states.last().unwrap(), ja);
            states.push(next);
            events.push(ev);
        }
        let f = explain(&level, &states[0], actions[0], &states[1], &events[0]);
        assert!(matches!(f.human, CookOutcome::Blocked { by: Blocked::SameCell, .. }), "{f:?}");
        assert_eq!(sentence(&level, &states[1], &f, Voice::Person), "You and the robot tried to enter the same cell: both stay");
        assert_eq!(sentence(&level, &states[1], &f, Voice::Simulated), "The human and the robot tried to enter the same cell: both stay");
        assert_eq!(noop_mark(f.human, true).as_deref(), Some("x bump"));
        let f = explain(&level, &states[1], actions[1], &states[2], &events[1]);
        assert_eq!(f.human, CookOutcome::Blocked { by: Blocked::Edge, target: Pos::new(2, 0) });
        let s = status(&level, &states[..2], &actions[..1], &events[..1], Voice::Person).unwrap();
        assert_eq!(s.tone, Tone::Bad);
        assert_eq!(s.cells, vec![(Pos::new(1, 0), Tone::Bad), (Pos::new(1, 0), Tone::Bad)]);
        let pm = post_mortem(&level, &states, &actions, &events);
        assert_eq!(pm, PostMortem { collisions: 1, goal_blocking: 0, idle: (2, 2) });
    }
}
