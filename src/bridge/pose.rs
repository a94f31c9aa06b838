//! Poses from the 3D fridge model: a planned 2D placement (benchmark units, left edge on a shelf
//! floor) becomes the foot of the object's box in the real fridge (metres; the frame of
//! `world::fridge3d`), and a pose the robot is sent reads back as the 2D rectangle it stands on.
//! The foot is the centre of the object's bottom face, halfway back on the shelf (the benchmark
//! has no depth).

use super::{FridgeModel, HalfShelf, Pose};
use crate::fridge::{Catalog, Location, ObjectId};
use crate::world::fridge3d::Fridge3D;
use crate::world::{Fridge2D, Placement, Rect};

/// Poses closer than this (metres) to a shelf floor or a half-shelf's edge are on it.
const SLACK: f64 = 1e-3;

/// The foot of `placement`'s object in the real fridge.
pub fn foot(fridge: &Fridge3D, placement: &Placement) -> Pose {
    let scale = fridge.metres_per_unit();
    Pose {
        x: (placement.rect.x + placement.rect.w / 2.0) * scale,
        y: fridge.level(placement.location.shelf()).floor,
        z: fridge.depth / 2.0,
    }
}

/// The 2D rectangle that object `object` stands on when its foot is at `pose` on `location`, or
/// why the pose is not on that half-shelf's floor.
pub fn rect_at(
    fridge: &Fridge3D,
    catalog: &Catalog,
    object: ObjectId,
    location: Location,
    pose: Pose,
) -> Result<Rect, String> {
    let region = fridge.region(location);
    let inside = |v: f64, lo: f64, hi: f64| v >= lo - SLACK && v <= hi + SLACK;
    if (pose.y - region.min.y).abs() > SLACK {
        return Err(format!(
            "y = {:.3} m is not the {}'s floor ({:.3} m)",
            pose.y,
            location.shelf().name(),
            region.min.y
        ));
    }
    if !inside(pose.x, region.min.x, region.max.x) || !inside(pose.z, region.min.z, region.max.z) {
        return Err(format!("x = {:.3} m, z = {:.3} m is outside the {}", pose.x, pose.z, location.name()));
    }
    let info = catalog.get(object);
    let x = pose.x / fridge.metres_per_unit() - info.width / 2.0;
    let floor = Fridge2D::benchmark().area(location).floor;
    Ok(Rect { x: crate::geometry::tidy(x), y: floor, w: info.width, h: info.height })
}

/// The fridge as `capabilities` describes it: its frame and every half-shelf's box.
pub fn model(fridge: &Fridge3D) -> FridgeModel {
    let point = |p: nalgebra::Point3<f64>| Pose { x: p.x, y: p.y, z: p.z };
    FridgeModel {
        frame: "fridge".into(),
        units: "m".into(),
        axes: "x left to right from the left inner wall, y up from the inner floor, z front to back from \
               the door opening; a pose is an object's foot (the centre of its bottom face)"
            .into(),
        width: fridge.width,
        depth: fridge.depth,
        half_shelves: Location::ALL
            .into_iter()
            .map(|l| {
                let r = fridge.region(l);
                HalfShelf { location: l.name().into(), min: point(r.min), max: point(r.max) }
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_placement_goes_to_its_foot_and_back() {
        let fridge = Fridge3D::builtin().unwrap();
        let catalog = Catalog::builtin();
        let milk = catalog.id("whole milk").unwrap();
        let l = Location::TopRight;
        let floor = Fridge2D::benchmark().area(l).floor;
        let info = catalog.get(milk);
        let rect = Rect { x: 0.6, y: floor, w: info.width, h: info.height };
        let pose = foot(&fridge, &Placement { object: milk, location: l, rect });
        assert!((pose.x - (0.6 + info.width / 2.0) * 0.6).abs() < 1e-12 && pose.y == fridge.level(l.shelf()).floor);
        assert_eq!(rect_at(&fridge, catalog, milk, l, pose), Ok(rect));
        let e = rect_at(&fridge, catalog, milk, Location::TopLeft, pose).unwrap_err();
        assert!(e.contains("outside the left side of top shelf"), "{e}");
        let e = rect_at(&fridge, catalog, milk, Location::MiddleRight, pose).unwrap_err();
        assert!(e.contains("not the middle shelf's floor"), "{e}");
    }
}
