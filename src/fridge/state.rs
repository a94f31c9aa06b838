//! What is in the fridge: objects per place, with positions where known. The reward and the
//! planners read states; nothing here judges preferences or geometry.

use super::catalog::ObjectId;
use super::layout::{Location, LocationSet};
use super::taxonomy::Category;

/// One object standing in the fridge. `x` is its left edge and `y` the shelf floor, as in the
/// dataset; a semantic plan's placement has no position yet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Item {
    pub object: ObjectId,
    pub position: Option<[f64; 2]>,
}

/// The fridge's contents, by specific location (slot i is place i; places past the last slot
/// are empty).
#[derive(Clone, Debug, Default)]
pub struct FridgeState {
    slots: Vec<Vec<Item>>,
}

impl PartialEq for FridgeState {
    fn eq(&self, other: &FridgeState) -> bool {
        let n = self.slots.len().max(other.slots.len());
        (0..n).all(|i| {
            self.slots.get(i).map_or(&[][..], Vec::as_slice) == other.slots.get(i).map_or(&[][..], Vec::as_slice)
        })
    }
}

impl FridgeState {
    pub fn new() -> FridgeState {
        FridgeState::default()
    }

    pub fn add(&mut self, at: Location, item: Item) {
        if self.slots.len() <= at.index() {
            self.slots.resize_with(at.index() + 1, Vec::new);
        }
        self.slots[at.index()].push(item);
    }

    /// Takes away the object added last at `l` (a planner undoing a tentative placement).
    pub fn remove_last(&mut self, l: Location) -> Option<Item> {
        self.slots.get_mut(l.index())?.pop()
    }

    /// Takes away one object `object` from `l`, if there is one: a person took it out.
    pub fn remove(&mut self, l: Location, object: ObjectId) -> Option<Item> {
        let slot = self.slots.get_mut(l.index())?;
        slot.iter().position(|it| it.object == object).map(|i| slot.remove(i))
    }

    pub fn at(&self, l: Location) -> &[Item] {
        self.slots.get(l.index()).map_or(&[], Vec::as_slice)
    }

    pub fn count(&self, l: Location) -> usize {
        self.at(l).len()
    }

    pub fn total(&self) -> usize {
        self.slots.iter().map(Vec::len).sum()
    }

    /// Every object with the location it stands at, in canonical location order.
    pub fn items(&self) -> impl Iterator<Item = (Location, &Item)> {
        self.slots.iter().enumerate().flat_map(|(i, slot)| slot.iter().map(move |it| (Location(i as u8), it)))
    }

    /// The places that hold at least one object of category `c`.
    pub fn locations_of(&self, home: &super::Home, c: Category) -> LocationSet {
        self.items().filter(|(_, it)| home.category(it.object) == c).map(|(l, _)| l).collect()
    }
}
