//! What is in the fridge: objects per half-shelf, with positions where known. The reward and the
//! planners read states; nothing here judges preferences or geometry.

use super::catalog::{Catalog, Category, ObjectId};
use super::location::{Location, LocationSet};

/// One object standing in the fridge. `x` is its left edge and `y` the shelf floor, as in the
/// dataset; a semantic plan's placement has no position yet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    pub object: ObjectId,
    pub position: Option<[f64; 2]>,
}

/// The fridge's contents, by specific location.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FridgeState {
    slots: [Vec<Item>; 6],
}

impl FridgeState {
    pub fn new() -> FridgeState {
        FridgeState::default()
    }

    pub fn add(&mut self, at: Location, item: Item) {
        self.slots[at.index()].push(item);
    }

    /// Takes away the object added last at `l` (a planner undoing a tentative placement).
    pub fn remove_last(&mut self, l: Location) -> Option<Item> {
        self.slots[l.index()].pop()
    }

    /// Takes away one object `object` from `l`, if there is one: a person took it out.
    pub fn remove(&mut self, l: Location, object: ObjectId) -> Option<Item> {
        let slot = &mut self.slots[l.index()];
        slot.iter().position(|it| it.object == object).map(|i| slot.remove(i))
    }

    pub fn at(&self, l: Location) -> &[Item] {
        &self.slots[l.index()]
    }

    pub fn count(&self, l: Location) -> usize {
        self.slots[l.index()].len()
    }

    pub fn total(&self) -> usize {
        self.slots.iter().map(Vec::len).sum()
    }

    /// Every object with the location it stands at, in canonical location order.
    pub fn items(&self) -> impl Iterator<Item = (Location, &Item)> {
        Location::ALL.into_iter().flat_map(move |l| self.slots[l.index()].iter().map(move |it| (l, it)))
    }

    /// The half-shelves that hold at least one object of category `c`.
    pub fn locations_of(&self, catalog: &Catalog, c: Category) -> LocationSet {
        Location::ALL.into_iter().filter(|&l| self.at(l).iter().any(|it| catalog.category(it.object) == c)).collect()
    }
}
