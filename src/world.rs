//! The world of `assets/RULES.md`: positions, actions, joint states and the pure step function.

use serde::{Deserialize, Serialize};

use crate::grid::Grid;
pub use crate::grid::{Collisions, ItemId, ItemSet, Pos};

/// One of the six actions of an agent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, strum::Display, strum::IntoStaticStr)]
pub enum Action {
    Up,
    Down,
    Left,
    Right,
    Wait,
    Interact,
}

impl Action {
    pub const ALL: [Action; 6] = [Action::Up, Action::Down, Action::Left, Action::Right, Action::Wait, Action::Interact];
    pub const MOVES: [Action; 4] = [Action::Up, Action::Down, Action::Left, Action::Right];

    /// The (dx, dy) of a move; (0, 0) for Wait and Interact.
    pub const fn delta(self) -> (i8, i8) {
        match self {
            Action::Up => (0, -1),
            Action::Down => (0, 1),
            Action::Left => (-1, 0),
            Action::Right => (1, 0),
            Action::Wait | Action::Interact => (0, 0),
        }
    }

    pub fn name(self) -> &'static str {
        self.into()
    }

    /// Index in [`Action::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }
}

impl std::str::FromStr for Action {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Action::ALL
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown action '{s}' (expected Up Down Left Right Wait Interact)"))
    }
}

/// The two agents of the kitchen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, strum::Display, strum::IntoStaticStr)]
#[serde(rename_all = "lowercase")]
#[strum(serialize_all = "lowercase")]
pub enum Agent {
    Robot,
    Human,
}

impl Agent {
    pub const BOTH: [Agent; 2] = [Agent::Robot, Agent::Human];
    pub const fn index(self) -> usize {
        self as usize
    }
    pub const fn other(self) -> Agent {
        match self {
            Agent::Robot => Agent::Human,
            Agent::Human => Agent::Robot,
        }
    }
    pub fn name(self) -> &'static str {
        self.into()
    }
}

/// Both agents' actions for one timestep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct JointAction {
    pub robot: Action,
    pub human: Action,
}

impl JointAction {
    pub const fn new(robot: Action, human: Action) -> Self {
        JointAction { robot, human }
    }
    pub const fn of(self, agent: Agent) -> Action {
        match agent {
            Agent::Robot => self.robot,
            Agent::Human => self.human,
        }
    }
}

/// One agent on the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct AgentState {
    pub pos: Pos,
    pub holding: Option<ItemId>,
}

/// The whole state of the kitchen at one timestep.
///
/// An absent agent (`None`) is not on the grid: that is how a solo optimum and
/// the thesis's Single Agent model are played.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct JointState {
    pub robot: Option<AgentState>,
    pub human: Option<AgentState>,
    /// Items still lying on the floor at their start cell.
    pub floor: ItemSet,
    /// Items delivered to a goal.
    pub delivered: ItemSet,
}

impl JointState {
    /// The start state of a level, both agents present.
    pub fn start(grid: &Grid) -> Self {
        JointState {
            robot: Some(AgentState { pos: grid.robot_start, holding: None }),
            human: Some(AgentState { pos: grid.human_start, holding: None }),
            floor: grid.all_items(),
            delivered: 0,
        }
    }

    /// The start state with only `agent` on the grid.
    pub fn start_solo(grid: &Grid, agent: Agent) -> Self {
        let mut s = Self::start(grid);
        match agent {
            Agent::Robot => s.human = None,
            Agent::Human => s.robot = None,
        }
        s
    }

    pub fn agent(&self, agent: Agent) -> Option<&AgentState> {
        match agent {
            Agent::Robot => self.robot.as_ref(),
            Agent::Human => self.human.as_ref(),
        }
    }

    /// Every item is delivered.
    pub fn is_done(&self, grid: &Grid) -> bool {
        self.delivered == grid.all_items()
    }

    /// Items held by either agent.
    pub fn held(&self) -> ItemSet {
        [self.robot, self.human].iter().flatten().filter_map(|a| a.holding).fold(0, |m, i| m | (1 << i))
    }

    /// A stable 64-bit hash of the state (FNV-1a over a fixed encoding), the
    /// same on every platform and version: episode files store it.
    pub fn hash64(&self) -> u64 {
        let mut bytes = Vec::with_capacity(12);
        for a in [self.robot, self.human] {
            match a {
                Some(a) => bytes.extend_from_slice(&[1, a.pos.x, a.pos.y, a.holding.map_or(255, |i| i)]),
                None => bytes.extend_from_slice(&[0, 0, 0, 0]),
            }
        }
        bytes.extend_from_slice(&self.floor.to_le_bytes());
        bytes.extend_from_slice(&self.delivered.to_le_bytes());
        crate::hash::fnv1a(&bytes)
    }
}

/// Whether `agent`'s move from `before` to `after` with `action` failed
/// because of its partner (the one collision-step definition).
pub fn move_failed(grid: &Grid, before: &JointState, action: JointAction, after: &JointState, agent: Agent) -> bool {
    let (Some(b), Some(a)) = (before.agent(agent), after.agent(agent)) else { return false };
    let target = move_target(grid, b.pos, action.of(agent));
    target != b.pos && a.pos == b.pos
}

