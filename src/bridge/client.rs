//! The HTTP bridge: a `RobotBridge` across the wire to any protocol v1 server (`apricot bridge
//! serve`, or a robot's own). Owns the client side of the wire: the token, timeouts, problem+json
//! read back into `BridgeError`, retries of the calls that are safe to repeat (every call of v1
//! is: a plan is named by its id), and an event stream that reconnects after a drop and resumes
//! with `Last-Event-ID`, so that no event is lost or seen twice.

use std::collections::VecDeque;
use std::time::Duration;

use bytes::Bytes;
use futures::StreamExt;
use futures::future::BoxFuture;
use futures::stream::BoxStream;
use reqwest::{Method, StatusCode};
use serde::de::DeserializeOwned;

use super::sse::{Frame, Parser};
use super::{
    BridgeError, Capabilities, Event, EventKind, Events, PlanRequest, PlanState, PlanStatus, RobotBridge, Submitted,
    WorldView,
};

/// How hard the client tries before it says the bridge is gone: a call that gets no answer
/// within `timeout` fails at once; a connection refused or dropped is tried again.
#[derive(Clone, Copy, Debug)]
pub struct Patience {
    /// The longest one call may take (the event stream: the longest silence, its keep-alives
    /// included).
    pub timeout: Duration,
    /// How many times in a row a call or the stream is tried before the client gives up.
    pub attempts: u32,
    /// The wait before the first retry; it doubles up to a second.
    pub backoff: Duration,
}

impl Default for Patience {
    fn default() -> Patience {
        Patience { timeout: Duration::from_secs(10), attempts: 20, backoff: Duration::from_millis(50) }
    }
}

impl Patience {
    fn wait(&self, failures: u32) -> Duration {
        (self.backoff * 2u32.saturating_pow(failures.min(16))).min(Duration::from_secs(1))
    }
}

/// Told of each retry: how many calls in a row have failed, and why the last did.
pub type OnRetry = std::sync::Arc<dyn Fn(u32, &BridgeError) + Send + Sync>;

/// A protocol v1 bridge at `base` (e.g. `http://127.0.0.1:8765`).
#[derive(Clone)]
pub struct HttpBridge {
    base: String,
    token: Option<String>,
    patience: Patience,
    calls: reqwest::Client,
    streams: reqwest::Client,
    on_retry: Option<OnRetry>,
}

fn transport(e: &reqwest::Error, base: &str, endpoint: &str, timeout: Duration) -> BridgeError {
    if e.is_timeout() {
        BridgeError::Timeout(format!("{timeout:?} ({endpoint} on {base})"))
    } else if e.is_connect() {
        BridgeError::Unreachable(format!("{base} ({endpoint})"))
    } else {
        BridgeError::Unreachable(format!("{base} ({endpoint}): {e}"))
    }
}

/// The `BridgeError` a problem+json answer stands for; an answer that is not one is a protocol
/// error naming the endpoint.
fn read_problem(status: StatusCode, body: &[u8], endpoint: &str) -> BridgeError {
    let v: serde_json::Value = serde_json::from_slice(body).unwrap_or(serde_json::Value::Null);
    let text = |key: &str| v.get(key).and_then(|t| t.as_str()).unwrap_or("").to_string();
    let number = |key: &str| v.get(key).and_then(|n| n.as_u64()).unwrap_or(0);
    let kind = text("type");
    let name = kind.rsplit([':', '/']).next().unwrap_or("");
    let detail = text("detail");
    match name {
        "unauthorized" => BridgeError::Unauthorized,
        _ if status == StatusCode::UNAUTHORIZED => BridgeError::Unauthorized,
        "not-found" => BridgeError::NotFound(format!("{endpoint}: {detail}")),
        "bad-request" => BridgeError::BadRequest(format!("{endpoint}: {detail}")),
        "too-large" => BridgeError::TooLarge(format!("{endpoint}: {detail}")),
        "not-json" => BridgeError::NotJson(format!("{endpoint}: {detail}")),
        "method-not-allowed" => BridgeError::MethodNotAllowed { allow: text("allow") },
        "invalid-plan" => BridgeError::InvalidPlan {
            action: number("action_index") as usize,
            message: detail.split_once(": ").map_or(detail.clone(), |(_, m)| m.to_string()),
        },
        "stale-world" => {
            BridgeError::StaleWorld { planned: number("planned_revision"), current: number("current_revision") }
        }
        "plan-conflict" => BridgeError::PlanConflict { running: text("running_plan") },
        "plan-id-taken" => BridgeError::PlanIdTaken(text("plan_id")),
        "estopped" => BridgeError::Estopped,
        "robot-unavailable" => BridgeError::Robot(detail),
        "timeout" => BridgeError::Timeout(detail),
        _ => BridgeError::Protocol(format!(
            "{endpoint}: HTTP {} without a problem v1 knows{}",
            status.as_u16(),
            if detail.is_empty() { String::new() } else { format!(" ({detail})") }
        )),
    }
}

