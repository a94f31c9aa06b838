//! Rectangles standing on shelf floors and when two of them collide: the pure geometry shared by
//! the dataset loader (which rejects overlapping objects) and the world model (which plans around
//! them). A collision is a parry3d contact query, each rectangle a box of unit depth, so touching
//! is fine and overlapping interiors are not. Knows nothing of the fridge's layout or its objects.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::Cuboid;

/// Overlaps smaller than this are touching (the data's positions are written to 3 decimals).
pub const TOUCH: f64 = 1e-9;

/// An object's rectangle: `x` its left edge and `y` the floor it stands on, as in the dataset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

impl Rect {
    fn cuboid(&self) -> (Pose, Cuboid) {
        let centre = Pose::translation(self.x + self.w / 2.0, self.y + self.h / 2.0, 0.0);
        (centre, Cuboid::new(Vector::new(self.w / 2.0, self.h / 2.0, 0.5)))
    }

    /// Whether the interiors of the two rectangles overlap (parry3d's contact query).
    pub fn overlaps(&self, other: &Rect) -> bool {
        let (p1, s1) = self.cuboid();
        let (p2, s2) = other.cuboid();
        matches!(query::contact(&p1, &s1, &p2, &s2, 0.0), Ok(Some(c)) if c.dist < -TOUCH)
    }

    /// Whether two standing objects collide: on the same floor, with overlapping interiors.
    /// (Objects on different floors meet only through a shelf, which is the fridge's business.)
    pub fn collides(&self, other: &Rect) -> bool {
        (self.y - other.y).abs() < TOUCH && self.overlaps(other)
    }
}

/// Removes floating-point noise from sums of positions and widths written to 3 decimals
/// (0.35000000000000003 → 0.35), so that a written dataset reads back bit for bit and prints as
/// it was meant; any other value is left as it is.
pub fn tidy(x: f64) -> f64 {
    let r = (x * 1000.0).round() / 1000.0;
    if (r - x).abs() < TOUCH { r } else { x }
}

/// Every pair `(i, j)` with `i < j` of `rects` that collide, in order.
pub fn collisions(rects: &[Rect]) -> impl Iterator<Item = (usize, usize)> + '_ {
    rects.iter().enumerate().flat_map(move |(i, a)| {
        rects.iter().enumerate().skip(i + 1).filter(move |(_, b)| a.collides(b)).map(move |(j, _)| (i, j))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x: f64, w: f64) -> Rect {
        Rect { x, y: 0.33, w, h: 0.1 }
    }

    #[test]
    fn touching_is_fine_and_overlapping_is_not() {
        assert!(!rect(0.1, 0.1).overlaps(&rect(0.2, 0.1)));
        assert!(rect(0.1, 0.1).overlaps(&rect(0.19, 0.1)));
        assert!(rect(0.1, 0.3).overlaps(&rect(0.15, 0.05)));
    }

    #[test]
    fn only_objects_on_the_same_floor_collide_and_every_pair_is_found() {
        let low = Rect { y: 0.0, h: 0.5, ..rect(0.1, 0.1) };
        assert!(low.overlaps(&rect(0.1, 0.1)) && !low.collides(&rect(0.1, 0.1)));
        let rects = [rect(0.0, 0.2), rect(0.1, 0.2), rect(0.2, 0.1), rect(0.5, 0.1), rect(0.55, 0.1)];
        assert_eq!(collisions(&rects).collect::<Vec<_>>(), [(0, 1), (1, 2), (3, 4)]);
    }
}
