//! The paper's simulated user on a language model, against a scripted server on loopback: the
//! model is told the ground truth in words and the question, and its yes or no is the answer; a
//! joined question is put to it part by part; an answer it cannot give readably is a skip; a
//! server that is gone ends the session (the user is gone; a benchmark stops there and keeps the
//! scenarios it finished), and nothing else passes to the learner.

use std::time::Duration;

use apricot::learner::Answer;
use apricot::llm::fault::{FaultServer, Reply};
use apricot::llm::{LlmClient, LlmConfig};
use apricot::preference::text;
use apricot::usage::Role;
use apricot::user::User;
use apricot::user::llm::LlmUser;

use crate::common::binary;
use crate::common::temp::temp_dir;

fn client(url: &str) -> LlmClient {
    LlmClient::new(LlmConfig {
        url: url.into(),
        cache_dir: None,
        timeout: Duration::from_secs(10),
        ..LlmConfig::default()
    })
    .unwrap()
}

fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap()
}

#[test]
fn the_model_answers_from_the_truth_it_was_told_and_joined_questions_part_by_part() {
    let home = apricot::fridge::Home::paper();
    let truth = text::parse(home, "I want fruits on the left side of top shelf.").unwrap();
    runtime().block_on(async {
        // A model that says yes exactly when the question names the place its preference names.
        let server = FaultServer::respond_with(|req| {
            let prompt = req.last_message();
            let question = prompt.split("# The robot asks").nth(1).unwrap_or("");
            let yes = prompt.contains("left side of top shelf") && question.contains("left side of top shelf");
            Reply::text(format!(r#"{{"reasoning": "-", "answer": "{}"}}"#, if yes { "yes" } else { "no" })).into()
        })
        .await;
        let mut user = LlmUser::new(client(&server.url()), home, &truth);
        assert_eq!(user.answer("Do your fruits go on the left side of top shelf?"), Ok(Some(Answer::Yes)));
        assert_eq!(user.answer("Do your fruits go on the right side of bottom shelf?"), Ok(Some(Answer::No)));
        assert!(server.requests()[0].last_message().contains(&text::render(home, &truth)), "the truth is in the prompt");
        // Parts not asked before (an answer already given comes from the client's cache).
        let joined = "Are all of these so? (1) Do your fruits always go on the left side of top shelf? (2) Do your fruits always go on the right side of bottom shelf?";
        let before = server.count();
        assert_eq!(user.answer(joined), Ok(Some(Answer::No)), "all: one part is not so");
        assert_eq!(server.count() - before, 2, "one request per part");
        assert_eq!(user.usage().role(Role::User).calls as usize, server.count());
    });
}

#[test]
fn an_unreadable_answer_is_a_skip_and_a_dead_server_ends_the_session() {
    let home = apricot::fridge::Home::paper();
    let truth = text::parse(home, "I want fruits on the left side of top shelf.").unwrap();
    runtime().block_on(async {
        let server = FaultServer::respond_with(|_| Reply::text("I like turtles.").into()).await;
        let mut user = LlmUser::new(client(&server.url()), home, &truth);
        assert_eq!(user.answer("Do your fruits go on the left side of top shelf?"), Ok(None));
        assert_eq!(server.count(), 3, "the question and at most two re-asks");

        let mut gone = LlmUser::new(client("http://127.0.0.1:9/v1"), home, &truth);
        let said = gone.answer("Do your fruits go on the left side of top shelf?");
        assert!(said.is_err(), "{said:?}");
        assert!(gone.failure().is_some_and(|f| f.contains("user")), "{:?}", gone.failure());
    });
}

#[test]
fn a_benchmark_whose_user_is_gone_keeps_the_scenarios_it_finished() {
    let dir = temp_dir("llm-user-bench");
    let dataset = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json");
    // Non-interactive asks nothing, so it finishes; apricot's first question finds no server.
    let args = [
        "bench",
        "--dataset",
        dataset,
        "--cases",
        "3",
        "--methods",
        "non-interactive,apricot",
        "--llm-user",
        "--llm-url",
        "http://127.0.0.1:9/v1",
        "--out",
        "results.json",
    ];
    let (ok, stdout, stderr) = binary::run(&dir, &args, "");
    assert!(!ok, "{stdout}");
    assert!(stdout.contains("non-interactive") && stdout.contains("all"), "the finished part's table: {stdout}");
    assert!(
        stderr.contains(
            "case 0 scenario 0: apricot: the simulated user stopped answering before question 1; what finished before it (3 scenarios) is in results.json"
        ),
        "{stderr}"
    );
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(written["methods"]["non-interactive"]["cases"].as_array().unwrap().len(), 3);
    assert!(written["methods"].get("apricot").is_none(), "a method with nothing finished is left out");
    assert!(written["stopped"].as_str().is_some_and(|why| why.contains("apricot")), "{written}");
}