fn decode<T: DeserializeOwned>(body: &[u8], endpoint: &str) -> Result<T, BridgeError> {
    serde_json::from_slice(body)
        .map_err(|e| BridgeError::Protocol(format!("{endpoint}: the answer does not read: {e}")))
}

impl HttpBridge {
    /// A client for the bridge at `base`, sending `token` (if any) with every call.
    pub fn new(base: &str, token: Option<String>, patience: Patience) -> Result<HttpBridge, BridgeError> {
        let base = base.trim_end_matches('/');
        if !(base.starts_with("http://") || base.starts_with("https://")) || base.contains(char::is_whitespace) {
            return Err(BridgeError::BadRequest(format!(
                "bridge address '{base}': expected http://HOST:PORT or https://HOST:PORT"
            )));
        }
        let build = |b: reqwest::ClientBuilder| {
            b.connect_timeout(patience.timeout)
                .no_proxy()
                .build()
                .map_err(|e| BridgeError::Unreachable(format!("{base}: cannot make an HTTP client: {e}")))
        };
        Ok(HttpBridge {
            base: base.to_string(),
            token: token.filter(|t| !t.is_empty()),
            patience,
            calls: build(reqwest::Client::builder().timeout(patience.timeout))?,
            streams: build(reqwest::Client::builder().read_timeout(patience.timeout))?,
            on_retry: None,
        })
    }

    /// The same client, telling `on_retry` each time it tries a call or the stream again (the
    /// console says "connecting (try N)").
    pub fn with_on_retry(self, on_retry: OnRetry) -> HttpBridge {
        HttpBridge { on_retry: Some(on_retry), ..self }
    }

    fn retrying(&self, failures: u32, e: &BridgeError) {
        if let Some(tell) = &self.on_retry {
            tell(failures, e);
        }
    }

    fn request(&self, client: &reqwest::Client, method: Method, path: &str) -> reqwest::RequestBuilder {
        let r = client.request(method, format!("{}{path}", self.base));
        match &self.token {
            Some(t) => r.bearer_auth(t),
            None => r,
        }
    }

    /// One call, tried again while the connection (not the bridge) fails; a status that is not
    /// 2xx is read back as the problem it names.
    async fn call(
        &self,
        method: Method,
        path: &str,
        body: Option<Vec<u8>>,
    ) -> Result<(StatusCode, Bytes), BridgeError> {
        let endpoint = format!("{method} {path}");
        let mut failures = 0;
        loop {
            let mut r = self.request(&self.calls, method.clone(), path);
            if let Some(b) = &body {
                r = r.header(reqwest::header::CONTENT_TYPE, "application/json").body(b.clone());
            }
            let answer = async {
                let response = r.send().await?;
                let status = response.status();
                Ok::<_, reqwest::Error>((status, response.bytes().await?))
            };
            let e = match answer.await {
                Ok((status, bytes)) if status.is_success() => return Ok((status, bytes)),
                Ok((status, bytes)) => return Err(read_problem(status, &bytes, &endpoint)),
                Err(e) => transport(&e, &self.base, &endpoint, self.patience.timeout),
            };
            failures += 1;
            // A bridge that is away refuses at once and is asked again; one that takes the call
            // and says nothing has had its time.
            if failures >= self.patience.attempts || matches!(e, BridgeError::Timeout(_)) {
                return Err(e);
            }
            tracing::warn!("bridge: {e}; trying again");
            self.retrying(failures, &e);
            tokio::time::sleep(self.patience.wait(failures)).await;
        }
    }

    async fn get<T: DeserializeOwned>(&self, path: &str) -> Result<T, BridgeError> {
        let (_, body) = self.call(Method::GET, path, None).await?;
        decode(&body, &format!("GET {path}"))
    }

    async fn post<T: DeserializeOwned>(
        &self,
        path: &str,
        body: Option<Vec<u8>>,
    ) -> Result<(StatusCode, T), BridgeError> {
        let (status, answer) = self.call(Method::POST, path, body).await?;
        Ok((status, decode(&answer, &format!("POST {path}"))?))
    }

