//! What robots and simulated humans share: what an agent may look at when
//! it decides ([`Context`]), its sub-goals, and the solo-plan and
//! conflict helpers of [`solo`]. Neither the AI models nor the humans own
//! these, so `session` and `human` need nothing from `ai`.

use serde::{Deserialize, Serialize};

use crate::grid::Grid;
use crate::solver::Solver;
use crate::world::{ItemId, JointAction, JointState};

pub mod exec;
pub mod protocol;
pub mod solo;

/// A sub-goal of an agent: fetch an item, or deliver what it holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SubGoal {
    Item(ItemId),
    Deliver,
}

impl SubGoal {
    /// The sub-goal in words: the item's name ("carrot") or "deliver"; an
    /// item the level lacks (a damaged episode file) as "item #3".
    pub fn describe(self, grid: &Grid) -> String {
        match self {
            SubGoal::Item(k) if (k as usize) < grid.n_items() => grid.item_name(k).to_string(),
            SubGoal::Item(k) => format!("item #{k}"),
            SubGoal::Deliver => "deliver".into(),
        }
    }

    /// The same with the item's cell, e.g. "carrot (0,3)".
    pub fn describe_at(self, grid: &Grid) -> String {
        match self {
            SubGoal::Item(k) if (k as usize) < grid.n_items() => format!("{} {}", grid.item_name(k), grid.items[k as usize].pos),
            _ => self.describe(grid),
        }
    }
}

/// What an agent may look at when it decides: the level (through its
/// solver), every state so far and every past joint action.
#[derive(Clone, Copy)]
pub struct Context<'a> {
    pub solver: &'a Solver,
    /// `states[0]` is the level's start, `states[t]` the current state.
    pub states: &'a [JointState],
    /// `actions[i]` led from `states[i]` to `states[i + 1]`.
    pub actions: &'a [JointAction],
}

impl<'a> Context<'a> {
    pub fn state(&self) -> &'a JointState {
        self.states.last().expect("a context has at least the start state")
    }
    /// The current timestep (steps taken so far).
    pub fn t(&self) -> usize {
        self.actions.len()
    }
}
