//! The learner's behaviour end to end: it learns from an oracle, gains nothing from a coin,
//! undoes exactly, and the benchmark writes results in the promised shape. Runs on the shipped
//! dataset and on one the project's generator writes, so it needs nothing outside the repository.

use std::path::Path;

use apricot::bench::report::CaseRecord;
use apricot::bench::{Method, solve};
use apricot::dataset::{self, Case};
use apricot::fridge::Home;
use apricot::learner::{Answer, LearnerConfig, Session};
use apricot::reasoner::Context;
use apricot::reasoner::embedded::{Embedded, EmbeddedConfig};
use apricot::rng::Rng;
use apricot::user::{CoinFlipUser, SimulatedUser, User};

/// Every fourth case of the shipped dataset (`assets/benchmark-seed1.json`): all five groups.
fn shipped_sample() -> Vec<Case> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    dataset::load(&path, Home::paper()).unwrap().into_iter().step_by(4).collect()
}

fn accuracy(method: Method, cases: &[Case], coin: bool) -> (f64, f64) {
    let home = apricot::fridge::Home::paper();
    let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
    let (mut correct, mut queries) = (0usize, 0usize);
    for (i, case) in cases.iter().enumerate() {
        let mut user: Box<dyn User> = if coin {
            Box::new(CoinFlipUser(Rng::new(i as u64)))
        } else {
            Box::new(SimulatedUser::oracle(case.ground_truth(home).unwrap(), Home::paper()))
        };
        let reasoner = method.reasoner(&EmbeddedConfig::default());
        let solved = rt
            .block_on(solve(
                method,
                &reasoner,
                LearnerConfig::default(),
                Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] },
                user.as_mut(),
                i as u64,
            ))
            .unwrap();
        let record = CaseRecord::new(Home::paper(), case, 0, &solved, false).unwrap();
        correct += record.correct as usize;
        queries += record.num_queries;
    }
    (correct as f64 / cases.len() as f64, queries as f64 / cases.len() as f64)
}

#[test]
fn learns_from_an_oracle_with_few_questions() {
    let cases = shipped_sample();
    let (acc, q) = accuracy(Method::Apricot, &cases, false);
    let (base, _) = accuracy(Method::NonInteractive, &cases, false);
    assert!(acc >= 0.9, "accuracy {acc}");
    assert!(q <= 2.5, "mean questions {q}");
    assert!(acc > base, "asking must help: {acc} vs non-interactive {base}");
}

#[test]
fn a_coin_flipping_user_teaches_nothing() {
    let cases = shipped_sample();
    let (coin, _) = accuracy(Method::Apricot, &cases, true);
    let (base, _) = accuracy(Method::NonInteractive, &cases, false);
    assert!(coin <= base, "coin-flip answers {coin} must not beat non-interactive {base}");
}

#[test]
fn undo_restores_the_posterior_exactly() {
    let home = apricot::fridge::Home::paper();
    let cases = shipped_sample();
    let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
    let case = cases.iter().find(|c| c.kind == Some(dataset::Group::Conditional)).unwrap();
    let reasoner = Embedded::new(EmbeddedConfig::default());
    let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
    let mut session = rt.block_on(Session::prepare(&reasoner, ctx, LearnerConfig::default())).unwrap();
    let before: Vec<_> = (0..session.factors.len()).map(|f| session.candidates(home, f)).collect();
    let ed_before = session.outcome().expected_disadvantage;
    let q = session.next_question().expect("a conditional case asks something");
    rt.block_on(session.answer(&reasoner, ctx, q, Some(Answer::Yes))).unwrap();
    let during: Vec<_> = (0..session.factors.len()).map(|f| session.candidates(home, f)).collect();
    assert_ne!(before, during, "an answer moves the posterior");
    assert_eq!(session.undo(), Some(q));
    let after: Vec<_> = (0..session.factors.len()).map(|f| session.candidates(home, f)).collect();
    assert_eq!(before, after);
    assert_eq!(session.outcome().expected_disadvantage, ed_before);
}

#[test]
fn bench_writes_results_in_the_promised_shape() {
    let dir = std::env::temp_dir().join(format!("apricot-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("results.json");
    // A small dataset from the project's own generator: one case per group.
    let data = dir.join("cases.json");
    let generated = std::process::Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["dataset", "generate", "--seed", "2", "--per-group", "1", "--out"])
        .arg(&data)
        .output()
        .unwrap();
    assert!(generated.status.success(), "{}", String::from_utf8_lossy(&generated.stderr));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["bench", "--dataset"])
        .arg(&data)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for m in ["apricot", "apricot-paper", "random-questions", "non-interactive"] {
        let cases = v["methods"][m]["cases"].as_array().unwrap_or_else(|| panic!("{m}"));
        assert_eq!(cases.len(), 5, "{m}: one record per generated case");
        for c in cases {
            for key in ["id", "type", "scenario", "num_queries", "queries", "preference", "plan", "correct"] {
                assert!(c.get(key).is_some(), "{m}: missing {key}");
            }
            assert_eq!(c["num_queries"].as_u64().unwrap() as usize, c["queries"].as_array().unwrap().len());
            let plan = c["plan"].as_array().unwrap();
            assert!(plan.iter().all(|p| p["object"].is_string() && p["location"].is_string()));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ctrl_c_stops_a_benchmark_between_scenarios_and_keeps_the_finished_ones() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    let dir = crate::common::temp::temp_dir("bench-interrupt");
    let dataset = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/households-seed1.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["bench", "--out", "results.json", "--dataset"])
        .arg(&dataset)
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The first line comes once the watcher is in place.
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    stderr.read_line(&mut line).unwrap();
    assert!(line.starts_with("bench: 4 methods on 100 scenarios (Ctrl-C stops"), "{line}");
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success(), "the run says it did not finish: {rest}");
    assert!(rest.contains("error: interrupted (Ctrl-C) before case "), "{rest}");
    // Unless the signal came before the first scenario ended, what was done is on disk.
    let finished = rest
        .split("what finished before it (")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .map(|n| n.parse::<usize>().unwrap());
    match finished {
        None => assert!(rest.contains("before case 0 scenario 0: apricot"), "{rest}"),
        Some(n) => {
            let scenarios = if n == 1 { "scenario" } else { "scenarios" };
            assert!(rest.contains(&format!("what finished before it ({n} {scenarios}) is in results.json")), "{rest}");
            let text = std::fs::read_to_string(dir.join("results.json")).unwrap();
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            let kept: usize =
                v["methods"].as_object().unwrap().values().map(|m| m["cases"].as_array().unwrap().len()).sum();
            assert_eq!(kept, n);
            assert!(n < 400, "the run stopped early");
            assert!(v["stopped"].as_str().unwrap().starts_with("interrupted (Ctrl-C)"), "{v}");
            assert!(String::from_utf8_lossy(&out.stdout).contains(" all "), "the finished part's table");
        }
    }
}
