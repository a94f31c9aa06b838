//! Protocol v1 over HTTP (axum): any `RobotBridge` served as `docs/bridge.openapi.yaml` says.
//! Owns the wire only — the bearer token, problem+json errors, the world's ETag, server-sent
//! events with ids and `Last-Event-ID` — and none of the plans' rules, which live in the bridge
//! it serves. The simulator's own endpoints (`/v1/sim/...`) are served when a `SimControl` is given.

use std::sync::Arc;
use std::time::Duration;

use axum::extract::rejection::JsonRejection;
use axum::extract::{Path, Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{MethodRouter, get, post};
use axum::{Json, Router};
use futures::StreamExt;
use serde::Deserialize;
use serde_json::json;

use super::sim::{Disturbance, Script, Scripted};
use super::{BridgeError, PROTOCOL, PlanRequest, PlanState, RobotBridge, problem_type};

/// The largest request body the bridge reads (a plan of `plans::MAX_ACTIONS` actions is about
/// 45 KiB); a larger one is 413.
pub const MAX_BODY: usize = 128 * 1024;
/// The longest the bridge takes over one request (its body read, the robot asked) before it
/// answers 504: a client that sends its body slowly, or a robot that does not answer, cannot
/// hold a request open for ever. An event stream's answer starts at once; its body is not
/// bounded (keep-alives show it lives).
pub const REQUEST_TIMEOUT: Duration = Duration::from_secs(30);

/// How often an idle event stream sends a comment, so that clients and proxies know it lives.
const KEEP_ALIVE: Duration = Duration::from_secs(2);

/// What the handlers share.
#[derive(Clone)]
struct Served {
    bridge: Arc<dyn RobotBridge>,
    token: Arc<str>,
    sim: Option<Arc<dyn Scripted>>,
    /// Cancelled when the server stops: open event streams end with it.
    stopping: tokio_util::sync::CancellationToken,
}

/// A problem+json answer (RFC 9457) for `e`, with the fields a client needs to act on it.
fn problem(e: &BridgeError) -> Response {
    let status = StatusCode::from_u16(e.status()).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    let mut body = json!({
        "type": problem_type(e.name()),
        "title": e.name().replace('-', " "),
        "status": status.as_u16(),
        "detail": e.to_string(),
    });
    match e {
        BridgeError::StaleWorld { planned, current } => {
            body["planned_revision"] = json!(planned);
            body["current_revision"] = json!(current);
        }
        BridgeError::PlanConflict { running } => body["running_plan"] = json!(running),
        BridgeError::PlanIdTaken(id) => body["plan_id"] = json!(id),
        BridgeError::InvalidPlan { action, .. } => body["action_index"] = json!(action),
        BridgeError::MethodNotAllowed { allow } => body["allow"] = json!(allow),
        _ => {}
    }
    let mut response = (status, body.to_string()).into_response();
    response.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/problem+json"));
    if matches!(e, BridgeError::Unauthorized) {
        response.headers_mut().insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
    }
    if let BridgeError::MethodNotAllowed { allow } = e
        && let Ok(v) = HeaderValue::from_str(allow)
    {
        response.headers_mut().insert(header::ALLOW, v);
    }
    response
}

struct Problem(BridgeError);

impl IntoResponse for Problem {
    fn into_response(self) -> Response {
        problem(&self.0)
    }
}

impl From<BridgeError> for Problem {
    fn from(e: BridgeError) -> Problem {
        Problem(e)
    }
}

/// A JSON body that did not read, as the problem naming what was wrong with it: over the limit
/// (413), not JSON (415), or not what the endpoint takes (400, unknown fields included).
fn body_problem(what: &str, rejection: JsonRejection) -> Problem {
    let text = format!("{what}: {}", rejection.body_text());
    Problem(match rejection.status() {
        StatusCode::PAYLOAD_TOO_LARGE => BridgeError::TooLarge(text),
        StatusCode::UNSUPPORTED_MEDIA_TYPE => BridgeError::NotJson(text),
        _ => BridgeError::BadRequest(text),
    })
}

type Answer = Result<Response, Problem>;

fn json_response(status: StatusCode, value: &impl serde::Serialize) -> Response {
    (status, Json(value)).into_response()
}

/// Every endpoint as the OpenAPI file names it (method, path), with its handler; the router is
/// built from this list and a test holds it against `docs/bridge.openapi.yaml`.
fn endpoints(sim: bool) -> Vec<(&'static str, &'static str, MethodRouter<Served>)> {
    let mut list: Vec<(&'static str, &'static str, MethodRouter<Served>)> = vec![
        ("get", "/v1/health", get(health)),
        ("get", "/v1/capabilities", get(capabilities)),
        ("get", "/v1/world", get(world)),
        ("get", "/v1/plans", get(list)),
        ("post", "/v1/plans", post(submit)),
        ("get", "/v1/plans/{id}", get(plan)),
        ("get", "/v1/plans/{id}/events", get(events)),
        ("post", "/v1/plans/{id}/cancel", post(cancel)),
        ("get", "/v1/estop", get(estop_state)),
        ("post", "/v1/estop", post(estop)),
        ("post", "/v1/estop/reset", post(reset)),
    ];
    if sim {
        list.extend([
            ("post", "/v1/sim/script", post(sim_script)),
            ("post", "/v1/sim/disturb", post(sim_disturb)),
            ("post", "/v1/sim/hold", post(sim_hold)),
        ]);
    }
    list
}

/// The (method, path) pairs served, the simulator's included when `sim`.
pub fn served_paths(sim: bool) -> Vec<(&'static str, &'static str)> {
    endpoints(sim).into_iter().map(|(m, p, _)| (m, p)).collect()
}

/// The protocol's router; requests other than health need `Bearer token`.
fn router(served: Served) -> Router {
    let mut router = Router::new();
    let list = endpoints(served.sim.is_some());
    let allowed = |path: &str| {
        let methods: Vec<String> = list.iter().filter(|e| e.1 == path).map(|e| e.0.to_uppercase()).collect();
        methods.join(", ")
    };
    let mut allow: Vec<(&'static str, String)> = list.iter().map(|e| (e.1, allowed(e.1))).collect();
    allow.dedup();
    for (_, path, handler) in list {
        router = router.route(path, handler);
    }
    let allow = Arc::new(allow);
    router
        .fallback(|| async { Problem(BridgeError::NotFound("no such endpoint in protocol v1".into())) })
        .method_not_allowed_fallback(move |uri: axum::http::Uri| {
            let allow = allow.clone();
            async move {
                let methods = allow.iter().find(|(p, _)| path_matches(p, uri.path())).map(|(_, m)| m.clone());
                Problem(BridgeError::MethodNotAllowed { allow: methods.unwrap_or_default() })
            }
        })
        .layer(axum::extract::DefaultBodyLimit::max(MAX_BODY))
        .layer(axum::middleware::from_fn_with_state(served.clone(), authorize))
        .layer(axum::middleware::from_fn_with_state(REQUEST_TIMEOUT, deadline))
        .with_state(served)
}

/// Whether a request path fits an endpoint's path (`{id}` takes any one segment).
fn path_matches(pattern: &str, path: &str) -> bool {
    let (p, q): (Vec<&str>, Vec<&str>) = (pattern.split('/').collect(), path.split('/').collect());
    p.len() == q.len() && p.iter().zip(&q).all(|(a, b)| a.starts_with('{') || a == b)
}

/// Whether `given` is `expected`, taking as long whatever the first differing byte.
fn same_secret(given: &[u8], expected: &[u8]) -> bool {
    given.len() == expected.len() && given.iter().zip(expected).fold(0u8, |acc, (a, b)| acc | (a ^ b)) == 0
}

/// Answers 504 (problem `timeout`) when a request takes longer than `limit`.
async fn deadline(State(limit): State<Duration>, request: Request, next: Next) -> Response {
    let endpoint = format!("{} {}", request.method(), request.uri().path());
    match tokio::time::timeout(limit, next.run(request)).await {
        Ok(response) => response,
        Err(_) => problem(&BridgeError::Timeout(format!("{limit:?} ({endpoint}, on the bridge's side)"))),
    }
}

async fn authorize(State(served): State<Served>, request: Request, next: Next) -> Response {
    if request.uri().path() == "/v1/health" {
        return next.run(request).await;
    }
    let given = request
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split_once(' '))
        .filter(|(scheme, _)| scheme.eq_ignore_ascii_case("bearer"))
        .map(|(_, t)| t.trim());
    match given {
        Some(t) if same_secret(t.as_bytes(), served.token.as_bytes()) => next.run(request).await,
        _ => problem(&BridgeError::Unauthorized),
    }
}

/// How long health waits for the robot to say what it sees.
const HEALTH_LOOK: Duration = Duration::from_secs(2);

/// The server answers, and says whether the robot does, whether the e-stop is latched and, for a
/// robot behind a connection, its link (without the token: nothing of the world is shown).
async fn health(State(s): State<Served>) -> Response {
    let robot = match tokio::time::timeout(HEALTH_LOOK, s.bridge.world()).await {
        Ok(Ok(_)) => "ok".to_string(),
        Ok(Err(e)) => format!("unavailable: {e}"),
        Err(_) => format!("unavailable: no answer within {HEALTH_LOOK:?}"),
    };
    let estopped = s.bridge.estopped().await.ok();
    let mut body = json!({"status": "ok", "protocol": PROTOCOL, "robot": robot, "estopped": estopped});
    if let Some(link) = s.bridge.link() {
        body["link"] = json!(link);
    }
    json_response(StatusCode::OK, &body)
}

/// The plan state a listing asks for (`?state=running`), if any; anything else is refused.
fn listing_state(query: Option<&str>) -> Result<Option<PlanState>, BridgeError> {
    let mut state = None;
    for pair in query.unwrap_or("").split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
        if key != "state" {
            return Err(BridgeError::BadRequest(format!("query: '{key}' is not a parameter here (state)")));
        }
        state = Some(serde_json::from_value::<PlanState>(json!(value)).map_err(|_| {
            BridgeError::BadRequest(format!(
                "state: '{value}' is not a plan state (queued, running, succeeded, failed, cancelled, aborted)"
            ))
        })?);
    }
    Ok(state)
}

