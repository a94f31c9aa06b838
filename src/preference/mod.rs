//! The preference language: rules and preferences, their text form, and the exact reward.
//! Knows the fridge; knows nothing of reasoners, learners or the terminal.

pub mod reward;
pub mod rule;
pub mod text;

pub use reward::{judge, judge_action, reward};
pub use rule::{Preference, Rule, RuleKind};

use crate::fridge::{Category, GeneralLocation, Location};

/// Every well-formed rule for a category, in a fixed order: the whole hypothesis language.
pub fn all_rules(c: Category) -> Vec<Rule> {
    let mut rules: Vec<Rule> = Location::ALL.into_iter().map(Rule::Specific).collect();
    rules.extend(GeneralLocation::ALL.into_iter().map(Rule::General));
    rules.push(Rule::Together);
    rules.extend(Category::ALL.into_iter().filter(|&d| d != c).map(Rule::NextTo));
    for &attribute in c.subcategories() {
        for usual in Location::ALL {
            for other in Location::ALL.into_iter().filter(|&o| o != usual) {
                rules.push(Rule::Except { usual, attribute, other });
            }
        }
    }
    for limit in 1..=3 {
        for first in Location::ALL {
            for otherwise in Location::ALL.into_iter().filter(|&o| o != first) {
                rules.push(Rule::IfSpace { limit, first, otherwise });
            }
        }
    }
    rules
}
