//! The world model: what physically fits in a fridge whose geometry is its layout's
//! (`crate::fridge::Layout`; the paper's fridge is spec §1). Objects are rectangles standing on
//! place floors; when two collide is `crate::geometry`'s call
//! (parry3d, touching is fine and any overlap of interiors is not), shared with the dataset
//! loader. The walls and the shelf above are hard limits. Planners in `grounding` ask this module where an
//! object can go; nothing here knows about preferences. The planners themselves are the
//! submodules: `default_planner` is the one the console and the commands use.

pub mod against;
pub mod complete;
pub mod default_planner;
pub mod fridge3d;
pub mod grounding;
pub mod packing;
pub mod picture;
pub mod ply;
pub mod refine;
pub mod replan;

use std::fmt;
use std::sync::Arc;

use crate::fridge::{FridgeState, Home, Item, Layout, Location, ObjectId};
use crate::geometry::{TOUCH, collisions, tidy};

pub use crate::geometry::Rect;

/// A place's extent: x from `left` to `right`, standing on `floor`, below `top`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Area {
    pub left: f64,
    pub right: f64,
    pub floor: f64,
    pub top: f64,
}

/// One object standing in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub object: ObjectId,
    pub location: Location,
    pub rect: Rect,
}

/// Placements as the semantic plan they carry out (each at its place, in order), for the
/// reward to judge.
pub fn as_plan(placements: &[Placement]) -> crate::plan::SemanticPlan {
    let actions = placements
        .iter()
        .map(|p| crate::plan::Action { object: p.object, region: crate::fridge::Region::Specific(p.location) })
        .collect();
    crate::plan::SemanticPlan { actions }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum WorldError {
    #[error("{object} on the {location} has no position")]
    Unpositioned { object: String, location: String },
    #[error("{object} on the {location} stands at y = {y}, which is not that place's floor")]
    OffShelf { object: String, location: String, y: f64 },
}

/// Why an object cannot stand at a place, with the room there is (the place named as the
/// layout names it).
#[derive(Clone, Debug, PartialEq)]
pub enum NoRoom {
    /// Taller than the space between the place's floor and the limit above it.
    TooTall { place: String, height: f64, room: f64 },
    /// No free stretch of the place's floor is as wide as the object.
    TooWide { place: String, width: f64, widest: f64, free: f64 },
}

impl fmt::Display for NoRoom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NoRoom::TooTall { place, height, room } => {
                write!(f, "too tall for the {place}: it is {height} high and there is room for {room}")
            }
            NoRoom::TooWide { place, width, free, .. } if *free <= TOUCH => {
                write!(f, "no free stretch wide enough: it needs {width} and the {place} is full")
            }
            NoRoom::TooWide { place, width, widest, free } => write!(
                f,
                "no free stretch wide enough: it needs {width}; the widest free stretch on the {place} is \
                 {widest} ({free} free in all)"
            ),
        }
    }
}

impl std::error::Error for NoRoom {}

/// A place's extent in the layout.
pub fn area(layout: &Layout, l: Location) -> Area {
    let p = layout.place(l);
    Area { left: p.left, right: p.right, floor: p.floor, top: p.top() }
}

/// The fridge with the objects standing in it.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    pub fridge: Arc<Layout>,
    pub placed: Vec<Placement>,
}

impl World {
    pub fn empty(fridge: &Arc<Layout>) -> World {
        World { fridge: fridge.clone(), placed: Vec::new() }
    }

    /// The world of a dataset state in `home`'s fridge; every object must have a position on
    /// its place's floor. Objects already there are taken as they are, even if they stick out
    /// of their place.
    pub fn from_state(home: &Home, state: &FridgeState) -> Result<World, WorldError> {
        let mut world = World::empty(&home.layout);
        for (location, item) in state.items() {
            let name = || home.get(item.object).name.clone();
            let place = || home.place_name(location).to_string();
            let [x, y] = item.position.ok_or_else(|| WorldError::Unpositioned { object: name(), location: place() })?;
            let floor = world.area(location).floor;
            if (y - floor).abs() > 1e-6 {
                return Err(WorldError::OffShelf { object: name(), location: place(), y });
            }
            let info = home.get(item.object);
            let (w, h) = (info.width, info.height);
            // Stood on the floor exactly, so every check below compares floors alike.
            world.placed.push(Placement { object: item.object, location, rect: Rect { x, y: floor, w, h } });
        }
        Ok(world)
    }

