//! The cases a console session can go on to: the file its case came from (or the bundled set),
//! and where in it the session is. After a plan finishes, `n` starts the next scenario of the
//! same case if it has one, else the first scenario of the file's next case; after the file's
//! last case there is nothing next (no wrapping: the operator is told it was the last).

use std::sync::Arc;

use crate::dataset::Case;

/// Where the cases come from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// The dataset built into the binary: the journal names its cases by id alone.
    Bundled,
    /// A case file, as given (the journal makes it absolute).
    File(String),
}

/// The cases of one source, in its order (by id), and the session's case among them.
#[derive(Clone, Debug)]
pub struct Series {
    pub source: Source,
    pub cases: Arc<[Case]>,
    pub index: usize,
}

/// A case of the series and one of its scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    pub index: usize,
    pub scenario: usize,
}

impl Series {
    /// `index` is the session's case (one past the end is taken as the last).
    pub fn new(source: Source, cases: Vec<Case>, index: usize) -> Series {
        let index = index.min(cases.len().saturating_sub(1));
        Series { source, cases: cases.into(), index }
    }

    /// A series of one case from the bundled set (tests and benchmarks): only its own other
    /// scenarios come after it.
    pub fn single(case: Case) -> Series {
        Series::new(Source::Bundled, vec![case], 0)
    }

    /// What comes after `scenario` of the session's case, if anything.
    pub fn next(&self, scenario: usize) -> Option<Step> {
        let case = self.cases.get(self.index)?;
        if scenario + 1 < case.scenarios.len() {
            return Some(Step { index: self.index, scenario: scenario + 1 });
        }
        // A case without scenarios cannot be started: the next one that has some.
        (self.index + 1..self.cases.len())
            .find(|&i| !self.cases[i].scenarios.is_empty())
            .map(|index| Step { index, scenario: 0 })
    }

    /// The series at `step`'s case.
    pub fn at(&self, step: Step) -> Series {
        Series { index: step.index.min(self.cases.len().saturating_sub(1)), ..self.clone() }
    }

    /// Where the cases come from, in words ("assets/x.json", "the bundled set").
    pub fn from_where(&self) -> String {
        match &self.source {
            Source::Bundled => "the bundled set".into(),
            Source::File(file) => file.clone(),
        }
    }

    /// `step` in words, for the log: "case 43 (2 of 100 in the bundled set)", "scenario 2 of case 7".
    pub fn describe(&self, step: Step) -> String {
        let Some(case) = self.cases.get(step.index) else { return "no case".into() };
        if step.index == self.index {
            return format!("scenario {} of case {}", step.scenario, case.id);
        }
        format!("case {} ({} of {} in {})", case.id, step.index + 1, self.cases.len(), self.from_where())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Home;

    fn cases(n: usize) -> Vec<Case> {
        let text = include_str!("../../assets/benchmark-seed1.json");
        let mut all = crate::dataset::format::parse("bundled", text, Home::paper()).unwrap();
        all.truncate(n);
        all
    }

    #[test]
    fn next_is_the_cases_next_scenario_then_the_next_case_and_nothing_after_the_last() {
        let mut cs = cases(3);
        let extra = cs[0].scenarios[0].clone();
        cs[0].scenarios.push(extra);
        let s = Series::new(Source::File("f.json".into()), cs, 0);
        assert_eq!(s.next(0), Some(Step { index: 0, scenario: 1 }));
        assert_eq!(s.next(1), Some(Step { index: 1, scenario: 0 }));
        let last = s.at(Step { index: 2, scenario: 0 });
        assert_eq!(last.next(0), None);
        assert_eq!(Series::single(cases(1).remove(0)).next(0), None);
        let second = s.describe(Step { index: 1, scenario: 0 });
        assert!(second.contains("2 of 3 in f.json"), "{second}");
    }
}
