//! The model's P(yes) calibrated against the engine in the same case, against scripted models on
//! loopback that know the true answers: a timid model (0.6 for a true yes, 0.4 for a true no) is
//! made surer, one that says the opposite of the truth is read the right way round, and with
//! `calibrate` off both are taken as said. The probes cost two requests per question the engine
//! can read, and the health line counts their pairs. `bench calibration` scores the same models:
//! calibrated, both beat what they said.

use std::collections::HashMap;
use std::time::Duration;

use apricot::bench::calibration;
use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::llm::LlmConfig;
use apricot::llm::fault::{FaultServer, Recorded, Reply, Step};
use apricot::preference::text;
use apricot::question::Query;
use apricot::reasoner::embedded::{Embedded, EmbeddedConfig};
use apricot::reasoner::llm::LlmReasoner;
use apricot::reasoner::{Candidate, Context, Question, Reasoner, Role};

/// A free-text candidate whose true answers are those of the first rule candidate.
const WORDS: &str = "Whatever I buy goes where my grandmother kept it.";

fn case() -> Case {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    dataset::load(&path, Home::paper()).unwrap().swap_remove(0)
}

fn ctx(case: &Case) -> Context<'_> {
    Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] }
}

fn block_on<T>(f: impl std::future::Future<Output = T>) -> T {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap().block_on(f)
}

/// Two candidates of the engine's that some of its questions tell apart, the free text, and
/// those questions.
async fn setting(case: &Case) -> (Vec<Candidate>, Vec<Question>) {
    let engine = Embedded::new(EmbeddedConfig::default());
    let space = engine.propose(ctx(case)).await.unwrap();
    for factor in &space.factors {
        let (a, b) = match factor.hypotheses.as_slice() {
            [a, b, ..] => (a.candidate.rules().unwrap(), b.candidate.rules().unwrap()),
            _ => continue,
        };
        let questions = engine.questions(ctx(case), a, b, 3).await.unwrap();
        if !questions.is_empty() {
            return (vec![Candidate::Rules(*a), Candidate::Rules(*b), Candidate::text(WORDS)], questions);
        }
    }
    panic!("no factor with two candidates the engine can ask about");
}

/// The true answer for each (sentence, question): the engine's for the rule candidates, the
/// first rule candidate's for the free text.
async fn truths(case: &Case, candidates: &[Candidate], questions: &[Question]) -> HashMap<(String, String), bool> {
    let engine = Embedded::new(EmbeddedConfig::default());
    let home = Home::paper();
    let rules: Vec<_> = candidates.iter().filter_map(Candidate::rules).collect();
    let mut out = HashMap::new();
    for q in questions {
        let p = engine.p_yes(ctx(case), q, &rules).await.unwrap();
        for (c, p) in candidates.iter().filter(|c| !c.is_text()).zip(&p) {
            out.insert((c.sentence(home), q.text.clone()), *p > 0.5);
        }
        out.insert((WORDS.to_string(), q.text.clone()), p[0] > 0.5);
    }
    out
}

/// A model that answers likelihood prompts with `yes_if_true` when `truth_of(preference,
/// question)` is yes and `1 - yes_if_true` when it is no.
fn model(
    truth_of: impl Fn(&str, &str) -> Option<bool> + Send + Sync,
    yes_if_true: f64,
) -> impl Fn(&Recorded) -> Step + Send + Sync {
    move |req: &Recorded| {
        let asked = req.last_message();
        let line = |head: &str| asked.lines().find_map(|l| l.strip_prefix(head)).unwrap_or("").trim().to_string();
        let reply = match (req.role(), truth_of(&line("Your preference:"), &line("Question:"))) {
            (Some(Role::Likelihood), Some(truth)) => {
                let p = if truth { yes_if_true } else { 1.0 - yes_if_true };
                Reply::text(if p > 0.5 { "Yes" } else { "No" }).with_logprobs(&[("Yes", p), ("No", 1.0 - p)])
            }
            other => Reply::status(400, format!("the scripted model has no answer for {other:?}")),
        };
        reply.into()
    }
}

