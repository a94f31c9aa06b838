//! The speed benchmark: wall-clock time of the learner's three steps with the default embedded
//! reasoner (the `apricot` method's configuration), on each case's first scenario:
//!
//! * `Session::prepare`: candidates, plan library, rewards, questions and answer likelihoods;
//! * `Session::next_question` on the freshly prepared session: the termination test plus the
//!   information gain of every remaining question (a fresh session has them all remaining);
//! * `Session::answer` with a fixed answer (yes) to the question chosen: the posterior update
//!   and the extension of the plan library.
//!
//! next_question and answer are timed on a clone of the prepared session, so every sample starts
//! from the same state; only the call is timed, never the clone or the drop. Percentiles are
//! nearest-rank over all samples of all cases. The sizes that drive the cost are reported with
//! the timings. A measurement tool, not a test: the tests below check counts and sizes only.

use std::hint::black_box;
use std::time::{Duration, Instant};

use super::methods::Method;
use crate::dataset::Case;
use crate::fridge::Home;
use crate::learner::{Answer, LearnerConfig, Session};
use crate::reasoner::embedded::EmbeddedConfig;
use crate::reasoner::{Context, Reasoner, ReasonerError};
use crate::words::count;
use crate::world::{World, grounding};

/// Timed next_question calls per case and repeat.
pub const NEXT_QUESTION_SAMPLES: usize = 20;
/// Timed answer calls per case and repeat.
pub const ANSWER_SAMPLES: usize = 5;
/// Timed groundings per case and repeat.
pub const GROUND_SAMPLES: usize = 5;

/// One measurement over all its samples, in microseconds. All zero when `count` is 0.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timing {
    pub count: usize,
    pub median_us: f64,
    pub p90_us: f64,
    pub max_us: f64,
    /// The largest per-case minimum: the slowest case timed at its best, which a descheduled
    /// sample cannot inflate (unlike `max_us` on a busy machine).
    pub slowest_case_min_us: f64,
    pub slowest_case: String,
}

/// Samples of one step, all cases together, plus each case's fastest sample.
#[derive(Default)]
struct Samples {
    all: Vec<Duration>,
    case_min: Vec<(String, Duration)>,
}

impl Samples {
    fn case(&mut self, id: &str, samples: &[Duration]) {
        if let Some(&min) = samples.iter().min() {
            self.all.extend_from_slice(samples);
            self.case_min.push((id.to_string(), min));
        }
    }

    fn timing(mut self) -> Timing {
        if self.all.is_empty() {
            return Timing::default();
        }
        let samples = &mut self.all;
        samples.sort_unstable();
        let n = samples.len();
        // Nearest rank: the smallest sample with at least a fraction p of all samples at or below it.
        let rank = |p: f64| samples[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        let (slowest_case, slowest) = self.case_min.iter().max_by_key(|(_, d)| *d).cloned().unwrap_or_default();
        Timing {
            count: n,
            median_us: us(rank(0.5)),
            p90_us: us(rank(0.9)),
            max_us: us(samples[n - 1]),
            slowest_case_min_us: us(slowest),
            slowest_case,
        }
    }
}

/// Mean and maximum of a size over the cases (or, per factor, over all factors of all cases).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Size {
    pub mean: f64,
    pub max: usize,
}

impl Size {
    fn of(values: &[usize]) -> Size {
        if values.is_empty() {
            return Size::default();
        }
        Size {
            mean: values.iter().sum::<usize>() as f64 / values.len() as f64,
            max: values.iter().copied().max().unwrap_or(0),
        }
    }
}

