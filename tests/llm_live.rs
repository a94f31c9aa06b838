//! Against a real model: runs when `APRICOT_LLM_URL` is set (`scripts/local-llm.sh start` prints
//! one for a local SmolLM2; `.ci/run` starts it), and otherwise passes printing "SKIPPED" and why.
//! The config comes from the environment as for any run (`APRICOT_LLM_MODEL`, `APRICOT_LLM_KEY`,
//! `APRICOT_LLM_CONFIG`), with a fresh cache. What the model said goes to standard error, past
//! the test harness's capture, so that a CI log shows it.

use std::io::Write;
use std::time::Duration;

use apricot::llm::client::{ChatRequest, PYesSource};
use apricot::llm::error::ErrorKind;
use apricot::llm::reader::{read_rules, schema};
use apricot::llm::{LlmClient, LlmConfig, Prompts, Role};

fn say(text: &str) {
    let _ = writeln!(std::io::stderr(), "llm_live: {text}");
}

#[tokio::test]
async fn a_live_model_answers_with_logprobs_and_a_rerun_makes_no_call() {
    let home = apricot::fridge::Home::paper();
    if std::env::var("APRICOT_LLM_URL").is_err() {
        say("SKIPPED: APRICOT_LLM_URL is not set, so no live request was made (scripts/local-llm.sh start prints one)");
        return;
    }
    let env = |name: &str| std::env::var(name).ok();
    let dir = std::env::temp_dir().join(format!("apricot-llm-live-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let config = LlmConfig {
        cache_dir: Some(dir.clone()),
        timeout: Duration::from_secs(300),
        ..LlmConfig::load(LlmConfig::user_path(&env).as_deref(), &env).unwrap()
    };
    let client = LlmClient::new(config.clone()).unwrap();
    let prompts = Prompts::builtin();
    let preference = "I want fruits on the top shelf, and dairy products on the left side of the middle shelf.";
    let question = "Do you keep your fruits on the top shelf?";
    let messages = prompts.likelihood(preference, question).unwrap();

    let asked = ChatRequest { logprobs: true, ..ChatRequest::new(Role::Likelihood, messages.clone()) };
    let response = client.chat(&asked).await.unwrap();
    match response.logprobs {
        Some(tokens) => {
            let first = tokens.first().expect("at least one token");
            let top: Vec<String> = first.top.iter().map(|(t, l)| format!("{t:?} {:.3}", l.exp())).collect();
            say(&format!(
                "answer {:?}; first token {:?}, alternatives: {}",
                response.content,
                first.token,
                top.join(", ")
            ));
            assert!(!first.top.is_empty(), "top_logprobs are sent");
        }
        None => {
            // Only a server that rejected them may send none (then the client stopped asking).
            assert!(!client.asks_for_logprobs(), "logprobs were asked for and accepted, but none came");
            say(&format!("answer {:?}; this server takes no logprobs, so P(yes) is sampled", response.content));
        }
    }

    // The same request through p_yes comes from the cache.
    let p = client.p_yes(messages).await.unwrap();
    say(&format!("P(yes) = {:.3} ({:?})", p.p, p.source));
    assert!((0.0..=1.0).contains(&p.p));
    if p.source == PYesSource::Logprobs {
        assert_eq!(client.usage().role(Role::Likelihood).cache_hits, 1, "the same request came from the cache");
    }

    // A JSON role: a tiny model may not manage it, and then the reader says so after its re-asks.
    let read = ChatRequest::new(Role::Read, prompts.read(home, preference).unwrap()).with_schema(schema(
        home,
        Role::Read,
        &[],
    ));
    match client.ask_json(read.clone(), |v| read_rules(v, home)).await {
        Ok(rules) => say(&format!("read into the rule language: {rules:?}")),
        Err(e) if e.kind() == ErrorKind::InvalidOutput => say(&format!("the model's reading was unusable: {e}")),
        Err(e) => panic!("{e}"),
    }
    say(&format!("structured output used: {:?}; usage:\n{}", client.structured_output(), client.usage()));

    // A rerun of everything is served from the cache.
    let again = LlmClient::new(config).unwrap();
    again.chat(&asked).await.unwrap();
    let _ = again.ask_json(read, |v| read_rules(v, home)).await;
    assert_eq!(again.usage().total().calls, 0, "{}", again.usage());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A whole case on the live model, learned with APRICOT and with the paper's `llm-qa`, the
/// person played by the model too: each finishes with a plan for every object (a tiny model's
/// invalid output is the test of the reader, the re-asks and the fallbacks). Correctness is
/// reported, not asserted: a 135M model is not expected to be right.
#[test]
fn a_live_model_learns_a_whole_case_end_to_end() {
    let home = apricot::fridge::Home::paper();
    if std::env::var("APRICOT_LLM_URL").is_err() {
        say("SKIPPED: APRICOT_LLM_URL is not set, so no case was learned live");
        return;
    }
    use apricot::bench::Method;
    use apricot::bench::solve_chosen;
    use apricot::fridge::Home;
    use apricot::learner::LearnerConfig;
    use apricot::reasoner::chosen::{Backend, Chosen};
    use apricot::reasoner::embedded::EmbeddedConfig;
    use apricot::reasoner::{Context, Reasoner};
    let env = |name: &str| std::env::var(name).ok();
    let config = LlmConfig {
        cache_dir: None,
        timeout: Duration::from_secs(300),
        ..LlmConfig::load(LlmConfig::user_path(&env).as_deref(), &env).unwrap()
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/benchmark-seed1.json");
    let case = apricot::dataset::load(&path, Home::paper()).unwrap().swap_remove(0);
    let truth = case.ground_truth(home).unwrap();
    let ctx = Context { home: Home::paper(), demonstrations: &case.demonstrations, scenario: &case.scenarios[0] };
    let backend = Backend::Llm { llm: Box::new(config.clone()), exact: EmbeddedConfig::default() };
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    for method in [Method::Apricot, Method::LlmQa] {
        let reasoner: Chosen = method.chosen(&backend).unwrap();
        let mut user = apricot::user::llm::LlmUser::new(LlmClient::new(config.clone()).unwrap(), home, &truth);
        let learner = LearnerConfig { max_questions: 2, ..LearnerConfig::default() };
        let solved = rt.block_on(solve_chosen(method, &reasoner, learner, ctx, &mut user, 0)).unwrap();
        assert_eq!(solved.plan.actions.len(), case.scenarios[0].objects_to_put_away.len(), "{}", method.name());
        let reward = apricot::preference::reward(Home::paper(), &truth, &case.scenarios[0].initial, &solved.plan);
        // What the record says is what happened: the engine stood in exactly when it was counted,
        // and a case the model proposed for has the model's sentences on record.
        assert_eq!(solved.provenance.fell_back(), reasoner.fallbacks() > 0, "{:?}", solved.provenance);
        if let apricot::reasoner::Provenance::Model { candidates } = &solved.provenance {
            assert!(!candidates.is_empty() && candidates.iter().all(|c| !c.sentence.is_empty()));
        }
        assert_ne!(solved.provenance, apricot::reasoner::Provenance::Engine, "an LLM run is never the engine's own");
        say(&format!(
            "{}: {} asked, R = {reward:.2} against the truth, a {} candidate won, {}, fallbacks {}, free-text \
             candidates it could not plan for {}; model: {}; user: {}",
            method.name(),
            solved.queries.len(),
            solved.preference.kind(),
            solved.provenance.summary().unwrap_or_default(),
            reasoner.fallbacks(),
            reasoner.llm().map_or(0, |r| r.unplannable()),
            reasoner.usage().summary(),
            user.usage().summary()
        ));
    }
}
