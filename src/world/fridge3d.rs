//! The real fridge in 3D, in metres: a model file's shelves (`assets/fridge3d.toml`, the real
//! robot's fridge, which the paper's layout names) or a layout's own geometry (every other
//! bundled fridge), the box of each place, object boxes, placement grids, and collision checks of an object
//! box against other boxes (parry3d contact) and against a sensed point cloud (a parry3d BVH
//! over the points). Also generates the sample cloud shipped as `assets/sample_fridge.ply`.
//!
//! Frame: x runs left to right from the left inner wall, y up from the inner floor, z front to
//! back from the door opening. An object placement is given by its *foot*: the centre of the
//! object's bottom face, which stands on a shelf floor.
//!
//! Sizes: an object's width and height are the catalog's benchmark values scaled by
//! 1 benchmark unit = the fridge's inner width (the benchmark fridge is 1 unit wide; the shipped
//! fridge is 0.60 m, so the 0.1 × 0.1 apple is 0.06 m × 0.06 m). The benchmark has no depth, so
//! each object's real front-to-back depth comes from `assets/depths.tsv`, chosen by hand as the
//! typical size of the item standing in a fridge (a fruit's diameter, a can's 0.066 m, a
//! carton's side; long vegetables lie front to back).
//!
//! Collisions: boxes that only touch do not collide; overlapping interiors do. A cloud point hits
//! a box when it lies strictly inside the box shrunk by `margin` on every side, so surfaces the
//! box rests on or touches (and sensor noise up to `margin`) do not count; a negative margin
//! adds clearance instead. Only sensed surfaces are in a cloud: a box wholly inside an object's
//! hull touches none of its points.

use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::Path;

use nalgebra::{Point3, Vector3};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::partitioning::{Bvh, BvhBuildStrategy};
use parry3d_f64::query;
use parry3d_f64::shape::Cuboid;
use serde::Deserialize;

use super::ply::{self, PlyError};
use crate::fridge::{Home, Layout, Location, ObjectId};
use crate::rng::Rng;

/// Overlaps and overhangs smaller than this (metres) are touching.
const TOUCH: f64 = 1e-9;
/// How far each shelf floor may be from where the shelf below puts it (metres).
const STACK_TOLERANCE: f64 = 1e-6;
/// Half the side of the small box around each cloud point in the BVH (metres).
const POINT_PAD: f64 = 1e-6;
/// The shelves in the TOML file, bottom first (the order of `Fridge3D::shelves`).
const SHELF_KEYS: [&str; 3] = ["bottom", "middle", "top"];

/// How messages name the sample cloud built into the binary.
pub const SAMPLE_NAME: &str = "assets/sample_fridge.ply (built in)";

/// The seed of the shipped `assets/sample_fridge.ply`.
pub const SAMPLE_SEED: u64 = 1;
/// Sample points per square metre on the fridge's walls and shelves.
const FRIDGE_DENSITY: f64 = 1_000.0;
/// Sample points per square metre on an object's box (a round object gets π/6 of that, the
/// ratio of a sphere's area to its cube's).
const OBJECT_DENSITY: f64 = 10_000.0;

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum Fridge3DError {
    #[error("{file}: cannot read: {message}")]
    Read { file: String, message: String },
    #[error("{file}: {message}")]
    Toml { file: String, message: String },
    #[error("{file}: field {field}: {message}")]
    Field { file: String, field: String, message: String },
    #[error("{file} line {line}: {message}")]
    DepthLine { file: String, line: usize, message: String },
    #[error("{file} has no depth for object '{object}'")]
    NoDepth { file: String, object: String },
    #[error("the catalog has no object '{0}'")]
    UnknownObject(String),
}

/// One shelf: the height of its floor and the free height above it, up to the underside of the
/// shelf above (or the ceiling).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShelfLevel {
    pub floor: f64,
    pub clearance: f64,
}

/// The real fridge's inside, in metres: either a 3D model file's shelves, onto which a
/// layout's places map by floor (the paper's fridge and `assets/fridge3d.toml`), or a layout's
/// own geometry, each place its own box.
#[derive(Clone, Debug, PartialEq)]
pub struct Fridge3D {
    pub width: f64,
    pub depth: f64,
    pub shelf_thickness: f64,
    /// The shelf levels, bottom first: a model file's three, or a layout's distinct floors
    /// (each as high as its tallest place).
    pub shelves: Vec<ShelfLevel>,
    /// For a layout's own geometry, each place's box (by `Location::index`), scaled to metres;
    /// `None` for a model file's fridge, whose places are stretches of its shelves.
    own: Option<Vec<Aabb3>>,
    /// Metres per layout unit: a model's inner width (the paper's fridge is 1 unit wide), or the
    /// layout's own `metres_per_unit`.
    unit: f64,
}

/// The bundled 3D model a layout may name (its `model` key).
pub const BUILTIN_MODEL: &str = "fridge3d";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FridgeFile {
    width: f64,
    depth: f64,
    shelf_thickness: f64,
    shelves: ShelvesFile,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShelvesFile {
    bottom: ShelfLevel,
    middle: ShelfLevel,
    top: ShelfLevel,
}

/// An axis-aligned box in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb3 {
    pub min: Point3<f64>,
    pub max: Point3<f64>,
}

/// An object's size in metres: x its width, y its height, z its depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectBox {
    pub size: Vector3<f64>,
}

/// The real depth of every catalog object, from `assets/depths.tsv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Depths {
    file: String,
    by_name: HashMap<String, f64>,
}

/// A sensed point cloud with a BVH over its points, built once.
#[derive(Clone, Debug)]
pub struct PointCloud {
    points: Vec<Point3<f64>>,
    bvh: Bvh,
}

/// The shape of a sample object's surface inside its box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Surface {
    Box,
    Ellipsoid,
}

/// An object standing in the sample scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Standing {
    pub object: ObjectId,
    pub location: Location,
    pub foot: Point3<f64>,
    pub size: ObjectBox,
    pub surface: Surface,
}