/// The sizes of one case's prepared session.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSizes {
    pub id: String,
    pub hypotheses: usize,
    pub max_hypotheses_per_factor: usize,
    pub questions: usize,
    pub plans: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SpeedReport {
    /// Cases measured (those with at least one scenario).
    pub cases: usize,
    /// Cases skipped because they have no scenario.
    pub skipped: usize,
    pub repeats: usize,
    /// Cases whose prepared session asks a question (next_question returns Some).
    pub asking_cases: usize,
    pub prepare: Timing,
    /// next_question samples that chose a question (the information-gain computation ran).
    pub next_question: Timing,
    /// next_question samples that returned None (the termination test said stop).
    pub next_question_stopped: Timing,
    /// answer(yes) to the question chosen, on asking cases only.
    pub answer: Timing,
    /// Grounding the ground truth's semantic plan for the scenario by beam search (beam 10,
    /// 10 positions per region), on cases whose scenario states have positions.
    pub ground: Timing,
    /// Sizes of the prepared session, per case.
    pub factors: Size,
    /// Per factor, over all factors of all cases.
    pub hypotheses_per_factor: Size,
    /// Groups of hypotheses leading to the same plan, per factor, over all factors of all cases.
    pub groups_per_factor: Size,
    /// Hypotheses summed over a case's factors.
    pub hypotheses: Size,
    pub questions: Size,
    /// Plans in the library after prepare.
    pub plans: Size,
    /// Plans in the library after the timed answer (asking cases only).
    pub plans_after_answer: Size,
    /// Every measured case's sizes, in dataset order.
    pub per_case: Vec<CaseSizes>,
}

impl SpeedReport {
    pub fn table(&self) -> String {
        let profile = if cfg!(debug_assertions) { "debug" } else { "release" };
        let mut out = format!(
            "speed: {} (first scenario each{}), repeats = {}, method apricot (embedded reasoner, default configuration), {} build\n\
             prepared sessions that ask a question: {} of {}\n\n",
            count(self.cases, "case"),
            if self.skipped > 0 {
                format!("; {} without a scenario skipped", count(self.skipped, "case"))
            } else {
                String::new()
            },
            self.repeats,
            profile,
            self.asking_cases,
            self.cases,
        );
        out += &format!(
            "{:<40} {:>7} {:>11} {:>11} {:>11}   {}\n",
            "step", "samples", "median µs", "p90 µs", "max µs", "slowest case, its fastest sample"
        );
        let rows = [
            ("Session::prepare", &self.prepare),
            ("Session::next_question (chose one)", &self.next_question),
            ("Session::next_question (stopped)", &self.next_question_stopped),
            ("Session::answer (yes, chosen question)", &self.answer),
            ("world::ground (beam 10, 10 per region)", &self.ground),
        ];
        for (name, t) in rows {
            if t.count == 0 {
                out += &format!("{name:<40} {:>7} {:>11} {:>11} {:>11}   -\n", 0, "-", "-", "-");
            } else {
                let sizes = match self.per_case.iter().find(|c| c.id == t.slowest_case) {
                    Some(c) => format!(
                        ": {}, {}, {}",
                        count(c.hypotheses, "hypothesis"),
                        count(c.questions, "question"),
                        count(c.plans, "plan")
                    ),
                    None => String::new(),
                };
                out += &format!(
                    "{name:<40} {:>7} {:>11.1} {:>11.1} {:>11.1}   {:.1} µs (case {}{sizes})\n",
                    t.count, t.median_us, t.p90_us, t.max_us, t.slowest_case_min_us, t.slowest_case
                );
            }
        }
        out += &format!("\n{:<40} {:>7} {:>11}\n", "size (prepared session)", "mean", "max");
        let sizes = [
            ("factors per case", self.factors),
            ("hypotheses per factor", self.hypotheses_per_factor),
            ("groups per factor", self.groups_per_factor),
            ("hypotheses per case (all factors)", self.hypotheses),
            ("questions per case", self.questions),
            ("plans in library", self.plans),
            ("plans in library after one answer", self.plans_after_answer),
        ];
        for (name, s) in sizes {
            out += &format!("{name:<40} {:>7.1} {:>11}\n", s.mean, s.max);
        }
        out
    }
}

