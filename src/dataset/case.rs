//! Test cases as the engine sees them: demonstrations (before and after) and scenarios (before
//! only), with objects resolved against the catalog. The ground-truth sentence travels with the
//! case for evaluators; the learner is handed demonstrations and a scenario, never the case.

use crate::fridge::{FridgeState, ObjectId};
use crate::preference::{Preference, text};

/// The benchmark's five groups (spec §5), named as the dataset's `type` field names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Group {
    SpecificLocation,
    GeneralLocation,
    RelativePosition,
    SubcategoryException,
    Conditional,
}

impl Group {
    pub const ALL: [Group; 5] = [
        Group::SpecificLocation,
        Group::GeneralLocation,
        Group::RelativePosition,
        Group::SubcategoryException,
        Group::Conditional,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Group::SpecificLocation => "specific_location",
            Group::GeneralLocation => "general_location",
            Group::RelativePosition => "relative_position",
            Group::SubcategoryException => "subcategory_exception",
            Group::Conditional => "conditional",
        }
    }

    pub fn parse(text: &str) -> Option<Group> {
        Group::ALL.into_iter().find(|g| g.name() == text.trim())
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Demonstration {
    /// In the order the person placed them.
    pub objects_to_put_away: Vec<ObjectId>,
    pub initial: FridgeState,
    pub final_state: FridgeState,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub objects_to_put_away: Vec<ObjectId>,
    pub initial: FridgeState,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub id: String,
    /// The file's `type`: the benchmark group the case was drawn for, when it says.
    pub kind: Option<Group>,
    /// The file's `group`: a finer label for reports (a generator profile's group), when it says.
    pub label: Option<String>,
    /// The answer key. A household's own case has none: it can be learned and planned, not judged.
    pub gt_preference: Option<String>,
    pub demonstrations: Vec<Demonstration>,
    pub scenarios: Vec<Scenario>,
}

/// Why a case cannot say what its person wants.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TruthError {
    #[error("case {0} has no gt_preference (answer key), so it cannot be judged")]
    Missing(String),
    #[error(transparent)]
    Unreadable(#[from] text::ParseError),
}

impl Case {
    /// The ground truth as rules. For evaluators and simulated users only.
    pub fn ground_truth(&self, home: &crate::fridge::Home) -> Result<Preference, TruthError> {
        let sentence = self.gt_preference.as_deref().ok_or_else(|| TruthError::Missing(self.id.clone()))?;
        Ok(text::parse(home, sentence)?)
    }

    /// The name reports group the case under: its label, else its type, else `unlabelled`.
    pub fn group_name(&self) -> &str {
        self.label.as_deref().or(self.kind.map(Group::name)).unwrap_or("unlabelled")
    }

    /// Every fridge state the case shows: each demonstration's before and after, then each
    /// scenario's start.
    pub fn states(&self) -> impl Iterator<Item = &FridgeState> {
        self.demonstrations
            .iter()
            .flat_map(|d| [&d.initial, &d.final_state])
            .chain(self.scenarios.iter().map(|s| &s.initial))
    }
}

impl Demonstration {
    /// The person's placements as a plan: each object put away, in order, at the half-shelf
    /// where the final state shows it newly standing. Fails (naming the object) when the final
    /// state does not show it, which makes the demonstration impossible to replay.
    pub fn as_plan(&self, home: &crate::fridge::Home) -> Result<crate::plan::SemanticPlan, String> {
        use crate::fridge::Region;
        let mut extra = vec![vec![0usize; home.layout.len()]; home.catalog.len()];
        for (l, it) in self.final_state.items() {
            extra[it.object.0 as usize][l.index()] += 1;
        }
        for (l, it) in self.initial.items() {
            let slot = &mut extra[it.object.0 as usize][l.index()];
            *slot = slot.saturating_sub(1);
        }
        let mut actions = Vec::with_capacity(self.objects_to_put_away.len());
        for &object in &self.objects_to_put_away {
            let counts = &mut extra[object.0 as usize];
            let Some(l) = home.places().find(|l| counts[l.index()] > 0) else {
                return Err(format!("'{}' is put away but the final state does not show it", home.name(object)));
            };
            counts[l.index()] -= 1;
            actions.push(crate::plan::Action { object, region: Region::Specific(l) });
        }
        Ok(crate::plan::SemanticPlan { actions })
    }
}

/// The naive guess, per category: the half-shelves where the demonstrations' final states most
/// often show it, ties kept (empty when it never shows). The engine takes the first in canonical
/// order; the generator tries every tie when it checks that a scenario defeats the guess.
pub fn naive_guess(home: &crate::fridge::Home, demos: &[Demonstration]) -> Vec<crate::fridge::LocationSet> {
    let mut counts = vec![vec![0usize; home.layout.len()]; home.taxonomy().len()];
    for (l, it) in demos.iter().flat_map(|d| d.final_state.items()) {
        counts[home.category(it.object).index()][l.index()] += 1;
    }
    counts
        .into_iter()
        .map(|row| {
            let best = row.iter().copied().max().unwrap_or(0);
            home.places().filter(|l| best > 0 && row[l.index()] == best).collect()
        })
        .collect()
}
