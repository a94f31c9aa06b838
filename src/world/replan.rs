//! Closed-loop replanning: the fridge as it is now (a person may have added or taken out
//! objects since the plan was made) and the objects still to put away give a new scenario, and
//! the default planner (`default_planner`) runs again on it. Nothing of the old plan is trusted
//! except what is in the fridge.

use super::default_planner::{self, Planned};
use super::{World, WorldError};
use crate::dataset::{Demonstration, Scenario};
use crate::fridge::{FridgeState, Home, ObjectId};
use crate::reasoner::{Candidate, Context, Reasoner, ReasonerError};

#[derive(Debug, thiserror::Error)]
pub enum ReplanError {
    #[error("the fridge as observed: {0}")]
    World(#[from] WorldError),
    #[error(transparent)]
    Reasoner(#[from] ReasonerError),
}

/// A new plan for `remaining` in the fridge as `now` shows it (every object with its position),
/// the complete planner spending at most `budget` search nodes.
pub async fn replan<R: Reasoner>(
    reasoner: &R,
    home: &Home,
    demonstrations: &[Demonstration],
    preference: &Candidate,
    now: &FridgeState,
    remaining: &[ObjectId],
    budget: usize,
) -> Result<(Scenario, Planned), ReplanError> {
    let world = World::from_state(home, now)?;
    let scenario = Scenario { objects_to_put_away: remaining.to_vec(), initial: now.clone() };
    let ctx = Context { home, demonstrations, scenario: &scenario };
    let planned = default_planner::plan(reasoner, ctx, preference, &world, budget).await?;
    Ok((scenario, planned))
}