    /// The bridge's health check, as it answered (`robot`, `estopped`, ...; it needs no token).
    pub async fn health(&self) -> Result<serde_json::Value, BridgeError> {
        self.get("/v1/health").await
    }

    /// The plan's event stream after event `after`, as raw bytes; None when the bridge says
    /// there is nothing more (204: the plan finished and its last event was had).
    async fn open(&self, id: &str, after: u64) -> Result<Option<Body>, BridgeError> {
        let path = format!("/v1/plans/{id}/events");
        let endpoint = format!("GET {path}");
        let mut r =
            self.request(&self.streams, Method::GET, &path).header(reqwest::header::ACCEPT, "text/event-stream");
        if after > 0 {
            r = r.header("Last-Event-ID", after.to_string());
        }
        let response = r.send().await.map_err(|e| transport(&e, &self.base, &endpoint, self.patience.timeout))?;
        let status = response.status();
        if !status.is_success() {
            let body = response.bytes().await.unwrap_or_default();
            return Err(read_problem(status, &body, &endpoint));
        }
        if status == StatusCode::NO_CONTENT {
            return Ok(None);
        }
        Ok(Some(response.bytes_stream().boxed()))
    }

    /// Opens the stream again after a drop, as often as patience allows.
    async fn reopen(&self, id: &str, after: u64, failures: &mut u32) -> Result<Option<Body>, BridgeError> {
        loop {
            *failures += 1;
            tokio::time::sleep(self.patience.wait(*failures)).await;
            match self.open(id, after).await {
                Ok(body) => return Ok(body),
                Err(e) if e.transient() && *failures < self.patience.attempts => {
                    tracing::warn!("bridge: events of plan {id}: {e}; trying again");
                    self.retrying(*failures, &e);
                }
                Err(e) => return Err(e),
            }
        }
    }
}

/// An event stream's bytes as they come.
type Body = BoxStream<'static, reqwest::Result<Bytes>>;

/// Where a plan's event stream is.
struct Follow {
    bridge: HttpBridge,
    id: String,
    /// The id of the last event handed on.
    last: u64,
    body: Option<BoxStream<'static, reqwest::Result<Bytes>>>,
    parser: Parser,
    frames: VecDeque<Frame>,
    /// Drops in a row since the last event.
    failures: u32,
    done: bool,
}

impl Follow {
    /// The event `frame` carries, checked against its SSE id and event name.
    fn read(&self, frame: &Frame) -> Result<Event, BridgeError> {
        let bad = |why: String| {
            BridgeError::Protocol(format!("GET /v1/plans/{}/events, the event after id {}: {why}", self.id, self.last))
        };
        let event: Event = serde_json::from_str(&frame.data).map_err(|e| bad(format!("data does not read: {e}")))?;
        if frame.id.as_deref() != Some(event.id.to_string().as_str()) {
            return Err(bad(format!("its id field {:?} is not its data's id {}", frame.id, event.id)));
        }
        if frame.event.as_deref().is_some_and(|name| name != event.kind.name()) {
            return Err(bad(format!("named {:?} but its data is {}", frame.event, event.kind.name())));
        }
        if event.plan != self.id {
            return Err(bad(format!("it belongs to plan '{}'", event.plan)));
        }
        Ok(event)
    }

    async fn next(&mut self) -> Option<Result<Event, BridgeError>> {
        loop {
            if let Some(frame) = self.frames.pop_front() {
                let event = match self.read(&frame) {
                    Ok(e) => e,
                    Err(e) => {
                        self.done = true;
                        return Some(Err(e));
                    }
                };
                // A server that sends an event again after a resume: seen already.
                if event.id <= self.last {
                    continue;
                }
                self.last = event.id;
                self.failures = 0;
                self.done = matches!(event.kind, EventKind::PlanFinished { .. });
                return Some(Ok(event));
            }
            if self.done {
                return None;
            }
            let chunk = match &mut self.body {
                Some(body) => body.next().await,
                None => None,
            };
            match chunk {
                Some(Ok(bytes)) => match self.parser.feed(&bytes) {
                    Ok(frames) => self.frames.extend(frames),
                    Err(why) => {
                        self.done = true;
                        return Some(Err(BridgeError::Protocol(format!(
                            "GET /v1/plans/{}/events: not an event stream: {why}",
                            self.id
                        ))));
                    }
                },
                // The connection dropped, or the stream ended before plan_finished: resume.
                Some(Err(_)) | None => {
                    self.body = None;
                    self.parser = Parser::default();
                    match self.bridge.reopen(&self.id, self.last, &mut self.failures).await {
                        Ok(Some(body)) => self.body = Some(body),
                        // Nothing more: the plan had finished.
                        Ok(None) => self.done = true,
                        Err(e) => {
                            self.done = true;
                            return Some(Err(e));
                        }
                    }
                }
            }
        }
    }
}

