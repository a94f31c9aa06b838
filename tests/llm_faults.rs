//! The LLM client against a scripted server on loopback (`apricot::llm::fault`): every fault the
//! operator may meet, with the requests the client made (count, waits between tries, headers,
//! bodies) and the error the operator reads. Waits between retries are recorded, not slept, so
//! no test depends on the wall clock; the only real waits are the short timeouts of the
//! hanging-server test.

use std::sync::Arc;
use std::time::Duration;

use apricot::fridge::Home;
use apricot::llm::client::{ChatRequest, PYesSource};
use apricot::llm::error::ErrorKind;
use apricot::llm::fault::{FaultServer, Logs, Reply};
use apricot::llm::reader::{read_plan, read_questions};
use apricot::llm::retry::{Backoff, RecordedSleeps};
use serde_json::Value;

use apricot::llm::{ApiKey, LlmClient, LlmConfig, LlmError, MaxTokensField, Message, Role, StructuredOutput};

const KEY: &str = "sk-planted-0123456789abcdef";

fn config(url: &str) -> LlmConfig {
    LlmConfig { url: url.into(), cache_dir: None, timeout: Duration::from_secs(10), ..LlmConfig::default() }
}

/// A client whose waits between tries are recorded instead of slept.
fn client_of(config: LlmConfig) -> (LlmClient, Arc<RecordedSleeps>) {
    let sleeps = Arc::new(RecordedSleeps::default());
    let backoff = Backoff::new(Duration::from_millis(500), Duration::from_secs(8), 1);
    let client = LlmClient::new(config).unwrap().with_waits(sleeps.clone(), backoff);
    (client, sleeps)
}

fn ask(role: Role) -> ChatRequest {
    ChatRequest::new(role, vec![Message::system("You ask questions."), Message::user("Ask one question.")])
}

const GOOD: &str = r#"{"questions": ["Do you keep fruits on the top shelf?"]}"#;

async fn questions(client: &LlmClient) -> Result<Vec<String>, LlmError> {
    client.ask_json(ask(Role::Questions), |v| read_questions(v, 2)).await
}

#[tokio::test]
async fn a_malformed_http_body_is_a_transport_error_and_is_not_retried() {
    let server = FaultServer::start([Reply::status(200, "{\"choices\": [{\"message\": ")]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Transport);
    assert!(e.to_string().contains("not Chat Completions JSON"), "{e}");
    assert_eq!(server.count(), 1);
    assert!(sleeps.waits().is_empty());
}

#[tokio::test]
async fn prose_instead_of_json_is_asked_again_twice_then_named_and_quoted() {
    let prose = "I would ask whether the person likes fruit, since fruit matters a great deal to everyone.";
    let server = FaultServer::start([Reply::text(prose), Reply::text(prose), Reply::text(prose)]).await;
    let (client, _) = client_of(config(&server.url()));
    let e = questions(&client).await.unwrap_err();
    let LlmError::InvalidOutput { role, excerpt, asks, .. } = &e else { panic!("{e:?}") };
    assert_eq!((*role, *asks), (Role::Questions, 3));
    assert!(excerpt.starts_with("I would ask whether"), "{excerpt}");
    let text = e.to_string();
    assert!(text.starts_with("questions: ") && text.contains("after 3 asks") && text.contains("no JSON"), "{text}");
    let requests = server.requests();
    assert_eq!(requests.len(), 3);
    // Each re-ask carries the unusable answer back, with the problem.
    let messages = requests[2].body["messages"].as_array().unwrap();
    assert_eq!(messages.len(), 6);
    assert_eq!(messages[2]["role"], "assistant");
    assert_eq!(messages[2]["content"], prose);
    assert!(requests[1].last_message().starts_with("That answer could not be used: the answer holds no JSON"));
}

#[tokio::test]
async fn json_inside_prose_and_fences_is_read_without_asking_again() {
    let fenced = format!("Here are my questions.\n```json\n{GOOD}\n```\nI hope they help!");
    let server = FaultServer::start([Reply::text(fenced)]).await;
    let (client, _) = client_of(config(&server.url()));
    assert_eq!(questions(&client).await.unwrap(), vec!["Do you keep fruits on the top shelf?"]);
    assert_eq!(server.count(), 1);
}

#[tokio::test]
async fn unknown_objects_are_fed_back_and_a_corrected_plan_is_taken() {
    let home = Home::paper();
    let objects: Vec<_> = home.ids().take(2).collect();
    let (a, b) = (home.name(objects[0]), home.name(objects[1]));
    let wrong = format!(
        r#"{{"placements": [{{"object": "banana split", "location": "top shelf"}}, {{"object": "{b}", "location": "top shelf"}}]}}"#
    );
    let right = format!(
        r#"{{"placements": [{{"object": "{a}", "location": "left side of top shelf"}}, {{"object": "{b}", "location": "right side of top shelf"}}]}}"#
    );
    let server = FaultServer::start([Reply::text(wrong), Reply::text(right)]).await;
    let (client, _) = client_of(config(&server.url()));
    let plan = client.ask_json(ask(Role::Plan), |v| read_plan(v, home, &objects)).await.unwrap();
    assert_eq!(plan.actions.len(), 2);
    assert_eq!(server.count(), 2);
    let reask = server.requests()[1].last_message().to_string();
    assert!(reask.contains("\"banana split\" is not one of the objects to put away") && reask.contains(a), "{reask}");
}

