//! Poses from the 3D fridge model: a planned 2D placement (in the home's layout units, left edge
//! on a place's floor) becomes the foot of the object's box in the real fridge (metres; the
//! frame of `world::fridge3d`, which gives each of the layout's places its box), and a pose the
//! robot is sent reads back as the 2D rectangle it stands on. The foot is the centre of the
//! object's bottom face, halfway back in its place (the layout's plan has no depth).

use super::{FridgeModel, HalfShelf, Pose};
use crate::fridge::{Home, Layout, Location, ObjectId};
use crate::world::fridge3d::{Aabb3, Fridge3D};
use crate::world::{Placement, Rect};

/// Poses closer than this (metres) to a place's floor or edge are on it.
const SLACK: f64 = 1e-3;

/// A place's box in the real fridge, and metres per layout unit across it.
fn across(fridge: &Fridge3D, layout: &Layout, location: Location) -> (Aabb3, f64) {
    let region = fridge.region(layout, location);
    let scale = (region.max.x - region.min.x) / layout.place(location).width();
    (region, scale)
}

/// The foot of `placement`'s object in the real fridge.
pub fn foot(fridge: &Fridge3D, layout: &Layout, placement: &Placement) -> Pose {
    let (region, scale) = across(fridge, layout, placement.location);
    let centre = placement.rect.x + placement.rect.w / 2.0;
    Pose {
        x: region.min.x + (centre - layout.place(placement.location).left) * scale,
        y: region.min.y,
        z: (region.min.z + region.max.z) / 2.0,
    }
}

/// The 2D rectangle that object `object` stands on when its foot is at `pose` on `location`, or
/// why the pose is not on that place's floor.
pub fn rect_at(
    fridge: &Fridge3D,
    home: &Home,
    object: ObjectId,
    location: Location,
    pose: Pose,
) -> Result<Rect, String> {
    rect_near(fridge, home, object, location, pose, SLACK)
}

/// As [`rect_at`], for a pose the robot saw: within `slack` metres of the floor and the place.
pub fn rect_near(
    fridge: &Fridge3D,
    home: &Home,
    object: ObjectId,
    location: Location,
    pose: Pose,
    slack: f64,
) -> Result<Rect, String> {
    on_place(fridge, &home.layout, location, pose, slack)?;
    let (region, scale) = across(fridge, &home.layout, location);
    let place = home.layout.place(location);
    let info = home.get(object);
    let x = place.left + (pose.x - region.min.x) / scale - info.width / 2.0;
    // A pose a little off (within the slack) that would put the object past its place's side
    // stands at that side.
    let x = if info.width <= place.width() { x.clamp(place.left, place.right - info.width) } else { x };
    Ok(Rect { x: crate::geometry::tidy(x), y: place.floor, w: info.width, h: info.height })
}

/// Whether `pose` stands on the floor of `location`'s box and inside it, to within `slack`
/// metres (at least a millimetre), or why not.
pub fn on_place(fridge: &Fridge3D, layout: &Layout, location: Location, pose: Pose, slack: f64) -> Result<(), String> {
    let slack = slack.max(SLACK);
    let region = fridge.region(layout, location);
    let name = &layout.place(location).name;
    let inside = |v: f64, lo: f64, hi: f64| v >= lo - slack && v <= hi + slack;
    if (pose.y - region.min.y).abs() > slack {
        return Err(format!("y = {:.3} m is not the floor of the {name} ({:.3} m)", pose.y, region.min.y));
    }
    if !inside(pose.x, region.min.x, region.max.x) || !inside(pose.z, region.min.z, region.max.z) {
        return Err(format!("x = {:.3} m, z = {:.3} m is outside the {name}", pose.x, pose.z));
    }
    Ok(())
}

