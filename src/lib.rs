//! apricot: active preference learning and constraint-aware task planning for a robot that puts
//! groceries away in a fridge. Layers, lowest first: `fridge`, `geometry` (rectangles and their
//! collisions) and `words` → `preference` → `dataset`/`plan` → `reasoner` → `learner`, `world` →
//! `generator` (synthetic datasets, checked with the world model) → the faces (`cli`, `bench`,
//! `tui`). Lower layers never import higher ones, no file of the faces or of the language-model
//! modules is on a circle of imports (`tests/layers.rs`, which lists the console's last few), and
//! the learner never sees a simulated user's ground truth.

pub mod bench;
pub mod bridge;
pub mod cli;
pub mod dataset;
pub mod fridge;
pub mod generator;
pub mod geometry;
pub mod joined;
pub mod learner;
pub mod likelihood;
pub mod llm;
pub mod plan;
pub mod preference;
pub mod question;
pub mod reasoner;
pub mod rng;
pub mod toml_error;
pub mod tui;
pub mod usage;
pub mod user;
pub mod values;
pub mod words;
pub mod world;
pub mod xdg;
