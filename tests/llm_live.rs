//! Against a real model: runs when `APRICOT_LLM_URL` is set (`scripts/local-llm.sh start` prints
//! one for a local SmolLM2; `.ci/run` starts it), and otherwise passes with a note saying so.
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
    if std::env::var("APRICOT_LLM_URL").is_err() {
        say("APRICOT_LLM_URL is not set, so no live request was made (scripts/local-llm.sh start prints one)");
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
    let read = ChatRequest::new(Role::Read, prompts.read(preference).unwrap()).with_schema(schema(Role::Read, &[]));
    match client.ask_json(read.clone(), read_rules).await {
        Ok(rules) => say(&format!("read into the rule language: {rules:?}")),
        Err(e) if e.kind() == ErrorKind::InvalidOutput => say(&format!("the model's reading was unusable: {e}")),
        Err(e) => panic!("{e}"),
    }
    say(&format!("structured output used: {:?}; usage:\n{}", client.structured_output(), client.usage()));

    // A rerun of everything is served from the cache.
    let again = LlmClient::new(config).unwrap();
    again.chat(&asked).await.unwrap();
    let _ = again.ask_json(read, read_rules).await;
    assert_eq!(again.usage().total().calls, 0, "{}", again.usage());
    std::fs::remove_dir_all(&dir).unwrap();
}
