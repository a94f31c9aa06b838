//! The language-model reasoner against a scripted server on loopback: its candidates are read
//! into the rule language (directly, or through the model's read role), weighed by the
//! evidence, and learned from exactly; a case costs a handful of requests, a rerun none (the
//! cache); garbage falls back to the engine's own candidates; a server fault is an error that
//! names the role and its kind. (Free-text candidates: `tests/llm_free_text.rs`.)

use std::time::Duration;

use crate::common::paper::*;
use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::learner::{LearnerConfig, Session};
use apricot::llm::LlmConfig;
use apricot::llm::fault::{FaultServer, Reply};
use apricot::preference::text;
use apricot::reasoner::embedded::EmbeddedConfig;
use apricot::reasoner::llm::LlmReasoner;
use apricot::reasoner::{Context, ErrorKind, Reasoner, Role};

fn case() -> Case {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    dataset::load(&path, Home::paper()).unwrap().swap_remove(0)
}

fn config(url: &str, cache: Option<std::path::PathBuf>) -> LlmConfig {
    LlmConfig { url: url.into(), cache_dir: cache, timeout: Duration::from_secs(10), ..LlmConfig::default() }
}

/// The case's truth and four variants, as the model might propose them.
fn proposals(case: &Case) -> Vec<String> {
    let home = apricot::fridge::Home::paper();
    let truth = case.ground_truth(home).unwrap();
    let mut out = vec![text::render(home, &truth)];
    for (i, (c, _)) in truth.rules().enumerate().take(4) {
        let other = PLACES[(i + 2) % 6];
        out.push(text::render(home, &truth.with(c, apricot::preference::Rule::Specific(other))));
    }
    out
}

fn answer(preferences: &[String]) -> Reply {
    Reply::text(serde_json::json!({ "preferences": preferences }).to_string())
}

fn block_on<T>(f: impl std::future::Future<Output = T>) -> T {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap().block_on(f)
}

