//! The `households` profile: five groups that break spec §5's design the way real households
//! do (several kinds of special rule in one preference, two categories sharing a half-shelf,
//! three special categories of one kind, scenarios not chosen to discriminate, sparse
//! demonstrations). Says only what each group draws: its cases' variants, the demonstrations'
//! size and whether scenarios discriminate. The drawing is the benchmark's own code (`mod.rs`).

use super::{DemoShape, SPEC_DEMOS, Variant, random_benchmark_variant};
use crate::preference::RuleKind;
use crate::rng::Rng;

/// The kinds of rule a special category can have.
const SPECIAL_KINDS: [RuleKind; 5] =
    [RuleKind::General, RuleKind::Together, RuleKind::NextTo, RuleKind::Except, RuleKind::IfSpace];

/// Four or five objects in each final state, two or three of them put away; a category may be
/// missing from both demonstrations.
const SPARSE_DEMOS: DemoShape = DemoShape { objects: (4, 5), put_away: (2, 3), every_category: false, ..SPEC_DEMOS };

/// The profile's groups, named as the dataset's `group` field names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum HouseholdGroup {
    /// Two or three special categories, each with a different kind of rule.
    MixedKinds,
    /// Two plain categories on one half-shelf; every other case also one special category.
    SharedHomes,
    /// Three special categories with rules of one kind.
    ThreeOfAKind,
    /// A benchmark preference; the scenario is any that has a witness.
    RandomScenarios,
    /// A benchmark preference; demonstrations of four or five objects.
    SparseDemonstrations,
}

impl HouseholdGroup {
    pub(super) const ALL: [HouseholdGroup; 5] = [
        HouseholdGroup::MixedKinds,
        HouseholdGroup::SharedHomes,
        HouseholdGroup::ThreeOfAKind,
        HouseholdGroup::RandomScenarios,
        HouseholdGroup::SparseDemonstrations,
    ];

    pub(super) fn name(self) -> &'static str {
        match self {
            HouseholdGroup::MixedKinds => "mixed_kinds",
            HouseholdGroup::SharedHomes => "shared_homes",
            HouseholdGroup::ThreeOfAKind => "three_of_a_kind",
            HouseholdGroup::RandomScenarios => "random_scenarios",
            HouseholdGroup::SparseDemonstrations => "sparse_demonstrations",
        }
    }

    /// The variants of `n` cases in id order. Where a group fixes proportions (half with a
    /// special rule, each kind in turn) the order is shuffled, so that an id says nothing.
    pub(super) fn variants(self, rng: &mut Rng, n: usize) -> Vec<Variant> {
        let mut order: Vec<Variant> = match self {
            HouseholdGroup::MixedKinds => (0..n)
                .map(|_| {
                    let mut kinds = SPECIAL_KINDS;
                    rng.shuffle(&mut kinds);
                    Variant::of(&kinds[..2 + rng.below(2)])
                })
                .collect(),
            HouseholdGroup::SharedHomes => (0..n)
                .map(|i| {
                    let specials = if i % 2 == 0 { vec![*rng.pick(&SPECIAL_KINDS)] } else { Vec::new() };
                    Variant { specials, shared_home: true }
                })
                .collect(),
            HouseholdGroup::ThreeOfAKind => {
                (0..n).map(|i| Variant::of(&[SPECIAL_KINDS[i % SPECIAL_KINDS.len()]; 3])).collect()
            }
            HouseholdGroup::RandomScenarios | HouseholdGroup::SparseDemonstrations => {
                return (0..n).map(|_| random_benchmark_variant(rng)).collect();
            }
        };
        rng.shuffle(&mut order);
        order
    }

    pub(super) fn demos(self) -> DemoShape {
        match self {
            HouseholdGroup::SparseDemonstrations => SPARSE_DEMOS,
            _ => SPEC_DEMOS,
        }
    }

    pub(super) fn discriminating(self) -> bool {
        self != HouseholdGroup::RandomScenarios
    }
}
