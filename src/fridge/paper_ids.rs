// The paper fridge's places, general locations, categories and attributes by id, for tests
// only: `crate::fridge::testing` in unit tests and `tests/common/paper.rs` include this file.
// A test (`names_match_the_bundled_files`) checks every id against assets/fridges/paper.toml
// and assets/objects.tsv, which are the only definition of those names.

pub const TOP_LEFT: Location = Location(0);
pub const TOP_RIGHT: Location = Location(1);
pub const MIDDLE_LEFT: Location = Location(2);
pub const MIDDLE_RIGHT: Location = Location(3);
pub const BOTTOM_LEFT: Location = Location(4);
pub const BOTTOM_RIGHT: Location = Location(5);
/// Every place of the paper's fridge, in canonical order.
pub const PLACES: [Location; 6] = [TOP_LEFT, TOP_RIGHT, MIDDLE_LEFT, MIDDLE_RIGHT, BOTTOM_LEFT, BOTTOM_RIGHT];

pub const TOP_SHELF: GeneralLocation = GeneralLocation(0);
pub const MIDDLE_SHELF: GeneralLocation = GeneralLocation(1);
pub const BOTTOM_SHELF: GeneralLocation = GeneralLocation(2);
pub const LEFT_SIDE: GeneralLocation = GeneralLocation(3);
pub const RIGHT_SIDE: GeneralLocation = GeneralLocation(4);

pub const FRUITS: Category = Category(0);
pub const VEGETABLES: Category = Category(1);
pub const DRINKS: Category = Category(2);
pub const DAIRY: Category = Category(3);
pub const CONDIMENTS: Category = Category(4);
/// Every category of the paper's catalog, in canonical order.
pub const CATEGORIES: [Category; 5] = [FRUITS, VEGETABLES, DRINKS, DAIRY, CONDIMENTS];

pub const HEAVY_FRUITS: Subcategory = Subcategory { index: 0, category: FRUITS };
pub const MILK: Subcategory = Subcategory { index: 1, category: DAIRY };
pub const CHEESE: Subcategory = Subcategory { index: 2, category: DAIRY };
pub const JUICE: Subcategory = Subcategory { index: 3, category: DRINKS };
pub const SOFT_DRINKS: Subcategory = Subcategory { index: 4, category: DRINKS };
pub const SWEET_CONDIMENTS: Subcategory = Subcategory { index: 5, category: CONDIMENTS };
pub const SAVORY_CONDIMENTS: Subcategory = Subcategory { index: 6, category: CONDIMENTS };
pub const HEAVY_VEGETABLES: Subcategory = Subcategory { index: 7, category: VEGETABLES };
