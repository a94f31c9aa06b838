//! The complete planner (the paper's stated future work): a search over the half-shelves each
//! object may go to and over exact positions. If a collision-free plan with R = 1 exists, it
//! finds one. Otherwise it maximizes the number of objects placed where the preference allows,
//! then the number placed at all. The search is bounded by a node budget and says when it gave up.
//!
//! Geometry is exact, not sampled. Objects stand side by side on a shelf floor, so whether a set
//! of objects fits on a half-shelf is a one-dimensional bin packing of their widths into the
//! free stretches of floor. Any packing can be realized by pushing each object left against its
//! neighbour, which gives the positions.

use std::collections::HashMap;

use super::{Placement, Rect, World, packing};
use crate::fridge::{FridgeState, Home, Item, Location, LocationSet, ObjectId};
use crate::plan::SemanticPlan;
use crate::preference::{Preference, RuleKind};

/// Search nodes before the planner gives up and returns the best plan found so far.
pub const NODE_BUDGET: usize = 200_000;

#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// The plan is the best there is: every object placed where the preference allows, or no plan
    /// does better (the search was exhaustive).
    Optimal,
    /// The budget ran out; the plan is the best found in `nodes` nodes.
    GaveUp { nodes: usize },
}

#[derive(Clone, Debug, PartialEq)]
pub struct CompletePlan {
    /// In the order placed.
    pub placements: Vec<Placement>,
    pub unplaced: Vec<ObjectId>,
    /// Placements that satisfy the preference when they are made.
    pub satisfied: usize,
    pub verdict: Verdict,
    pub nodes: usize,
}

/// Plans `objects` into `world` for `preference`. `hint` (the reasoner's semantic plan, if any)
/// orders the search so that a good plan is usually found first.
pub fn plan(
    world: &World,
    home: &Home,
    preference: &Preference,
    objects: &[ObjectId],
    hint: Option<&SemanticPlan>,
    budget: usize,
) -> CompletePlan {
    let mut order: Vec<ObjectId> = objects.to_vec();
    if let Some(h) = hint {
        order.sort_by_key(|o| h.actions.iter().position(|a| a.object == *o).unwrap_or(usize::MAX));
    }
    let hinted: HashMap<ObjectId, Location> =
        hint.map(|h| h.actions.iter().map(|a| (a.object, a.landing(home))).collect()).unwrap_or_default();
    // Order matters only for rules that look at what is already in the fridge.
    let order_matters = order.iter().any(|&o| {
        let c = home.category(o);
        matches!(preference.rule(c).map(|r| r.kind()), Some(RuleKind::IfSpace | RuleKind::Together | RuleKind::NextTo))
            || preference.rules().any(|(_, r)| matches!(r, crate::preference::Rule::NextTo(d) if d == c))
    });
    let state = world.state();
    let mut search = Search {
        world,
        home,
        preference,
        order,
        hinted,
        order_matters,
        budget,
        nodes: 0,
        seen: HashMap::new(),
        best: None,
        state,
        added: vec![Vec::new(); home.layout.len()],
        path: Vec::new(),
        usual_place: Vec::new(),
        ruled: Vec::new(),
        floor: home.places().map(|l| world.free_stretches(l).iter().map(|s| s.1).sum()).collect(),
    };
    let empty = FridgeState::new();
    for &o in &search.order {
        let c = home.category(o);
        let rule = preference.rule(c);
        search.ruled.push(rule.is_some());
        search.usual_place.push(
            rule.filter(|r| matches!(r.kind(), RuleKind::Specific | RuleKind::Except))
                .and_then(|r| r.allowed(home, c, o, &empty).iter().next()),
        );
    }
    let n = search.order.len();
    search.dfs(vec![false; n], 0, 0);
    let perfect = search.best.as_ref().is_some_and(|b| b.satisfied == n);
    let gave_up = search.nodes >= budget && !perfect;
    let (path, satisfied) = search.best.take().map(|b| (b.path, b.satisfied)).unwrap_or_default();
    let (placements, unplaced) = realize(world, home, &path, objects);
    CompletePlan {
        placements,
        unplaced,
        satisfied,
        verdict: if gave_up { Verdict::GaveUp { nodes: search.nodes } } else { Verdict::Optimal },
        nodes: search.nodes,
    }
}