/// The sample scene in the paper's fridge: object, place (by index: its middle shelf's left
/// half and its bottom shelf's right half), foot's x and z from the place's front-left corner
/// (metres), surface.
const SAMPLE_SCENE: [(&str, Location, f64, f64, Surface); 3] = [
    ("whole milk", Location(2), 0.10, 0.20, Surface::Box),
    ("apple", Location(5), 0.08, 0.10, Surface::Ellipsoid),
    ("apple", Location(5), 0.16, 0.30, Surface::Ellipsoid),
];

impl Fridge3D {
    /// The fridge of the shipped `assets/fridge3d.toml`.
    pub fn builtin() -> Result<Fridge3D, Fridge3DError> {
        Fridge3D::parse(include_str!("../../assets/fridge3d.toml"), "assets/fridge3d.toml")
    }

    pub fn load(path: &Path) -> Result<Fridge3D, Fridge3DError> {
        Fridge3D::parse(&read_text(path)?, &path.display().to_string())
    }

    /// Reads and checks a fridge TOML; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Fridge3D, Fridge3DError> {
        let raw: FridgeFile = toml::from_str(text).map_err(|e| Fridge3DError::Toml {
            file: file.into(),
            message: crate::toml_error::explain(text, &e).to_string(),
        })?;
        let fridge = Fridge3D {
            width: raw.width,
            depth: raw.depth,
            shelf_thickness: raw.shelf_thickness,
            shelves: vec![raw.shelves.bottom, raw.shelves.middle, raw.shelves.top],
            own: None,
            unit: raw.width,
        };
        fridge.check(file)?;
        Ok(fridge)
    }

    /// The 3D fridge a layout stands for: the bundled model it names, or else its own geometry
    /// in metres (every place a box from its floor to its clear height, its depth from the door).
    pub fn for_layout(layout: &Layout) -> Result<Fridge3D, Fridge3DError> {
        match layout.model.as_deref() {
            Some(BUILTIN_MODEL) => Fridge3D::builtin(),
            Some(other) => Err(Fridge3DError::Field {
                file: format!("the {} layout", layout.name),
                field: "model".into(),
                message: format!("no bundled 3D model '{other}' (the bundled one is '{BUILTIN_MODEL}')"),
            }),
            None => Ok(Fridge3D::of_layout(layout)),
        }
    }

    /// A layout's own geometry as a 3D fridge (see [`Fridge3D::for_layout`]).
    pub fn of_layout(layout: &Layout) -> Fridge3D {
        let m = layout.metres_per_unit;
        let (left, _, right, _) = layout.extent();
        let (_, bottom, _, _) = layout.extent();
        let mut shelves: Vec<ShelfLevel> = Vec::new();
        let mut by_floor: Vec<&crate::fridge::Place> = layout.places().map(|l| layout.place(l)).collect();
        by_floor.sort_by(|a, b| a.floor.total_cmp(&b.floor));
        for p in by_floor {
            let floor = (p.floor - bottom) * m;
            match shelves.last_mut() {
                Some(level) if (level.floor - floor).abs() < 1e-9 => {
                    level.clearance = level.clearance.max(p.height * m)
                }
                _ => shelves.push(ShelfLevel { floor, clearance: p.height * m }),
            }
        }
        let depth = layout.places().map(|l| layout.place(l).depth * m).fold(0.0, f64::max);
        let boxes = layout
            .places()
            .map(|l| {
                let place = layout.place(l);
                Aabb3 {
                    min: Point3::new((place.left - left) * m, (place.floor - bottom) * m, 0.0),
                    max: Point3::new((place.right - left) * m, (place.top() - bottom) * m, place.depth * m),
                }
            })
            .collect();
        Fridge3D { width: (right - left) * m, depth, shelf_thickness: 0.0, shelves, own: Some(boxes), unit: m }
    }

    /// Sizes are positive and the shelves stack: each floor is the one below plus its
    /// clearance plus the shelf thickness.
    fn check(&self, file: &str) -> Result<(), Fridge3DError> {
        let fail = |field: String, message: String| Fridge3DError::Field { file: file.into(), field, message };
        let positive = |field: String, v: f64| {
            if v > 0.0 && v.is_finite() { Ok(()) } else { Err(fail(field, format!("{v} is not a positive length"))) }
        };
        positive("width".into(), self.width)?;
        positive("depth".into(), self.depth)?;
        positive("shelf_thickness".into(), self.shelf_thickness)?;
        for (key, level) in SHELF_KEYS.iter().zip(&self.shelves) {
            positive(format!("shelves.{key}.clearance"), level.clearance)?;
            if !level.floor.is_finite() {
                return Err(fail(format!("shelves.{key}.floor"), format!("{} is not a height", level.floor)));
            }
        }
        for i in 1..self.shelves.len() {
            let below = self.shelves[i - 1];
            let want = below.floor + below.clearance + self.shelf_thickness;
            let floor = self.shelves[i].floor;
            if (floor - want).abs() > STACK_TOLERANCE {
                let message = format!(
                    "{floor} does not stack: the {} shelf's floor + clearance + shelf_thickness is {want}",
                    SHELF_KEYS[i - 1]
                );
                return Err(fail(format!("shelves.{}.floor", SHELF_KEYS[i]), message));
            }
        }
        Ok(())
    }

    /// Height of the inner ceiling.
    pub fn ceiling(&self) -> f64 {
        self.shelves.iter().map(|s| s.floor + s.clearance).fold(0.0, f64::max)
    }

    /// Metres per layout unit (for a model file, its inner width: the paper's fridge is 1 unit
    /// wide).
    pub fn metres_per_unit(&self) -> f64 {
        self.unit
    }

    /// The whole inside, from the bottom shelf's floor to the ceiling.
    pub fn interior(&self) -> Aabb3 {
        let floor = self.shelves.first().map_or(0.0, |s| s.floor);
        Aabb3 { min: Point3::new(0.0, floor, 0.0), max: Point3::new(self.width, self.ceiling(), self.depth) }
    }

    /// A place's room: its stretch of the width (the layout's extent scaled to this fridge's
    /// width), the full depth, from the floor of the shelf level it stands on (the layout's
    /// floors counted from the bottom) to the underside of the shelf above.
    /// A fridge of a layout's own geometry boxes each place as the layout does, in metres.
    pub fn region(&self, layout: &Layout, location: Location) -> Aabb3 {
        let place = layout.place(location);
        if let Some(region) = self.own.as_ref().and_then(|boxes| boxes.get(location.index())) {
            return *region;
        }
        let mut floors: Vec<f64> = layout.places().map(|l| layout.place(l).floor).collect();
        floors.sort_by(f64::total_cmp);
        floors.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let rank = floors.iter().position(|f| (f - place.floor).abs() < 1e-9).unwrap_or(0);
        let level = self.shelves[rank.min(self.shelves.len().saturating_sub(1))];
        let (extent_left, _, extent_right, _) = layout.extent();
        let scale = self.width / (extent_right - extent_left);
        let (left, right) = ((place.left - extent_left) * scale, (place.right - extent_left) * scale);
        Aabb3 {
            min: Point3::new(left, level.floor, 0.0),
            max: Point3::new(right, level.floor + level.clearance, self.depth),
        }
    }

    /// The real size of a catalog object: width and height scaled, depth from `depths`. In a
    /// fridge of a layout's own geometry an object `depths` does not list is taken to be as deep
    /// as it is wide (see [`Fridge3D::assumes_depth`]); for a model file's fridge it is an error.
    pub fn object_box(&self, home: &Home, depths: &Depths, id: ObjectId) -> Result<ObjectBox, Fridge3DError> {
        let info = home.get(id);
        let scale = self.metres_per_unit();
        let depth = match depths.get(&info.name) {
            Ok(depth) => depth,
            Err(_) if self.own.is_some() => info.width * scale,
            Err(e) => return Err(e),
        };
        Ok(ObjectBox { size: Vector3::new(info.width * scale, info.height * scale, depth) })
    }

    /// Whether it is a layout's own geometry (not a model file's shelves).
    pub fn is_own_geometry(&self) -> bool {
        self.own.is_some()
    }

    /// Whether [`Fridge3D::object_box`] takes the object's depth to be its width, `depths`
    /// having none for it.
    pub fn assumes_depth(&self, home: &Home, depths: &Depths, id: ObjectId) -> bool {
        self.own.is_some() && depths.get(&home.get(id).name).is_err()
    }

    /// Up to `nx` × `nz` feet evenly spread over the floor of a place's `region` such that the
    /// object stays wholly inside it (none when it does not fit; a single row where it fits
    /// exactly), whether or not they are free.
    pub fn grid(&self, region: Aabb3, object: &ObjectBox, nx: usize, nz: usize) -> Vec<Point3<f64>> {
        let room = region.size() - object.size;
        if nx == 0 || nz == 0 || room.iter().any(|r| *r < -TOUCH) {
            return Vec::new();
        }
        let xs = spread(region.min.x + object.size.x / 2.0, room.x, nx);
        let zs = spread(region.min.z + object.size.z / 2.0, room.z, nz);
        xs.iter().flat_map(|&x| zs.iter().map(move |&z| Point3::new(x, region.min.y, z))).collect()
    }

    /// The grid feet in a place's `region` (see [`Fridge3D::region`]) where the object's box touches no cloud point
    /// (see [`PointCloud::box_collides`] for `margin`); all of them keep it inside the half-shelf.
    pub fn free_placements(
        &self,
        cloud: &PointCloud,
        region: Aabb3,
        object: &ObjectBox,
        nx: usize,
        nz: usize,
        margin: f64,
    ) -> Vec<Point3<f64>> {
        let mut feet = self.grid(region, object, nx, nz);
        feet.retain(|&foot| !object.hits_cloud(foot, cloud, margin));
        feet
    }

    /// The walls (not the open front), ceiling, shelf floors and shelf undersides; for a
    /// layout's own geometry, each place's floor instead of the shelves.
    fn surfaces(&self) -> Vec<Face> {
        let inside = self.interior();
        let size = inside.size();
        let (across, up, back) = (Vector3::x() * size.x, Vector3::y() * size.y, Vector3::z() * size.z);
        let horizontal = |y: f64| Face { origin: Point3::new(0.0, y, 0.0), u: across, v: back };
        let mut faces = vec![
            Face { origin: inside.min, u: up, v: back },
            Face { origin: inside.min + across, u: up, v: back },
            Face { origin: inside.min + back, u: across, v: up },
            horizontal(inside.max.y),
        ];
        if let Some(boxes) = &self.own {
            for b in boxes {
                let size = b.size();
                faces.push(Face { origin: b.min, u: Vector3::x() * size.x, v: Vector3::z() * size.z });
            }
            return faces;
        }
        for (i, level) in self.shelves.iter().enumerate() {
            faces.push(horizontal(level.floor));
            if i > 0 {
                faces.push(horizontal(level.floor - self.shelf_thickness));
            }
        }
        faces
    }
}