/// Times prepare `repeats` times per case, next_question `NEXT_QUESTION_SAMPLES × repeats` times
/// and answer `ANSWER_SAMPLES × repeats` times, each on the case's first scenario.
pub async fn measure(home: &Home, cases: &[Case], repeats: usize) -> Result<SpeedReport, ReasonerError> {
    let method = Method::Apricot;
    let reasoner = method.reasoner(&EmbeddedConfig::default());
    let config = method.learner(LearnerConfig::default(), 0);
    let repeats = repeats.max(1);

    let (mut prepare, mut chose, mut stopped, mut answer) =
        (Samples::default(), Samples::default(), Samples::default(), Samples::default());
    let mut ground = Samples::default();
    let (mut factors, mut hyps_per_factor, mut groups_per_factor, mut hyps, mut questions, mut plans, mut plans_after) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut measured, mut skipped, mut asking) = (0, 0, 0);
    let mut per_case = Vec::new();

    let bar = super::progress::Progress::new(cases.len());
    for case in cases {
        bar.at(format!("case {}", case.id));
        let Some(scenario) = case.scenarios.first() else {
            skipped += 1;
            continue;
        };
        measured += 1;
        let ctx = Context { home, demonstrations: &case.demonstrations, scenario };

        let mut session = None;
        let mut times = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let start = Instant::now();
            let s = Session::prepare(&reasoner, ctx, config).await?;
            times.push(start.elapsed());
            session = Some(s);
        }
        prepare.case(&case.id, &times);
        let session = session.expect("repeats ≥ 1");

        factors.push(session.factors.len());
        hyps.push(session.factors.iter().map(|f| f.hypotheses.len()).sum());
        for f in &session.factors {
            hyps_per_factor.push(f.hypotheses.len());
            groups_per_factor.push(f.groups.len());
        }
        questions.push(session.questions.len());
        plans.push(session.plans.len());
        per_case.push(CaseSizes {
            id: case.id.clone(),
            hypotheses: *hyps.last().unwrap_or(&0),
            max_hypotheses_per_factor: session.factors.iter().map(|f| f.hypotheses.len()).max().unwrap_or(0),
            questions: session.questions.len(),
            plans: session.plans.len(),
        });

        // The session as it was when a question was chosen: choosing a joined question adds
        // its entry to the session, so the answer must go to that session, not to the prepared one.
        let mut chosen = None;
        let (mut some, mut none) = (Vec::new(), Vec::new());
        for _ in 0..NEXT_QUESTION_SAMPLES * repeats {
            let mut s = session.clone();
            let start = Instant::now();
            let q = black_box(s.next_question());
            let elapsed = start.elapsed();
            if q.is_some() {
                some.push(elapsed)
            } else {
                none.push(elapsed)
            }
            chosen = q.map(|q| (q, s));
        }
        chose.case(&case.id, &some);
        stopped.case(&case.id, &none);

        if let Some((q, asked)) = chosen {
            asking += 1;
            let mut library = 0;
            let mut times = Vec::with_capacity(ANSWER_SAMPLES * repeats);
            for _ in 0..ANSWER_SAMPLES * repeats {
                let mut s = asked.clone();
                let start = Instant::now();
                s.answer(&reasoner, ctx, q, Some(Answer::Yes)).await?;
                times.push(start.elapsed());
                library = s.plans.len();
                drop(s);
            }
            answer.case(&case.id, &times);
            plans_after.push(library);
        }

        if let (Ok(truth), Ok(world)) = (case.ground_truth(home), World::from_state(home, &scenario.initial)) {
            let plan = reasoner.plan(ctx, &truth, None).await?;
            let times: Vec<Duration> = (0..GROUND_SAMPLES * repeats)
                .map(|_| {
                    let start = Instant::now();
                    black_box(grounding::ground(&world, home, &plan, grounding::BEAM, grounding::SAMPLES));
                    start.elapsed()
                })
                .collect();
            ground.case(&case.id, &times);
        }
    }

    Ok(SpeedReport {
        cases: measured,
        skipped,
        repeats,
        asking_cases: asking,
        prepare: prepare.timing(),
        next_question: chose.timing(),
        next_question_stopped: stopped.timing(),
        answer: answer.timing(),
        ground: ground.timing(),
        factors: Size::of(&factors),
        hypotheses_per_factor: Size::of(&hyps_per_factor),
        groups_per_factor: Size::of(&groups_per_factor),
        hypotheses: Size::of(&hyps),
        questions: Size::of(&questions),
        plans: Size::of(&plans),
        plans_after_answer: Size::of(&plans_after),
        per_case,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped dataset (`assets/benchmark-seed1.json`).
    fn shipped_cases() -> Vec<Case> {
        let text = include_str!("../../assets/benchmark-seed1.json");
        crate::dataset::format::parse("assets/benchmark-seed1.json", text, Home::paper())
            .unwrap_or_else(|e| panic!("{e}"))
    }

    fn sane(t: &Timing) -> bool {
        t.count == 0
            || (0.0 <= t.median_us
                && t.median_us <= t.p90_us
                && t.p90_us <= t.max_us
                && t.slowest_case_min_us <= t.max_us
                && !t.slowest_case.is_empty())
    }

    #[test]
    fn measure_counts_samples_and_sizes() {
        let cases = shipped_cases();
        let two = &cases[..2];
        let r = futures::executor::block_on(measure(Home::paper(), two, 1)).unwrap();
        assert_eq!((r.cases, r.skipped, r.repeats), (2, 0, 1));
        assert_eq!(r.prepare.count, 2);
        assert_eq!(
            r.per_case.iter().map(|c| c.id.as_str()).collect::<Vec<_>>(),
            [two[0].id.as_str(), two[1].id.as_str()]
        );
        assert_eq!(r.per_case.iter().map(|c| c.questions).max(), Some(r.questions.max));
        assert_eq!(r.per_case.iter().map(|c| c.max_hypotheses_per_factor).max(), Some(r.hypotheses_per_factor.max));
        assert_eq!(r.next_question.count + r.next_question_stopped.count, 2 * NEXT_QUESTION_SAMPLES);
        // The embedded engine is deterministic: every sample of a case takes the same branch.
        assert_eq!(r.next_question.count, r.asking_cases * NEXT_QUESTION_SAMPLES);
        assert_eq!(r.answer.count, r.asking_cases * ANSWER_SAMPLES);
        for t in [&r.prepare, &r.next_question, &r.next_question_stopped, &r.answer] {
            assert!(sane(t), "{t:?}");
        }
        assert!(r.factors.mean >= 1.0 && r.factors.max >= 1);
        assert!(
            r.hypotheses_per_factor.mean >= 1.0 && r.hypotheses_per_factor.max as f64 >= r.hypotheses_per_factor.mean
        );
        assert!(r.groups_per_factor.mean >= 1.0 && r.groups_per_factor.max <= r.hypotheses_per_factor.max);
        assert!(r.hypotheses.max >= r.hypotheses_per_factor.max);
        assert!(r.plans.mean >= 1.0 && r.plans.max as f64 >= r.plans.mean);
        if r.asking_cases > 0 {
            assert!(r.questions.max >= 1);
            assert!(r.plans_after_answer.max >= 1);
        }
        let table = r.table();
        assert!(table.contains("Session::next_question") && table.contains("questions per case"), "{table}");
    }

    /// The measurement itself: `cargo test --release --lib bench::speed -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn print_speed_table_for_shipped_cases() {
        let cases = shipped_cases();
        let r = futures::executor::block_on(measure(Home::paper(), &cases, 3)).unwrap();
        println!("{}", r.table());
    }
}
