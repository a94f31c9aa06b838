//! The headless benchmark: every method on every scenario of a dataset, side by side, with
//! simulated users; correctness judged against the ground truth here, outside the learner.

pub mod calibration;
pub mod chosen;
pub mod console;
pub mod learner_scaling;
pub mod llm;
pub mod methods;
pub mod planner;
pub mod progress;
pub mod qa;
pub mod report;
pub mod scaling;
pub mod speed;

pub use chosen::solve_chosen;
pub use methods::{Method, Solved, solve};
