//! The fridge's named places: the six half-shelves (specific locations), the five general
//! locations built from them, and sets of half-shelves. Knows nothing about objects.

use std::fmt;

/// One half-shelf. The order is the canonical order used everywhere (top to bottom, left first).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Location {
    TopLeft,
    TopRight,
    MiddleLeft,
    MiddleRight,
    BottomLeft,
    BottomRight,
}

/// A shelf level; its floor height is where objects standing on it have their `y`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Shelf {
    Top,
    Middle,
    Bottom,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Side {
    Left,
    Right,
}

/// A set of specific locations named by the preference language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum GeneralLocation {
    TopShelf,
    MiddleShelf,
    BottomShelf,
    LeftSide,
    RightSide,
}

/// Where a plan or a rule may put an object: one half-shelf or a general location.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Region {
    Specific(Location),
    General(GeneralLocation),
}

/// A set of half-shelves as a bit mask (bit i = `Location::ALL[i]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct LocationSet(u8);

impl Location {
    pub const ALL: [Location; 6] = [
        Location::TopLeft,
        Location::TopRight,
        Location::MiddleLeft,
        Location::MiddleRight,
        Location::BottomLeft,
        Location::BottomRight,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn shelf(self) -> Shelf {
        match self {
            Location::TopLeft | Location::TopRight => Shelf::Top,
            Location::MiddleLeft | Location::MiddleRight => Shelf::Middle,
            Location::BottomLeft | Location::BottomRight => Shelf::Bottom,
        }
    }

    pub fn side(self) -> Side {
        match self {
            Location::TopLeft | Location::MiddleLeft | Location::BottomLeft => Side::Left,
            _ => Side::Right,
        }
    }

    pub fn at(shelf: Shelf, side: Side) -> Location {
        Location::ALL.into_iter().find(|l| l.shelf() == shelf && l.side() == side).expect("every shelf has both sides")
    }

    /// The name the dataset and the preference language use, e.g. `left side of top shelf`.
    pub fn name(self) -> &'static str {
        match self {
            Location::TopLeft => "left side of top shelf",
            Location::TopRight => "right side of top shelf",
            Location::MiddleLeft => "left side of middle shelf",
            Location::MiddleRight => "right side of middle shelf",
            Location::BottomLeft => "left side of bottom shelf",
            Location::BottomRight => "right side of bottom shelf",
        }
    }

    /// Reads a specific location name, accepting `the` before the shelf
    /// (`right side of the middle shelf`) and surrounding whitespace or case.
    pub fn parse(text: &str) -> Option<Location> {
        let t = normalize(text);
        Location::ALL.into_iter().find(|l| normalize(l.name()) == t)
    }
}

/// The benchmark fridge's geometry (spec §1), defined once: 1 × 1 units, shelf floors at these
/// heights (bottom, middle, top), each shelf split into halves at `SPLIT`.
pub const WIDTH: f64 = 1.0;
pub const CEILING: f64 = 1.0;
pub const FLOORS: [f64; 3] = [0.0, 0.33, 0.66];
pub const SPLIT: f64 = 0.5;

impl Location {
    /// The x-range of this half-shelf in the benchmark fridge.
    pub fn x_range(self) -> (f64, f64) {
        match self.side() {
            Side::Left => (0.0, SPLIT),
            Side::Right => (SPLIT, WIDTH),
        }
    }
}

impl Shelf {
    pub const ALL: [Shelf; 3] = [Shelf::Top, Shelf::Middle, Shelf::Bottom];

    /// Height of the shelf floor in the benchmark's 1 × 1 fridge.
    pub fn floor(self) -> f64 {
        match self {
            Shelf::Top => FLOORS[2],
            Shelf::Middle => FLOORS[1],
            Shelf::Bottom => FLOORS[0],
        }
    }

    /// Height of the limit above this shelf (the next floor, or the fridge's ceiling).
    pub fn ceiling(self) -> f64 {
        match self {
            Shelf::Top => CEILING,
            Shelf::Middle => FLOORS[2],
            Shelf::Bottom => FLOORS[1],
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Shelf::Top => "top shelf",
            Shelf::Middle => "middle shelf",
            Shelf::Bottom => "bottom shelf",
        }
    }
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left side",
            Side::Right => "right side",
        }
    }
}

impl GeneralLocation {
    pub const ALL: [GeneralLocation; 5] = [
        GeneralLocation::TopShelf,
        GeneralLocation::MiddleShelf,
        GeneralLocation::BottomShelf,
        GeneralLocation::LeftSide,
        GeneralLocation::RightSide,
    ];

