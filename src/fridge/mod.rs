//! The fridge and its objects: locations, categories, the catalog and fridge states.
//! The lowest layer: depends on nothing else in the crate.

pub mod catalog;
pub mod location;
pub mod state;

pub use catalog::{Catalog, CatalogError, Category, ObjectId, ObjectInfo, Subcategory};
pub use location::{GeneralLocation, Location, LocationSet, Region, Shelf, Side};
pub use state::{FridgeState, Item};