/// `n` values from `start` to `start + span` evenly (the middle when `n` is 1, `start` alone
/// when the span is nil).
fn spread(start: f64, span: f64, n: usize) -> Vec<f64> {
    match n {
        _ if span <= TOUCH => vec![start],
        1 => vec![start + span / 2.0],
        _ => (0..n).map(|i| start + span * i as f64 / (n - 1) as f64).collect(),
    }
}

fn read_text(path: &Path) -> Result<String, Fridge3DError> {
    std::fs::read_to_string(path)
        .map_err(|e| Fridge3DError::Read { file: path.display().to_string(), message: e.to_string() })
}

impl Aabb3 {
    pub fn from_centre(centre: Point3<f64>, half_extents: Vector3<f64>) -> Aabb3 {
        Aabb3 { min: centre - half_extents, max: centre + half_extents }
    }

    pub fn size(&self) -> Vector3<f64> {
        self.max - self.min
    }

    pub fn centre(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// Whether `other` lies wholly inside this box (touching its sides is inside).
    pub fn contains(&self, other: &Aabb3) -> bool {
        (0..3).all(|i| other.min[i] >= self.min[i] - TOUCH && other.max[i] <= self.max[i] + TOUCH)
    }

    /// Whether the interiors of the two boxes overlap (parry3d's contact query).
    pub fn overlaps(&self, other: &Aabb3) -> bool {
        let (p1, s1) = self.cuboid();
        let (p2, s2) = other.cuboid();
        matches!(query::contact(&p1, &s1, &p2, &s2, 0.0), Ok(Some(c)) if c.dist < -TOUCH)
    }

    pub fn overlaps_any(&self, others: &[Aabb3]) -> bool {
        others.iter().any(|o| self.overlaps(o))
    }

    fn cuboid(&self) -> (Pose, Cuboid) {
        let c = self.centre();
        (Pose::translation(c.x, c.y, c.z), Cuboid::new(to_parry(&(self.size() / 2.0))))
    }

    fn faces(&self) -> [Face; 6] {
        let size = self.size();
        let (x, y, z) = (Vector3::x() * size.x, Vector3::y() * size.y, Vector3::z() * size.z);
        let lo = self.min;
        [
            Face { origin: lo, u: y, v: z },
            Face { origin: lo + x, u: y, v: z },
            Face { origin: lo, u: x, v: z },
            Face { origin: lo + y, u: x, v: z },
            Face { origin: lo, u: x, v: y },
            Face { origin: lo + z, u: x, v: y },
        ]
    }

    fn area(&self) -> f64 {
        self.faces().iter().map(Face::area).sum()
    }
}

impl ObjectBox {
    pub fn half_extents(&self) -> Vector3<f64> {
        self.size / 2.0
    }

