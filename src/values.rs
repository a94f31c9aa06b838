//! The numbers the command line takes, each with its documented range, checked as the command
//! line is parsed (clap value parsers) so that a bad value is named with its flag before any work
//! starts. The bounds live here once; `--help` states each one in the words its error uses.

/// A range of whole numbers, both ends included.
#[derive(Clone, Copy, Debug)]
pub struct Whole {
    pub min: usize,
    pub max: usize,
}

/// One end of a range of numbers: included or not.
#[derive(Clone, Copy, Debug)]
pub enum End {
    In(f64),
    Out(f64),
}

/// A range of finite numbers.
#[derive(Clone, Copy, Debug)]
pub struct Real {
    pub min: End,
    pub max: End,
}

use End::{In, Out};

pub const EPSILON: Real = Real { min: In(0.0), max: In(1.0) };
/// A share of the best question's information gain.
pub const NEAR_BEST: Real = Real { min: In(0.0), max: Out(1.0) };
pub const ANSWER_NOISE: Real = Real { min: In(0.0), max: Out(0.5) };
/// A probability: a demonstrated placement being a slip.
pub const DEMO_SLIP: Real = Real { min: In(0.0), max: Out(0.5) };
/// A probability: a simulated user's chance of flipping an answer.
pub const NOISE: Real = Real { min: In(0.0), max: In(1.0) };
pub const MAX_QUESTIONS: Whole = Whole { min: 0, max: 100 };
pub const ROBOT_STEP_MS: Whole = Whole { min: 0, max: 60_000 };
/// Feet per half-shelf along one axis of `scan`'s grid (a million feet at most per half-shelf).
pub const GRID: Whole = Whole { min: 1, max: 1_000 };
/// Metres.
pub const MARGIN: Real = Real { min: In(0.0), max: In(0.1) };
pub const REPEATS: Whole = Whole { min: 1, max: 100 };
pub const FRAMES: Whole = Whole { min: 1, max: 100_000 };
pub const IDLE_SECONDS: Real = Real { min: Out(0.0), max: In(600.0) };
/// Search nodes the complete planner may spend (`plan --budget`).
pub const PLAN_BUDGET: Whole = Whole { min: 1, max: 100_000_000 };
pub const INSTANCES: Whole = Whole { min: 1, max: 100 };
pub const PER_GROUP: Whole = Whole { min: 1, max: 1_000 };
pub const PER_LEVEL: Whole = Whole { min: 1, max: 1_000 };
/// A scripted server's time per request.
pub const LATENCY_MS: Whole = Whole { min: 0, max: 60_000 };
/// Candidate preferences asked of a language model per case.
pub const CANDIDATES: Whole = Whole { min: 1, max: 50 };
/// Requests to a language model in flight at once.
pub const IN_FLIGHT: Whole = Whole { min: 1, max: 256 };
/// How many of a dataset's cases `bench --cases` takes (a dataset holds at most this many).
pub const CASES: Whole = Whole { min: 1, max: 100_000 };
/// `bench bridge --plans`.
pub const PLANS: Whole = Whole { min: 1, max: 100_000 };
/// Metres: `bridge serve --pose-tolerance`.
pub const POSE_TOLERANCE: Real = Real { min: In(0.0), max: In(0.2) };
/// Metres: `bridge serve --pose-noise` (the simulator's `MAX_POSE_NOISE`).
pub const POSE_NOISE: Real = Real { min: In(0.0), max: In(0.02) };

impl Whole {
    /// The range in words, as `--help` and errors give it: `from 1 to 100`.
    pub fn describe(self) -> String {
        format!("from {} to {}", self.min, self.max)
    }

    fn expected(self) -> String {
        format!("expected a whole number {}", self.describe())
    }

    /// A number that came from elsewhere (a settings file), checked against the range.
    pub fn check(self, n: u64) -> Result<usize, String> {
        usize::try_from(n).ok().filter(|n| (self.min..=self.max).contains(n)).ok_or_else(|| self.expected())
    }

    pub fn parse(self, text: &str) -> Result<usize, String> {
        text.parse::<u64>().map_err(|_| self.expected()).and_then(|n| self.check(n))
    }

    /// The value parser for a flag of this range.
    pub fn parser(self) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
        move |text| self.parse(text)
    }
}

impl Real {
    /// The range in words, as `--help` and errors give it: `from 0 to 1`, `at least 0 and below 0.5`.
    pub fn describe(self) -> String {
        match (self.min, self.max) {
            (In(a), In(b)) => format!("from {a} to {b}"),
            (min, max) => {
                let low = match min {
                    In(a) => format!("at least {a}"),
                    Out(a) => format!("above {a}"),
                };
                let high = match max {
                    In(b) => format!("at most {b}"),
                    Out(b) => format!("below {b}"),
                };
                format!("{low} and {high}")
            }
        }
    }

