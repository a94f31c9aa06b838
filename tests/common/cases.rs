//! A small valid case shared by the integration tests that edit one (`common::cases` of
//! tests/suite.rs).

use serde_json::{Value, json};

pub const GT: &str = "I want fruits on the right side of middle shelf, dairy products on the left side of middle shelf, \
juice and soft drinks on the right side of bottom shelf, condiments on the left side of bottom shelf, \
vegetables on the left side of top shelf.";

/// A small valid case (id 7, so that the id is not confused with a list index).
pub fn good_case() -> Value {
    json!({
        "type": "specific_location",
        "gt_preference": GT,
        "demonstrations": [
            {
                "objects_to_put_away": ["mango", "coke bottle"],
                "initial_state": {"left side of middle shelf": [["butter", [0.2, 0.33]]]},
                "final_state": {
                    "left side of middle shelf": [["butter", [0.2, 0.33]]],
                    "right side of middle shelf": [["mango", [0.85, 0.33]]],
                    "right side of bottom shelf": [["coke bottle", [0.86, 0.0]]]
                }
            },
            {
                "objects_to_put_away": ["corn", "yogurt"],
                "initial_state": {"right side of middle shelf": [["cherries", [0.86, 0.33]]], "right side of top shelf": []},
                "final_state": {
                    "right side of middle shelf": [["cherries", [0.86, 0.33]]],
                    "left side of top shelf": [["corn", [0.42, 0.66]]],
                    "left side of middle shelf": [["yogurt", [0.27, 0.33]]]
                }
            }
        ],
        "scenarios": [
            {
                "objects_to_put_away": ["apple juice", "ketchup"],
                "initial_state": {"left side of top shelf": [["carrot", [0.3, 0.66]]], "right side of top shelf": []}
            }
        ]
    })
}
