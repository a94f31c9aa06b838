//! Where objects stand on a half-shelf: placing an object the way a person following a
//! preference would, the free stretches of a half-shelf, and packing widths into them exactly.
//! Knows positions and widths; which half-shelves a rule allows is `Rule::allowed`'s call.

use crate::fridge::{FridgeState, Home, Item, Location, LocationSet, ObjectId};
use crate::geometry::tidy;
use crate::preference::Preference;
use crate::rng::Rng;
use crate::world::{Placement, Rect, World};

/// Gaps between objects are drawn on this grid. Every catalog width is a multiple of it, so
/// packed edges meet exactly and positions print as short decimals.
pub(super) const GRID: f64 = 0.025;
/// Tolerance for comparing edges computed in floating point.
pub(super) const EPS: f64 = 1e-9;
/// How a scenario's initial object is placed: by the preference at random, by the preference at
/// a chosen half-shelf when it allows that one and there is room, or deliberately off the
/// preference (an object someone else left in the wrong place).
#[derive(Clone, Copy, Debug)]
pub(super) enum Steer {
    Free,
    Prefer(Location),
    Force(Location),
}
/// Puts `object` into `state` the way a person following `truth` would: at a half-shelf the
/// preference allows at this moment and that has room (the steered one if it qualifies, else one
/// at random), at a random free position there. `None` when no allowed half-shelf has room.
pub(super) fn place(
    rng: &mut Rng,
    home: &Home,
    truth: &Preference,
    state: &mut FridgeState,
    object: ObjectId,
    steer: Steer,
) -> Option<()> {
    let info = home.get(object);
    let allowed = match steer {
        Steer::Force(l) => LocationSet::single(l),
        _ => truth.rule(info.category)?.allowed(home, info.category, object, state),
    };
    let roomy: Vec<Location> = allowed
        .iter()
        .filter(|&l| info.height <= home.layout.place(l).height + EPS)
        .filter(|&l| free_spans(home, state, l).iter().any(|&(a, b)| b - a >= info.width - EPS))
        .collect();
    let at = match steer {
        Steer::Prefer(l) if roomy.contains(&l) => l,
        _ if roomy.is_empty() => return None,
        _ => *rng.pick(&roomy),
    };
    let x = draw_x(rng, &free_spans(home, state, at), info.width)?;
    state.add(at, Item { object, position: Some([x, home.layout.place(at).floor]) });
    Some(())
}

/// The stretches of a half-shelf no object covers, left to right, as the world model sees them
/// (an object sticking out of the half-shelf next door takes room here too). Objects without a
/// position take no room: there is nothing to lay out around.
pub(super) fn free_spans(home: &Home, state: &FridgeState, l: Location) -> Vec<(f64, f64)> {
    let mut world = World::empty(&home.layout);
    for (at, it) in state.items() {
        if let Some([x, y]) = it.position {
            let info = home.get(it.object);
            world.placed.push(Placement {
                object: it.object,
                location: at,
                rect: Rect { x, y, w: info.width, h: info.height },
            });
        }
    }
    world
        .free_stretches(l)
        .into_iter()
        .map(|(start, length)| (start, start + length))
        .filter(|(a, b)| b - a > EPS)
        .collect()
}

/// A left edge in a span wide enough: flush against one end of it, give or take up to two grid
/// steps, so that the rest of the span stays in one piece for later objects.
pub(super) fn draw_x(rng: &mut Rng, spans: &[(f64, f64)], width: f64) -> Option<f64> {
    let fitting: Vec<(f64, f64)> = spans.iter().copied().filter(|&(a, b)| b - a >= width - EPS).collect();
    if fitting.is_empty() {
        return None;
    }
    let (a, b) = *rng.pick(&fitting);
    let steps = (((b - a - width).max(0.0) + EPS) / GRID).floor().min(2.0) as usize;
    let gap = rng.below(steps + 1) as f64 * GRID;
    let x = if rng.chance(0.5) { a + gap } else { b - width - gap };
    Some(tidy(x))
}

/// Left edges for `widths` inside `spans`, or `None` when they cannot all fit. Each object goes
/// to a span (largest first, backtracking) so that no span is overfilled, and objects in a span
/// stand side by side from its left end; exact for the handful of objects a half-shelf holds.
pub(super) fn pack(spans: &[(f64, f64)], widths: &[f64]) -> Option<Vec<f64>> {
    let room: Vec<f64> = spans.iter().map(|&(a, b)| b - a).collect();
    let slot = crate::world::packing::assign(&room, widths)?;
    let mut cursor: Vec<f64> = spans.iter().map(|s| s.0).collect();
    Some(
        (0..widths.len())
            .map(|i| {
                let x = tidy(cursor[slot[i]]);
                cursor[slot[i]] += widths[i];
                x
            })
            .collect(),
    )
}

/// Room left on each half-shelf for the objects a search puts there: the free spans of the
/// fridge the search started from, and the widths placed on each so far, in placement order.
pub(super) struct Room {
    pub(super) spans: Vec<Vec<(f64, f64)>>,
    pub(super) placed: Vec<Vec<f64>>,
}

impl Room {
    pub(super) fn new(home: &Home, state: &FridgeState) -> Room {
        let spans: Vec<Vec<(f64, f64)>> = home.places().map(|l| free_spans(home, state, l)).collect();
        Room { placed: vec![Vec::new(); spans.len()], spans }
    }

    pub(super) fn fits(&self, l: Location, width: f64) -> bool {
        let mut widths = self.placed[l.index()].clone();
        widths.push(width);
        pack(&self.spans[l.index()], &widths).is_some()
    }

    /// Left edges for everything placed at `l`, in placement order.
    pub(super) fn layout(&self, l: Location) -> Vec<f64> {
        pack(&self.spans[l.index()], &self.placed[l.index()]).unwrap_or_default()
    }
}