async fn list(State(s): State<Served>, uri: axum::http::Uri) -> Answer {
    let state = listing_state(uri.query())?;
    Ok(json_response(StatusCode::OK, &s.bridge.plans(state).await?))
}

async fn estop_state(State(s): State<Served>) -> Answer {
    Ok(json_response(StatusCode::OK, &json!({"estopped": s.bridge.estopped().await?})))
}

async fn capabilities(State(s): State<Served>) -> Answer {
    Ok(json_response(StatusCode::OK, &s.bridge.capabilities().await?))
}

/// The world's entity tag: its revision, which changes exactly when what the robot sees does.
fn etag(revision: u64) -> String {
    format!("\"{revision}\"")
}

async fn world(State(s): State<Served>, headers: HeaderMap) -> Answer {
    let view = s.bridge.world().await?;
    let tag = etag(view.revision);
    let unchanged = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|t| t.trim() == tag || t.trim() == "*"));
    let mut response =
        if unchanged { StatusCode::NOT_MODIFIED.into_response() } else { json_response(StatusCode::OK, &view) };
    if let Ok(v) = HeaderValue::from_str(&tag) {
        response.headers_mut().insert(header::ETAG, v);
    }
    Ok(response)
}

async fn submit(State(s): State<Served>, body: Result<Json<PlanRequest>, JsonRejection>) -> Answer {
    let Json(request) = body.map_err(|r| body_problem("plan", r))?;
    let submitted = s.bridge.submit(request).await?;
    let status = if submitted.created { StatusCode::ACCEPTED } else { StatusCode::OK };
    let mut response = json_response(status, &submitted.status);
    if let Ok(v) = HeaderValue::from_str(&format!("/v1/plans/{}", submitted.status.id)) {
        response.headers_mut().insert(header::LOCATION, v);
    }
    Ok(response)
}

