//! The cases built into the binary, one set per bundled fridge (what runs without `--case`
//! take), and finding a case and its scenario from a `--case FILE[:ID]` flag or the bundled set.

use anyhow::{Context as _, Result, bail};

use super::{Case, Scenario};
use crate::fridge::Home;
use crate::words::count;

/// The bundled dataset (100 generated cases), built into the binary so that `apricot learn`
/// works with no arguments from any folder.
pub const BUNDLED_NAME: &str = "assets/benchmark-seed1.json (bundled)";
pub const BUNDLED_TEXT: &str = include_str!("../../assets/benchmark-seed1.json");
/// The cases bundled for each bundled fridge, what runs without `--case` take: (fridge, how
/// messages name the file, its text).
pub const BUNDLED_CASES: [(&str, &str, &str); 3] = [
    ("paper", BUNDLED_NAME, BUNDLED_TEXT),
    ("top-freezer", "assets/cases/top-freezer.json (bundled)", include_str!("../../assets/cases/top-freezer.json")),
    ("french-door", "assets/cases/french-door.json (bundled)", include_str!("../../assets/cases/french-door.json")),
];

/// The bundled cases of `home`'s fridge; a fridge of one's own has none.
pub fn bundled_cases(home: &Home) -> Result<Vec<Case>> {
    let fridge = home.name.fridge.as_deref().unwrap_or(crate::fridge::home::DEFAULT);
    let Some((_, name, text)) = BUNDLED_CASES.iter().find(|b| b.0 == fridge) else {
        bail!("the fridge {fridge} has no bundled cases: name one with --case FILE, or build one with --new FILE")
    };
    Ok(super::format::parse(name, text, home)?)
}

/// The case a `--case` flag names (the bundled dataset's first case without one), its objects
/// named in `catalog`, and its scenario `index`.
pub fn case_and_scenario(home: &Home, spec: Option<&str>, index: usize) -> Result<(Case, Scenario)> {
    let case = match spec {
        Some(spec) => super::load_case(spec, home)?,
        None => bundled_cases(home)?.into_iter().next().context("the bundled dataset is empty")?,
    };
    let scenario = scenario_of(&case, index, spec)?;
    Ok((case, scenario))
}

/// Scenario `index` of `case` (from `spec`, or the bundled set), or an error naming both.
pub fn scenario_of(case: &Case, index: usize, spec: Option<&str>) -> Result<Scenario> {
    let Some(scenario) = case.scenarios.get(index).cloned() else {
        bail!(
            "{}: case {} has {}, no scenario {index}",
            spec.unwrap_or(BUNDLED_NAME),
            case.id,
            count(case.scenarios.len(), "scenario")
        );
    };
    Ok(scenario)
}
