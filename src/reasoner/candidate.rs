//! A candidate preference as the learner holds it: in the rule language (its plans, rewards and
//! answer likelihoods are exact) or free text, a sentence the rule language cannot say, which
//! only a language model can plan, score and answer for. Owns how the two kinds combine, how a
//! candidate is described to people and to prompts, and the `[text]` mark; nothing about how
//! either kind is reasoned about.

use std::sync::Arc;

use crate::fridge::Home;
use crate::preference::{Preference, text};

/// What marks a free-text candidate wherever candidates are listed (the console, plain mode, the
/// posterior in results).
pub const TEXT_TAG: &str = "[text]";

#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Candidate {
    /// In the rule language: exact.
    Rules(Preference),
    /// A whole preference in words, as the model proposed it.
    Text(Arc<str>),
}

impl From<Preference> for Candidate {
    fn from(p: Preference) -> Candidate {
        Candidate::Rules(p)
    }
}

impl Candidate {
    pub fn text(sentence: &str) -> Candidate {
        Candidate::Text(sentence.trim().into())
    }

    /// The rules, when the candidate is in the rule language.
    pub fn rules(&self) -> Option<&Preference> {
        match self {
            Candidate::Rules(p) => Some(p),
            Candidate::Text(_) => None,
        }
    }

    pub fn is_text(&self) -> bool {
        matches!(self, Candidate::Text(_))
    }

    /// `rules` or `text`, as results files name the kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Candidate::Rules(_) => "rules",
            Candidate::Text(_) => "text",
        }
    }

    /// `self` over `base` (a factor's hypothesis in the context of the other factors' most
    /// probable ones). Rules over rules merge, category by category. A free-text candidate is a
    /// whole preference, so it replaces whatever it goes over, and rules over free text are the
    /// rules alone: words and rules cannot be combined (the language model's candidates form
    /// one factor of whole preferences, where this never loses anything).
    pub fn over(&self, base: &Candidate) -> Candidate {
        match (base, self) {
            (Candidate::Rules(b), Candidate::Rules(p)) => Candidate::Rules(b.merged(p)),
            _ => self.clone(),
        }
    }

    /// The sentence a prompt reads: the rule language's canonical one, or the words.
    pub fn sentence(&self, home: &Home) -> String {
        match self {
            Candidate::Rules(p) => text::render(home, p),
            Candidate::Text(t) => t.to_string(),
        }
    }

    /// How a list of candidates shows it to a person: its clauses as a person says them, or the
    /// words after the `[text]` mark.
    pub fn describe(&self, home: &Home) -> String {
        match self {
            Candidate::Rules(p) => {
                p.rules().map(|(c, r)| text::spoken_clause(home, c, &r)).collect::<Vec<_>>().join(", ")
            }
            Candidate::Text(t) => format!("{TEXT_TAG} {t}"),
        }
    }

    /// The words of a free-text candidate; `None` for one in the rule language.
    pub fn words(&self) -> Option<&str> {
        match self {
            Candidate::Rules(_) => None,
            Candidate::Text(t) => Some(t),
        }
    }

    /// The sentence as a person reads it, with the `[text]` mark before free text.
    pub fn shown(&self, home: &Home) -> String {
        match self {
            Candidate::Rules(p) => text::spoken(home, p),
            Candidate::Text(_) => self.describe(home),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::testing::*;
    use crate::preference::Rule;

    #[test]
    fn rules_merge_and_free_text_replaces() {
        let home = Home::paper();
        let fruits = Preference::single(FRUITS, Rule::Specific(TOP_LEFT));
        let dairy = Preference::single(DAIRY, Rule::Specific(TOP_RIGHT));
        let both = Candidate::from(dairy).over(&fruits.into());
        assert_eq!(both, Candidate::Rules(fruits.merged(&dairy)));
        let words = Candidate::text("  Everything cold goes low. ");
        assert_eq!(words.over(&both), words);
        assert_eq!(both.over(&words), both);
        assert_eq!(words.describe(home), "[text] Everything cold goes low.");
        assert_eq!(words.shown(home), words.describe(home));
        assert_eq!(Candidate::from(fruits).shown(home), "I want fruits on the left side of the top shelf.");
        assert_eq!((words.kind(), both.kind()), ("text", "rules"));
        assert_eq!(Candidate::from(fruits).describe(home), "fruits on the left side of the top shelf");
    }
}
