//! The preference language: rules and preferences, their text form, and the exact reward.
//! Knows the fridge; knows nothing of reasoners, learners or the terminal.

pub mod reward;
pub mod rule;
pub mod text;

pub use reward::{Judges, judge, judge_action, reward, rewards};
pub use rule::{Preference, Rule, RuleKind};

use crate::fridge::{Category, Home};

/// Every well-formed rule for a category of `home`, in a fixed order: the whole hypothesis
/// language.
pub fn all_rules(home: &Home, c: Category) -> Vec<Rule> {
    let places = || home.places();
    let mut rules: Vec<Rule> = places().map(Rule::Specific).collect();
    rules.extend(home.layout.groups().map(Rule::General));
    rules.push(Rule::Together);
    rules.extend(home.categories().filter(|&d| d != c).map(Rule::NextTo));
    for attribute in home.taxonomy().subcategories(c) {
        for usual in places() {
            for other in places().filter(|&o| o != usual) {
                rules.push(Rule::Except { usual, attribute, other });
            }
        }
    }
    for limit in 1..=3 {
        for first in places() {
            for otherwise in places().filter(|&o| o != first) {
                rules.push(Rule::IfSpace { limit, first, otherwise });
            }
        }
    }
    rules
}
