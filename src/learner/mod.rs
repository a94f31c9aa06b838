//! Bayesian active preference learning (the paper's Algorithm 1): beliefs over candidate
//! preferences, a plan library, expected disadvantage for termination, and greedy
//! information-gain question choice (among nearly equally informative questions, the one most
//! likely to end the session). Talks to a `Reasoner`; never to a user directly.

pub mod belief;
mod rewards;
pub mod session;

pub use session::{Outcome, QuestionEntry, Session};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    Yes,
    No,
}

impl Answer {
    pub fn word(self) -> &'static str {
        match self {
            Answer::Yes => "yes",
            Answer::No => "no",
        }
    }

    /// The chance of this answer, given the chance `p_yes` of a yes.
    pub fn chance(self, p_yes: f64) -> f64 {
        match self {
            Answer::Yes => p_yes,
            Answer::No => 1.0 - p_yes,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Selection {
    /// Greedy expected information gain (the paper).
    InfoGain,
    /// Uniformly among the informative questions (a baseline).
    Random { seed: u64 },
}

/// The paper's stopping threshold, chosen by its rule ε ≤ P(θ̂)·x: with N = 5 uniform
/// candidates P(θ̂) ≥ 1/5, and x = 0.35 the least disadvantage of a wrong plan it observed.
pub const PAPER_EPSILON: f64 = 0.07;

/// The same rule for a household's fridge: a wrong plan there usually misplaces one object of
/// the six or so being put away (x = 1/6), and the household prior assumes nothing about how
/// the scenario was chosen, so the learner must itself insure against a special rule it has not
/// seen. Stopping only when a one-object error has at most a 9% chance gives ε = 0.09 / 6 =
/// 0.015: over five generated sets of each profile, the largest ε tried that keeps both at 97% or
/// more (docs/benchmark.md shows the trade-off).
pub const DEFAULT_EPSILON: f64 = 0.015;

/// The most questions in one case. Consistent answers seldom come near it (of the 1,000 cases
/// of ten generated sets, 5 asked 10 or more and none more than 14); it binds when answers
/// contradict each other, and then more questions are how the learner finds the slip. With one
/// answer in ten flipped, a cap of 10 stopped 23 of 600 runs of the shipped households set
/// there with a wrong plan; 20 is the smallest cap tried (10, 15, 20, 30) past which accuracy
/// no longer rose (docs/engine.md).
pub const DEFAULT_MAX_QUESTIONS: usize = 20;

/// Questions within 15% of the most informative one's gain count as nearly as informative; among
/// them the learner asks the one most likely to end the session (docs/engine.md).
pub const NEAR_BEST: f64 = 0.15;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LearnerConfig {
    /// Stop once some plan's expected disadvantage is at most this.
    pub epsilon: f64,
    pub max_questions: usize,
    /// Questions generated per pair of candidate groups.
    pub questions_per_pair: usize,
    /// Ask from every question that tells some of a factor's candidates apart, when the back end
    /// can list them (the embedded engine's whole question language), rather than only from the
    /// questions written for each pair of groups' representatives (the paper's way).
    pub every_question: bool,
    pub selection: Selection,
    /// Whether a question may ask about two or three categories at once ("Do your A always go on
    /// X and your B always on Y, whatever else is in the fridge?").
    pub join_questions: bool,
    /// Among the questions whose information gain is within this share of the best one's, ask
    /// the one most likely to let the learner stop after its answer (0: always the most
    /// informative, the paper's choice).
    pub near_best: f64,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig {
            epsilon: DEFAULT_EPSILON,
            max_questions: DEFAULT_MAX_QUESTIONS,
            questions_per_pair: usize::MAX,
            every_question: true,
            selection: Selection::InfoGain,
            join_questions: true,
            near_best: NEAR_BEST,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    Confident { expected_disadvantage: f64, epsilon: f64 },
    QuestionCap { asked: usize, expected_disadvantage: f64 },
    NothingToAsk { expected_disadvantage: f64 },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            StopReason::Confident { expected_disadvantage, epsilon } => {
                write!(f, "confident: expected disadvantage {expected_disadvantage:.3} ≤ ε = {epsilon}")
            }
            StopReason::QuestionCap { asked, expected_disadvantage } => {
                write!(
                    f,
                    "question limit reached after {} (expected disadvantage {expected_disadvantage:.3})",
                    crate::words::count(asked, "question")
                )
            }
            StopReason::NothingToAsk { expected_disadvantage } => {
                write!(
                    f,
                    "no question left that could change the plan (expected disadvantage {expected_disadvantage:.3})"
                )
            }
        }
    }
}
