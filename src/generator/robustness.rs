//! The `robustness` profile: five groups of what real people do that spec §5's design leaves
//! out. A person slips once or twice while demonstrating (an object put away where their own
//! preference would not put it), shows the robot one demonstration instead of two, or keeps four
//! or five of the five categories by habits other than one fixed place. Says only what each
//! group draws; the drawing is the benchmark's own code (`mod.rs`), the slips `slips.rs`.

use super::{DemoShape, SPEC_DEMOS, Variant, random_benchmark_variant};
use crate::preference::RuleKind;
use crate::rng::Rng;

/// The kinds of rule a category that follows a habit can have.
const HABITS: [RuleKind; 5] =
    [RuleKind::General, RuleKind::Together, RuleKind::NextTo, RuleKind::Except, RuleKind::IfSpace];

/// The profile's groups, named as the dataset's `group` field names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum RobustnessGroup {
    /// A benchmark preference; one placement of the two demonstrations is a slip.
    OneSlip,
    /// A benchmark preference; two placements are slips (in one demonstration or both).
    TwoSlips,
    /// A benchmark preference shown by one demonstration of seven objects.
    OneDemonstration,
    /// Four categories follow habits, each of a kind drawn at random (kinds may repeat).
    FourHabits,
    /// All five categories follow habits.
    FiveHabits,
}

impl RobustnessGroup {
    pub(super) const ALL: [RobustnessGroup; 5] = [
        RobustnessGroup::OneSlip,
        RobustnessGroup::TwoSlips,
        RobustnessGroup::OneDemonstration,
        RobustnessGroup::FourHabits,
        RobustnessGroup::FiveHabits,
    ];

    pub(super) fn name(self) -> &'static str {
        match self {
            RobustnessGroup::OneSlip => "one_slip",
            RobustnessGroup::TwoSlips => "two_slips",
            RobustnessGroup::OneDemonstration => "one_demonstration",
            RobustnessGroup::FourHabits => "four_habits",
            RobustnessGroup::FiveHabits => "five_habits",
        }
    }

    /// The variants of `n` cases in id order.
    pub(super) fn variants(self, rng: &mut Rng, n: usize) -> Vec<Variant> {
        let habits = |rng: &mut Rng, k: usize| Variant::of(&(0..k).map(|_| *rng.pick(&HABITS)).collect::<Vec<_>>());
        (0..n)
            .map(|_| match self {
                RobustnessGroup::FourHabits => habits(rng, 4),
                RobustnessGroup::FiveHabits => habits(rng, 5),
                _ => random_benchmark_variant(rng),
            })
            .collect()
    }

    pub(super) fn demos(self) -> DemoShape {
        match self {
            RobustnessGroup::OneSlip => DemoShape { slips: 1, ..SPEC_DEMOS },
            RobustnessGroup::TwoSlips => DemoShape { slips: 2, ..SPEC_DEMOS },
            RobustnessGroup::OneDemonstration => DemoShape { count: 1, ..SPEC_DEMOS },
            RobustnessGroup::FourHabits | RobustnessGroup::FiveHabits => SPEC_DEMOS,
        }
    }
}
