//! Every integration test but the bridge's, as one test binary: linked once instead of once per
//! file, which saved about two minutes of a fresh build. A new test file is a `mod` line here
//! (`Cargo.toml` turns off cargo's one binary per file). Run one file's tests with its module
//! name as the filter: `cargo test --release --test suite parsers_prop::`. The bridge's tests
//! (`tests/bridge.rs`) stay a binary of their own, which CI builds again with the `ros1` feature.

/// Helpers the test files share (`tests/common/`), each loaded once.
mod common {
    pub mod binary;
    pub mod bridge_rig;
    pub mod cases;
    pub mod paper;
    pub mod temp;
}

mod any_fridge;
mod bad_input;
mod case_schema;
mod cli_bounds;
mod cli_contract;
mod console_e2e;
mod console_loop;
mod household_case;
mod layers;
mod learning;
mod llm_baselines;
mod llm_calibration;
mod llm_faults;
mod llm_free_text;
mod llm_live;
mod llm_provenance;
mod llm_reader_prop;
mod llm_reasoner;
mod llm_user;
mod own_catalog;
mod parsers_prop;
mod planner_bench;
mod planning;
mod question_meaning;
mod question_pool;
mod reference_data;
mod replanning;
mod self_contained;
mod session_contract;
mod shipped_data;
mod slips;

/// With cargo's one binary per file turned off, a test file missing above would never run.
#[test]
fn every_test_file_is_a_module_of_the_suite_or_the_bridge() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let listed = include_str!("suite.rs");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let Some(module) = name.strip_suffix(".rs") else { continue };
        if module == "suite" || module == "bridge" {
            continue;
        }
        assert!(listed.contains(&format!("\nmod {module};\n")), "tests/{name} is not a `mod` line of tests/suite.rs");
    }
}
