//! The paper fridge's places, general locations, categories and attributes by id
//! (`src/fridge/paper_ids.rs`, checked there against the bundled files).
#![allow(dead_code)]

use apricot::fridge::{Category, GeneralLocation, Location, Subcategory};

include!("../../src/fridge/paper_ids.rs");