    pub fn name(self) -> &'static str {
        match self {
            GeneralLocation::TopShelf => "top shelf",
            GeneralLocation::MiddleShelf => "middle shelf",
            GeneralLocation::BottomShelf => "bottom shelf",
            GeneralLocation::LeftSide => "left side of fridge",
            GeneralLocation::RightSide => "right side of fridge",
        }
    }

    pub fn members(self) -> LocationSet {
        let keep = |l: Location| match self {
            GeneralLocation::TopShelf => l.shelf() == Shelf::Top,
            GeneralLocation::MiddleShelf => l.shelf() == Shelf::Middle,
            GeneralLocation::BottomShelf => l.shelf() == Shelf::Bottom,
            GeneralLocation::LeftSide => l.side() == Side::Left,
            GeneralLocation::RightSide => l.side() == Side::Right,
        };
        Location::ALL.into_iter().filter(|&l| keep(l)).collect()
    }

    /// Accepts `left side of fridge`, `left side of the fridge`, `the top shelf`, ….
    pub fn parse(text: &str) -> Option<GeneralLocation> {
        let t = normalize(text);
        GeneralLocation::ALL.into_iter().find(|g| normalize(g.name()) == t)
    }
}

impl Region {
    pub fn name(self) -> &'static str {
        match self {
            Region::Specific(l) => l.name(),
            Region::General(g) => g.name(),
        }
    }

    pub fn members(self) -> LocationSet {
        match self {
            Region::Specific(l) => LocationSet::single(l),
            Region::General(g) => g.members(),
        }
    }

    /// Every region: the six specific locations, then the five general ones.
    pub fn all() -> impl Iterator<Item = Region> {
        Location::ALL.into_iter().map(Region::Specific).chain(GeneralLocation::ALL.into_iter().map(Region::General))
    }

    pub fn parse(text: &str) -> Option<Region> {
        Location::parse(text).map(Region::Specific).or_else(|| GeneralLocation::parse(text).map(Region::General))
    }
}

impl LocationSet {
    pub const EMPTY: LocationSet = LocationSet(0);
    pub const ALL: LocationSet = LocationSet(0b11_1111);

    pub fn single(l: Location) -> LocationSet {
        LocationSet(1 << l.index())
    }
    pub fn contains(self, l: Location) -> bool {
        self.0 & (1 << l.index()) != 0
    }
    pub fn insert(&mut self, l: Location) {
        self.0 |= 1 << l.index();
    }
    pub fn is_subset(self, other: LocationSet) -> bool {
        self.0 & !other.0 == 0
    }
    pub fn union(self, other: LocationSet) -> LocationSet {
        LocationSet(self.0 | other.0)
    }
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    pub fn iter(self) -> impl Iterator<Item = Location> {
        Location::ALL.into_iter().filter(move |&l| self.contains(l))
    }
}

impl FromIterator<Location> for LocationSet {
    fn from_iter<I: IntoIterator<Item = Location>>(iter: I) -> Self {
        let mut set = LocationSet::EMPTY;
        for l in iter {
            set.insert(l);
        }
        set
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Lower-cases, collapses whitespace and drops every standalone `the`, so that
/// `Right side of the Middle shelf` and `right side of middle shelf` compare equal.
pub fn normalize(text: &str) -> String {
    text.split_whitespace().map(|w| w.to_lowercase()).filter(|w| w != "the").collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_with_and_without_the() {
        for l in Location::ALL {
            assert_eq!(Location::parse(l.name()), Some(l));
        }
        assert_eq!(Location::parse("right side of the middle shelf"), Some(Location::MiddleRight));
        assert_eq!(Region::parse("the left side of the fridge"), Some(Region::General(GeneralLocation::LeftSide)));
        assert_eq!(Region::parse("left side of the shelf"), None);
    }

    #[test]
    fn general_locations_hold_the_right_half_shelves() {
        assert_eq!(GeneralLocation::TopShelf.members().len(), 2);
        assert_eq!(GeneralLocation::LeftSide.members().len(), 3);
        assert!(GeneralLocation::RightSide.members().contains(Location::BottomRight));
        assert!(!GeneralLocation::RightSide.members().contains(Location::BottomLeft));
        assert!(LocationSet::single(Location::TopLeft).is_subset(GeneralLocation::TopShelf.members()));
    }
}