async fn plan(State(s): State<Served>, Path(id): Path<String>) -> Answer {
    Ok(json_response(StatusCode::OK, &s.bridge.plan(id).await?))
}

async fn events(State(s): State<Served>, Path(id): Path<String>, headers: HeaderMap) -> Answer {
    let after = match headers.get("last-event-id") {
        None => 0,
        Some(v) => v.to_str().ok().and_then(|t| t.trim().parse::<u64>().ok()).ok_or_else(|| {
            BridgeError::BadRequest("Last-Event-ID: expected the number of the last event received".into())
        })?,
    };
    let mut events = s.bridge.events(id, after).await?;
    // A finished plan's stream resumed past its last event: 204, which tells a browser's
    // EventSource to stop reconnecting, rather than an empty 200 it would open again forever.
    let first = match futures::FutureExt::now_or_never(events.next()) {
        Some(None) => return Ok(StatusCode::NO_CONTENT.into_response()),
        Some(Some(e)) => Some(e),
        None => None,
    };
    let events = futures::stream::iter(first).chain(events);
    let stream = events.take_until(s.stopping.clone().cancelled_owned()).map(|item| {
        let e = item.map_err(|e| axum::Error::new(e.to_string()))?;
        SseEvent::default().id(e.id.to_string()).event(e.kind.name()).json_data(&e)
    });
    Ok(Sse::new(stream).keep_alive(KeepAlive::new().interval(KEEP_ALIVE)).into_response())
}

async fn cancel(State(s): State<Served>, Path(id): Path<String>) -> Answer {
    Ok(json_response(StatusCode::OK, &s.bridge.cancel(id).await?))
}

async fn estop(State(s): State<Served>) -> Answer {
    s.bridge.estop().await?;
    Ok(json_response(StatusCode::OK, &json!({"estopped": true})))
}

async fn reset(State(s): State<Served>) -> Answer {
    s.bridge.reset().await?;
    Ok(json_response(StatusCode::OK, &json!({"estopped": false})))
}

