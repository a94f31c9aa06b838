//! What the case itself says about a category, apart from the engine's beliefs: whether any
//! demonstration or the fridge to solve shows one of its objects (evidence), and whether the
//! scenario has one to put away. A category with nothing to put away has one group of
//! candidates, so its "100%" says nothing about what was learned; the candidates panel says so.

use crate::dataset::Case;
use crate::fridge::{FridgeState, Home};

/// What the case says about one category.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Known {
    /// A demonstration (its fridge after) or the fridge to solve holds one of its objects.
    pub evidence: bool,
    /// The scenario has one of its objects to put away.
    pub to_put_away: bool,
}

/// What `case`'s `scenario` says about the category named `label`; `None` when the label names
/// no category (a language model's factor spans whole preferences).
pub fn known(home: &Home, case: &Case, scenario: usize, label: &str) -> Option<Known> {
    let c = home.categories().find(|&c| home.category_name(c) == label)?;
    let scenario = case.scenarios.get(scenario)?;
    let holds = |s: &FridgeState| s.items().any(|(_, it)| home.category(it.object) == c);
    let evidence = case.demonstrations.iter().any(|d| holds(&d.final_state)) || holds(&scenario.initial);
    let to_put_away = scenario.objects_to_put_away.iter().any(|&o| home.category(o) == c);
    Some(Known { evidence, to_put_away })
}
