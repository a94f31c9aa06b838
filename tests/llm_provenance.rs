//! Where the candidates came from, against scripted servers on loopback: a model that answers
//! only prose is reported as the engine standing in, in every `results.json` record, in the
//! bench table and in `learn`'s transcript, and its cases count as failures unless
//! `--allow-fallback`; a model that speaks only of fruits has the engine's four completed
//! categories on record, and with `--llm-complete off` its candidates are learned from as said.

use std::path::Path;
use std::time::Duration;

use apricot::bench::Method;
use apricot::bench::report::CaseRecord;
use apricot::bench::solve_chosen;
use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::learner::LearnerConfig;
use apricot::llm::LlmConfig;
use apricot::llm::fault::{FaultServer, Reply};
use apricot::reasoner::chosen::Chosen;
use apricot::reasoner::embedded::EmbeddedConfig;
use apricot::reasoner::llm::LlmReasoner;
use apricot::reasoner::provenance::{Provenance, ReadBy};
use apricot::reasoner::{Context, Reasoner};
use apricot::user::SimulatedUser;

use crate::common::binary::run;
use crate::common::temp::temp_dir;

fn dataset_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json")
}

fn first_case() -> Case {
    dataset::load(&dataset_path(), Home::paper()).unwrap().swap_remove(0)
}

fn block_on<T>(f: impl std::future::Future<Output = T>) -> T {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap().block_on(f)
}

/// An LLM config file for `url`: no cache, one try, a short timeout.
fn config_file(dir: &Path, url: &str) -> std::path::PathBuf {
    let path = dir.join("llm.toml");
    std::fs::write(&path, format!("url = \"{url}\"\ncache = false\nmax_tries = 1\ntimeout_secs = 10\n")).unwrap();
    path
}