#[test]
fn candidates_in_the_rule_language_cost_one_request_and_a_rerun_none() {
    let home = apricot::fridge::Home::paper();
    let case = case();
    let cache = std::env::temp_dir().join(format!("apricot-llm-reasoner-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&cache);
    let said = proposals(&case);
    block_on(async {
        let server = FaultServer::start([answer(&said)]).await;
        let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
        for run in 0..2 {
            let reasoner =
                LlmReasoner::new(config(&server.url(), Some(cache.clone())), EmbeddedConfig::default()).unwrap();
            let session = Session::prepare(&reasoner, ctx, LearnerConfig::default()).await.unwrap();
            assert_eq!(session.factors.len(), 1, "one factor of whole candidates");
            let truth = case.ground_truth(home).unwrap();
            assert!(session.factors[0].hypotheses.contains(&truth.into()), "the truth is among the candidates");
            assert_eq!(reasoner.fallbacks(), 0);
            let usage = reasoner.usage();
            if run == 0 {
                assert_eq!(usage.role(Role::Propose).calls, 1);
            } else {
                assert_eq!((usage.total().calls, usage.role(Role::Propose).cache_hits), (0, 1), "a rerun is free");
            }
        }
        assert_eq!(server.count(), 1);
    });
    let _ = std::fs::remove_dir_all(&cache);
}

#[test]
fn a_candidate_in_other_words_is_read_by_the_model_and_one_it_can_neither_say_nor_plan_for_is_dropped() {
    let home = apricot::fridge::Home::paper();
    let case = case();
    let truth = case.ground_truth(home).unwrap();
    let clauses: Vec<String> = truth.rules().map(|(c, r)| text::render_clause(home, c, &r)).collect();
    block_on(async {
        let server = FaultServer::respond_with(move |req| {
            let asked = req.last_message().to_string();
            if asked.contains("candidate preferences") || asked.contains("Demonstration 1") {
                answer(&["Everything goes wherever I saw it go, roughly.".into(), "I like a tidy fridge.".into()])
                    .into()
            } else if asked.contains("tidy") {
                Reply::text(r#"{"clauses": []}"#).into()
            } else {
                Reply::text(serde_json::json!({ "clauses": clauses }).to_string()).into()
            }
        })
        .await;
        let reasoner = LlmReasoner::new(config(&server.url(), None), EmbeddedConfig::default()).unwrap();
        let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
        let session = Session::prepare(&reasoner, ctx, LearnerConfig::default()).await.unwrap();
        assert_eq!(session.factors[0].hypotheses, vec![truth.into()]);
        let usage = reasoner.usage();
        assert_eq!((usage.role(Role::Propose).calls, usage.role(Role::Read).calls), (1, 2));
        // The tidy fridge stayed free text, but the model answered its plan with clauses, three times.
        assert_eq!((usage.role(Role::Plan).calls, reasoner.unplannable()), (3, 1));
    });
}

#[test]
fn garbage_falls_back_to_the_engines_candidates_and_a_dead_server_is_a_transport_error() {
    let case = case();
    block_on(async {
        let nonsense = answer(&["The moon is made of cheese.".into()]);
        let read_nothing = Reply::text(r#"{"clauses": []}"#);
        // Kept as free text, the cheese moon gets three plans that place nothing it was asked to.
        let no_plan = Reply::text(r#"{"placements": [{"object": "moon", "location": "sky"}]}"#);
        let server = FaultServer::start([nonsense, read_nothing, no_plan.clone(), no_plan.clone(), no_plan]).await;
        let reasoner = LlmReasoner::new(config(&server.url(), None), EmbeddedConfig::default()).unwrap();
        let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
        let session = Session::prepare(&reasoner, ctx, LearnerConfig::default()).await.unwrap();
        assert_eq!((reasoner.fallbacks(), reasoner.unplannable()), (1, 1));
        assert_eq!(session.factors.len(), 5, "the engine's per-category factors");

        let dead = LlmReasoner::new(config("http://127.0.0.1:9/v1", None), EmbeddedConfig::default()).unwrap();
        let err = match Session::prepare(&dead, ctx, LearnerConfig::default()).await {
            Ok(_) => panic!("a dead server gave candidates"),
            Err(e) => e,
        };
        assert_eq!((err.role, err.kind), (Some(Role::Propose), ErrorKind::Transport), "{err}");
    });
}

#[test]
fn a_back_end_that_cannot_be_set_up_is_no_roles_failure() {
    let Err(err) = LlmReasoner::new(config("", None), EmbeddedConfig::default()) else {
        panic!("a reasoner with no URL was set up");
    };
    assert_eq!((err.role, err.kind), (None, ErrorKind::Configuration), "{err}");
    assert!(err.to_string().starts_with("no language model URL is set"), "not blamed on propose: {err}");
}

#[test]
fn preparing_costs_a_few_concurrent_requests_and_a_rerun_none() {
    // `apricot bench llm` with a short latency: what it counts, not how long it takes.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    let cases: Vec<Case> = dataset::load(&path, Home::paper()).unwrap().into_iter().take(3).collect();
    let cache = std::env::temp_dir().join(format!("apricot-bench-llm-test-{}", std::process::id()));
    let rows =
        block_on(apricot::bench::llm::measure(Home::paper(), &cases, Duration::from_millis(20), 5, 8, &cache)).unwrap();
    let _ = std::fs::remove_dir_all(&cache);
    assert_eq!(rows.len(), 3);
    for r in &rows {
        // One proposal, then each of the five candidates read by the model, all at once.
        assert_eq!(r.calls, 6, "case {}", r.id);
        assert!(r.peak_in_flight >= 2, "the reads run concurrently: {}", r.peak_in_flight);
        assert_eq!(r.rerun_calls, 0, "a rerun is served by the cache");
        assert!(r.candidates >= 1);
    }
    let table = apricot::bench::llm::table(&rows, Duration::from_millis(20));
    assert!(table.contains("rerun calls in all: 0"), "{table}");
}

#[test]
fn a_proposal_still_unreadable_after_the_reasks_falls_back_to_the_engine() {
    let case = case();
    block_on(async {
        let broken = Reply::text(r#"```json { "preferences": [ { "id": 1 "name": "fruits" } ] }"#);
        let server = FaultServer::start([broken.clone(), broken.clone(), broken]).await;
        let reasoner = LlmReasoner::new(config(&server.url(), None), EmbeddedConfig::default()).unwrap();
        let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
        let session = Session::prepare(&reasoner, ctx, LearnerConfig::default()).await.unwrap();
        assert_eq!(server.count(), 3, "the proposal and two re-asks");
        assert_eq!(reasoner.fallbacks(), 1);
        assert_eq!(session.factors.len(), 5, "the engine's per-category factors");
    });
}
