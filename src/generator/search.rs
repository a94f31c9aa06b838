//! The searches that check a case: an order and half-shelves for objects that satisfy the
//! preference at every step (and, with room, fit), a scenario's witness plan, and whether the
//! naive guess from the demonstrations is defeated.

use super::Witness;
use super::layout::Room;
use crate::dataset::{Demonstration, Scenario};
use crate::fridge::{FridgeState, Home, Item, Location, LocationSet, ObjectId, Region};
use crate::plan::{Action, SemanticPlan};
use crate::preference::Preference;

/// Search nodes before a search gives up; a search that gives up counts as failed, so the
/// generator redraws rather than spending long on an awkward fridge.
const SEARCH_BUDGET: usize = 200_000;

/// The naive guess with a category that never shows allowed anywhere.
pub(super) fn naive_guess(home: &Home, demos: &[Demonstration]) -> Vec<LocationSet> {
    crate::dataset::naive_guess(home, demos)
        .into_iter()
        .map(|s| if s.is_empty() { home.all_places() } else { s })
        .collect()
}

/// A depth-first search for an order of `objects`, and a half-shelf for each among its
/// `options`, in which every placement satisfies `truth` at the moment it is made and, with a
/// `room`, everything fits. Objects are tried in list order first, so a list that already works
/// comes back unchanged.
pub(super) struct Search<'a> {
    home: &'a Home,
    truth: &'a Preference,
    objects: &'a [ObjectId],
    options: Vec<LocationSet>,
    pub(super) room: Option<Room>,
    used: Vec<bool>,
    /// The placements found, as (index into `objects`, half-shelf).
    pub(super) steps: Vec<(usize, Location)>,
    pub(super) budget: usize,
}

impl<'a> Search<'a> {
    pub(super) fn new(
        home: &'a Home,
        truth: &'a Preference,
        objects: &'a [ObjectId],
        options: Vec<LocationSet>,
        room: Option<Room>,
    ) -> Search<'a> {
        Search {
            home,
            truth,
            objects,
            options,
            room,
            used: vec![false; objects.len()],
            steps: Vec::new(),
            budget: SEARCH_BUDGET,
        }
    }

    /// Whether a plan was found (then in `steps`); false also when the budget ran out.
    pub(super) fn run(&mut self, initial: &FridgeState) -> bool {
        self.dfs(initial)
    }

    fn dfs(&mut self, state: &FridgeState) -> bool {
        if self.steps.len() == self.objects.len() {
            return true;
        }
        for i in 0..self.objects.len() {
            if self.used[i] {
                continue;
            }
            let object = self.objects[i];
            let info = self.home.get(object);
            let Some(rule) = self.truth.rule(info.category) else { return false };
            let options = self.options[i];
            let allowed = rule.allowed(self.home, info.category, object, state);
            for l in allowed.iter().filter(|&l| options.contains(l)) {
                if self.budget == 0 {
                    return false;
                }
                self.budget -= 1;
                let too_tall = info.height > self.home.layout.place(l).height + 1e-9;
                if self.room.as_ref().is_some_and(|room| too_tall || !room.fits(l, info.width)) {
                    continue;
                }
                let mut next = state.clone();
                next.add(l, Item { object, position: None });
                self.used[i] = true;
                self.steps.push((i, l));
                if let Some(room) = &mut self.room {
                    room.placed[l.index()].push(info.width);
                }
                if self.dfs(&next) {
                    return true;
                }
                if let Some(room) = &mut self.room {
                    room.placed[l.index()].pop();
                }
                self.steps.pop();
                self.used[i] = false;
            }
        }
        false
    }
}

/// A plan for the scenario scoring R = 1 under `truth` that fits, with its final fridge.
pub(super) fn find_witness(home: &Home, truth: &Preference, scenario: &Scenario) -> Option<Witness> {
    let objects = &scenario.objects_to_put_away;
    let room = Room::new(home, &scenario.initial);
    let mut search = Search::new(home, truth, objects, vec![home.all_places(); objects.len()], Some(room));
    if !search.run(&scenario.initial) {
        return None;
    }
    let room = search.room?;
    let xs: Vec<Vec<f64>> = home.places().map(|l| room.layout(l)).collect();
    let mut next = vec![0usize; xs.len()];
    let mut final_state = scenario.initial.clone();
    let mut actions = Vec::with_capacity(objects.len());
    for &(i, l) in &search.steps {
        let x = *xs[l.index()].get(next[l.index()])?;
        next[l.index()] += 1;
        final_state.add(l, Item { object: objects[i], position: Some([x, home.layout.place(l).floor]) });
        actions.push(Action { object: objects[i], region: Region::Specific(l) });
    }
    Some(Witness { plan: SemanticPlan { actions }, final_state })
}

/// Whether every way of breaking the naive guess's ties fails: no order of putting the
/// scenario's objects at their guessed half-shelves scores R = 1 and fits. A search that runs
/// out of budget proves nothing, so it counts as the guess succeeding.
pub(super) fn naive_fails(home: &Home, truth: &Preference, naive: &[LocationSet], scenario: &Scenario) -> bool {
    let objects = &scenario.objects_to_put_away;
    let mut guesses = vec![vec![home.all_places(); home.taxonomy().len()]];
    for c in home.categories().filter(|&c| objects.iter().any(|&o| home.category(o) == c)) {
        guesses = guesses
            .into_iter()
            .flat_map(|g| {
                naive[c.index()].iter().map(move |l| {
                    let mut g = g.clone();
                    g[c.index()] = LocationSet::single(l);
                    g
                })
            })
            .collect();
    }
    guesses.iter().all(|guess| {
        let options = objects.iter().map(|&o| guess[home.category(o).index()]).collect();
        let room = Room::new(home, &scenario.initial);
        let mut search = Search::new(home, truth, objects, options, Some(room));
        !search.run(&scenario.initial) && search.budget > 0
    })
}
