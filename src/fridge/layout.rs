//! A fridge's layout as data: its places (what the rule language calls specific locations:
//! shelf sections, drawers, door bins), each with the name a person says and its geometry, and
//! its general locations (named groups of places). Read from a TOML file
//! (`docs/fridge-format.md`); the paper's fridge is the bundled `assets/fridges/paper.toml`.
//! Knows nothing about objects.

use std::fmt;

use serde::Deserialize;

/// Most places a layout may have: a [`LocationSet`] is a 64-bit mask.
pub const MAX_PLACES: usize = 64;

/// Positions closer than this are the same (layout units).
const TOUCH: f64 = 1e-9;

/// One place of a layout, by its index in the layout's list (the canonical order used
/// everywhere: the order the file lists them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Location(pub u8);

/// One of a layout's general locations, by its index in the layout's list of groups.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct GeneralLocation(pub u8);

/// Where a plan or a rule may put an object: one place or a general location.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Region {
    Specific(Location),
    General(GeneralLocation),
}

/// A set of places as a bit mask (bit i = the layout's place i).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct LocationSet(u64);

/// What kind of place it is: how views draw it and how a person names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlaceKind {
    Shelf,
    Drawer,
    DoorBin,
}

/// A place's name and geometry, in the layout's frame: x from `left` to `right`, objects stand
/// on `floor` and must fit under `floor + height`, `depth` front to back.
#[derive(Clone, Debug, PartialEq)]
pub struct Place {
    pub name: String,
    /// A few letters for tight views (the shelf map, the plan list).
    pub short: String,
    pub kind: PlaceKind,
    pub left: f64,
    pub right: f64,
    pub floor: f64,
    pub height: f64,
    pub depth: f64,
}

impl Place {
    /// The limit above the floor: objects must fit below it.
    pub fn top(&self) -> f64 {
        self.floor + self.height
    }

    pub fn width(&self) -> f64 {
        self.right - self.left
    }
}

/// A general location: a name and the places it groups.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub name: String,
    pub members: LocationSet,
}

/// A run of places side by side on one floor under one limit: an object may stand anywhere
/// along it, even across the places' borders (spec §1: objects may stick out of their
/// half-shelf).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Board {
    left: f64,
    right: f64,
    floor: f64,
    top: f64,
}

/// A whole layout, checked: names unique, groups name known places, places do not overlap.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub name: String,
    pub description: String,
    /// Metres per unit of this layout's frame (the paper's fridge is 1 × 1 units).
    pub metres_per_unit: f64,
    /// The bundled 3D model of the real fridge this layout stands for, when it has one; without
    /// one, the 3D fridge is the places' own geometry in metres (`world::fridge3d`).
    pub model: Option<String>,
    places: Vec<Place>,
    groups: Vec<Group>,
    boards: Vec<Board>,
}