#[tokio::test]
async fn a_rate_limit_waits_at_least_what_retry_after_asks_and_then_succeeds() {
    let server = FaultServer::start([Reply::rate_limited(2), Reply::rate_limited(3), Reply::text(GOOD)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    assert!(questions(&client).await.is_ok());
    assert_eq!(server.count(), 3);
    let waits = sleeps.waits();
    assert_eq!(waits.len(), 2);
    assert!(waits[0] >= Duration::from_secs(2) && waits[1] >= Duration::from_secs(3), "{waits:?}");
    let usage = client.usage().role(Role::Questions);
    assert_eq!((usage.calls, usage.retries), (3, 2));
}

#[tokio::test]
async fn three_rate_limits_give_up_saying_so() {
    let server = FaultServer::start([Reply::rate_limited(1), Reply::rate_limited(1), Reply::rate_limited(1)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert!(matches!(e, LlmError::RateLimited { quota_exhausted: false, tries: 3, .. }), "{e:?}");
    assert!(e.to_string().contains("rate limiting") && e.to_string().contains("max_in_flight"), "{e}");
    assert_eq!((server.count(), sleeps.waits().len()), (3, 2));
}

#[tokio::test]
async fn a_rate_limit_without_retry_after_waits_seconds_not_a_moment() {
    let busy = r#"{"error": {"message": "Rate limit reached for requests"}}"#;
    let server = FaultServer::start([Reply::status(429, busy), Reply::status(429, busy), Reply::text(GOOD)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    questions(&client).await.unwrap();
    let waits = sleeps.waits();
    assert!(waits[0] >= Duration::from_millis(2500) && waits[1] >= Duration::from_secs(5), "{waits:?}");
}

#[tokio::test]
async fn a_rate_limit_reset_header_is_waited_for() {
    let headers = vec![
        ("x-ratelimit-remaining-requests".into(), "0".into()),
        ("x-ratelimit-reset-requests".into(), "7.5s".into()),
        ("x-ratelimit-reset-tokens".into(), "120ms".into()),
    ];
    let limited = Reply::Status { status: 429, headers, body: String::new() };
    let server = FaultServer::start([limited, Reply::text(GOOD)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    questions(&client).await.unwrap();
    assert!(sleeps.waits()[0] >= Duration::from_millis(7500), "{:?}", sleeps.waits());
}

#[tokio::test]
async fn a_used_up_quota_fails_at_once_and_says_so_plainly() {
    let server = FaultServer::start([Reply::quota_exhausted()]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Propose)).await.unwrap_err();
    assert!(matches!(e, LlmError::RateLimited { quota_exhausted: true, .. }), "{e:?}");
    assert!(e.to_string().contains("quota is used up") && e.to_string().contains("waiting will not help"), "{e}");
    assert_eq!(server.count(), 1);
    assert!(sleeps.waits().is_empty());
}

#[tokio::test]
async fn a_retry_after_longer_than_allowed_fails_at_once() {
    let server = FaultServer::start([Reply::rate_limited(3600)]).await;
    let (client, _) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert!(e.to_string().contains("asks to wait 3600 s"), "{e}");
    assert_eq!(server.count(), 1);
}

#[tokio::test]
async fn server_errors_are_retried_with_growing_jittered_waits() {
    let server = FaultServer::start([Reply::status(500, "oops"), Reply::status(503, "busy"), Reply::text(GOOD)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    assert!(questions(&client).await.is_ok());
    assert_eq!(server.count(), 3);
    let waits = sleeps.waits();
    let ms = |d: Duration| d.as_millis();
    assert!((250..=500).contains(&ms(waits[0])) && (500..=1000).contains(&ms(waits[1])), "{waits:?}");
    // The requests came one after another, none in parallel.
    assert_eq!(server.peak_in_flight(), 1);
}

/// With real waits, the server sees requests spaced at least as the client meant to wait (a
/// lower bound only: a sleep never ends early, however loaded the machine).
#[tokio::test]
async fn the_server_sees_the_retries_spaced_out() {
    let slow_down =
        Reply::Status { status: 429, headers: vec![("retry-after-ms".into(), "150".into())], body: String::new() };
    let server = FaultServer::start([slow_down, Reply::status(503, "busy"), Reply::text(GOOD)]).await;
    let backoff = Backoff::new(Duration::from_millis(40), Duration::from_secs(1), 3);
    let client =
        LlmClient::new(config(&server.url())).unwrap().with_waits(Arc::new(apricot::llm::retry::TokioSleep), backoff);
    questions(&client).await.unwrap();
    let gaps = server.gaps();
    assert_eq!(gaps.len(), 2);
    assert!(gaps[0] >= Duration::from_millis(150), "Retry-After honoured: {gaps:?}");
    assert!(gaps[1] >= Duration::from_millis(40), "the second wait is at least half of 2 × 40 ms: {gaps:?}");
}

#[tokio::test]
async fn a_server_that_always_fails_is_reported_after_three_tries() {
    let body = r#"{"error": {"message": "upstream exploded"}}"#;
    let server =
        FaultServer::start([Reply::status(500, body), Reply::status(500, body), Reply::status(502, body)]).await;
    let (client, _) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Transport);
    assert!(e.to_string().contains("HTTP 502 on each of 3 tries: upstream exploded"), "{e}");
}

#[tokio::test]
async fn unauthorised_forbidden_and_not_found_fail_at_once_saying_what_to_fix() {
    let cases = [
        (
            Reply::status(401, r#"{"error": {"message": "Incorrect API key provided: sk-pl***cdef"}}"#),
            "APRICOT_LLM_KEY",
        ),
        (Reply::status(403, r#"{"error": {"message": "forbidden"}}"#), "choose another model"),
        (Reply::status(404, r#"{"error": {"message": "The model `gpt-9` does not exist"}}"#), "APRICOT_LLM_MODEL"),
        (Reply::status(404, "Not Found"), "check APRICOT_LLM_URL"),
        (Reply::status(400, r#"{"error": {"message": "Unsupported parameter: 'max_tokens'"}}"#), "max_tokens_field"),
    ];
    for (reply, fix) in cases {
        let server = FaultServer::start([reply.clone(), Reply::text(GOOD)]).await;
        let (client, sleeps) = client_of(LlmConfig { api_key: Some(ApiKey::new(KEY)), ..config(&server.url()) });
        let e = client.chat(&ask(Role::Plan)).await.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Configuration, "{reply:?}");
        assert!(e.to_string().contains(fix), "{e}");
        assert_eq!(e.role(), Some(Role::Plan), "the role whose request showed it");
        assert!(e.to_string().starts_with("plan: "), "{e}");
        let reasoned = apricot::reasoner::llm::from_llm(e);
        assert_eq!(reasoned.role, Some(Role::Plan), "not reported as propose's");
        assert_eq!(server.count(), 1, "no retry for {reply:?}");
        assert!(sleeps.waits().is_empty());
    }
    let server = FaultServer::start([Reply::status(401, "no")]).await;
    let (client, _) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Plan)).await.unwrap_err();
    assert!(e.to_string().contains("no key was sent"), "{e}");
}

#[tokio::test]
async fn a_server_that_hangs_times_out_on_each_of_three_tries() {
    let server = FaultServer::start([Reply::Hang, Reply::Hang, Reply::Hang]).await;
    let (client, sleeps) = client_of(LlmConfig { timeout: Duration::from_millis(300), ..config(&server.url()) });
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert!(matches!(e, LlmError::Timeout { tries: 3, .. }), "{e:?}");
    assert!(e.to_string().contains("did not answer within 0.3 s (3 tries)"), "{e}");
    assert_eq!((server.count(), sleeps.waits().len()), (3, 2));
}

#[tokio::test]
async fn a_role_has_its_own_timeout() {
    let server = FaultServer::start([Reply::Hang, Reply::text(GOOD)]).await;
    let mut quick = LlmConfig { max_tries: 1, ..config(&server.url()) };
    quick.roles.insert(
        Role::Likelihood,
        apricot::llm::config::RoleSettings { timeout_secs: Some(0.25), ..Default::default() },
    );
    let (client, _) = client_of(quick);
    let e = client.chat(&ask(Role::Likelihood)).await.unwrap_err();
    assert!(e.to_string().contains("likelihood: ") && e.to_string().contains("within 0.25 s"), "{e}");
    assert_eq!(client.config().timeout_for(Role::Score), Duration::from_secs(10), "the others keep the global one");
    assert!(client.chat(&ask(Role::Score)).await.is_ok());
}

#[tokio::test]
async fn a_server_side_timeout_counts_as_a_timeout() {
    let server = FaultServer::start([Reply::status(408, ""), Reply::status(408, ""), Reply::status(408, "")]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert!(matches!(e, LlmError::Timeout { tries: 3, .. }), "{e:?}");
    assert_eq!((server.count(), sleeps.waits().len()), (3, 2));
}

#[tokio::test]
async fn a_connection_cut_mid_body_is_tried_again() {
    let server = FaultServer::start([Reply::ResetMidBody, Reply::text(GOOD)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let answer = client.chat(&ask(Role::Score)).await.unwrap();
    assert_eq!(answer.content, GOOD);
    assert_eq!((server.count(), sleeps.waits().len()), (2, 1));
    assert_eq!(client.usage().role(Role::Score).retries, 1);
}

#[tokio::test]
async fn connections_closed_without_an_answer_are_tried_again_within_the_bound() {
    let server = FaultServer::start([Reply::Close, Reply::text(GOOD)]).await;
    let (client, _) = client_of(config(&server.url()));
    assert_eq!(client.chat(&ask(Role::Score)).await.unwrap().content, GOOD);
    assert_eq!(server.count(), 2);

    let server = FaultServer::start([Reply::Close, Reply::Close, Reply::ResetMidBody, Reply::text(GOOD)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Transport, "{e:?}");
    assert!(e.to_string().starts_with("score: ") && e.to_string().contains("on each of 3 tries"), "{e}");
    assert_eq!((server.count(), sleeps.waits().len()), (3, 2), "max_tries bounds these too");
}

/// A sleep that brings the server up at `addr` when the client first waits: a server that was
/// restarting when the first request came.
struct ServerComesUp {
    addr: std::net::SocketAddr,
    server: Arc<tokio::sync::Mutex<Option<FaultServer>>>,
    waits: std::sync::Mutex<Vec<Duration>>,
}

impl apricot::llm::retry::Sleep for ServerComesUp {
    fn sleep(&self, d: Duration) -> std::pin::Pin<Box<dyn std::future::Future<Output = ()> + Send>> {
        self.waits.lock().unwrap().push(d);
        let (addr, server) = (self.addr, self.server.clone());
        Box::pin(async move {
            let mut server = server.lock().await;
            if server.is_none() {
                *server = Some(FaultServer::start_at(addr, [Reply::text(GOOD)]).await);
            }
        })
    }
}

#[tokio::test]
async fn a_refused_connection_is_tried_again_and_reaches_a_server_that_came_up() {
    let addr = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let url = format!("http://{addr}/v1");
    let sleep = Arc::new(ServerComesUp { addr, server: Default::default(), waits: Default::default() });
    let backoff = Backoff::new(Duration::from_millis(500), Duration::from_secs(8), 1);
    let client = LlmClient::new(config(&url)).unwrap().with_waits(sleep.clone(), backoff);
    assert_eq!(client.chat(&ask(Role::Questions)).await.unwrap().content, GOOD);
    assert_eq!(sleep.waits.lock().unwrap().len(), 1, "one refusal, one wait");
    assert_eq!(sleep.server.lock().await.as_ref().unwrap().count(), 1);
}

#[tokio::test]
async fn no_server_at_the_url_says_to_check_it() {
    let url = {
        let server = FaultServer::start(Vec::<Reply>::new()).await;
        server.url()
    };
    tokio::task::yield_now().await;
    let (client, sleeps) = client_of(LlmConfig { connect_timeout: Duration::from_secs(2), ..config(&url) });
    let e = client.chat(&ask(Role::Score)).await.unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Transport, "{e:?}");
    assert!(e.to_string().contains("is the server running"), "{e}");
    assert!(e.to_string().contains("on each of 3 tries"), "{e}");
    assert_eq!(sleeps.waits().len(), 2, "a refusal is tried again");
}

#[tokio::test]
async fn a_refusal_is_reported_as_one() {
    let server = FaultServer::start([Reply::refusal("I cannot help with fridges.")]).await;
    let (client, _) = client_of(config(&server.url()));
    let e = questions(&client).await.unwrap_err();
    assert_eq!(e, LlmError::Refused { role: Role::Questions, reason: "I cannot help with fridges.".into() });
}

#[tokio::test]
async fn p_yes_comes_from_the_first_tokens_logprobs_when_the_server_sends_them() {
    let reply = Reply::text("Yes").with_logprobs(&[("Yes", 0.6), ("No", 0.3), (" yes", 0.1)]);
    let server = FaultServer::start([reply]).await;
    let (client, _) = client_of(config(&server.url()));
    let p = client.p_yes(vec![Message::user("Would you?")]).await.unwrap();
    assert_eq!(p.source, PYesSource::Logprobs);
    assert!((p.p - 0.7).abs() < 1e-9, "{p:?}");
    let body = &server.requests()[0].body;
    assert_eq!((body["logprobs"].as_bool(), body["top_logprobs"].as_u64()), (Some(true), Some(20)));
    assert_eq!(body["max_tokens"], 3);
}

#[tokio::test]
async fn without_logprobs_p_yes_is_estimated_from_sampled_answers() {
    let replies = ["No", "Yes", "yes.", "No", "maybe", "YES"].map(|t| Reply::text(t).without_usage());
    let server = FaultServer::start(replies.into_iter().chain(["Yes"; 5].map(Reply::text))).await;
    let (client, _) = client_of(config(&server.url()));
    let p = client.p_yes(vec![Message::user("Would you?")]).await.unwrap();
    // Five of six answers say yes or no: three yes.
    assert_eq!(p.source, PYesSource::Samples(5));
    assert!((p.p - 3.5 / 6.0).abs() < 1e-9, "{p:?}");
    let requests = server.requests();
    assert_eq!(requests.len(), 6);
    let mut seeds: Vec<u64> = requests[1..].iter().map(|r| r.body["seed"].as_u64().unwrap()).collect();
    seeds.sort();
    assert_eq!(seeds, vec![1, 2, 3, 4, 5]);
    assert!(requests[1..].iter().all(|r| r.body.get("logprobs").is_none()));
    let usage = client.usage().role(Role::Likelihood);
    assert_eq!((usage.calls, usage.estimated), (6, 6));
    assert!(usage.prompt_tokens > 0);
    // The server dropped them silently: the next likelihood costs k requests, not 1 + k.
    assert!(!client.asks_for_logprobs());
    let p = client.p_yes(vec![Message::user("And would you?")]).await.unwrap();
    assert_eq!((p.source, server.count()), (PYesSource::Samples(5), 11));
    assert!(server.requests()[6..].iter().all(|r| r.body.get("logprobs").is_none()));
    // With logprobs off in the config, no request asks for them.
    let server = FaultServer::start(["Yes", "Yes", "No", "Yes", "Yes"].map(Reply::text)).await;
    let (client, _) = client_of(LlmConfig { logprobs: false, ..config(&server.url()) });
    let p = client.p_yes(vec![Message::user("Would you?")]).await.unwrap();
    assert_eq!((p.source, server.count()), (PYesSource::Samples(5), 5));
}

#[tokio::test]
async fn a_server_that_rejects_logprobs_gets_none_and_p_yes_is_sampled() {
    // llama-cpp-python's words when it runs without --logits_all, with HTTP 500.
    let rejected = r#"{"error": {"message": "logprobs is not supported for models created with logits_all=False"}}"#;
    let mut script = vec![Reply::status(500, rejected)];
    script.extend(["Yes", "No", "Yes", "Yes", "No", "Yes"].map(Reply::text));
    script.extend(["No"; 5].map(Reply::text));
    let server = FaultServer::start(script).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let p = client.p_yes(vec![Message::user("Would you?")]).await.unwrap();
    assert_eq!(p.source, PYesSource::Samples(6));
    assert!((p.p - 4.5 / 7.0).abs() < 1e-9, "{p:?}");
    assert!(sleeps.waits().is_empty(), "a rejection is not retried as it was");
    let requests = server.requests();
    assert_eq!(requests.len(), 7);
    assert_eq!(requests[0].body["logprobs"], true);
    assert!(requests[1..].iter().all(|r| r.body.get("logprobs").is_none()));
    assert!(!client.asks_for_logprobs());
    // From now on no request asks for them.
    client.p_yes(vec![Message::user("Would you not?")]).await.unwrap();
    assert_eq!(server.count(), 12);
}

#[tokio::test]
async fn a_role_can_have_its_own_server() {
    let main = FaultServer::start([Reply::text(GOOD)]).await;
    let logprobs = FaultServer::start([Reply::text("Yes").with_logprobs(&[("Yes", 0.9), ("No", 0.1)])]).await;
    let mut both = config(&main.url());
    both.roles.insert(
        Role::Likelihood,
        apricot::llm::config::RoleSettings { url: Some(logprobs.url()), ..Default::default() },
    );
    let (client, _) = client_of(both);
    questions(&client).await.unwrap();
    let p = client.p_yes(vec![Message::user("Would you?")]).await.unwrap();
    assert_eq!(p.source, PYesSource::Logprobs);
    assert_eq!((main.count(), logprobs.count()), (1, 1));
}

#[tokio::test]
async fn tokens_come_from_the_servers_usage_or_are_estimated_and_marked() {
    let server = FaultServer::start([Reply::text(GOOD), Reply::text(GOOD).without_usage()]).await;
    let (client, _) = client_of(config(&server.url()));
    client.chat(&ask(Role::Score)).await.unwrap();
    let reported = client.usage().role(Role::Score);
    assert_eq!((reported.calls, reported.estimated), (1, 0));
    assert!(reported.prompt_tokens > 0 && reported.completion_tokens > 0);
    client.chat(&ask(Role::Plan)).await.unwrap();
    assert_eq!(client.usage().role(Role::Plan).estimated, 1);
    assert!(client.usage().to_string().contains("~"), "{}", client.usage());
}

#[tokio::test]
async fn the_request_speaks_the_configured_dialect() {
    let home = apricot::fridge::Home::paper();
    let server = FaultServer::start([Reply::text(GOOD), Reply::text(GOOD), Reply::text(GOOD)]).await;
    let mut extra = serde_json::Map::new();
    extra.insert("top_k".into(), 40.into());
    let mut dialect = LlmConfig {
        api_key: Some(ApiKey::new(KEY)),
        max_tokens_field: MaxTokensField::MaxCompletionTokens,
        extra,
        ..config(&server.url())
    };
    dialect.roles.insert(
        Role::Questions,
        apricot::llm::config::RoleSettings { model: Some("big".into()), ..Default::default() },
    );
    let (client, _) = client_of(dialect);
    let schema = apricot::llm::reader::schema(home, Role::Questions, &[]);
    client.chat(&ask(Role::Questions).with_schema(schema.clone())).await.unwrap();
    let first = &server.requests()[0];
    assert_eq!(first.path, "/v1/chat/completions");
    assert_eq!(first.header("authorization"), Some(format!("Bearer {KEY}").as_str()));
    assert_eq!(first.body["model"], "big");
    assert_eq!(first.body["max_completion_tokens"], 512);
    assert!(first.body.get("max_tokens").is_none());
    assert_eq!(first.body["top_k"], 40);
    assert_eq!(first.body["temperature"], 0.7);
    assert_eq!(first.body["response_format"]["type"], "json_schema");
    assert_eq!(first.body["response_format"]["json_schema"]["schema"], schema.clone().unwrap());

    let (plain, _) = client_of(LlmConfig { structured_output: StructuredOutput::Off, ..config(&server.url()) });
    plain.chat(&ask(Role::Score).with_schema(schema.clone())).await.unwrap();
    let second = &server.requests()[1];
    assert!(second.body.get("response_format").is_none());
    assert_eq!(second.header("authorization"), None);
    assert_eq!(second.body["model"], "default");

    let (llama, _) =
        client_of(LlmConfig { structured_output: StructuredOutput::JsonObjectSchema, ..config(&server.url()) });
    llama.chat(&ask(Role::Score).with_schema(schema)).await.unwrap();
    assert_eq!(server.requests()[2].body["response_format"]["type"], "json_object");
    assert!(server.requests()[2].body["response_format"]["schema"].is_object());
}

#[tokio::test]
async fn a_server_that_rejects_the_schema_form_gets_a_less_exact_one() {
    let home = apricot::fridge::Home::paper();
    // llama-cpp-python answers a json_schema response_format with HTTP 500 and this message.
    let rejected = r#"{"error": {"message": "response_format.type: Input should be 'text' or 'json_object'"}}"#;
    let server = FaultServer::start([Reply::status(500, rejected), Reply::text(GOOD), Reply::text(GOOD)]).await;
    let (client, sleeps) = client_of(config(&server.url()));
    let schema = apricot::llm::reader::schema(home, Role::Questions, &[]);
    client.ask_json(ask(Role::Questions).with_schema(schema.clone()), |v| read_questions(v, 2)).await.unwrap();
    client.ask_json(ask(Role::Questions).with_schema(schema.clone()), |v| read_questions(v, 2)).await.unwrap();
    let formats: Vec<Value> = server.requests().iter().map(|r| r.body["response_format"]["type"].clone()).collect();
    assert_eq!(formats, ["json_schema", "json_object", "json_object"]);
    assert!(sleeps.waits().is_empty(), "a rejected form is not retried as it was");
    assert_eq!(client.structured_output(), StructuredOutput::JsonObjectSchema);

    // A server that takes no response_format at all ends up with none.
    let server = FaultServer::start([
        Reply::status(400, rejected),
        Reply::status(400, rejected),
        Reply::status(400, rejected),
        Reply::text(GOOD),
    ])
    .await;
    let (client, _) = client_of(config(&server.url()));
    client.ask_json(ask(Role::Questions).with_schema(schema), |v| read_questions(v, 2)).await.unwrap();
    assert_eq!(server.count(), 4);
    assert!(server.requests()[3].body.get("response_format").is_none());
    assert_eq!(client.structured_output(), StructuredOutput::Off);

    // The cache remembers the rejection too: a rerun asks nothing, not even the rejected form.
    let dir = temp_dir("rejected-format");
    let server = FaultServer::start([Reply::status(400, rejected), Reply::text(GOOD)]).await;
    let (client, _) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&server.url()) });
    questions_with_schema(&client).await;
    assert_eq!(server.count(), 2);
    let rerun = FaultServer::start_at(server.shut_down().await, Vec::<Reply>::new()).await;
    let (client, _) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&rerun.url()) });
    questions_with_schema(&client).await;
    assert_eq!((rerun.count(), client.structured_output()), (0, StructuredOutput::JsonObjectSchema));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test]
async fn a_5xx_naming_logprobs_is_tried_again_and_never_cached_as_a_rejection() {
    let dir = temp_dir("transient-logprobs");
    let failing = r#"{"error": {"message": "logprobs: the worker crashed"}}"#;
    let yes = || Reply::text("Yes").with_logprobs(&[("Yes", 0.9), ("No", 0.1)]);
    let server = FaultServer::start([Reply::status(503, failing), yes()]).await;
    let (client, sleeps) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&server.url()) });
    let p = client.p_yes(vec![Message::user("Would you?")]).await.unwrap();
    assert_eq!(p.source, PYesSource::Logprobs, "one 503 is a passing fault, not a verdict");
    assert_eq!((server.count(), sleeps.waits().len()), (2, 1));

    // Failing on every try: this run does without logprobs, the next one asks for them again.
    let question = vec![Message::user("Would you, really?")];
    let mut script = vec![Reply::status(503, failing), Reply::status(503, failing), Reply::status(503, failing)];
    script.extend((0..6).map(|_| Reply::text("Yes")));
    let server = FaultServer::start(script).await;
    let (client, _) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&server.url()) });
    assert!(matches!(client.p_yes(question.clone()).await.unwrap().source, PYesSource::Samples(_)));
    assert!(!client.asks_for_logprobs());
    let rerun = FaultServer::start_at(server.shut_down().await, [yes()]).await;
    let (client, _) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&rerun.url()) });
    assert_eq!(client.p_yes(question).await.unwrap().source, PYesSource::Logprobs);
    assert_eq!(rerun.requests()[0].body["logprobs"], true);
    std::fs::remove_dir_all(&dir).unwrap();
}

