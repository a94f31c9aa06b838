//! Semantic plans: ordered `pickandplace(object, location)` actions, before any geometry.

use crate::fridge::{Home, Location, ObjectId, Region};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Action {
    pub object: ObjectId,
    pub region: Region,
}

impl Action {
    /// The place the object ends up on. A placement at a general location lands on its first
    /// place in canonical order (the layout's order); our own planners always name a place, so
    /// this only matters for plans read from outside.
    pub fn landing(&self, home: &Home) -> Location {
        home.members(self.region).first().expect("every region has a place (the layout checks)")
    }
}

#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct SemanticPlan {
    pub actions: Vec<Action>,
}