/// `bench` and `learn` against a server whose every answer is prose: every case is the engine
/// standing in, counted as a failure (exit status 1, results written) unless `--allow-fallback`,
/// and `learn` says so on stdout.
#[test]
fn a_model_that_answers_only_prose_is_reported_as_the_engine_standing_in() {
    let dir = temp_dir("llm-provenance-prose");
    let runtime = tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().unwrap();
    let server = runtime.block_on(FaultServer::respond_with(|_| {
        Reply::text("I think the person likes a tidy fridge, with fruit near the top.").into()
    }));
    let config = config_file(&dir, &server.url());
    let data = dataset_path();
    let out = dir.join("results.json");
    let args = |extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = ["bench", "--dataset", data.to_str().unwrap(), "--reasoner", "llm", "--methods"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        // The flag, not only the file: a URL in the environment (CI's live model) outranks the file.
        let url = server.url();
        a.extend(
            ["apricot", "--cases", "3", "--llm-config", config.to_str().unwrap(), "--llm-url", &url, "--out"]
                .map(String::from),
        );
        a.push(out.to_str().unwrap().into());
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let strict = args(&[]);
    let (ok, stdout, stderr) = run(&dir, &strict.iter().map(String::as_str).collect::<Vec<_>>(), "");
    assert!(!ok, "a run where the engine stood in must not exit 0\n{stdout}\n{stderr}");
    assert!(stderr.contains("stood in for the language model in 3 of 3 cases"), "{stderr}");
    let all = stdout.lines().find(|l| l.starts_with("apricot") && l.contains(" all ")).unwrap();
    assert!(all.contains("0.0%"), "every case is a failure: {all}");
    assert!(stdout.lines().next().unwrap().contains("fallback"), "{stdout}");
    // The health line and the log say what the model cost and what had to be repaired.
    let health = stdout.lines().find(|l| l.starts_with("apricot: llm health:")).expect("a health line");
    assert!(health.contains("6 re-asks") && health.contains("3 cases where the engine stood in"), "{health}");
    assert!(stderr.contains("the model's answer could not be used after 3 asks"), "the log on stderr: {stderr}");
    let results: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(results["methods"]["apricot"]["health"]["fallbacks"], 3, "{}", results["methods"]["apricot"]["health"]);
    let cases = results["methods"]["apricot"]["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 3);
    for c in cases {
        assert_eq!(c["provenance"]["source"], "fallback", "{c}");
        assert!(c["provenance"]["why"].as_str().unwrap().contains("unusable"), "{c}");
        assert_eq!(c["correct"], false);
        assert_eq!(c["fallback_counted_as_failure"].as_bool().unwrap_or(false), c["reward"] == 1.0, "{c}");
    }
    let lenient = args(&["--allow-fallback", "--force"]);
    let (ok, stdout, stderr) = run(&dir, &lenient.iter().map(String::as_str).collect::<Vec<_>>(), "");
    assert!(ok, "{stdout}\n{stderr}");
    let results: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for c in results["methods"]["apricot"]["cases"].as_array().unwrap() {
        assert_eq!(c["correct"], c["reward"] == 1.0, "{c}");
        assert_eq!(c["provenance"]["source"], "fallback");
    }
    let url = server.url();
    let learn =
        ["learn", "--reasoner", "llm", "--llm-config", config.to_str().unwrap(), "--llm-url", &url, "--user", "oracle"];
    let (ok, stdout, stderr) = run(&dir, &learn, "");
    assert!(ok, "{stdout}\n{stderr}");
    assert!(stdout.contains("the ENGINE STOOD IN for the model"), "{stdout}");
    assert!(stdout.contains("llm health:") && stdout.contains("1 case where the engine stood in"), "{stdout}");
    let quiet = [&learn[..], &["--log-level", "error"]].concat();
    let (ok, _, stderr) = run(&dir, &quiet, "");
    assert!(ok && !stderr.contains("could not be used"), "--log-level error keeps warnings out: {stderr}");
    drop(server);
}

/// A server that proposes only rules about fruits (in the rule language, so no read calls).
async fn fruit_only() -> FaultServer {
    FaultServer::respond_with(|_| {
        let preferences = [
            "I want fruits on the left side of bottom shelf.",
            "I want fruits on the left side of top shelf.",
            "I want fruits on the right side of middle shelf.",
        ];
        let list: Vec<_> = preferences.iter().map(|p| serde_json::json!({ "preference": p })).collect();
        Reply::text(serde_json::json!({ "preferences": list }).to_string()).into()
    })
    .await
}

fn reasoner(url: &str, complete: bool) -> LlmReasoner {
    let config = LlmConfig {
        url: url.into(),
        cache_dir: None,
        complete,
        max_tries: 1,
        timeout: Duration::from_secs(10),
        ..LlmConfig::default()
    };
    LlmReasoner::new(config, EmbeddedConfig::default()).unwrap()
}

/// The engine completes the four categories a fruit-only candidate leaves out, and the record
/// says which; with completion off the candidates are learned from as the model said them: the
/// learned preference speaks of fruits only, and nothing is on record as completed. (The plan
/// still puts the other objects where the demonstrations showed them: for a category without a
/// rule every place is allowed, and the planner's tie-break is the demonstrated habit.)
#[test]
fn a_fruit_only_model_has_the_engines_completions_on_record_and_is_learned_as_said_without_them() {
    let home = Home::paper();
    let case = first_case();
    let truth = case.ground_truth(home).unwrap();
    block_on(async {
        let server = fruit_only().await;
        let ctx = Context { home, demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
        let completed = reasoner(&server.url(), true);
        let space = completed.propose(ctx).await.unwrap();
        let Provenance::Model { candidates } = &space.provenance else { panic!("{:?}", space.provenance) };
        assert!(!candidates.is_empty());
        for c in candidates {
            assert_eq!(c.read_by, ReadBy::Parser, "{c:?}");
            assert_eq!(c.completed.len(), 4, "{c:?}");
            assert!(!c.completed.iter().any(|name| name == "fruits"), "{c:?}");
        }
        let mut user = SimulatedUser::noisy(truth, home, 0.0, 0);
        let chosen = Chosen::Llm(std::sync::Arc::new(completed));
        let solved = solve_chosen(Method::Apricot, &chosen, LearnerConfig::default(), ctx, &mut user, 0).await.unwrap();
        let record = CaseRecord::new(home, &case, 0, &solved, false).unwrap();
        assert_eq!(record.provenance.completed(), 4 * candidates.len());
        assert!(record.preference.contains("vegetables"), "{}", record.preference);
        let json = serde_json::to_value(&record).unwrap();
        assert_eq!(json["provenance"]["source"], "model");
        assert_eq!(json["provenance"]["candidates"][0]["completed"].as_array().unwrap().len(), 4);

        let as_said = Chosen::Llm(std::sync::Arc::new(reasoner(&server.url(), false)));
        let mut user = SimulatedUser::noisy(truth, home, 0.0, 0);
        let solved =
            solve_chosen(Method::Apricot, &as_said, LearnerConfig::default(), ctx, &mut user, 0).await.unwrap();
        let record = CaseRecord::new(home, &case, 0, &solved, false).unwrap();
        assert_eq!(record.provenance.completed(), 0);
        let Provenance::Model { candidates } = &record.provenance else { panic!("{:?}", record.provenance) };
        assert!(candidates.iter().all(|c| c.completed.is_empty()));
        assert!(record.preference.contains("fruits"), "{}", record.preference);
        for other in ["vegetables", "juice", "dairy", "condiments"] {
            assert!(!record.preference.contains(other), "{}", record.preference);
        }
    });
}