fn reasoner(server: &FaultServer, calibrate: bool) -> LlmReasoner {
    let config = LlmConfig {
        url: server.url(),
        cache_dir: None,
        timeout: Duration::from_secs(10),
        calibrate,
        ..LlmConfig::default()
    };
    LlmReasoner::new(config, EmbeddedConfig::default()).unwrap()
}

/// The free text's likelihood per question and what the truth says, with the model answering
/// `yes_if_true`, and the reasoner's calibration pairs and likelihood calls.
fn run(yes_if_true: f64, calibrate: bool) -> (Vec<(f64, bool)>, u64, u64, usize) {
    let case = case();
    block_on(async {
        let (candidates, questions) = setting(&case).await;
        let truths = truths(&case, &candidates, &questions).await;
        let known = truths.clone();
        let truth_of = move |p: &str, q: &str| known.get(&(p.to_string(), q.to_string())).copied();
        let server = FaultServer::respond_with(model(truth_of, yes_if_true)).await;
        let reasoner = reasoner(&server, calibrate);
        let got = reasoner.p_yes_many(ctx(&case), &questions, &candidates).await;
        let words: Vec<(f64, bool)> = got
            .into_iter()
            .zip(&questions)
            .map(|(p, q)| (p.unwrap().get(2), truths[&(WORDS.to_string(), q.text.clone())]))
            .collect();
        let health = reasoner.health();
        (words, health.calibration_pairs, reasoner.usage().role(Role::Likelihood).calls, questions.len())
    })
}

#[test]
fn a_timid_model_is_made_surer_by_what_it_said_about_the_engines_candidates() {
    let (words, pairs, calls, n) = run(0.6, true);
    assert_eq!(pairs, 2 * n as u64, "one candidate answering yes and one no per question");
    assert_eq!(calls, 3 * n as u64, "the free text and two probes per question");
    for (p, truth) in words {
        // Surer than the 0.6 / 0.4 it said, on the side of the truth.
        if truth {
            assert!(p > 0.7, "{p}");
        } else {
            assert!(p < 0.3, "{p}");
        }
    }
}

#[test]
fn a_model_that_says_the_opposite_is_read_the_right_way_round() {
    let (words, _, _, _) = run(0.1, true);
    for (p, truth) in words {
        assert_eq!(p > 0.5, truth, "{p}");
    }
}

#[test]
fn with_calibration_off_the_model_is_taken_as_said_and_not_probed() {
    let (timid, pairs, calls, n) = run(0.6, false);
    assert_eq!((pairs, calls), (0, n as u64));
    for (p, truth) in timid {
        assert!((p - if truth { 0.6 } else { 0.4 }).abs() < 1e-9, "{p}");
    }
    let (opposite, _, _, _) = run(0.1, false);
    for (p, truth) in opposite {
        assert_eq!(p > 0.5, !truth, "{p}");
    }
}

/// The true answer for a sentence in the rule language, as the engine's questions mean it.
fn engine_truth(preference: &str, question: &str) -> Option<bool> {
    let home = Home::paper();
    Query::parse(home, question)?.truth_for(home, &text::parse(home, preference).ok()?)
}

#[test]
fn the_bench_scores_a_timid_and_an_opposite_model_better_calibrated_than_as_said() {
    let case = case();
    let home = Home::paper();
    block_on(async {
        let timid = FaultServer::respond_with(model(engine_truth, 0.6)).await;
        let report = calibration::measure(home, std::slice::from_ref(&case), &reasoner(&timid, true)).await.unwrap();
        assert!(report.said.pairs >= 4 && report.unanswered == 0, "{report}");
        assert_eq!(report.said.right, 1.0, "{report}");
        assert!(report.calibrated.brier < report.said.brier, "{report}");
        assert!(report.slopes.iter().all(|s| *s > 1.0), "too timid: {report}");
        let opposite = FaultServer::respond_with(model(engine_truth, 0.2)).await;
        let report = calibration::measure(home, &[case], &reasoner(&opposite, true)).await.unwrap();
        assert_eq!(report.said.right, 0.0, "{report}");
        assert!(report.calibrated.right > 0.5 && report.calibrated.log_loss < report.said.log_loss, "{report}");
        assert!(report.slopes.iter().all(|s| *s < 0.0), "the wrong way round: {report}");
    });
}
