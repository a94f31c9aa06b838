//! The fridge and its objects: the layout (places and general locations), the taxonomy
//! (categories and attributes), the catalog, the home that joins a layout and a catalog, and
//! fridge states. The lowest layer: depends on nothing else in the crate.

pub mod catalog;
pub mod home;
pub mod layout;
pub mod naming;
pub mod state;
pub mod taxonomy;

pub use catalog::{Catalog, CatalogError, ObjectId, ObjectInfo};
pub use home::Home;
pub use layout::{GeneralLocation, Layout, Location, LocationSet, Place, PlaceKind, Region};
pub use naming::WorldName;
pub use state::{FridgeState, Item};
pub use taxonomy::{Category, Subcategory, Taxonomy};

/// The paper fridge's ids by name, for unit tests (`paper_ids.rs`).
#[cfg(test)]
pub mod testing {
    use super::{Category, GeneralLocation, Location, Subcategory};
    include!("paper_ids.rs");

    #[test]
    fn names_match_the_bundled_files() {
        let home = super::Home::paper();
        let places = ["left side of top shelf", "right side of top shelf", "left side of middle shelf"];
        let more = ["right side of middle shelf", "left side of bottom shelf", "right side of bottom shelf"];
        for (l, name) in PLACES.iter().zip(places.iter().chain(more.iter())) {
            assert_eq!(home.place_name(*l), *name);
        }
        assert_eq!(home.places().count(), PLACES.len());
        let groups = [
            (TOP_SHELF, "top shelf"),
            (MIDDLE_SHELF, "middle shelf"),
            (BOTTOM_SHELF, "bottom shelf"),
            (LEFT_SIDE, "left side of fridge"),
            (RIGHT_SIDE, "right side of fridge"),
        ];
        for (g, name) in groups {
            assert_eq!(home.group_name(g), name);
        }
        let names = ["fruits", "vegetables", "juice and soft drinks", "dairy products", "condiments"];
        for (c, name) in CATEGORIES.iter().zip(names) {
            assert_eq!(home.category_name(*c), name);
        }
        assert_eq!(home.categories().count(), CATEGORIES.len());
        let attributes = [
            (HEAVY_FRUITS, "heavy fruits"),
            (MILK, "milk"),
            (CHEESE, "cheese"),
            (JUICE, "juice"),
            (SOFT_DRINKS, "soft drinks"),
            (SWEET_CONDIMENTS, "sweet condiments"),
            (SAVORY_CONDIMENTS, "savory condiments"),
            (HEAVY_VEGETABLES, "heavy vegetables"),
        ];
        for (a, name) in attributes {
            assert_eq!(home.attribute_name(a), name);
            assert_eq!(home.taxonomy().parse_attribute(name), Some(a));
        }
        assert_eq!(home.taxonomy().all_attributes().count(), attributes.len());
    }
}
