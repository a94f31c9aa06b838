//! The case being built in the editor: its three fridges (two demonstrations and the fridge to
//! solve), each a sheet of objects packed by the world model with those marked as put away, and
//! how a sheet's rows are listed; and the case they make. What the editor does with them is
//! `state.rs`; how they are kept between sessions is `autosave.rs`.

use std::sync::Arc;

use crate::dataset::{Case, Demonstration, Scenario};
use crate::fridge::{Layout, ObjectId};
use crate::world::{Placement, World};

/// The three fridges a case needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    First,
    Second,
    Solve,
}

impl Part {
    pub const ALL: [Part; 3] = [Part::First, Part::Second, Part::Solve];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            Part::First => "Demo 1",
            Part::Second => "Demo 2",
            Part::Solve => "Fridge to solve",
        }
    }

    pub fn is_demonstration(self) -> bool {
        self != Part::Solve
    }

    /// The part `step` places further on, round the three.
    pub(super) fn after(self, step: usize) -> Part {
        Part::ALL[(self.index() + step) % Part::ALL.len()]
    }
}

/// One fridge of the case.
#[derive(Clone, Debug, PartialEq)]
pub struct Sheet {
    /// What stands in it, in the order placed: a demonstration's fridge after the person put
    /// things away, or the fridge to solve as it is now.
    pub world: World,
    /// A demonstration's objects put away, in the order put away: indices into `world.placed`.
    pub marked: Vec<usize>,
    /// The fridge to solve's objects to put away, in order: not in the fridge yet, not placed.
    pub waiting: Vec<ObjectId>,
}

/// A line of a fridge's list: the `i`th object placed, already there; or the `k`th put away.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Row {
    There(usize),
    Away(usize),
}

impl Sheet {
    pub(super) fn new(fridge: &Arc<Layout>) -> Sheet {
        Sheet { world: World::empty(fridge), marked: Vec::new(), waiting: Vec::new() }
    }

    /// Its lines: what was already there (in the order placed), then what was put away, in order.
    pub fn rows(&self) -> Vec<Row> {
        let there = (0..self.world.placed.len()).filter(|i| !self.marked.contains(i)).map(Row::There);
        there.chain((0..self.put_away()).map(Row::Away)).collect()
    }

    /// How many objects were put away.
    pub fn put_away(&self) -> usize {
        self.marked.len() + self.waiting.len()
    }

    /// The objects put away, in order.
    pub fn order(&self) -> Vec<ObjectId> {
        self.marked.iter().map(|&i| self.world.placed[i].object).chain(self.waiting.iter().copied()).collect()
    }

    /// The `k`th object put away, and where it stands (the fridge to solve's stand nowhere).
    pub fn away(&self, k: usize) -> (ObjectId, Option<&Placement>) {
        match self.marked.get(k) {
            Some(&i) => (self.world.placed[i].object, Some(&self.world.placed[i])),
            None => (self.waiting[k - self.marked.len()], None),
        }
    }

    /// The object of row `r`.
    pub fn object(&self, r: Row) -> ObjectId {
        match r {
            Row::There(i) => self.world.placed[i].object,
            Row::Away(k) => self.away(k).0,
        }
    }

    /// The row that shows the `i`th object placed.
    pub(super) fn row_of(&self, i: usize) -> Row {
        self.marked.iter().position(|&m| m == i).map_or(Row::There(i), Row::Away)
    }

    /// Takes the object of row `r` out (of the fridge, or off the list to put away).
    pub(super) fn take_out(&mut self, r: Row) {
        let placed = match r {
            Row::There(i) => i,
            Row::Away(k) if k < self.marked.len() => self.marked[k],
            Row::Away(k) => {
                self.waiting.remove(k - self.marked.len());
                return;
            }
        };
        self.world.placed.remove(placed);
        self.marked.retain(|&m| m != placed);
        self.marked.iter_mut().filter(|m| **m > placed).for_each(|m| *m -= 1);
    }

    /// Swaps the `k`th and `k + 1`th objects put away.
    pub(super) fn swap_away(&mut self, k: usize) {
        match self.marked.len() {
            0 => self.waiting.swap(k, k + 1),
            _ => self.marked.swap(k, k + 1),
        }
    }
}

/// The case being built: what a save writes.
#[derive(Clone, Debug, PartialEq)]
pub struct Doc {
    pub id: String,
    pub sheets: [Sheet; 3],
}

impl Doc {
    /// An empty case `id` in `fridge`.
    pub fn new(id: &str, fridge: &Arc<Layout>) -> Doc {
        Doc { id: id.to_string(), sheets: [Sheet::new(fridge), Sheet::new(fridge), Sheet::new(fridge)] }
    }

    /// A fridge's name and how much it holds ("Demo 1: 3 objects, 2 put away").
    pub fn summary(&self, part: Part) -> String {
        let sheet = &self.sheets[part.index()];
        let away = if part.is_demonstration() { "put away" } else { "to put away" };
        let objects = crate::words::count(sheet.world.placed.len(), "object");
        format!("{}: {objects}, {} {away}", part.name(), sheet.put_away())
    }

    /// The case in the dataset's terms (no type, no answer key), or what it still lacks to teach
    /// anything: each demonstration must put something away, and so must the fridge to solve. A
    /// demonstration's fridge before is its fridge after without what was put away.
    pub fn case(&self) -> Result<Case, String> {
        let [first, second, solve] = &self.sheets;
        for (part, sheet) in [(Part::First, first), (Part::Second, second)] {
            if sheet.marked.is_empty() {
                return Err(format!(
                    "{}: nothing is marked put away (p marks what the person put away; the rest was there before)",
                    part.name()
                ));
            }
        }
        if solve.waiting.is_empty() {
            return Err("the fridge to solve has nothing to put away (on its map, p adds an object to put away)".into());
        }
        let demonstration = |s: &Sheet| {
            let kept = s.world.placed.iter().enumerate().filter(|(i, _)| !s.marked.contains(i));
            let before = World { fridge: s.world.fridge.clone(), placed: kept.map(|(_, p)| *p).collect() };
            Demonstration { objects_to_put_away: s.order(), initial: before.state(), final_state: s.world.state() }
        };
        Ok(Case {
            id: self.id.clone(),
            kind: None,
            label: None,
            gt_preference: None,
            demonstrations: vec![demonstration(first), demonstration(second)],
            scenarios: vec![Scenario { objects_to_put_away: solve.order(), initial: solve.world.state() }],
        })
    }
}