#[derive(Clone, Copy, Debug)]
struct Step {
    object: ObjectId,
    /// `None`: left out.
    location: Option<Location>,
}

struct Best {
    path: Vec<Step>,
    satisfied: usize,
    placed: usize,
}

/// A search state: which objects are placed or left out, and what this search put on each
/// half-shelf (sorted).
type StateKey = (Vec<bool>, Vec<Vec<ObjectId>>);

struct Search<'a> {
    world: &'a World,
    home: &'a Home,
    preference: &'a Preference,
    order: Vec<ObjectId>,
    hinted: HashMap<ObjectId, Location>,
    order_matters: bool,
    budget: usize,
    nodes: usize,
    /// Best (satisfied, placed) seen on reaching a state: a path that arrives no better is cut.
    seen: HashMap<StateKey, (usize, usize)>,
    best: Option<Best>,
    state: FridgeState,
    /// The objects this search has put on each half-shelf.
    added: Vec<Vec<ObjectId>>,
    path: Vec<Step>,
    /// Per object of `order`: the one half-shelf that can satisfy it whatever else is in the
    /// fridge (specific and exception rules), `None` otherwise.
    usual_place: Vec<Option<Location>>,
    /// Per object: whether it can satisfy the preference at all (its category has a rule).
    ruled: Vec<bool>,
    /// Total free floor of each half-shelf before the search.
    floor: Vec<f64>,
}