fn sim_of(s: &Served) -> Result<&dyn Scripted, Problem> {
    s.sim.as_deref().ok_or_else(|| Problem(BridgeError::NotFound("this robot cannot be scripted".into())))
}

async fn sim_script(State(s): State<Served>, body: Result<Json<Script>, JsonRejection>) -> Answer {
    let Json(script) = body.map_err(|r| body_problem("script", r))?;
    sim_of(&s)?.script(script).await.map_err(|e| Problem(BridgeError::BadRequest(format!("script: {e}"))))?;
    Ok(StatusCode::NO_CONTENT.into_response())
}

async fn sim_disturb(State(s): State<Served>, body: Result<Json<Disturbance>, JsonRejection>) -> Answer {
    let Json(d) = body.map_err(|r| body_problem("disturbance", r))?;
    let problems =
        sim_of(&s)?.disturb(d).await.map_err(|e| Problem(BridgeError::BadRequest(format!("disturbance: {e}"))))?;
    Ok(json_response(StatusCode::OK, &json!({ "problems": problems })))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Hold {
    hold: bool,
}

async fn sim_hold(State(s): State<Served>, body: Result<Json<Hold>, JsonRejection>) -> Answer {
    let Json(Hold { hold }) = body.map_err(|r| body_problem("hold", r))?;
    sim_of(&s)?.hold(hold).await.map_err(|e| Problem(BridgeError::BadRequest(format!("hold: {e}"))))?;
    Ok(StatusCode::NO_CONTENT.into_response())
}

/// A running server: its address, and a way to stop it.
pub struct Running {
    pub addr: std::net::SocketAddr,
    stopping: tokio_util::sync::CancellationToken,
    task: tokio::task::JoinHandle<()>,
}

impl Running {
    /// Stops listening and ends the open connections (a bridge that goes away).
    pub async fn stop(self) {
        self.stopping.cancel();
        let _ = self.task.await;
    }

    /// Waits until the server ends (it ends only when stopped, or its listener fails).
    pub async fn wait(self) -> anyhow::Result<()> {
        self.task.await.map_err(|e| anyhow::anyhow!("the bridge's server task ended: {e}"))
    }
}

/// Serves protocol v1 over `bridge` on `listener` in a task of its own; every request but
/// health needs `Authorization: Bearer token`, and the simulator's endpoints are there when
/// `sim` (a robot tests can script) is given.
pub fn start(
    listener: tokio::net::TcpListener,
    bridge: Arc<dyn RobotBridge>,
    token: &str,
    sim: Option<Arc<dyn Scripted>>,
) -> std::io::Result<Running> {
    let addr = listener.local_addr()?;
    let stopping = tokio_util::sync::CancellationToken::new();
    let app = router(Served { bridge, token: token.into(), sim, stopping: stopping.clone() });
    let stopped = stopping.clone();
    // Events are small writes: without TCP_NODELAY each waits for the peer's delayed ACK (~40 ms).
    let listener = axum::serve::ListenerExt::tap_io(listener, |tcp: &mut tokio::net::TcpStream| {
        if let Err(e) = tcp.set_nodelay(true) {
            tracing::warn!("bridge server: cannot set TCP_NODELAY: {e}");
        }
    });
    let task = tokio::spawn(async move {
        let serve = axum::serve(listener, app).with_graceful_shutdown(stopped.cancelled_owned());
        if let Err(e) = serve.await {
            tracing::error!("bridge server on {addr}: {e}");
        }
    });
    Ok(Running { addr, stopping, task })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn a_request_over_the_deadline_is_answered_504_with_a_problem() {
        let slow = || async {
            tokio::time::sleep(Duration::from_millis(500)).await;
            "late"
        };
        let app: Router = Router::new()
            .route("/slow", get(slow))
            .route("/quick", get(|| async { "ok" }))
            .layer(axum::middleware::from_fn_with_state(Duration::from_millis(50), deadline));
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let url = format!("http://{}", listener.local_addr().unwrap());
        tokio::spawn(async move { axum::serve(listener, app).await });
        let client = reqwest::Client::builder().no_proxy().build().unwrap();
        let quick = client.get(format!("{url}/quick")).send().await.unwrap();
        assert_eq!(quick.status(), 200);
        let late = client.get(format!("{url}/slow")).send().await.unwrap();
        assert_eq!(late.status(), 504);
        let body: serde_json::Value = serde_json::from_slice(&late.bytes().await.unwrap()).unwrap();
        assert_eq!(body["type"], problem_type("timeout"));
        assert!(body["detail"].as_str().unwrap().contains("GET /slow"), "{body}");
    }

    #[test]
    fn secrets_compare_whole() {
        assert!(same_secret(b"abc", b"abc"));
        assert!(!same_secret(b"abd", b"abc") && !same_secret(b"ab", b"abc") && !same_secret(b"", b"abc"));
    }
}
