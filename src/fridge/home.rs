//! One value that describes the world a case lives in: the fridge's layout and the catalog of
//! groceries with its taxonomy. Everything that names a place or a category borrows one; the
//! bundled homes (the paper's fridge, the default) are files under `assets/`, not code.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use super::catalog::{self, Catalog};
use super::layout::{self, GeneralLocation, Layout, Location, LocationSet, Region};
use super::naming::WorldName;
use super::taxonomy::{Category, Subcategory, Taxonomy};

#[derive(Clone, Debug)]
pub struct Home {
    pub layout: Arc<Layout>,
    pub catalog: Catalog,
    /// How a case file written in this home names it (`naming.rs`); the default for the
    /// paper's fridge with its own catalog, so that such files stay as the reference writes them.
    pub name: WorldName,
}

/// The bundled layouts with their catalogs, by name: (name, layout file, its text, catalog file,
/// its text).
const BUNDLED: [(&str, &str, &str, &str, &str); 3] = [
    (
        "paper",
        "assets/fridges/paper.toml",
        include_str!("../../assets/fridges/paper.toml"),
        "assets/objects.tsv",
        include_str!("../../assets/objects.tsv"),
    ),
    (
        "top-freezer",
        "assets/fridges/top-freezer.toml",
        include_str!("../../assets/fridges/top-freezer.toml"),
        "assets/catalogs/groceries.tsv",
        include_str!("../../assets/catalogs/groceries.tsv"),
    ),
    (
        "french-door",
        "assets/fridges/french-door.toml",
        include_str!("../../assets/fridges/french-door.toml"),
        "assets/catalogs/groceries.tsv",
        include_str!("../../assets/catalogs/groceries.tsv"),
    ),
];

/// The name of the default home: the paper's fridge and catalog.
pub const DEFAULT: &str = "paper";

impl Home {
    /// A layout with a catalog, checked together: every place must hold at least one of the
    /// catalog's objects (standing on its floor, under its limit).
    pub fn new(layout: Layout, catalog: Catalog) -> Result<Home, String> {
        for l in layout.places() {
            let p = layout.place(l);
            let fits = catalog.ids().any(|o| {
                let info = catalog.get(o);
                info.width <= p.width() + 1e-9 && info.height <= p.height + 1e-9
            });
            if !fits {
                return Err(format!(
                    "{}: place '{}': no object of the catalog fits in it ({} wide, {} high)",
                    layout.name,
                    p.name,
                    p.width(),
                    p.height
                ));
            }
        }
        Ok(Home { layout: Arc::new(layout), catalog, name: WorldName::default() })
    }