    /// The box's centre when its foot (bottom-face centre) is at `foot`.
    pub fn centre_at(&self, foot: Point3<f64>) -> Point3<f64> {
        foot + Vector3::y() * (self.size.y / 2.0)
    }

    /// The box standing at `foot`.
    pub fn at(&self, foot: Point3<f64>) -> Aabb3 {
        Aabb3::from_centre(self.centre_at(foot), self.half_extents())
    }

    /// Whether the box at `foot` overlaps any of `others`.
    pub fn hits_boxes(&self, foot: Point3<f64>, others: &[Aabb3]) -> bool {
        self.at(foot).overlaps_any(others)
    }

    /// Whether the box at `foot` has a cloud point inside (see [`PointCloud::box_collides`]).
    pub fn hits_cloud(&self, foot: Point3<f64>, cloud: &PointCloud, margin: f64) -> bool {
        cloud.box_collides(self.centre_at(foot), self.half_extents(), margin)
    }
}

impl Depths {
    /// The depths of the shipped `assets/depths.tsv`.
    pub fn builtin() -> Result<Depths, Fridge3DError> {
        Depths::parse(include_str!("../../assets/depths.tsv"), "assets/depths.tsv")
    }

    pub fn load(path: &Path) -> Result<Depths, Fridge3DError> {
        Depths::parse(&read_text(path)?, &path.display().to_string())
    }

    /// Reads `name<TAB>depth_m` lines after that header; blank lines and `#` comments are skipped.
    pub fn parse(text: &str, file: &str) -> Result<Depths, Fridge3DError> {
        let mut by_name = HashMap::new();
        let mut seen_header = false;
        for (i, line) in text.lines().enumerate() {
            let line = line.trim_end_matches('\r');
            if line.trim().is_empty() || line.starts_with('#') {
                continue;
            }
            let fail = |message: String| Fridge3DError::DepthLine { file: file.into(), line: i + 1, message };
            if !seen_header {
                if line != "name\tdepth_m" {
                    return Err(fail(format!("expected the header 'name<TAB>depth_m', found '{line}'")));
                }
                seen_header = true;
                continue;
            }
            let (name, depth) = line.split_once('\t').ok_or_else(|| fail("expected 'name<TAB>depth_m'".into()))?;
            let depth = depth
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|d| *d > 0.0 && d.is_finite())
                .ok_or_else(|| fail(format!("depth '{depth}' is not a positive number")))?;
            if by_name.insert(name.trim().to_string(), depth).is_some() {
                return Err(fail(format!("object '{}' listed twice", name.trim())));
            }
        }
        Ok(Depths { file: file.into(), by_name })
    }

    /// The depth of the object named `object`, in metres.
    pub fn get(&self, object: &str) -> Result<f64, Fridge3DError> {
        self.by_name
            .get(object)
            .copied()
            .ok_or_else(|| Fridge3DError::NoDepth { file: self.file.clone(), object: object.into() })
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.by_name.keys().map(String::as_str)
    }

    pub fn len(&self) -> usize {
        self.by_name.len()
    }

    pub fn is_empty(&self) -> bool {
        self.by_name.is_empty()
    }
}

impl PointCloud {
    /// The cloud of `points` (points with a non-finite coordinate are dropped) and its BVH.
    pub fn from_points(points: Vec<Point3<f64>>) -> PointCloud {
        let points: Vec<Point3<f64>> = points.into_iter().filter(|p| p.iter().all(|v| v.is_finite())).collect();
        let pad = Vector::splat(POINT_PAD);
        let leaves: Vec<Aabb> = points.iter().map(|p| Aabb::from_half_extents(to_parry(&p.coords), pad)).collect();
        PointCloud { bvh: Bvh::from_leaves(BvhBuildStrategy::Binned, &leaves), points }
    }

    pub fn load_ply(path: impl AsRef<Path>) -> Result<PointCloud, PlyError> {
        Ok(PointCloud::from_points(ply::read(path.as_ref())?))
    }

