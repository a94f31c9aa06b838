//! apricot: active preference learning and constraint-aware task planning for a robot that puts
//! groceries away in a fridge. Layers, lowest first: `fridge` → `preference` → `dataset`/`plan`
//! → `reasoner` → `learner` → the faces (`cli`, `bench`). Lower layers never import higher ones,
//! and the learner never sees a simulated user's ground truth.

pub mod bench;
pub mod cli;
pub mod dataset;
pub mod fridge;
pub mod learner;
pub mod plan;
pub mod preference;
pub mod question;
pub mod reasoner;
pub mod rng;
pub mod tui;
pub mod user;
pub mod words;
pub mod world;