async fn questions_with_schema(client: &LlmClient) {
    let home = apricot::fridge::Home::paper();
    let schema = apricot::llm::reader::schema(home, Role::Questions, &[]);
    client.ask_json(ask(Role::Questions).with_schema(schema), |v| read_questions(v, 2)).await.unwrap();
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("apricot-llm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[tokio::test]
async fn a_rerun_is_served_from_the_cache_with_no_call() {
    let dir = temp_dir("rerun");
    let first = FaultServer::start([Reply::text("prose first"), Reply::text(GOOD)]).await;
    let (client, _) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&first.url()) });
    let asked = questions(&client).await.unwrap();
    assert_eq!(first.count(), 2);

    // Another run against the same server: nothing is asked.
    let second = FaultServer::start_at(first.shut_down().await, Vec::<Reply>::new()).await;
    let (again, _) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&second.url()) });
    assert_eq!(questions(&again).await.unwrap(), asked);
    assert_eq!(second.count(), 0);
    let usage = again.usage().role(Role::Questions);
    assert_eq!((usage.calls, usage.cache_hits, usage.tokens()), (0, 2, 0));

    // `--llm-cache refresh` asks again and keeps the new answer.
    let third = FaultServer::start_at(second.shut_down().await, [Reply::text(OTHER)]).await;
    let (refreshed, _) =
        client_of(LlmConfig { cache_dir: Some(dir.clone()), cache_refresh: true, ..config(&third.url()) });
    assert_eq!(refreshed.chat(&ask(Role::Questions)).await.unwrap().content, OTHER);
    let (plain, _) = client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(&third.url()) });
    assert_eq!(plain.chat(&ask(Role::Questions)).await.unwrap().content, OTHER, "the refreshed entry");
    assert_eq!(third.count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

const OTHER: &str = r#"{"questions": ["Do you keep vegetables in the door?"]}"#;

#[tokio::test]
async fn another_server_or_another_served_model_is_asked_not_answered_from_the_cache() {
    let dir = temp_dir("scope");
    let cached = |url: &str| client_of(LlmConfig { cache_dir: Some(dir.clone()), ..config(url) }).0;
    let first = FaultServer::start([Reply::text(GOOD)]).await;
    first.serve_models(&["smollm2-135m"]);
    assert_eq!(cached(&first.url()).chat(&ask(Role::Score)).await.unwrap().content, GOOD);

    // Same request, same model name `default`, another server: its own answer.
    let elsewhere = FaultServer::start([Reply::text(OTHER)]).await;
    assert_eq!(cached(&elsewhere.url()).chat(&ask(Role::Score)).await.unwrap().content, OTHER);

    // The same URL now serving another model under `default`: asked, not replayed.
    let swapped = FaultServer::start_at(first.shut_down().await, [Reply::text(OTHER)]).await;
    swapped.serve_models(&["qwen2.5-0.5b"]);
    let client = cached(&swapped.url());
    assert_eq!(client.chat(&ask(Role::Score)).await.unwrap().content, OTHER);
    assert_eq!(client.chat(&ask(Role::Score)).await.unwrap().content, OTHER, "now from the cache");
    assert_eq!((swapped.count(), swapped.models_asked()), (1, 1), "the list is asked once a client");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test]
async fn the_runs_seed_reaches_sampled_requests_and_seeds_are_cached_apart() {
    let dir = temp_dir("seeds");
    let server =
        FaultServer::respond_with(|r| Reply::text(format!("{{\"questions\": [\"seed {}\"]}}", r.body["seed"])).into())
            .await;
    let seeded = |seed: Option<u64>| {
        client_of(LlmConfig { cache_dir: Some(dir.clone()), sample_seed: seed, ..config(&server.url()) }).0
    };
    let said = |client: LlmClient| async move { client.chat(&ask(Role::Questions)).await.unwrap().content };
    let unseeded = said(seeded(None)).await;
    assert!(unseeded.contains("seed null"), "no run seed, no seed field: {unseeded}");
    let (one, two) = (said(seeded(Some(1))).await, said(seeded(Some(2))).await);
    assert_ne!(one, two, "two seeds, two samples");
    assert_eq!(said(seeded(Some(1))).await, one);
    assert_eq!(server.count(), 3, "seed 1 again comes from the cache");
    let greedy = LlmConfig { temperature: Some(0.0), sample_seed: Some(5), ..config(&server.url()) };
    assert!(client_of(greedy).0.body(&ask(Role::Questions)).get("seed").is_none(), "nothing sampled");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[tokio::test]
async fn requests_in_flight_never_exceed_the_bound() {
    let server = FaultServer::respond_with(|_| Reply::text(GOOD).after(Duration::from_millis(150))).await;
    let (client, _) = client_of(LlmConfig { max_in_flight: 4, ..config(&server.url()) });
    let calls = (0..12).map(|i| {
        let client = client.clone();
        let req = ChatRequest { seed: Some(i), ..ask(Role::Score) };
        tokio::spawn(async move { client.chat(&req).await })
    });
    for call in futures::future::join_all(calls).await {
        call.unwrap().unwrap();
    }
    assert_eq!(server.count(), 12);
    assert_eq!(server.peak_in_flight(), 4);
    assert_eq!(client.limiter().in_flight(), 0);
}

#[tokio::test]
async fn cancelling_stops_running_and_waiting_requests() {
    let server = FaultServer::respond_with(|_| Reply::Hang.into()).await;
    let (client, _) = client_of(LlmConfig { max_in_flight: 2, ..config(&server.url()) });
    let token = apricot::llm::limit::CancellationToken::new();
    let work = client.with_cancellation(token.clone());
    let calls: Vec<_> = (0..5)
        .map(|i| {
            let work = work.clone();
            tokio::spawn(async move { work.chat(&ChatRequest { seed: Some(i), ..ask(Role::Plan) }).await })
        })
        .collect();
    while server.count() < 2 {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    token.cancel();
    for call in calls {
        assert_eq!(call.await.unwrap(), Err(LlmError::Cancelled { role: Role::Plan }));
    }
    assert_eq!(server.count(), 2, "the three waiting requests were never sent");
    assert_eq!(client.limiter().in_flight(), 0);
    // The client itself is not cancelled: other work goes on.
    assert!(!client.limiter().token().is_cancelled());
}

#[tokio::test]
async fn a_planted_key_appears_in_no_error_log_line_or_cache_file() {
    let (logs, _guard) = Logs::capture();
    let dir = temp_dir("planted");
    let echo = |status| Reply::EchoHeaders { status };
    // The server echoes the request's headers, Authorization included, in every way it can.
    let script = [echo(500), echo(500), echo(500), echo(400), echo(401), echo(200), echo(200), echo(200), echo(200)];
    let server = FaultServer::start(script).await;
    let (client, _) =
        client_of(LlmConfig { api_key: Some(ApiKey::new(KEY)), cache_dir: Some(dir.clone()), ..config(&server.url()) });
    let mut errors = vec![
        client.chat(&ask(Role::Score)).await.unwrap_err(),
        client.chat(&ask(Role::Score)).await.unwrap_err(),
        client.chat(&ask(Role::Score)).await.unwrap_err(),
        questions(&client).await.unwrap_err(),
    ];
    let answered = client.chat(&ask(Role::Plan)).await.unwrap();
    assert!(answered.content.contains("<redacted>"), "{}", answered.content);
    errors.push(LlmClient::new(config("not a url")).unwrap_err());
    assert_eq!(server.count(), 9);
    assert!(server.requests().iter().all(|r| r.header("authorization") == Some(&format!("Bearer {KEY}"))));

    for e in &errors {
        for text in [e.to_string(), format!("{e:?}")] {
            assert!(!text.contains(KEY) && !text.contains("0123456789abcdef"), "{text}");
        }
    }
    assert!(errors[3].to_string().contains("<redacted>"), "the echo reached the error, scrubbed: {}", errors[3]);
    assert!(!format!("{client:?}").contains(KEY));
    let logged = logs.text();
    assert!(logged.contains("llm call"), "the test saw the client's log lines: {logged}");
    assert!(!logged.contains(KEY), "{logged}");
    let mut files = 0;
    for entry in walk(&dir) {
        files += 1;
        assert!(!std::fs::read_to_string(&entry).unwrap().contains(KEY), "{}", entry.display());
    }
    assert!(files >= 3, "the answers were cached ({files} files)");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let path = entry.path();
        if path.is_dir() { out.extend(walk(&path)) } else { out.push(path) }
    }
    out
}

/// The lead's preparation graph spawns calls on the runtime: every call's future must be `Send`.
#[test]
fn calls_can_be_spawned() {
    fn send<T: Send>(_: &T) {}
    let client = LlmClient::new(config("http://127.0.0.1:9/v1")).unwrap();
    send(&client.chat(&ask(Role::Score)));
    send(&client.ask_json(ask(Role::Questions), |v| read_questions(v, 2)));
    send(&client.p_yes(vec![Message::user("?")]));
}

#[test]
fn the_model_name_default_is_warned_about_at_start() {
    let (logs, _guard) = Logs::capture();
    // A URL of this test's own: the warning comes once per server a process.
    let url = "http://127.0.0.1:7/warned/v1";
    let _ = client_of(LlmConfig { model: "smollm2".into(), ..config(url) });
    assert!(!logs.text().contains("model name is `default`"), "{}", logs.text());
    let _ = client_of(config(url));
    assert!(logs.text().contains("model name is `default`") && logs.text().contains("APRICOT_LLM_MODEL"));
    let _ = client_of(config(url));
    assert_eq!(logs.text().matches("model name is `default`").count(), 1, "once, not per client");
}