    /// The sample cloud shipped as `assets/sample_fridge. py`, built into the binary so that
    /// `apricot scan` works from any folder.
    pub fn sample() -> Result<PointCloud, PlyError> {
        Ok(PointCloud::from_points(ply::parse(include_bytes!("../../assets/sample_fridge.ply"), SAMPLE_NAME)?))
    }

    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Whether some point lies strictly inside the box `centre` ± (`half_extents` − `margin`)
    /// (a negative margin grows the box). Candidates come from a BVH query, not a scan.
    pub fn box_collides(&self, centre: Point3<f64>, half_extents: Vector3<f64>, margin: f64) -> bool {
        let Some(inner) = shrunk(half_extents, margin) else { return false };
        let query = Aabb::new(to_parry(&(centre - inner).coords), to_parry(&(centre + inner).coords));
        self.bvh
            .intersect_aabb(&query)
            .any(|leaf| self.points.get(leaf as usize).is_some_and(|p| strictly_inside(p, &centre, &inner)))
    }
}

/// The half-extents less `margin`, or `None` when nothing can be inside them.
fn shrunk(half_extents: Vector3<f64>, margin: f64) -> Option<Vector3<f64>> {
    let inner = half_extents.add_scalar(-margin);
    inner.iter().all(|h| *h > 0.0).then_some(inner)
}

fn strictly_inside(p: &Point3<f64>, centre: &Point3<f64>, inner: &Vector3<f64>) -> bool {
    (0..3).all(|i| (p[i] - centre[i]).abs() < inner[i])
}

fn to_parry(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A rectangle `origin + a·u + b·v` for a, b in [0, 1].
#[derive(Clone, Copy, Debug)]
struct Face {
    origin: Point3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
}

impl Face {
    fn area(&self) -> f64 {
        self.u.cross(&self.v).norm()
    }

    /// Uniform random points on the face, `density` per square metre (at least one).
    fn sample(&self, rng: &mut Rng, density: f64, out: &mut Vec<Point3<f64>>) {
        for _ in 0..count(self.area() * density) {
            let a = rng.unit();
            let b = rng.unit();
            out.push(self.origin + self.u * a + self.v * b);
        }
    }
}

fn count(expected: f64) -> usize {
    expected.ceil().max(1.0) as usize
}

impl Standing {
    pub fn aabb(&self) -> Aabb3 {
        self.size.at(self.foot)
    }

    /// Random points on the object's surface (its box, or the ellipsoid inscribed in it).
    fn sample(&self, rng: &mut Rng, out: &mut Vec<Point3<f64>>) {
        let aabb = self.aabb();
        match self.surface {
            Surface::Box => aabb.faces().iter().for_each(|f| f.sample(rng, OBJECT_DENSITY, out)),
            Surface::Ellipsoid => {
                let (centre, half) = (aabb.centre(), self.size.half_extents());
                for _ in 0..count(aabb.area() * OBJECT_DENSITY * PI / 6.0) {
                    out.push(centre + unit_direction(rng).component_mul(&half));
                }
            }
        }
    }
}

/// A random unit vector (rejection sampling in the cube: only `sqrt`, so deterministic).
fn unit_direction(rng: &mut Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(rng.unit(), rng.unit(), rng.unit()) * 2.0 - Vector3::repeat(1.0);
        let r2 = v.norm_squared();
        if r2 > 1e-6 && r2 <= 1.0 {
            return v / r2.sqrt();
        }
    }
}

/// The objects of the sample scene: a milk carton on the middle shelf's left and two apples on
/// the bottom shelf's right.
pub fn sample_scene(fridge: &Fridge3D, home: &Home, depths: &Depths) -> Result<Vec<Standing>, Fridge3DError> {
    SAMPLE_SCENE
        .iter()
        .map(|&(name, location, x, z, surface)| {
            let object = home.id(name).ok_or_else(|| Fridge3DError::UnknownObject(name.into()))?;
            let size = fridge.object_box(home, depths, object)?;
            let foot = fridge.region(&home.layout, location).min + Vector3::new(x, 0.0, z);
            Ok(Standing { object, location, foot, size, surface })
        })
        .collect()
}

/// A synthetic sensed cloud of the empty fridge: random points on its walls, ceiling and
/// shelves (or places' floors); the same for the same seed.
pub fn empty_cloud(fridge: &Fridge3D, seed: u64) -> Vec<Point3<f64>> {
    surface_points(fridge, &mut Rng::new(seed))
}

fn surface_points(fridge: &Fridge3D, rng: &mut Rng) -> Vec<Point3<f64>> {
    let mut points = Vec::new();
    for face in fridge.surfaces() {
        face.sample(rng, FRIDGE_DENSITY, &mut points);
    }
    points
}