/// Whether step `i` (from `states[i]` by `actions[i]`) was a collision step:
/// either cook's move failed because of the other.
pub fn is_collision_step(grid: &Grid, states: &[JointState], actions: &[JointAction], i: usize) -> bool {
    Agent::BOTH.into_iter().any(|agent| move_failed(grid, &states[i], actions[i], &states[i + 1], agent))
}

/// What an interact did during a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Event {
    PickedUp { agent: Agent, item: ItemId },
    Delivered { agent: Agent, item: ItemId },
}

/// What a step's interacts did: at most one event per agent, robot first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Events(pub [Option<Event>; 2]);

impl Event {
    /// The event in words, e.g. "robot picks up carrot (3,0)".
    pub fn describe(&self, grid: &Grid) -> String {
        match *self {
            Event::PickedUp { agent, item } => format!("{agent} picks up {} {}", grid.item_name(item), grid.items[item as usize].pos),
            Event::Delivered { agent, item } => format!("{agent} delivers {}", grid.item_name(item)),
        }
    }

    /// The same in a few words, for narrow columns: "R picks carrot".
    pub fn describe_short(&self, grid: &Grid) -> String {
        let letter = |a: Agent| if a == Agent::Robot { "R" } else { "H" };
        match *self {
            Event::PickedUp { agent, item } => format!("{} picks {}", letter(agent), grid.item_name(item)),
            Event::Delivered { agent, item } => format!("{} delivers {}", letter(agent), grid.item_name(item)),
        }
    }
}

impl Events {
    /// What the step's interacts did in words, robot first, e.g. "robot
    /// picks up carrot (3,0), human delivers leek"; empty when nothing.
    pub fn describe(&self, grid: &Grid) -> String {
        self.iter().map(|e| e.describe(grid)).collect::<Vec<_>>().join(", ")
    }
    pub fn iter(&self) -> impl Iterator<Item = &Event> {
        self.0.iter().flatten()
    }
    pub fn is_empty(&self) -> bool {
        self.0.iter().all(Option::is_none)
    }
}

/// The target cell of a move, or the same cell when it is off the grid or a wall.
pub fn move_target(grid: &Grid, pos: Pos, action: Action) -> Pos {
    grid.offset(pos, action.delta()).unwrap_or(pos)
}

/// The interact of one agent, from its position at the start of the step.
fn interact(grid: &Grid, agent: Agent, a: &mut AgentState, floor: &mut ItemSet, delivered: &mut ItemSet) -> Option<Event> {
    match a.holding {
        None => {
            let item = grid.item_at(a.pos)?;
            if *floor & (1 << item) == 0 {
                return None;
            }
            *floor &= !(1 << item);
            a.holding = Some(item);
            Some(Event::PickedUp { agent, item })
        }
        Some(item) if grid.is_goal(a.pos) => {
            *delivered |= 1 << item;
            a.holding = None;
            Some(Event::Delivered { agent, item })
        }
        Some(_) => None,
    }
}

/// One timestep of assets/RULES.md: interacts first (from the start positions; the
/// robot's first, which is the tie rule of [`Collisions::None`]), then moves;
/// under [`Collisions::Block`] the same target cell or a swap means both stay,
/// under [`Collisions::None`] both always move. Returns the next
/// state and what was picked up or delivered (robot first).
pub fn step_events(grid: &Grid, state: &JointState, action: JointAction) -> (JointState, Events) {
    let mut next = *state;
    let mut events = Events::default();
    for agent in Agent::BOTH {
        let act = action.of(agent);
        let JointState { robot, human, floor, delivered } = &mut next;
        let slot = match agent {
            Agent::Robot => robot,
            Agent::Human => human,
        };
        if let (Some(a), Action::Interact) = (slot.as_mut(), act) {
            events.0[agent.index()] = interact(grid, agent, a, floor, delivered);
        }
    }
    match (next.robot.as_mut(), next.human.as_mut()) {
        (Some(r), Some(h)) => {
            let rt = move_target(grid, r.pos, action.robot);
            let ht = move_target(grid, h.pos, action.human);
            let conflict = rt == ht || (rt == h.pos && ht == r.pos);
            if grid.collisions == Collisions::None || !conflict {
                r.pos = rt;
                h.pos = ht;
            }
        }
        (Some(r), None) => r.pos = move_target(grid, r.pos, action.robot),
        (None, Some(h)) => h.pos = move_target(grid, h.pos, action.human),
        (None, None) => {}
    }
    (next, events)
}

/// The pure step function `JointState × JointAction → JointState`.
pub fn step(grid: &Grid, state: &JointState, action: JointAction) -> JointState {
    step_events(grid, state, action).0
}

/// One agent's action with its partner removed from the grid: the step
/// function itself, for the models and humans that ask what an action does
/// for one agent (its cost-to-go, whether it changes anything). Returns the
/// agent's new state, the items left on the floor and what it picked up or
/// delivered.
pub fn solo_step(grid: &Grid, me: Agent, agent: AgentState, floor: ItemSet, action: Action) -> (AgentState, ItemSet, Option<Event>) {
    let (slot, joint) = match me {
        Agent::Robot => ((Some(agent), None), JointAction::new(action, Action::Wait)),
        Agent::Human => ((None, Some(agent)), JointAction::new(Action::Wait, action)),
    };
    let state = JointState { robot: slot.0, human: slot.1, floor, delivered: 0 };
    let (next, events) = step_events(grid, &state, joint);
    (*next.agent(me).expect("an agent stays on the grid"), next.floor, events.0[me.index()])
}
