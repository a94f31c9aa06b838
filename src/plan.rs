//! Semantic plans: ordered `pickandplace(object, location)` actions, before any geometry.

use crate::fridge::{Location, ObjectId, Region};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Action {
    pub object: ObjectId,
    pub region: Region,
}

impl Action {
    /// The half-shelf the object ends up on. A placement at a general location lands on its
    /// first half-shelf in canonical order (top before bottom, left before right); our own
    /// planners always name a half-shelf, so this only matters for plans read from outside.
    pub fn landing(&self) -> Location {
        self.region.members().iter().next().expect("every region has a half-shelf")
    }
}

#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct SemanticPlan {
    pub actions: Vec<Action>,
}
