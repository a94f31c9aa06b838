//! Datasets of test cases: the in-memory case types, and the reference JSON format.

pub mod bundled;
pub mod case;
pub mod format;

pub use case::{Case, Demonstration, Group, Scenario, TruthError, naive_guess};
pub use format::{DatasetError, load, load_case};