    /// The paper's fridge and catalog, parsed once: the default wherever no fridge is named.
    pub fn paper() -> &'static Home {
        Home::bundled(DEFAULT).expect("the paper's fridge is bundled")
    }

    /// A bundled home by name (`paper`), parsed once; `None` for a name not bundled.
    pub fn bundled(name: &str) -> Option<&'static Home> {
        static HOMES: OnceLock<Vec<Home>> = OnceLock::new();
        let homes = HOMES.get_or_init(|| {
            BUNDLED
                .iter()
                .map(|(name, layout_file, layout, catalog_file, objects)| {
                    let layout = Layout::parse(layout_file, layout).expect("bundled layouts are valid (a test checks)");
                    let catalog =
                        Catalog::parse(catalog_file, objects).expect("bundled catalogs are valid (a test checks)");
                    let mut home = Home::new(layout, catalog).expect("bundled homes are valid (a test checks)");
                    // The paper's fridge is the default: files made in it name no fridge.
                    home.name.fridge = (*name != DEFAULT).then(|| name.to_string());
                    home
                })
                .collect()
        });
        BUNDLED.iter().position(|b| b.0 == name).map(|i| &homes[i])
    }

    /// The names of the bundled homes.
    pub fn bundled_names() -> impl Iterator<Item = &'static str> {
        BUNDLED.iter().map(|b| b.0)
    }

    /// This home with a catalog file merged over its catalog (`--catalog FILE`).
    pub fn with_catalog_file(&self, path: &Path) -> Result<Home, String> {
        let (file, text) = catalog::read(path).map_err(|e| e.to_string())?;
        let merged = self.catalog.with_file(&file, &text).map_err(|e| e.to_string())?;
        Home::new((*self.layout).clone(), merged)
    }

    pub fn taxonomy(&self) -> &Taxonomy {
        self.catalog.taxonomy()
    }

    /// Every category, in canonical order.
    pub fn categories(&self) -> impl Iterator<Item = Category> + use<> {
        self.catalog.taxonomy().categories()
    }

    /// Every place, in canonical order.
    pub fn places(&self) -> impl Iterator<Item = Location> + use<> {
        self.layout.places()
    }

    pub fn category_name(&self, c: Category) -> &str {
        self.taxonomy().name(c)
    }

    pub fn attribute_name(&self, a: Subcategory) -> &str {
        self.taxonomy().attribute_name(a)
    }

    /// The place's name as a person says it (`left side of the top shelf`): for questions, the
    /// console and the transcript; [`Home::place_name`] is the dataset's and the prompts'.
    pub fn place_words(&self, l: Location) -> String {
        layout::in_words(self.place_name(l))
    }

    /// A general location's name as a person says it (`right side of the fridge`).
    pub fn group_words(&self, g: GeneralLocation) -> String {
        layout::in_words(self.group_name(g))
    }

    pub fn region_words(&self, r: Region) -> String {
        layout::in_words(self.region_name(r))
    }

    pub fn place_name(&self, l: Location) -> &str {
        self.layout.name(l)
    }

    pub fn group_name(&self, g: GeneralLocation) -> &str {
        self.layout.group_name(g)
    }

    pub fn region_name(&self, r: Region) -> &str {
        self.layout.region_name(r)
    }

    pub fn members(&self, r: Region) -> LocationSet {
        self.layout.members(r)
    }

    /// Every place as a set.
    pub fn all_places(&self) -> LocationSet {
        self.layout.all()
    }
}

/// The catalog's object facts, reached through the home that holds the catalog.
impl Home {
    pub fn id(&self, name: &str) -> Option<super::ObjectId> {
        self.catalog.id(name)
    }

    pub fn get(&self, id: super::ObjectId) -> &super::ObjectInfo {
        self.catalog.get(id)
    }

    /// An object's name.
    pub fn name(&self, id: super::ObjectId) -> &str {
        self.catalog.name(id)
    }

    /// An object's category.
    pub fn category(&self, id: super::ObjectId) -> Category {
        self.catalog.category(id)
    }