impl Search<'_> {
    fn done(&self) -> bool {
        self.nodes >= self.budget || self.best.as_ref().is_some_and(|b| b.satisfied == self.order.len())
    }

    fn dfs(&mut self, used: Vec<bool>, satisfied: usize, placed: usize) {
        if self.done() {
            return;
        }
        self.nodes += 1;
        let left = used.iter().filter(|u| !**u).count();
        if self
            .best
            .as_ref()
            .is_some_and(|b| (satisfied + self.could_still_satisfy(&used), placed + left) <= (b.satisfied, b.placed))
        {
            return;
        }
        if left == 0 {
            self.best = Some(Best { path: self.path.clone(), satisfied, placed });
            return;
        }
        let mut key_added = self.added.clone();
        key_added.iter_mut().for_each(|v| v.sort());
        let key = (used.clone(), key_added);
        match self.seen.get(&key) {
            Some(&(s, p)) if (satisfied, placed) <= (s, p) => return,
            _ => {
                self.seen.insert(key, (satisfied, placed));
            }
        }
        // Which object goes next: the first one left, or (when order matters) any of them,
        // trying each distinct kind of object once.
        let mut tried: Vec<ObjectId> = Vec::new();
        for i in 0..self.order.len() {
            if used[i] || tried.contains(&self.order[i]) {
                continue;
            }
            let object = self.order[i];
            tried.push(object);
            let c = self.home.category(object);
            // Without a rule for its category an object can go anywhere, but (as the reward
            // judges it) never counts as satisfying the preference.
            let rule = self.preference.rule(c);
            let allowed = rule.map_or(self.home.all_places(), |r| r.allowed(self.home, c, object, &self.state));
            let mut next = used.clone();
            next[i] = true;
            for (location, ok) in self.candidates(object, allowed) {
                if !self.fits(location, object) {
                    continue;
                }
                self.state.add(location, Item { object, position: None });
                self.added[location.index()].push(object);
                self.path.push(Step { object, location: Some(location) });
                self.dfs(next.clone(), satisfied + usize::from(ok && rule.is_some()), placed + 1);
                self.path.pop();
                self.added[location.index()].pop();
                self.state.remove_last(location);
                if self.done() {
                    return;
                }
            }
            self.path.push(Step { object, location: None });
            self.dfs(next, satisfied, placed);
            self.path.pop();
            if !self.order_matters || self.done() {
                return;
            }
        }
    }

    /// An upper bound on how many of the objects left can still satisfy the preference: those
    /// with a single possible half-shelf count only as many as could fit on its free floor (the
    /// narrowest first), the others all count, objects without a rule never do.
    fn could_still_satisfy(&self, used: &[bool]) -> usize {
        let mut bound = 0;
        let mut widths: Vec<Vec<f64>> = vec![Vec::new(); self.home.layout.len()];
        for (i, &o) in self.order.iter().enumerate().filter(|(i, _)| !used[*i] && self.ruled[*i]) {
            match self.usual_place[i] {
                Some(l) => widths[l.index()].push(self.home.get(o).width),
                None => bound += 1,
            }
        }
        for l in self.home.places() {
            let w = &mut widths[l.index()];
            let taken: f64 = self.added[l.index()].iter().map(|&o| self.home.get(o).width).sum();
            let mut room = self.floor[l.index()] - taken + 1e-9;
            w.sort_by(f64::total_cmp);
            for x in w.iter() {
                if *x > room {
                    break;
                }
                room -= x;
                bound += 1;
            }
        }
        bound
    }

    /// Half-shelves to try for `object`: the hinted one first, then the others the preference
    /// allows, then the rest (a placement that breaks the preference still counts as placed).
    fn candidates(&self, object: ObjectId, allowed: LocationSet) -> Vec<(Location, bool)> {
        let first = self.hinted.get(&object).copied().filter(|h| allowed.contains(*h));
        let mut out: Vec<(Location, bool)> = first.map(|h| (h, true)).into_iter().collect();
        out.extend(allowed.iter().filter(|l| Some(*l) != first).map(|l| (l, true)));
        out.extend(self.home.places().filter(|l| !allowed.contains(*l)).map(|l| (l, false)));
        out
    }

    /// Whether the objects this search put on half-shelf `l`, plus `object`, fit there.
    fn fits(&self, l: Location, object: ObjectId) -> bool {
        let mut widths: Vec<f64> = self.added[l.index()].iter().map(|&o| self.home.get(o).width).collect();
        widths.push(self.home.get(object).width);
        let area = self.world.area(l);
        if self.home.get(object).height > area.top - area.floor + 1e-9 {
            return false;
        }
        packing::assign(&lengths(&self.world.free_stretches(l)), &widths).is_some()
    }
}

fn lengths(stretches: &[(f64, f64)]) -> Vec<f64> {
    stretches.iter().map(|s| s.1).collect()
}