    /// The dataset state of this world: every object at its half-shelf and position, in the
    /// order placed (what `from_state` reads).
    pub fn state(&self) -> FridgeState {
        let mut state = FridgeState::new();
        for p in &self.placed {
            state.add(p.location, Item { object: p.object, position: Some([p.rect.x, p.rect.y]) });
        }
        state
    }

    /// Where a `w` × `h` object stands on half-shelf `l` packed flush: at the left end of the
    /// first free stretch of floor, left to right, that is wide enough (so it stays inside its
    /// half-shelf). Refused, saying why and how much room there is, when it is too tall for
    /// the shelf or no free stretch is wide enough.
    pub fn flush(&self, l: Location, w: f64, h: f64) -> Result<Rect, NoRoom> {
        let a = self.area(l);
        let place = || crate::fridge::layout::in_words(self.fridge.name(l));
        if h > a.top - a.floor + TOUCH {
            return Err(NoRoom::TooTall { place: place(), height: h, room: tidy(a.top - a.floor) });
        }
        let stretches = self.free_stretches(l);
        let at = |&(x, len): &(f64, f64)| {
            let r = Rect { x: tidy(x), y: a.floor, w, h };
            (len + TOUCH >= w && self.fits(&r)).then_some(r)
        };
        stretches.iter().find_map(at).ok_or_else(|| NoRoom::TooWide {
            place: place(),
            width: w,
            widest: tidy(stretches.iter().map(|g| g.1).fold(0.0, f64::max)),
            free: tidy(stretches.iter().map(|g| g.1).sum()),
        })
    }

    /// A place's extent in this world's fridge.
    pub fn area(&self, l: Location) -> Area {
        area(&self.fridge, l)
    }

    /// Whether `r` stands inside the fridge: on a floor, within its walls, below the limit above.
    pub fn inside(&self, r: &Rect) -> bool {
        self.fridge.contains(r.x, r.y, r.w, r.h)
    }

    /// Whether `r` can stand here now: inside the fridge and overlapping nothing.
    pub fn fits(&self, r: &Rect) -> bool {
        self.inside(r) && !self.placed.iter().any(|p| p.rect.collides(r))
    }

    /// Up to `samples` positions for a `w` × `h` object evenly spread along x inside the
    /// half-shelf `l` (the object wholly inside it), whether or not they are free.
    pub fn grid(&self, l: Location, w: f64, h: f64, samples: usize) -> Vec<Rect> {
        let a = self.area(l);
        let span = a.right - a.left - w;
        if span < -TOUCH || h > a.top - a.floor + TOUCH || samples == 0 {
            return Vec::new();
        }
        let span = span.max(0.0);
        let n = if span <= TOUCH { 1 } else { samples };
        (0..n)
            .map(|i| {
                let t = if n == 1 { 0.0 } else { i as f64 / (n - 1) as f64 };
                Rect { x: a.left + t * span, y: a.floor, w, h }
            })
            .collect()
    }

    /// The free stretches of floor on half-shelf `l` (inside its bounds), as (start, length),
    /// left to right.
    pub fn free_stretches(&self, l: Location) -> Vec<(f64, f64)> {
        let a = self.area(l);
        let mut taken: Vec<(f64, f64)> = self
            .placed
            .iter()
            .filter(|p| (p.rect.y - a.floor).abs() < TOUCH)
            .map(|p| (p.rect.x.max(a.left), (p.rect.x + p.rect.w).min(a.right)))
            .filter(|(s, e)| e > s)
            .collect();
        taken.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut out = Vec::new();
        let mut cursor = a.left;
        for (s, e) in taken {
            if s > cursor + 1e-12 {
                out.push((cursor, s - cursor));
            }
            cursor = cursor.max(e);
        }
        if a.right > cursor + 1e-12 {
            out.push((cursor, a.right - cursor));
        }
        out
    }

    /// The widest free stretch of floor on half-shelf `l`: how much room is left there for one
    /// more object.
    pub fn widest_gap(&self, l: Location) -> f64 {
        self.free_stretches(l).iter().map(|g| g.1).fold(0.0, f64::max)
    }