/// A layout file that cannot be used: the file, where in it (a place, a group or a field) and
/// what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}: {at}: {message}")]
pub struct LayoutError {
    pub file: String,
    pub at: String,
    pub message: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LayoutFile {
    name: String,
    #[serde(default)]
    description: String,
    metres_per_unit: f64,
    #[serde(default)]
    model: Option<String>,
    #[serde(rename = "place")]
    places: Vec<PlaceFile>,
    #[serde(default, rename = "group")]
    groups: Vec<GroupFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlaceFile {
    name: String,
    short: Option<String>,
    kind: PlaceKind,
    x: [f64; 2],
    floor: f64,
    height: f64,
    depth: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupFile {
    name: String,
    places: Vec<String>,
}

impl Layout {
    /// Reads and checks a layout file's text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Layout, LayoutError> {
        let fail = |at: &str, message: String| LayoutError { file: file.to_string(), at: at.to_string(), message };
        let raw: LayoutFile = toml::from_str(text).map_err(|e| {
            let e = crate::toml_error::explain(text, &e);
            fail(&e.at, e.message)
        })?;
        if !(raw.metres_per_unit.is_finite() && raw.metres_per_unit > 0.0) {
            return Err(fail("metres_per_unit", format!("{} must be a positive number", raw.metres_per_unit)));
        }
        if raw.places.is_empty() {
            return Err(fail("place", "the layout has no places".into()));
        }
        if raw.places.len() > MAX_PLACES {
            return Err(fail("place", format!("{} places; a layout may have at most {MAX_PLACES}", raw.places.len())));
        }
        let mut places: Vec<Place> = Vec::with_capacity(raw.places.len());
        for p in raw.places {
            let name = collapse(&p.name);
            let at = format!("place '{name}'");
            if name.is_empty() {
                return Err(fail(&format!("place {}", places.len() + 1), "the name is empty".into()));
            }
            if let Some(other) = places.iter().find(|q| normalize(&q.name) == normalize(&name)) {
                return Err(fail(&at, format!("the name is taken by another place ('{}')", other.name)));
            }
            let numbers = [("x", p.x[0]), ("x", p.x[1]), ("floor", p.floor), ("height", p.height), ("depth", p.depth)];
            if let Some((field, v)) = numbers.iter().find(|(_, v)| !v.is_finite()) {
                return Err(fail(&format!("{at}, field {field}"), format!("{v} is not a number")));
            }
            if p.x[1] <= p.x[0] {
                return Err(fail(
                    &format!("{at}, field x"),
                    format!("[{}, {}] must run left to right", p.x[0], p.x[1]),
                ));
            }
            for (field, v) in [("height", p.height), ("depth", p.depth)] {
                if v <= 0.0 {
                    return Err(fail(&format!("{at}, field {field}"), format!("{v} must be above 0")));
                }
            }
            let short = p.short.unwrap_or_else(|| name.clone());
            if short.trim().is_empty() {
                return Err(fail(&format!("{at}, field short"), "the short name is empty".into()));
            }
            places.push(Place {
                name,
                short,
                kind: p.kind,
                left: p.x[0],
                right: p.x[1],
                floor: p.floor,
                height: p.height,
                depth: p.depth,
            });
        }
        for (i, a) in places.iter().enumerate() {
            for b in &places[i + 1..] {
                let apart = a.right <= b.left + TOUCH
                    || b.right <= a.left + TOUCH
                    || a.top() <= b.floor + TOUCH
                    || b.top() <= a.floor + TOUCH;
                if !apart {
                    return Err(fail(&format!("place '{}'", b.name), format!("it overlaps place '{}'", a.name)));
                }
            }
        }
        let find = |name: &str| places.iter().position(|p| normalize(&p.name) == normalize(name));
        let mut groups: Vec<Group> = Vec::with_capacity(raw.groups.len());
        for g in raw.groups {
            let name = collapse(&g.name);
            let at = format!("group '{name}'");
            if name.is_empty() {
                return Err(fail(&format!("group {}", groups.len() + 1), "the name is empty".into()));
            }
            if groups.iter().any(|h| normalize(&h.name) == normalize(&name)) {
                return Err(fail(&at, "another group has this name".into()));
            }
            if find(&name).is_some() {
                return Err(fail(&at, "a place has this name".into()));
            }
            if g.places.is_empty() {
                return Err(fail(&at, "the group names no places".into()));
            }
            let mut members = LocationSet::EMPTY;
            for member in &g.places {
                let i = find(member).ok_or_else(|| fail(&at, format!("unknown place '{member}'")))?;
                members.insert(Location(i as u8));
            }
            groups.push(Group { name, members });
        }
        if groups.len() > u8::MAX as usize {
            return Err(fail("group", format!("{} groups; at most {}", groups.len(), u8::MAX)));
        }
        let boards = boards(&places);
        Ok(Layout {
            name: raw.name,
            description: raw.description,
            metres_per_unit: raw.metres_per_unit,
            model: raw.model,
            places,
            groups,
            boards,
        })
    }

    /// Every place, in canonical order.
    pub fn places(&self) -> impl Iterator<Item = Location> + use<> {
        (0..self.places.len() as u8).map(Location)
    }

    /// Every general location, in the file's order.
    pub fn groups(&self) -> impl Iterator<Item = GeneralLocation> + use<> {
        (0..self.groups.len() as u8).map(GeneralLocation)
    }

    /// Every region: the places, then the general locations.
    pub fn regions(&self) -> impl Iterator<Item = Region> + use<> {
        self.places().map(Region::Specific).chain(self.groups().map(Region::General))
    }

    pub fn len(&self) -> usize {
        self.places.len()
    }

    pub fn is_empty(&self) -> bool {
        self.places.is_empty()
    }

    pub fn place(&self, l: Location) -> &Place {
        &self.places[l.0 as usize]
    }

    pub fn group(&self, g: GeneralLocation) -> &Group {
        &self.groups[g.0 as usize]
    }

    /// Every place of the layout as a set.
    pub fn all(&self) -> LocationSet {
        LocationSet(if self.places.len() == 64 { u64::MAX } else { (1u64 << self.places.len()) - 1 })
    }

    /// The name the dataset and the preference language use, e.g. `left side of top shelf`.
    pub fn name(&self, l: Location) -> &str {
        &self.place(l).name
    }

    pub fn short(&self, l: Location) -> &str {
        &self.place(l).short
    }

    pub fn group_name(&self, g: GeneralLocation) -> &str {
        &self.group(g).name
    }

    pub fn region_name(&self, r: Region) -> &str {
        match r {
            Region::Specific(l) => self.name(l),
            Region::General(g) => self.group_name(g),
        }
    }

    pub fn members(&self, r: Region) -> LocationSet {
        match r {
            Region::Specific(l) => LocationSet::single(l),
            Region::General(g) => self.group(g).members,
        }
    }

    /// Reads a place's name, accepting `the` anywhere (`right side of the middle shelf`) and
    /// any case or spacing.
    pub fn find(&self, text: &str) -> Option<Location> {
        let t = normalize(text);
        self.places().find(|&l| normalize(self.name(l)) == t)
    }

    /// Reads a general location's name (`left side of the fridge`, `the top shelf`, …).
    pub fn find_group(&self, text: &str) -> Option<GeneralLocation> {
        let t = normalize(text);
        self.groups().find(|&g| normalize(self.group_name(g)) == t)
    }

    pub fn find_region(&self, text: &str) -> Option<Region> {
        self.find(text).map(Region::Specific).or_else(|| self.find_group(text).map(Region::General))
    }

    /// Whether a rectangle (left edge `x`, floor `y`, `w` × `h`) stands on a floor of the layout,
    /// inside the run of places it stands in and below their limit.
    pub fn contains(&self, x: f64, y: f64, w: f64, h: f64) -> bool {
        self.boards.iter().any(|b| {
            (y - b.floor).abs() < TOUCH && x >= b.left - TOUCH && x + w <= b.right + TOUCH && y + h <= b.top + TOUCH
        })
    }

    /// The place whose floor is `y` and whose x range holds `x` (an object's left edge), if any.
    pub fn place_at(&self, x: f64, y: f64) -> Option<Location> {
        self.places().find(|&l| {
            let p = self.place(l);
            (p.floor - y).abs() < 1e-6 && x >= p.left - TOUCH && x < p.right - TOUCH
        })
    }

    /// This layout stretched across: every x multiplied by `factor` (a wider fridge with the
    /// same shelves, for benchmarks that grow the fridge).
    pub fn widened(&self, factor: f64) -> Layout {
        let mut wider = self.clone();
        for p in &mut wider.places {
            p.left *= factor;
            p.right *= factor;
        }
        wider.boards = boards(&wider.places);
        wider
    }

    /// The bounding box of every place: (left, floor, right, top).
    pub fn extent(&self) -> (f64, f64, f64, f64) {
        self.places.iter().fold((f64::MAX, f64::MAX, f64::MIN, f64::MIN), |(l, b, r, t), p| {
            (l.min(p.left), b.min(p.floor), r.max(p.right), t.max(p.top()))
        })
    }
}

/// The runs of places side by side on one floor under one limit, each as wide as they reach.
fn boards(places: &[Place]) -> Vec<Board> {
    let mut sorted: Vec<&Place> = places.iter().collect();
    sorted.sort_by(|a, b| a.floor.total_cmp(&b.floor).then(a.left.total_cmp(&b.left)));
    let mut out: Vec<Board> = Vec::new();
    for p in sorted {
        match out.last_mut() {
            Some(b)
                if (b.floor - p.floor).abs() < TOUCH
                    && (b.top - p.top()).abs() < TOUCH
                    && (b.right - p.left).abs() < TOUCH =>
            {
                b.right = p.right;
            }
            _ => out.push(Board { left: p.left, right: p.right, floor: p.floor, top: p.top() }),
        }
    }
    out
}

impl LocationSet {
    pub const EMPTY: LocationSet = LocationSet(0);

    pub fn single(l: Location) -> LocationSet {
        LocationSet(1 << l.0)
    }
    pub fn contains(self, l: Location) -> bool {
        self.0 & (1 << l.0) != 0
    }
    pub fn insert(&mut self, l: Location) {
        self.0 |= 1 << l.0;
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
    /// The places in the set, in canonical order.
    pub fn iter(self) -> impl Iterator<Item = Location> {
        let mut bits = self.0;
        std::iter::from_fn(move || {
            (bits != 0).then(|| {
                let i = bits.trailing_zeros();
                bits &= bits - 1;
                Location(i as u8)
            })
        })
    }
    /// The first place in canonical order, if any.
    pub fn first(self) -> Option<Location> {
        (self.0 != 0).then(|| Location(self.0.trailing_zeros() as u8))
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

impl Location {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for PlaceKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PlaceKind::Shelf => "shelf",
            PlaceKind::Drawer => "drawer",
            PlaceKind::DoorBin => "door bin",
        })
    }
}

/// A name as written with its runs of whitespace made single spaces, trimmed.
pub fn collapse(name: &str) -> String {
    name.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Lower-cases, collapses whitespace and drops every standalone `the`, so that
/// `Right side of the Middle shelf` and `right side of middle shelf` compare equal.
/// A place's name as a person says it: the dataset's `left side of top shelf` and `right side
/// of fridge` become `left side of the top shelf` and `right side of the fridge` (`the` after
/// every `of` that lacks one); [`normalize`] reads both back alike.
pub fn in_words(name: &str) -> String {
    let words: Vec<&str> = name.split_whitespace().collect();
    let mut out: Vec<&str> = Vec::with_capacity(words.len() + 2);
    for (i, w) in words.iter().enumerate() {
        out.push(w);
        let next = words.get(i + 1).map(|n| n.to_lowercase());
        if w.eq_ignore_ascii_case("of") && next.is_some_and(|n| n != "the" && n != "a") {
            out.push("the");
        }
    }
    out.join(" ")
}

pub fn normalize(text: &str) -> String {
    text.split_whitespace().map(|w| w.to_lowercase()).filter(|w| w != "the").collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_in_words_have_the_article_and_read_back_as_the_names() {
        assert_eq!(in_words("left side of top shelf"), "left side of the top shelf");
        assert_eq!(in_words("right side of fridge"), "right side of the fridge");
        assert_eq!(in_words("bottom bin of the left door"), "bottom bin of the left door");
        assert_eq!(in_words("top door bin"), "top door bin");
        assert_eq!(normalize(&in_words("left side of top shelf")), normalize("left side of top shelf"));
    }

    fn layout(places: &str, groups: &str) -> Result<Layout, LayoutError> {
        Layout::parse("mine.toml", &format!("name = \"mine\"\nmetres_per_unit = 1.0\n{places}\n{groups}"))
    }

    const TWO: &str = "[[place]]\nname = \"upper shelf\"\nkind = \"shelf\"\nx = [0.0, 0.5]\nfloor = 0.4\nheight = 0.3\ndepth = 0.4\n\
                       [[place]]\nname = \"crisper\"\nkind = \"drawer\"\nx = [0.0, 0.5]\nfloor = 0.0\nheight = 0.3\ndepth = 0.4\n";

    #[test]
    fn names_read_back_with_and_without_the() {
        let l = layout(TWO, "[[group]]\nname = \"inside\"\nplaces = [\"upper shelf\", \"crisper\"]\n").unwrap();
        assert_eq!(l.find("The Upper  shelf"), Some(Location(0)));
        assert_eq!(l.find_region("the inside"), Some(Region::General(GeneralLocation(0))));
        assert_eq!(l.members(Region::General(GeneralLocation(0))), l.all());
        assert_eq!(l.find("lower shelf"), None);
        assert!(l.contains(0.1, 0.0, 0.2, 0.3) && !l.contains(0.1, 0.0, 0.2, 0.31) && !l.contains(0.4, 0.4, 0.2, 0.1));
        assert_eq!(l.place_at(0.2, 0.4), Some(Location(0)));
    }

    #[test]
    fn each_mistake_names_the_file_the_place_and_the_field() {
        let err = |places: &str, groups: &str| layout(places, groups).unwrap_err().to_string();
        let overlap = TWO.replace("floor = 0.0", "floor = 0.2");
        assert_eq!(err(&overlap, ""), "mine.toml: place 'crisper': it overlaps place 'upper shelf'");
        let twice = TWO.replace("crisper", "Upper shelf").replace("floor = 0.0", "floor = 0.8");
        assert!(err(&twice, "").contains("place 'Upper shelf': the name is taken"), "{}", err(&twice, ""));
        assert_eq!(
            err(TWO, "[[group]]\nname = \"door\"\nplaces = [\"top bin\"]\n"),
            "mine.toml: group 'door': unknown place 'top bin'"
        );
        assert_eq!(
            err(&TWO.replace("x = [0.0, 0.5]\nfloor = 0.4", "x = [0.5, 0.0]\nfloor = 0.4"), ""),
            "mine.toml: place 'upper shelf', field x: [0.5, 0] must run left to right"
        );
        assert!(
            err(&TWO.replace("height = 0.3\ndepth = 0.4\n[[", "height = -1\ndepth = 0.4\n[["), "")
                .ends_with("place 'upper shelf', field height: -1 must be above 0")
        );
        // What serde finds wrong is said at its key's path.
        let kind = err(&TWO.replace("\"drawer\"", "\"basket\""), "");
        assert!(kind.starts_with("mine.toml: key `place[2].kind`: unknown variant `basket`"), "{kind}");
        assert!(err("", "").contains("place"), "{}", err("", ""));
    }
}