    fn contains(self, x: f64) -> bool {
        let low = match self.min {
            In(a) => x >= a,
            Out(a) => x > a,
        };
        let high = match self.max {
            In(b) => x <= b,
            Out(b) => x < b,
        };
        x.is_finite() && low && high
    }

    pub fn parse(self, text: &str) -> Result<f64, String> {
        text.parse::<f64>()
            .ok()
            .filter(|&x| self.contains(x))
            .ok_or_else(|| format!("expected a number {}", self.describe()))
    }

    /// The value parser for a flag of this range.
    pub fn parser(self) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
        move |text| self.parse(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_numbers_are_checked_against_both_ends() {
        assert_eq!(REPEATS.parse("1"), Ok(1));
        assert_eq!(REPEATS.parse("100"), Ok(100));
        for bad in ["0", "101", "-1", "1.5", "", "x", "99999999999999999999999"] {
            assert_eq!(REPEATS.parse(bad), Err("expected a whole number from 1 to 100".into()), "{bad}");
        }
        assert_eq!(MAX_QUESTIONS.parse("0"), Ok(0));
        assert!(ROBOT_STEP_MS.check(u64::MAX).is_err());
    }

    #[test]
    fn numbers_are_finite_and_open_ends_are_excluded() {
        assert_eq!(ANSWER_NOISE.parse("0"), Ok(0.0));
        assert_eq!(ANSWER_NOISE.parse("0.5"), Err("expected a number at least 0 and below 0.5".into()));
        assert_eq!(IDLE_SECONDS.parse("0"), Err("expected a number above 0 and at most 600".into()));
        assert_eq!(IDLE_SECONDS.parse("600"), Ok(600.0));
        for bad in ["nan", "NaN", "inf", "-inf", "-1", "1.01", "", "one"] {
            assert_eq!(EPSILON.parse(bad), Err("expected a number from 0 to 1".into()), "{bad}");
        }
        assert_eq!(EPSILON.parse("1e-3"), Ok(0.001));
    }

    /// Every numeric flag of every command (seeds and scenario indices aside) rejects a huge
    /// value with the range it states in `--help`, and reads `--flag -1` as `--flag=-1`.
    #[test]
    fn every_numeric_flag_states_and_enforces_its_range() {
        use clap::CommandFactory;
        use std::any::TypeId;
        fn visit(cmd: &clap::Command, checked: &mut Vec<String>) {
            let mut lone = cmd.clone().mut_args(|a| a.required(false)).subcommand_required(false);
            lone.build();
            for arg in lone.get_arguments() {
                let ty = arg.get_value_parser().type_id();
                let numeric =
                    [TypeId::of::<usize>(), TypeId::of::<u64>(), TypeId::of::<f64>()].iter().any(|t| ty == *t);
                let name = arg.get_id().as_str();
                if !numeric || ["seed", "scenario"].contains(&name) {
                    continue;
                }
                let flag = format!("--{}", arg.get_long().expect("numeric flags are long"));
                let error = |argv: &[&str]| -> String {
                    let mut argv: Vec<&str> = argv.to_vec();
                    argv.insert(0, cmd.get_name());
                    match lone.clone().try_get_matches_from(&argv) {
                        Ok(_) => panic!("{} {flag}: accepted {:?}", cmd.get_name(), argv),
                        Err(e) => e.to_string(),
                    }
                };
                let huge = error(&[&flag, "99999999999999999999"]);
                let range = huge
                    .split_once("expected a ")
                    .and_then(|(_, rest)| rest.split_once("number "))
                    .map(|(_, rest)| rest.lines().next().unwrap_or(""))
                    .unwrap_or_else(|| panic!("{flag}: {huge}"));
                let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
                assert!(help.contains(range), "{} {flag}: --help '{help}' does not say '{range}'", cmd.get_name());
                assert_eq!(error(&[&flag, "-1"]), error(&[&format!("{flag}=-1")]), "{flag}");
                checked.push(flag);
            }
            for sub in cmd.get_subcommands() {
                visit(sub, checked);
            }
        }
        let mut checked = Vec::new();
        visit(&crate::cli::Cli::command(), &mut checked);
        for flag in ["--epsilon", "--nx", "--nz", "--repeats", "--frames", "--idle-seconds", "--per-group", "--margin"]
        {
            assert!(checked.iter().any(|f| f == flag), "{flag} not checked: {checked:?}");
        }
    }

    #[test]
    fn the_command_line_is_well_formed() {
        use clap::CommandFactory;
        crate::cli::Cli::command().debug_assert();
    }
}