    /// Every object of the catalog, by id.
    pub fn ids(&self) -> impl Iterator<Item = super::ObjectId> + '_ {
        self.catalog.ids()
    }

    /// What to say when a case names an object the catalog does not hold.
    pub fn unknown(&self, name: &str) -> String {
        self.catalog.unknown(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::PlaceKind;

    /// The household fridges added beside the paper's, with their shared grocery catalog.
    const HOUSEHOLDS: [&str; 2] = ["top-freezer", "french-door"];

    fn household(name: &str) -> &'static Home {
        Home::bundled(name).unwrap_or_else(|| panic!("'{name}' is bundled"))
    }

    #[test]
    fn every_bundled_home_loads() {
        // Parsed here one by one so that a broken file fails with the loader's message.
        for (name, layout_file, layout, catalog_file, objects) in BUNDLED {
            let layout = Layout::parse(layout_file, layout).unwrap_or_else(|e| panic!("{name}: {e}"));
            let catalog = Catalog::parse(catalog_file, objects).unwrap_or_else(|e| panic!("{name}: {e}"));
            Home::new(layout, catalog).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        let names: Vec<&str> = Home::bundled_names().collect();
        assert_eq!(names, ["paper", "top-freezer", "french-door"]);
        assert_eq!(names[0], DEFAULT, "the paper's fridge stays first and the default");
        for name in names {
            let home = Home::bundled(name).unwrap();
            assert_eq!(home.layout.name, name, "a bundled layout is named as it is bundled");
        }
        assert!(Home::bundled("side-by-side").is_none());
    }

    #[test]
    fn the_household_catalog_is_rich_in_every_category() {
        for name in HOUSEHOLDS {
            let home = household(name);
            let tax = home.taxonomy();
            assert!(home.catalog.len() >= 120, "{name}: {} objects", home.catalog.len());
            assert!(home.categories().count() >= 9, "{name}: {} categories", home.categories().count());
            for c in home.categories() {
                let objects: Vec<_> = home.ids().filter(|&o| home.category(o) == c).collect();
                assert!(objects.len() >= 6, "{name}: {} has {} objects", tax.name(c), objects.len());
                let attributes = tax.subcategories(c);
                assert!(!attributes.is_empty(), "{name}: {} declares no attribute", tax.name(c));
                for a in attributes {
                    let with = objects.iter().filter(|&&o| home.get(o).subcategory == Some(a)).count();
                    assert!(with >= 1, "{name}: no object of {} is {}", tax.name(c), tax.attribute_name(a));
                    assert!(
                        with < objects.len(),
                        "{name}: every object of {} is {}",
                        tax.name(c),
                        tax.attribute_name(a)
                    );
                }
                assert!(tax.category(c).short.chars().count() <= 8, "{name}: short '{}'", tax.category(c).short);
            }
        }
        let home = household("top-freezer");
        let tax = home.taxonomy();
        // Words a person uses read as their categories and attributes; mass nouns ask "Does your …".
        let meat = tax.parse("meat").unwrap();
        assert_eq!(tax.name(meat), "meat and fish");
        assert_eq!(tax.parse("sauce or condiment"), tax.parse("condiments"));
        let fish = tax.parse_attribute("fish").unwrap();
        assert_eq!((fish.category(), tax.attribute(fish).is_mass()), (meat, true));
        assert!(tax.attribute(tax.parse_attribute("wine").unwrap()).is_mass());
        assert!(!tax.attribute(tax.parse_attribute("leafy green").unwrap()).is_mass());
        assert_eq!(tax.parse_attribute("berry"), tax.parse_attribute("berries"));
        // Sizes are the packages' own, in metres.
        let jug = home.get(home.id("gallon of milk").unwrap());
        assert_eq!((jug.width, jug.height), (0.15, 0.26));
        assert_eq!(home.get(home.id("white wine").unwrap()).subcategory, tax.parse_attribute("wine"));
    }

    #[test]
    fn the_household_layouts_have_shelves_drawers_and_door_bins() {
        for name in HOUSEHOLDS {
            let home = household(name);
            let layout = &home.layout;
            assert_eq!(layout.metres_per_unit, 1.0, "{name}: in metres");
            assert!((12..=32).contains(&layout.len()), "{name}: {} places", layout.len());
            // The cabinet is what the shelves span; every door bin stands beside it, off to a side.
            let shelves: Vec<_> = layout.places().filter(|&l| layout.place(l).kind == PlaceKind::Shelf).collect();
            let left = shelves.iter().map(|&l| layout.place(l).left).fold(f64::MAX, f64::min);
            let right = shelves.iter().map(|&l| layout.place(l).right).fold(f64::MIN, f64::max);
            let door = layout.find_group("the door").unwrap_or_else(|| panic!("{name}: a door group"));
            for l in layout.places() {
                let p = layout.place(l);
                assert!(p.short.chars().count() <= 6, "{name}: short '{}'", p.short);
                let beside = p.left >= right + 0.01 || p.right <= left - 0.01;
                assert_eq!(p.kind == PlaceKind::DoorBin, beside, "{name}: {}", p.name);
                assert_eq!(p.kind == PlaceKind::DoorBin, layout.group(door).members.contains(l), "{name}: {}", p.name);
                assert!(p.height >= 0.09 && p.height <= 0.35, "{name}: {} is {} m high", p.name, p.height);
            }
            // A 2 L bottle and a gallon jug stand on some shelf and in some door bin.
            for object in ["two-liter cola", "gallon of milk"] {
                let info = home.get(home.id(object).unwrap());
                for kind in [PlaceKind::Shelf, PlaceKind::DoorBin] {
                    let fits = layout
                        .places()
                        .map(|l| layout.place(l))
                        .any(|p| p.kind == kind && info.height <= p.height && info.width <= p.width());
                    assert!(fits, "{name}: no {kind} holds the {object}");
                }
            }
            // Each shelf is a group of its two halves; the sides do not reach the door.
            for shelf in ["top shelf", "middle shelf", "bottom shelf"] {
                let members = home.members(Region::General(layout.find_group(shelf).unwrap()));
                let names: Vec<&str> = members.iter().map(|l| layout.name(l)).collect();
                assert_eq!(names, [format!("left side of {shelf}"), format!("right side of {shelf}")], "{name}");
            }
            for side in ["left", "right"] {
                let members =
                    home.members(Region::General(layout.find_group(&format!("{side} side of fridge")).unwrap()));
                assert_eq!(members.len(), 4, "{name}: {side} side");
                assert!(members.iter().all(|l| !layout.group(door).members.contains(l)), "{name}: {side} side");
                assert!(members.contains(layout.find(&format!("{side} crisper drawer")).unwrap()), "{name}");
            }
            let crispers = home.members(Region::General(layout.find_group("crisper drawers").unwrap()));
            assert!(crispers.len() == 2 && crispers.iter().all(|l| layout.place(l).kind == PlaceKind::Drawer));
            // The two crispers are apart: nothing stands across the divider.
            let (l, r) = (layout.find("left crisper drawer").unwrap(), layout.find("right crisper drawer").unwrap());
            let (l, r) = (layout.place(l), layout.place(r));
            assert!(!layout.contains(l.right - 0.05, l.floor, 0.1, 0.05), "{name}");
            assert!(layout.contains(l.left, l.floor, 0.1, 0.05) && layout.contains(r.right - 0.1, r.floor, 0.1, 0.05));
        }

        let top = &household("top-freezer").layout;
        assert_eq!(top.len(), 12);
        let bin = top.find("the bottom door bin").unwrap();
        assert_eq!((top.place(bin).kind, top.short(bin)), (PlaceKind::DoorBin, "door4"));
        assert!(top.find_group("left door").is_none(), "a top-freezer has one door");
        // The two halves of a shelf are one run: an object may stand across the middle.
        let mid = top.place(top.find("left side of middle shelf").unwrap());
        assert!(top.contains(mid.right - 0.1, mid.floor, 0.2, 0.2));

        let french = household("french-door");
        let layout = &french.layout;
        assert_eq!(layout.len(), 17);
        let deli = layout.find("deli drawer").unwrap();
        assert_eq!(layout.place(deli).kind, PlaceKind::Drawer);
        let drawers = french.members(Region::General(layout.find_group("drawers").unwrap()));
        assert_eq!(
            drawers.iter().map(|l| layout.name(l)).collect::<Vec<_>>(),
            ["deli drawer", "left crisper drawer", "right crisper drawer"]
        );
        let doors = ["left door", "right door"].map(|d| french.members(Region::General(layout.find_group(d).unwrap())));
        assert!(doors.iter().all(|d| d.len() == 4));
        assert!(doors[0].iter().all(|l| layout.place(l).right < 0.0), "the left door's bins are left of the cabinet");
        assert!(doors[1].iter().all(|l| layout.place(l).left > 0.82), "the right door's bins are right of it");
        let door = french.members(Region::General(layout.find_group("door").unwrap()));
        assert_eq!(door, doors[0].union(doors[1]));
        assert_eq!(layout.find("the top bin of the left door").map(|l| layout.short(l)), Some("Ldoor1"));
    }
}