/// A synthetic sensed cloud of the sample scene: [`empty_cloud`]'s points, then points on the
/// surfaces of the scene's objects; the same for the same seed.
pub fn sample_cloud(
    fridge: &Fridge3D,
    home: &Home,
    depths: &Depths,
    seed: u64,
) -> Result<Vec<Point3<f64>>, Fridge3DError> {
    let mut rng = Rng::new(seed);
    let mut points = surface_points(fridge, &mut rng);
    for standing in sample_scene(fridge, home, depths)? {
        standing.sample(&mut rng, &mut points);
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;
    use std::path::PathBuf;

    /// Cloud points within 2 mm of a box's surface are touching, not colliding.
    const MARGIN: f64 = 0.002;

    #[test]
    fn the_paper_layout_names_the_model_file_and_other_layouts_are_their_own_geometry() {
        assert_eq!(Fridge3D::for_layout(&Home::paper().layout).unwrap(), Fridge3D::builtin().unwrap());
        for name in Home::bundled_names().filter(|&n| n != "paper") {
            let home = Home::bundled(name).unwrap();
            let fridge = Fridge3D::for_layout(&home.layout).unwrap();
            assert!(fridge.is_own_geometry(), "{name}");
            let interior = fridge.interior();
            let regions: Vec<Aabb3> = home.places().map(|l| fridge.region(&home.layout, l)).collect();
            for (a, ra) in regions.iter().enumerate() {
                assert!(interior.contains(ra), "{name}: place {a} sticks out of the inside");
                for rb in &regions[a + 1..] {
                    assert!(!ra.overlaps(rb), "{name}: places overlap");
                }
            }
            // The empty fridge's cloud lies on walls and floors: the smallest object stands free
            // wherever its box fits.
            let cloud = PointCloud::from_points(empty_cloud(&fridge, SAMPLE_SEED));
            assert!(!cloud.is_empty());
            let depths = Depths::builtin().unwrap();
            let smallest = home.ids().min_by(|&a, &b| home.get(a).width.total_cmp(&home.get(b).width)).unwrap();
            let object = fridge.object_box(home, &depths, smallest).unwrap();
            for (l, region) in home.places().zip(&regions) {
                let grid = fridge.grid(*region, &object, 3, 3).len();
                let free = fridge.free_placements(&cloud, *region, &object, 3, 3, MARGIN).len();
                assert_eq!(free, grid, "{name}: {}", home.place_name(l));
            }
        }
    }

    #[test]
    fn a_layout_naming_an_unknown_model_is_refused_naming_the_field() {
        let mut layout: Layout = (*Home::paper().layout).clone();
        layout.model = Some("garage fridge".into());
        let e = Fridge3D::for_layout(&layout).unwrap_err().to_string();
        assert!(e.contains("field model") && e.contains("garage fridge") && e.contains(BUILTIN_MODEL), "{e}");
    }

    #[test]
    fn an_object_without_a_depth_is_as_deep_as_it_is_wide_only_in_a_layouts_own_fridge() {
        let home = Home::bundled("top-freezer").unwrap();
        let depths = Depths::builtin().unwrap();
        let id = home.ids().find(|&o| depths.get(home.name(o)).is_err()).unwrap();
        let own = Fridge3D::for_layout(&home.layout).unwrap();
        assert!(own.assumes_depth(home, &depths, id));
        let size = own.object_box(home, &depths, id).unwrap().size;
        assert_eq!(size.z, size.x);
        let model = Fridge3D::builtin().unwrap();
        assert!(!model.assumes_depth(home, &depths, id));
        assert!(matches!(model.object_box(home, &depths, id), Err(Fridge3DError::NoDepth { .. })));
    }

    fn setup() -> (Fridge3D, &'static Home, Depths) {
        (Fridge3D::builtin().unwrap(), Home::paper(), Depths::builtin().unwrap())
    }

    fn asset(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets").join(name)
    }

    fn sample() -> PointCloud {
        PointCloud::load_ply(asset("sample_fridge.ply")).unwrap()
    }

    fn shipped_cloud_bytes() -> Vec<u8> {
        let (fridge, home, depths) = setup();
        let points = sample_cloud(&fridge, home, &depths, SAMPLE_SEED).unwrap();
        ply::encode(&points, ply::Format::BinaryLittleEndian)
    }

    /// The reference answer: every point tested in turn.
    fn linear_scan(cloud: &PointCloud, centre: Point3<f64>, half: Vector3<f64>, margin: f64) -> bool {
        shrunk(half, margin).is_some_and(|inner| cloud.points().iter().any(|p| strictly_inside(p, &centre, &inner)))
    }

    fn random_box(rng: &mut Rng, within: &Aabb3) -> (Point3<f64>, Vector3<f64>) {
        let size = within.size();
        let centre = within.min + Vector3::new(rng.unit() * size.x, rng.unit() * size.y, rng.unit() * size.z);
        let half = Vector3::new(rng.unit(), rng.unit(), rng.unit()) * 0.15;
        (centre, half)
    }

    fn toml_error(text: &str) -> String {
        Fridge3D::parse(text, "test.toml").unwrap_err().to_string()
    }

    const TOML: &str = "width = 0.6\ndepth = 0.5\nshelf_thickness = 0.01\n\
        [shelves.bottom]\nfloor = 0.0\nclearance = 0.28\n\
        [shelves.middle]\nfloor = 0.29\nclearance = 0.24\n\
        [shelves.top]\nfloor = 0.54\nclearance = 0.22\n";

    #[test]
    fn the_shipped_toml_loads() {
        let fridge = Fridge3D::builtin().unwrap();
        assert_eq!((fridge.width, fridge.depth, fridge.shelf_thickness), (0.6, 0.5, 0.01));
        assert_eq!(fridge.shelves[1], ShelfLevel { floor: 0.29, clearance: 0.24 });
        assert!((fridge.ceiling() - 0.76).abs() < 1e-12);
        assert_eq!(Fridge3D::load(&asset("fridge3d.toml")).unwrap(), fridge);
        assert_eq!(Fridge3D::parse(TOML, "test.toml").unwrap(), fridge);
    }

    #[test]
    fn toml_errors_name_the_file_and_the_field() {
        let missing = toml_error(&TOML.replace("depth = 0.5\n", ""));
        assert!(missing.starts_with("test.toml: ") && missing.contains("depth"), "{missing}");
        let wrong_type = toml_error(&TOML.replace("width = 0.6", "width = \"wide\""));
        assert!(wrong_type.starts_with("test.toml: ") && wrong_type.contains("width"), "{wrong_type}");
        let unknown = toml_error(&TOML.replace("depth = 0.5", "depth = 0.5\nheight = 1.0"));
        assert!(unknown.contains("height"), "{unknown}");
        let stacked = toml_error(&TOML.replace("floor = 0.54", "floor = 0.60"));
        assert!(stacked.starts_with("test.toml: field shelves.top.floor: 0.6 does not stack"), "{stacked}");
        let negative = toml_error(&TOML.replace("clearance = 0.22", "clearance = -0.22"));
        assert!(negative.starts_with("test.toml: field shelves.top.clearance"), "{negative}");
        let err = Fridge3D::load(Path::new("/nonexistent/fridge.toml")).unwrap_err().to_string();
        assert!(err.starts_with("/nonexistent/fridge.toml: cannot read"), "{err}");
    }

    #[test]
    fn every_object_has_a_depth_and_a_box_that_fits_some_shelf() {
        let (fridge, home, depths) = setup();
        assert_eq!(depths.len(), home.catalog.len(), "depths.tsv lists objects the catalog does not");
        assert!(depths.names().all(|name| home.id(name).is_some()));
        for id in home.ids() {
            let object = fridge.object_box(home, &depths, id).unwrap();
            assert!(object.size.iter().all(|s| *s > 0.0), "{}", home.name(id));
            let fits =
                PLACES.iter().any(|&l| !fridge.grid(fridge.region(&Home::paper().layout, l), &object, 1, 1).is_empty());
            assert!(fits, "{} fits nowhere", home.name(id));
        }
        let apple = fridge.object_box(home, &depths, home.id("apple").unwrap()).unwrap();
        assert!((apple.size - Vector3::new(0.06, 0.06, 0.08)).norm() < 1e-12);
    }

    #[test]
    fn missing_depths_and_bad_depth_lines_are_named() {
        let (fridge, home, _) = setup();
        let depths = Depths::parse("# only pears\nname\tdepth_m\npear\t0.07\n", "d.tsv").unwrap();
        let err = fridge.object_box(home, &depths, home.id("apple").unwrap()).unwrap_err();
        assert_eq!(err.to_string(), "d.tsv has no depth for object 'apple'");
        let bad = Depths::parse("name\tdepth_m\npear\tdeep\n", "d.tsv").unwrap_err().to_string();
        assert!(bad.starts_with("d.tsv line 2: depth 'deep'"), "{bad}");
        assert!(Depths::parse("name\tdepth\n", "d.tsv").unwrap_err().to_string().contains("header"));
        assert!(Depths::parse("name\tdepth_m\npear\t1\npear\t2\n", "d.tsv").unwrap_err().to_string().contains("twice"));
        let (loaded, builtin) = (Depths::load(&asset("depths.tsv")).unwrap(), Depths::builtin().unwrap());
        assert_eq!(loaded.by_name, builtin.by_name);
    }

    #[test]
    fn half_shelf_regions_do_not_overlap_and_lie_inside_the_fridge() {
        let fridge = Fridge3D::builtin().unwrap();
        let interior = fridge.interior();
        for (i, a) in PLACES.iter().enumerate() {
            let region = fridge.region(&Home::paper().layout, *a);
            assert!(interior.contains(&region), "{a:?}");
            assert!((region.size().x - 0.3).abs() < 1e-12 && (region.size().z - 0.5).abs() < 1e-12);
            for b in &PLACES[i + 1..] {
                assert!(!region.overlaps(&fridge.region(&Home::paper().layout, *b)), "{a:?} and {b:?} overlap");
            }
        }
        let bottom = fridge.region(&Home::paper().layout, BOTTOM_LEFT);
        let middle = fridge.region(&Home::paper().layout, MIDDLE_LEFT);
        assert!((middle.min.y - bottom.max.y - fridge.shelf_thickness).abs() < 1e-9);
    }

    #[test]
    fn boxes_that_touch_do_not_collide_and_overlapping_ones_do() {
        let object = ObjectBox { size: Vector3::new(0.1, 0.2, 0.1) };
        let other = object.at(Point3::new(0.2, 0.0, 0.2));
        assert!(!object.hits_boxes(Point3::new(0.1, 0.0, 0.2), &[other]));
        assert!(object.hits_boxes(Point3::new(0.15, 0.0, 0.25), &[other]));
        assert!(!object.hits_boxes(Point3::new(0.2, 0.2, 0.2), &[other]));
        assert!(!object.hits_boxes(Point3::new(0.2, 0.0, 0.2), &[]));
    }

    #[test]
    fn the_grid_spreads_feet_over_the_floor_and_keeps_the_object_inside() {
        let fridge = Fridge3D::builtin().unwrap();
        let region = fridge.region(&Home::paper().layout, MIDDLE_RIGHT);
        let object = ObjectBox { size: Vector3::new(0.1, 0.2, 0.1) };
        let grid = fridge.grid(fridge.region(&Home::paper().layout, MIDDLE_RIGHT), &object, 5, 4);
        assert_eq!(grid.len(), 20);
        assert!(grid.iter().all(|&f| region.contains(&object.at(f)) && f.y == region.min.y));
        assert!((grid[0] - Point3::new(0.35, 0.29, 0.05)).norm() < 1e-12);
        assert!((grid[19] - Point3::new(0.55, 0.29, 0.45)).norm() < 1e-12);
        let exact = ObjectBox { size: Vector3::new(0.3, 0.1, 0.1) };
        assert_eq!(fridge.grid(fridge.region(&Home::paper().layout, MIDDLE_RIGHT), &exact, 5, 4).len(), 4);
        let tall = ObjectBox { size: Vector3::new(0.1, 0.25, 0.1) };
        assert!(fridge.grid(fridge.region(&Home::paper().layout, MIDDLE_RIGHT), &tall, 5, 4).is_empty());
        assert!(fridge.grid(fridge.region(&Home::paper().layout, MIDDLE_RIGHT), &object, 0, 4).is_empty());
    }

    #[test]
    fn the_shipped_sample_cloud_matches_the_generator() {
        let shipped = std::fs::read(asset("sample_fridge.ply")).unwrap();
        let stale = "assets/sample_fridge.ply is stale: run the ignored test regenerate_sample_cloud";
        assert!(shipped == shipped_cloud_bytes(), "{stale}");
        let points = sample().len();
        assert!((2_000..10_000).contains(&points), "{points} points");
    }

    #[test]
    #[ignore = "writes assets/sample_fridge.ply"]
    fn regenerate_sample_cloud() {
        std::fs::write(asset("sample_fridge.ply"), shipped_cloud_bytes()).unwrap();
    }

    #[test]
    fn the_bvh_query_agrees_with_a_linear_scan() {
        let cloud = sample();
        let fridge = Fridge3D::builtin().unwrap();
        let mut rng = Rng::new(42);
        let random = PointCloud::from_points((0..500).map(|_| random_box(&mut rng, &fridge.interior()).0).collect());
        let (mut hits, mut misses) = (0, 0);
        for cloud in [&cloud, &random] {
            for _ in 0..3_000 {
                let (centre, half) = random_box(&mut rng, &fridge.interior());
                let margin = rng.unit() * 0.02 - 0.005;
                let want = linear_scan(cloud, centre, half, margin);
                assert_eq!(cloud.box_collides(centre, half, margin), want, "{centre} ± {half} (margin {margin})");
                if want { hits += 1 } else { misses += 1 }
            }
        }
        assert!(hits > 500 && misses > 500, "{hits} hits, {misses} misses");
        assert!(!PointCloud::from_points(Vec::new()).box_collides(Point3::origin(), Vector3::repeat(1.0), 0.0));
    }

    #[test]
    fn a_box_where_the_sample_cloud_has_an_object_collides_and_in_empty_space_does_not() {
        let (fridge, home, depths) = setup();
        let cloud = sample();
        let scene = sample_scene(&fridge, home, &depths).unwrap();
        for (i, s) in scene.iter().enumerate() {
            assert!(fridge.region(&Home::paper().layout, s.location).contains(&s.aabb()));
            let others: Vec<Aabb3> = scene.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, o)| o.aabb()).collect();
            assert!(!s.size.hits_boxes(s.foot, &others));
            let shifted = s.foot + Vector3::x() * (s.size.size.x / 3.0);
            assert!(s.size.hits_cloud(shifted, &cloud, MARGIN), "{}", home.name(s.object));
        }
        let milk = scene[0];
        for empty in [TOP_LEFT, TOP_RIGHT, MIDDLE_RIGHT] {
            let region = fridge.region(&Home::paper().layout, empty);
            let foot = Point3::new(region.centre().x, region.min.y, region.centre().z);
            assert!(!milk.size.hits_cloud(foot, &cloud, MARGIN), "{empty:?}");
        }
        let touching_the_floor_and_wall = Point3::new(milk.size.size.x / 2.0, milk.foot.y, 0.4);
        assert!(!milk.size.hits_cloud(touching_the_floor_and_wall, &cloud, MARGIN));
        assert!(milk.size.hits_cloud(touching_the_floor_and_wall, &cloud, -MARGIN));
    }

    #[test]
    fn free_placements_are_collision_free_and_inside_the_region() {
        let (fridge, home, depths) = setup();
        let cloud = sample();
        for (name, location) in [("apple", BOTTOM_RIGHT), ("yogurt", MIDDLE_LEFT)] {
            let object = fridge.object_box(home, &depths, home.id(name).unwrap()).unwrap();
            let region = fridge.region(&Home::paper().layout, location);
            let grid = fridge.grid(fridge.region(&Home::paper().layout, location), &object, 8, 8);
            let free =
                fridge.free_placements(&cloud, fridge.region(&Home::paper().layout, location), &object, 8, 8, MARGIN);
            assert!(!free.is_empty() && free.len() < grid.len(), "{name}: {} of {}", free.len(), grid.len());
            for foot in &grid {
                let clear = !linear_scan(&cloud, object.centre_at(*foot), object.half_extents(), MARGIN);
                assert_eq!(free.contains(foot), clear, "{name} at {foot}");
                assert!(!free.contains(foot) || region.contains(&object.at(*foot)));
            }
        }
    }

    #[test]
    #[ignore = "timing; run with --ignored --nocapture"]
    fn box_check_timing() {
        let (fridge, home, depths) = setup();
        let cloud = sample();
        let mut rng = Rng::new(3);
        let ids: Vec<ObjectId> = home.ids().collect();
        let placements: Vec<(Point3<f64>, Vector3<f64>)> = (0..100_000)
            .map(|_| {
                let object = fridge.object_box(home, &depths, *rng.pick(&ids)).unwrap();
                let region = fridge.region(&Home::paper().layout, *rng.pick(&PLACES));
                let foot = region.min + Vector3::new(rng.unit() * region.size().x, 0.0, rng.unit() * region.size().z);
                (object.centre_at(foot), object.half_extents())
            })
            .collect();
        let time = |check: &dyn Fn(Point3<f64>, Vector3<f64>) -> bool, want: bool| {
            let boxes: Vec<_> =
                placements.iter().filter(|(c, h)| linear_scan(&cloud, *c, *h, MARGIN) == want).collect();
            let start = std::time::Instant::now();
            let agree = boxes.iter().filter(|(c, h)| std::hint::black_box(check(*c, *h)) == want).count();
            assert_eq!(agree, boxes.len());
            (start.elapsed().as_nanos() as f64 / boxes.len() as f64, boxes.len())
        };
        let bvh = |c, h| cloud.box_collides(std::hint::black_box(c), h, MARGIN);
        let scan = |c, h| linear_scan(&cloud, std::hint::black_box(c), h, MARGIN);
        let ((bvh_hit, hits), (bvh_miss, misses)) = (time(&bvh, true), time(&bvh, false));
        let ((scan_hit, _), (scan_miss, _)) = (time(&scan, true), time(&scan, false));
        let start = std::time::Instant::now();
        let rebuilt = PointCloud::from_points(cloud.points().to_vec());
        let build = start.elapsed();
        println!(
            "{} points, object boxes at random feet: BVH {bvh_hit:.0} ns per colliding box ({hits}), \
             {bvh_miss:.0} ns per free box ({misses}); linear scan {scan_hit:.0} / {scan_miss:.0} ns; \
             BVH build {build:?}",
            rebuilt.len()
        );
    }
}