/// Positions for a path: each half-shelf's objects packed into its gaps, each pushed left.
/// Every one of `objects` ends up either placed or unplaced: those the path leaves out, and
/// those of a half-shelf whose packing fails (the search checks every placement, so that
/// happens only for a path it did not make).
fn realize(world: &World, home: &Home, path: &[Step], objects: &[ObjectId]) -> (Vec<Placement>, Vec<ObjectId>) {
    let mut at: HashMap<(Location, usize), Rect> = HashMap::new();
    for l in home.places() {
        let members: Vec<(usize, ObjectId)> =
            path.iter().enumerate().filter(|(_, s)| s.location == Some(l)).map(|(i, s)| (i, s.object)).collect();
        if members.is_empty() {
            continue;
        }
        let widths: Vec<f64> = members.iter().map(|(_, o)| home.get(*o).width).collect();
        let gaps = world.free_stretches(l);
        let Some(assign) = packing::assign(&lengths(&gaps), &widths) else { continue };
        let mut cursor: Vec<f64> = gaps.iter().map(|g| g.0).collect();
        let floor = world.area(l).floor;
        for (k, (i, o)) in members.iter().enumerate() {
            let info = home.get(*o);
            let g = assign[k];
            at.insert((l, *i), Rect { x: cursor[g], y: floor, w: info.width, h: info.height });
            cursor[g] += info.width;
        }
    }
    let placements: Vec<Placement> = path
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            s.location.and_then(|l| at.get(&(l, i)).map(|&rect| Placement { object: s.object, location: l, rect }))
        })
        .collect();
    let mut unplaced = objects.to_vec();
    for p in &placements {
        if let Some(i) = unplaced.iter().position(|u| *u == p.object) {
            unplaced.remove(i);
        }
    }
    (placements, unplaced)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;
    use crate::preference::Rule;

    /// Where beam search on a 10-point grid may fail, the complete planner packs exactly: five
    /// 0.1-wide apples fill a half-shelf.
    #[test]
    fn fills_a_half_shelf_exactly_and_finds_r_equal_one_when_it_exists() {
        let home = Home::paper();
        let apple = home.id("apple").unwrap();
        let world = World::empty(&Home::paper().layout);
        let pref = Preference::new().with(FRUITS, Rule::Specific(TOP_LEFT));
        let result = plan(&world, home, &pref, &[apple; 5], None, NODE_BUDGET);
        assert_eq!(result.verdict, Verdict::Optimal);
        assert_eq!((result.placements.len(), result.satisfied), (5, 5));
        let mut check = world.clone();
        check.placed.extend(result.placements.iter().copied());
        assert!(check.violations().is_empty());
        // A sixth apple cannot go there: it is placed elsewhere, breaking the preference.
        let result = plan(&world, home, &pref, &[apple; 6], None, NODE_BUDGET);
        assert_eq!((result.placements.len(), result.satisfied, result.unplaced.len()), (6, 5, 0));
    }

    /// A path that overfills a half-shelf (the search never makes one) still accounts for every
    /// object: what cannot be packed is reported unplaced, not dropped.
    #[test]
    fn every_object_is_placed_or_reported_unplaced() {
        let home = Home::paper();
        let (apple, melon) = (home.id("apple").unwrap(), home.id("watermelon").unwrap());
        let world = World::empty(&Home::paper().layout);
        let objects = [apple; 7];
        let mut path: Vec<Step> = objects.iter().map(|&o| Step { object: o, location: Some(TOP_LEFT) }).collect();
        path.push(Step { object: melon, location: None });
        let (placements, unplaced) = realize(&world, home, &path, &[&objects[..], &[melon]].concat());
        assert!(placements.is_empty(), "seven 0.1-wide apples do not pack into 0.5");
        assert_eq!(unplaced.len(), 8);
        path.truncate(3);
        let (placements, unplaced) = realize(&world, home, &path, &[apple, apple, apple, melon]);
        assert_eq!((placements.len(), unplaced), (3, vec![melon]));
    }

    #[test]
    fn a_general_rule_spreads_objects_over_its_half_shelves() {
        let home = Home::paper();
        let melon = home.id("watermelon").unwrap();
        let world = World::empty(&Home::paper().layout);
        let pref = Preference::new().with(FRUITS, Rule::General(BOTTOM_SHELF));
        let result = plan(&world, home, &pref, &[melon; 4], None, NODE_BUDGET);
        assert_eq!(result.satisfied, 4);
        assert!(result.placements.iter().all(|p| [BOTTOM_LEFT, BOTTOM_RIGHT].contains(&p.location)));
    }

    #[test]
    fn a_tiny_budget_gives_up_and_says_so() {
        let home = Home::paper();
        let apple = home.id("apple").unwrap();
        let world = World::empty(&Home::paper().layout);
        let pref = Preference::new().with(FRUITS, Rule::Specific(TOP_LEFT));
        let result = plan(&world, home, &pref, &[apple; 6], None, 3);
        assert!(matches!(result.verdict, Verdict::GaveUp { nodes: 3 }), "{:?}", result.verdict);
    }
}
