//! Grounding a semantic plan by beam search, as the paper does: objects in the plan's order,
//! each tried at evenly spaced positions inside the half-shelves its action names; the `beam`
//! best partial plans survive each step, ranked by how many objects they placed and then by how
//! much room they leave for the rest. Objects with no free position are reported, not forced.

use super::{Placement, World};
use crate::fridge::{Home, Location, LocationSet, ObjectId};
use crate::plan::SemanticPlan;

/// The paper's settings: a beam of 10, 10 positions per region.
pub const BEAM: usize = 10;
pub const SAMPLES: usize = 10;

/// A grounded plan: positions for the objects that fit, in the order placed, and the rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Grounded {
    pub placements: Vec<Placement>,
    pub unplaced: Vec<ObjectId>,
}

#[derive(Clone)]
struct Partial {
    world: World,
    placements: Vec<Placement>,
    unplaced: Vec<ObjectId>,
    room: f64,
}

/// Positions for every action of `plan` that fits in `world`, by beam search.
pub fn ground(world: &World, home: &Home, plan: &SemanticPlan, beam: usize, samples: usize) -> Grounded {
    let steps: Vec<(ObjectId, LocationSet)> = plan.actions.iter().map(|a| (a.object, home.members(a.region))).collect();
    ground_steps(world, home, &steps, beam, samples)
}

/// Beam search over `steps`: each object, in order, tried on every half-shelf of its set.
pub fn ground_steps(
    world: &World,
    home: &Home,
    steps: &[(ObjectId, LocationSet)],
    beam: usize,
    samples: usize,
) -> Grounded {
    let start = Partial { world: world.clone(), placements: Vec::new(), unplaced: Vec::new(), room: room(world) };
    let mut frontier = vec![start];
    for &(object, locations) in steps {
        let info = home.get(object);
        let mut next: Vec<Partial> = Vec::new();
        for partial in &frontier {
            let mut any = false;
            for location in locations.iter() {
                for rect in candidates(&partial.world, location, info.width, info.height, samples) {
                    if !partial.world.fits(&rect) {
                        continue;
                    }
                    any = true;
                    let mut child = partial.clone();
                    let placement = Placement { object, location, rect };
                    child.world.placed.push(placement);
                    child.placements.push(placement);
                    child.room = room(&child.world);
                    next.push(child);
                }
            }
            if !any {
                let mut child = partial.clone();
                child.unplaced.push(object);
                next.push(child);
            }
        }
        // Most placed first, then most room left; ties keep the earlier (leftmost) candidate.
        next.sort_by(|a, b| b.placements.len().cmp(&a.placements.len()).then(b.room.total_cmp(&a.room)));
        next.truncate(beam.max(1));
        frontier = next;
    }
    let best = frontier.swap_remove(0);
    Grounded { placements: best.placements, unplaced: best.unplaced }
}

/// Where to try an object on half-shelf `l`: the paper's even grid of `samples` positions, plus
/// the positions flush against either end of each free stretch wide enough for it. A grid alone
/// misses a gap that is just wide enough; the flush positions find it.
fn candidates(world: &World, l: Location, w: f64, h: f64, samples: usize) -> Vec<super::Rect> {
    let mut out = world.grid(l, w, h, samples);
    let Some(first) = world.grid(l, w, h, 1).first().copied() else { return out };
    for (start, len) in world.free_stretches(l) {
        if len + 1e-9 >= w {
            out.push(super::Rect { x: start, ..first });
            out.push(super::Rect { x: start + len - w, ..first });
        }
    }
    out
}

/// Room left for objects still to come: the widest free stretch of every half-shelf, summed.
fn room(world: &World) -> f64 {
    world.fridge.places().map(|l| world.widest_gap(l)).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Region;
    use crate::fridge::testing::*;
    use crate::plan::Action;
    use crate::world::Rect;

    fn action(home: &Home, name: &str, l: Location) -> Action {
        Action { object: home.id(name).unwrap(), region: Region::Specific(l) }
    }

    #[test]
    fn objects_that_fit_are_placed_without_overlap_and_the_rest_are_reported() {
        let home = Home::paper();
        let mut world = World::empty(&Home::paper().layout);
        let melon = home.id("watermelon").unwrap();
        // A 0.2-wide watermelon in the middle of the left bottom half-shelf leaves two 0.15 gaps.
        world.placed.push(Placement {
            object: melon,
            location: BOTTOM_LEFT,
            rect: Rect { x: 0.15, y: 0.0, w: 0.2, h: 0.25 },
        });
        let plan = SemanticPlan {
            actions: vec![
                action(home, "apple", BOTTOM_LEFT),
                action(home, "apple", BOTTOM_LEFT),
                action(home, "watermelon", BOTTOM_LEFT),
            ],
        };
        let g = ground(&world, home, &plan, BEAM, SAMPLES);
        assert_eq!(g.placements.len(), 2);
        assert_eq!(g.unplaced, vec![melon]);
        let mut check = world.clone();
        check.placed.extend(g.placements.iter().copied());
        assert!(check.violations().is_empty(), "{:?}", check.violations());
    }

    #[test]
    fn a_general_location_lands_on_whichever_of_its_half_shelves_has_room() {
        let home = Home::paper();
        let apple = home.id("apple").unwrap();
        let mut world = World::empty(&Home::paper().layout);
        for i in 0..5 {
            let rect = Rect { x: 0.1 * i as f64, y: 0.66, w: 0.1, h: 0.1 };
            world.placed.push(Placement { object: apple, location: TOP_LEFT, rect });
        }
        let plan = SemanticPlan { actions: vec![Action { object: apple, region: Region::General(TOP_SHELF) }] };
        let g = ground(&world, home, &plan, BEAM, SAMPLES);
        assert_eq!(g.placements.len(), 1);
        assert_eq!(g.placements[0].location, TOP_RIGHT);
    }
}