/// The fridge as `capabilities` describes it: its frame and the box of every place of `layout`.
pub fn model(fridge: &Fridge3D, layout: &Layout) -> FridgeModel {
    let point = |p: nalgebra::Point3<f64>| Pose { x: p.x, y: p.y, z: p.z };
    FridgeModel {
        frame: "fridge".into(),
        units: "m".into(),
        axes: "x left to right from the left inner wall, y up from the inner floor, z front to back from \
               the door opening; a pose is an object's foot (the centre of its bottom face)"
            .into(),
        width: fridge.width,
        depth: fridge.depth,
        half_shelves: layout
            .places()
            .map(|l| {
                let r = fridge.region(layout, l);
                HalfShelf { location: layout.name(l).into(), min: point(r.min), max: point(r.max) }
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;

    #[test]
    fn a_placement_goes_to_its_foot_and_back() {
        let fridge = Fridge3D::builtin().unwrap();
        let home = Home::paper();
        let layout = &home.layout;
        let milk = home.id("whole milk").unwrap();
        let l = TOP_RIGHT;
        let floor = layout.place(l).floor;
        let info = home.get(milk);
        let rect = Rect { x: 0.6, y: floor, w: info.width, h: info.height };
        let pose = foot(&fridge, layout, &Placement { object: milk, location: l, rect });
        assert!((pose.x - (0.6 + info.width / 2.0) * 0.6).abs() < 1e-12, "{pose:?}");
        assert_eq!(pose.y, fridge.region(layout, l).min.y);
        assert_eq!(rect_at(&fridge, home, milk, l, pose), Ok(rect));
        let e = rect_at(&fridge, home, milk, TOP_LEFT, pose).unwrap_err();
        assert!(e.contains("outside the left side of top shelf"), "{e}");
        let e = rect_at(&fridge, home, milk, MIDDLE_RIGHT, pose).unwrap_err();
        assert!(e.contains("not the floor of the right side of middle shelf"), "{e}");
    }

    #[test]
    fn poses_follow_any_layout() {
        let text = "name = \"two\"\nmetres_per_unit = 1.0\n\
            [[place]]\nname = \"upper shelf\"\nkind = \"shelf\"\nx = [0.0, 0.5]\nfloor = 0.4\nheight = 0.3\ndepth = 0.4\n\
            [[place]]\nname = \"crisper\"\nkind = \"drawer\"\nx = [0.0, 0.5]\nfloor = 0.0\nheight = 0.3\ndepth = 0.4\n";
        let layout = crate::fridge::Layout::parse("two.toml", text).unwrap();
        let home = Home::new(layout, Home::paper().catalog.clone()).unwrap();
        let fridge = Fridge3D::for_layout(&home.layout).unwrap();
        let apple = home.id("apple").unwrap();
        let info = home.get(apple);
        let names: Vec<String> = model(&fridge, &home.layout).half_shelves.into_iter().map(|h| h.location).collect();
        assert_eq!(names, ["upper shelf", "crisper"]);
        for l in home.places() {
            let rect = Rect { x: 0.2, y: home.layout.place(l).floor, w: info.width, h: info.height };
            let pose = foot(&fridge, &home.layout, &Placement { object: apple, location: l, rect });
            assert_eq!(rect_at(&fridge, &home, apple, l, pose), Ok(rect), "{}", home.place_name(l));
        }
    }

    #[test]
    fn every_bundled_fridge_sends_every_place_its_own_box_and_reads_its_poses_back() {
        for name in Home::bundled_names() {
            let home = Home::bundled(name).unwrap();
            let fridge = Fridge3D::for_layout(&home.layout).unwrap();
            let smallest = home.ids().min_by(|&a, &b| home.get(a).width.total_cmp(&home.get(b).width)).unwrap();
            let info = home.get(smallest);
            let boxes = model(&fridge, &home.layout).half_shelves;
            assert_eq!(boxes.len(), home.layout.len(), "{name}");
            for (l, b) in home.places().zip(&boxes) {
                let place = home.layout.place(l);
                let m = fridge.metres_per_unit();
                if name != "paper" {
                    // The layout's own geometry, in metres.
                    assert!((b.max.x - b.min.x - place.width() * m).abs() < 1e-9, "{name}: {}", place.name);
                    assert!((b.max.y - b.min.y - place.height * m).abs() < 1e-9, "{name}: {}", place.name);
                    assert!((b.max.z - place.depth * m).abs() < 1e-9, "{name}: {}", place.name);
                }
                let rect = Rect { x: place.left, y: place.floor, w: info.width, h: info.height };
                let pose = foot(&fridge, &home.layout, &Placement { object: smallest, location: l, rect });
                assert_eq!(rect_at(&fridge, home, smallest, l, pose), Ok(rect), "{name}: {}", place.name);
            }
        }
    }

    #[test]
    fn the_model_has_a_box_for_every_place() {
        let fridge = Fridge3D::builtin().unwrap();
        let home = Home::paper();
        let model = model(&fridge, &home.layout);
        let names: Vec<&str> = model.half_shelves.iter().map(|h| h.location.as_str()).collect();
        assert_eq!(names, PLACES.map(|l| home.place_name(l)));
        assert!(model.half_shelves.iter().all(|h| h.min.x < h.max.x && h.min.y < h.max.y));
    }
}