impl RobotBridge for HttpBridge {
    fn capabilities(&self) -> BoxFuture<'_, Result<Capabilities, BridgeError>> {
        Box::pin(self.get("/v1/capabilities"))
    }

    fn world(&self) -> BoxFuture<'_, Result<WorldView, BridgeError>> {
        Box::pin(self.get("/v1/world"))
    }

    fn submit(&self, plan: PlanRequest) -> BoxFuture<'_, Result<Submitted, BridgeError>> {
        Box::pin(async move {
            let body = serde_json::to_vec(&plan).map_err(|e| BridgeError::BadRequest(format!("plan: {e}")))?;
            let (code, status) = self.post::<PlanStatus>("/v1/plans", Some(body)).await?;
            Ok(Submitted { status, created: code == StatusCode::ACCEPTED })
        })
    }

    fn plan(&self, id: String) -> BoxFuture<'_, Result<PlanStatus, BridgeError>> {
        Box::pin(async move { self.get(&format!("/v1/plans/{id}")).await })
    }

    fn events(&self, id: String, after: u64) -> BoxFuture<'_, Result<Events, BridgeError>> {
        Box::pin(async move {
            let body = self.open(&id, after).await?;
            let follow = Follow {
                bridge: self.clone(),
                id,
                last: after,
                done: body.is_none(),
                body,
                parser: Parser::default(),
                frames: VecDeque::new(),
                failures: 0,
            };
            let stream = futures::stream::unfold(follow, |mut f| async move { f.next().await.map(|e| (e, f)) });
            Ok(stream.boxed())
        })
    }

    fn cancel(&self, id: String) -> BoxFuture<'_, Result<PlanStatus, BridgeError>> {
        Box::pin(async move { Ok(self.post(&format!("/v1/plans/{id}/cancel"), None).await?.1) })
    }

    fn estop(&self) -> BoxFuture<'_, Result<(), BridgeError>> {
        Box::pin(async move { self.post::<serde_json::Value>("/v1/estop", None).await.map(drop) })
    }

    fn reset(&self) -> BoxFuture<'_, Result<(), BridgeError>> {
        Box::pin(async move { self.post::<serde_json::Value>("/v1/estop/reset", None).await.map(drop) })
    }

    fn estopped(&self) -> BoxFuture<'_, Result<bool, BridgeError>> {
        Box::pin(async move {
            let answer: serde_json::Value = self.get("/v1/estop").await?;
            answer["estopped"]
                .as_bool()
                .ok_or_else(|| BridgeError::Protocol("GET /v1/estop: no boolean 'estopped'".into()))
        })
    }

    fn plans(&self, state: Option<PlanState>) -> BoxFuture<'_, Result<Vec<PlanStatus>, BridgeError>> {
        Box::pin(async move {
            match state {
                Some(s) => self.get(&format!("/v1/plans?state={}", s.name())).await,
                None => self.get("/v1/plans").await,
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problems_read_back_as_the_errors_they_name() {
        let body = br#"{"type":"urn:apricot:bridge:problem:stale-world","status":409,"planned_revision":2,"current_revision":5}"#;
        assert_eq!(
            read_problem(StatusCode::CONFLICT, body, "POST /v1/plans"),
            BridgeError::StaleWorld { planned: 2, current: 5 }
        );
        assert_eq!(read_problem(StatusCode::UNAUTHORIZED, b"", "GET /v1/world"), BridgeError::Unauthorized);
        let e = read_problem(StatusCode::INTERNAL_SERVER_ERROR, b"<html>", "GET /v1/world");
        assert_eq!(e, BridgeError::Protocol("GET /v1/world: HTTP 500 without a problem v1 knows".into()));
    }

    #[test]
    fn an_address_that_is_not_http_is_refused() {
        for bad in ["localhost:8765", "ftp://x", "http://a b"] {
            let Err(e) = HttpBridge::new(bad, None, Patience::default()) else { panic!("{bad} was taken") };
            assert!(e.to_string().contains("expected http://HOST:PORT"), "{e}");
        }
    }
}
