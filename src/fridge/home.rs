//! One value that describes the world a case lives in: the fridge's layout and the catalog of
//! groceries with its taxonomy. Everything that names a place or a category borrows one; the
//! bundled homes (the paper's fridge, the default) are files under `assets/`, not code.

use std::path::Path;
use std::sync::{Arc, OnceLock};

use super::catalog::{self, Catalog};
use super::layout::{GeneralLocation, Layout, Location, LocationSet, Region};
use super::taxonomy::{Category, Subcategory, Taxonomy};

#[derive(Clone, Debug)]
pub struct Home {
    pub layout: Arc<Layout>,
    pub catalog: Catalog,
}

/// The bundled layouts with their catalogs, by name: (name, layout file, its text, catalog file,
/// its text).
const BUNDLED: [(&str, &str, &str, &str, &str); 1] = [(
    "paper",
    "assets/fridges/paper.toml",
    include_str!("../../assets/fridges/paper.toml"),
    "assets/objects.tsv",
    include_str!("../../assets/objects.tsv"),
)];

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
        Ok(Home { layout: Arc::new(layout), catalog })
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
                .map(|(_, layout_file, layout, catalog_file, objects)| {
                    let layout = Layout::parse(layout_file, layout).expect("bundled layouts are valid (a test checks)");
                    let catalog =
                        Catalog::parse(catalog_file, objects).expect("bundled catalogs are valid (a test checks)");
                    Home::new(layout, catalog).expect("bundled homes are valid (a test checks)")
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