    /// Every pair of objects that overlap, and every object outside the fridge: an independent
    /// check of a finished plan.
    pub fn violations(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, p) in self.placed.iter().enumerate() {
            if !self.inside(&p.rect) {
                out.push(format!("object {} at x = {:.3}, y = {:.3} is outside the fridge", i, p.rect.x, p.rect.y));
            }
        }
        let rects: Vec<Rect> = self.placed.iter().map(|p| p.rect).collect();
        out.extend(collisions(&rects).map(|(i, j)| format!("objects {i} and {j} overlap")));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;

    #[test]
    fn walls_and_the_shelf_above_are_limits() {
        let f = World::empty(&Home::paper().layout);
        assert!(f.inside(&Rect { x: 0.9, y: 0.0, w: 0.1, h: 0.33 }));
        assert!(!f.inside(&Rect { x: 0.95, y: 0.0, w: 0.1, h: 0.1 }));
        assert!(!f.inside(&Rect { x: 0.1, y: 0.33, w: 0.1, h: 0.34 }));
        assert!(!f.inside(&Rect { x: 0.1, y: 0.2, w: 0.1, h: 0.1 }));
        // Sticking out of a half-shelf into the next is fine (spec §1); out of the fridge is not.
        assert!(f.inside(&Rect { x: 0.45, y: 0.66, w: 0.1, h: 0.34 }));
        assert!(!f.inside(&Rect { x: 0.45, y: 0.66, w: 0.1, h: 0.35 }));
    }

    #[test]
    fn the_grid_spreads_samples_inside_the_half_shelf_and_gaps_shrink_as_it_fills() {
        let mut world = World::empty(&Home::paper().layout);
        let grid = world.grid(MIDDLE_RIGHT, 0.1, 0.1, 10);
        assert_eq!(grid.len(), 10);
        assert!((grid[0].x - 0.5).abs() < 1e-12 && (grid[9].x - 0.9).abs() < 1e-12);
        assert!(world.grid(MIDDLE_RIGHT, 0.6, 0.1, 10).is_empty());
        assert!((world.widest_gap(MIDDLE_RIGHT) - 0.5).abs() < 1e-12);
        // A 0.1-wide object on the middle shelf's floor at `x`.
        let at = |x| Rect { x, y: 0.33, w: 0.1, h: 0.1 };
        world.placed.push(Placement { object: ObjectId(0), location: MIDDLE_RIGHT, rect: at(0.7) });
        assert!((world.widest_gap(MIDDLE_RIGHT) - 0.2).abs() < 1e-12);
        assert!(!world.fits(&at(0.75)) && world.fits(&at(0.8)));
    }

    #[test]
    fn objects_pack_flush_left_and_what_does_not_fit_is_refused_with_the_room_left() {
        let mut world = World::empty(&Home::paper().layout);
        let put = |world: &mut World, w: f64| {
            let r = world.flush(TOP_RIGHT, w, 0.1)?;
            world.placed.push(Placement { object: ObjectId(0), location: TOP_RIGHT, rect: r });
            Ok::<f64, NoRoom>(r.x)
        };
        // Flush from the half-shelf's left edge, with no floating-point noise in the edges.
        assert_eq!(put(&mut world, 0.1), Ok(0.5));
        assert_eq!(put(&mut world, 0.2), Ok(0.6));
        assert_eq!(put(&mut world, 0.15), Ok(0.8));
        let refused = put(&mut world, 0.1).unwrap_err();
        assert_eq!(
            refused,
            NoRoom::TooWide { place: "right side of the top shelf".into(), width: 0.1, widest: 0.05, free: 0.05 }
        );
        assert_eq!(
            refused.to_string(),
            "no free stretch wide enough: it needs 0.1; the widest free stretch on the right side of the top shelf is \
             0.05 (0.05 free in all)"
        );
        // A gap left by an object taken out is filled first; a full half-shelf says so.
        world.placed.remove(1);
        assert_eq!(put(&mut world, 0.15), Ok(0.6));
        assert_eq!(put(&mut world, 0.05), Ok(0.75));
        assert_eq!(put(&mut world, 0.05), Ok(0.95));
        assert!(put(&mut world, 0.05).unwrap_err().to_string().ends_with("the right side of the top shelf is full"));
        let tall = world.flush(MIDDLE_LEFT, 0.1, 0.4).unwrap_err();
        assert_eq!(
            tall.to_string(),
            "too tall for the left side of the middle shelf: it is 0.4 high and there is room for 0.33"
        );
        assert_eq!(world.state().at(TOP_RIGHT).len(), 5);
    }
}
