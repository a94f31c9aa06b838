//! A scripted Chat Completions server on loopback, for tests and benchmarks that need a model
//! that misbehaves on cue: each request takes the next scripted step (or, once the script is
//! used up, asks a responder function), waits the step's latency and replies: an answer with or
//! without log-probabilities and `usage`, a refusal, any status with any headers and body (429
//! with `Retry-After`, 500, 401), a hang past any timeout, a connection closed with no answer, or
//! one cut mid-body. It
//! records every request (arrival time, path, headers, JSON body) and the most requests it had in
//! flight at once. `GET /v1/models` lists the models `serve_models` names (404 until then),
//! outside the script and the record. It listens on 127.0.0.1 on a free port and stops when
//! dropped (or `shut_down`, which frees the port for another server at it). `Logs`
//! captures what `tracing` writes meanwhile, for tests that check what the log says.

use std::collections::VecDeque;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use bytes::Bytes;
use http_body_util::combinators::BoxBody;
use http_body_util::{BodyExt, Full, StreamBody};
use hyper::body::{Frame, Incoming};
use hyper::server::conn::http1;
use hyper::service::service_fn;
use hyper::{Request, Response};
use hyper_util::rt::TokioIo;
use serde_json::{Value, json};
use tokio::net::TcpListener;

use super::Role;
use tokio_util::sync::CancellationToken;

#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    /// A Chat Completions answer.
    Chat {
        content: Option<String>,
        refusal: Option<String>,
        finish_reason: String,
        /// The first token's alternatives; the first one is the token sent.
        top_logprobs: Option<Vec<(String, f64)>>,
        usage: bool,
    },
    /// Any status, headers and body (a malformed answer is a 200 with a broken body).
    Status { status: u16, headers: Vec<(String, String)>, body: String },
    /// Never answers; the connection stays open until the client gives up.
    Hang,
    /// Starts a 200 answer, then cuts the connection before the body is complete.
    ResetMidBody,
    /// Closes the connection without a word, as a server that crashed or reset it does.
    Close,
    /// Answers with the request's headers as the model's text, or as the body of an error status.
    EchoHeaders { status: u16 },
}

impl Reply {
    pub fn text(content: impl Into<String>) -> Reply {
        Reply::Chat {
            content: Some(content.into()),
            refusal: None,
            finish_reason: "stop".into(),
            top_logprobs: None,
            usage: true,
        }
    }

    pub fn refusal(reason: impl Into<String>) -> Reply {
        Reply::Chat {
            content: None,
            refusal: Some(reason.into()),
            finish_reason: "stop".into(),
            top_logprobs: None,
            usage: true,
        }
    }

    /// The answer with its first token's alternatives, given as probabilities (sent as logs).
    pub fn with_logprobs(self, top: &[(&str, f64)]) -> Reply {
        match self {
            Reply::Chat { content, refusal, finish_reason, usage, .. } => Reply::Chat {
                content,
                refusal,
                finish_reason,
                top_logprobs: Some(top.iter().map(|(t, p)| (t.to_string(), p.ln())).collect()),
                usage,
            },
            other => other,
        }
    }

    /// The answer without a `usage` object, as some servers send it.
    pub fn without_usage(self) -> Reply {
        match self {
            Reply::Chat { content, refusal, finish_reason, top_logprobs, .. } => {
                Reply::Chat { content, refusal, finish_reason, top_logprobs, usage: false }
            }
            other => other,
        }
    }

    pub fn finished_by(self, reason: &str) -> Reply {
        match self {
            Reply::Chat { content, refusal, top_logprobs, usage, .. } => {
                Reply::Chat { content, refusal, finish_reason: reason.into(), top_logprobs, usage }
            }
            other => other,
        }
    }

    pub fn status(status: u16, body: impl Into<String>) -> Reply {
        Reply::Status { status, headers: Vec::new(), body: body.into() }
    }

    /// HTTP 429 asking to wait `seconds`, worded as OpenAI words a passing rate limit.
    pub fn rate_limited(seconds: u64) -> Reply {
        let body = json!({"error": {"message": "Rate limit reached for requests", "type": "requests", "code": "rate_limit_exceeded"}});
        Reply::Status {
            status: 429,
            headers: vec![("retry-after".into(), seconds.to_string())],
            body: body.to_string(),
        }
    }

    /// HTTP 429 for an account with no credit left, as OpenAI words it.
    pub fn quota_exhausted() -> Reply {
        let body = json!({"error": {"message": "You exceeded your current quota, please check your plan and billing details.", "type": "insufficient_quota", "code": "insufficient_quota"}});
        Reply::status(429, body.to_string())
    }

    pub fn after(self, delay: Duration) -> Step {
        Step { delay, reply: self }
    }
}

/// A reply and how long the server waits before sending it.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub delay: Duration,
    pub reply: Reply,
}

impl From<Reply> for Step {
    fn from(reply: Reply) -> Step {
        Step { delay: Duration::ZERO, reply }
    }
}

/// A request as the server received it.
#[derive(Clone, Debug, PartialEq)]
pub struct Recorded {
    /// Since the server started.
    pub at: Duration,
    pub path: String,
    pub headers: Vec<(String, String)>,
    /// The JSON body (`null` if it was not JSON).
    pub body: Value,
}

impl Recorded {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }

    /// The role the request is for: the name of its response schema (every role but the
    /// likelihood sends one when structured output is on, as it is by default), else the
    /// likelihood, whose answer is one bare word.
    pub fn role(&self) -> Option<Role> {
        match &self.body["response_format"] {
            Value::Null => self.body.get("messages").map(|_| Role::Likelihood),
            format => serde_json::from_value(format["json_schema"]["name"].clone()).ok(),
        }
    }

    /// The text of the last message: what a responder usually decides on.
    pub fn last_message(&self) -> &str {
        self.body["messages"].as_array().and_then(|m| m.last()).and_then(|m| m["content"].as_str()).unwrap_or("")
    }
}

/// Everything `tracing` writes on this thread, at every level, while the guard of `Logs::capture`
/// lives.
///
/// One global subscriber, installed by the first capture, writes each event to the capture of the
/// thread that emitted it. (A per-thread default subscriber loses events now and then when tests
/// run in parallel: a callsite first reached on another thread can cache "no one listens" just as
/// this thread's subscriber is registered.)
#[derive(Clone, Default)]
pub struct Logs(Arc<Mutex<Vec<u8>>>);

thread_local! {
    static CAPTURING: std::cell::RefCell<Option<Logs>> = const { std::cell::RefCell::new(None) };
}

/// Ends a capture when dropped.
pub struct CaptureGuard(());

impl Drop for CaptureGuard {
    fn drop(&mut self) {
        CAPTURING.with(|c| *c.borrow_mut() = None);
    }
}

/// Writes to the capture of the current thread, if any.
struct ThisThread;

impl std::io::Write for ThisThread {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        CAPTURING.with(|c| c.borrow_mut().as_mut().map(|logs| logs.write(buf)).unwrap_or(Ok(buf.len())))
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Logs {
    pub fn capture() -> (Logs, CaptureGuard) {
        static INSTALL: std::sync::Once = std::sync::Once::new();
        INSTALL.call_once(|| {
            let subscriber = tracing_subscriber::fmt()
                .with_max_level(tracing::Level::TRACE)
                .with_writer(|| ThisThread)
                .with_ansi(false)
                .finish();
            // Fails only if the program set a global subscriber of its own; captures are then empty.
            let _ = tracing::subscriber::set_global_default(subscriber);
        });
        let logs = Logs::default();
        CAPTURING.with(|c| *c.borrow_mut() = Some(logs.clone()));
        (logs, CaptureGuard(()))
    }

    /// What was written so far.
    pub fn text(&self) -> String {
        self.0.lock().map(|b| String::from_utf8_lossy(&b).into_owned()).unwrap_or_default()
    }
}

impl std::io::Write for Logs {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if let Ok(mut b) = self.0.lock() {
            b.extend_from_slice(buf);
        }
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

type Responder = Arc<dyn Fn(&Recorded) -> Step + Send + Sync>;

struct Shared {
    script: Mutex<VecDeque<Step>>,
    responder: Option<Responder>,
    requests: Mutex<Vec<Recorded>>,
    in_flight: AtomicUsize,
    peak: AtomicUsize,
    started: Instant,
    stop: CancellationToken,
    /// What `GET /v1/models` lists; `None`: 404.
    models: Mutex<Option<Vec<String>>>,
    models_asked: AtomicUsize,
}

pub struct FaultServer {
    addr: SocketAddr,
    shared: Arc<Shared>,
    accepting: Option<tokio::task::JoinHandle<()>>,
}

impl FaultServer {
    /// A server that answers with `script`, one step per request, then HTTP 500.
    pub async fn start<S: Into<Step>>(script: impl IntoIterator<Item = S>) -> FaultServer {
        FaultServer::launch(script.into_iter().map(Into::into).collect(), None).await
    }

    /// A server that asks `responder` for every request (after `script`, if any).
    pub async fn respond_with(responder: impl Fn(&Recorded) -> Step + Send + Sync + 'static) -> FaultServer {
        FaultServer::launch(VecDeque::new(), Some(Arc::new(responder))).await
    }

    /// A server at `addr` (a port a test saw refuse connections), answering with `script`.
    pub async fn start_at<S: Into<Step>>(addr: SocketAddr, script: impl IntoIterator<Item = S>) -> FaultServer {
        let listener = TcpListener::bind(addr).await.expect("the port is free again");
        FaultServer::serve(listener, script.into_iter().map(Into::into).collect(), None)
    }

    async fn launch(script: VecDeque<Step>, responder: Option<Responder>) -> FaultServer {
        let listener = TcpListener::bind("127.0.0.1:0").await.expect("a free loopback port");
        FaultServer::serve(listener, script, responder)
    }

    fn serve(listener: TcpListener, script: VecDeque<Step>, responder: Option<Responder>) -> FaultServer {
        let addr = listener.local_addr().expect("a bound listener has an address");
        let shared = Arc::new(Shared {
            script: Mutex::new(script),
            responder,
            requests: Mutex::new(Vec::new()),
            in_flight: AtomicUsize::new(0),
            peak: AtomicUsize::new(0),
            started: Instant::now(),
            stop: CancellationToken::new(),
            models: Mutex::new(None),
            models_asked: AtomicUsize::new(0),
        });
        let serving = shared.clone();
        let accepting = tokio::spawn(async move {
            loop {
                let stream = tokio::select! {
                    _ = serving.stop.cancelled() => break,
                    accepted = listener.accept() => match accepted {
                        Ok((stream, _)) => stream,
                        Err(_) => continue,
                    },
                };
                let shared = serving.clone();
                tokio::spawn(async move {
                    let stop = shared.stop.clone();
                    let service = service_fn(move |req| handle(shared.clone(), req));
                    let connection = http1::Builder::new().serve_connection(TokioIo::new(stream), service);
                    tokio::select! {
                        _ = connection => {}
                        _ = stop.cancelled() => {}
                    }
                });
            }
        });
        FaultServer { addr, shared, accepting: Some(accepting) }
    }

    /// `GET /v1/models` lists these from now on.
    pub fn serve_models(&self, ids: &[&str]) {
        *self.shared.models.lock().expect("no panic while holding the lock") =
            Some(ids.iter().map(|id| id.to_string()).collect());
    }

    /// How many times `GET /v1/models` was asked.
    pub fn models_asked(&self) -> usize {
        self.shared.models_asked.load(Ordering::SeqCst)
    }

    /// Stops and waits until the port is free again: its address, for `start_at`.
    pub async fn shut_down(mut self) -> SocketAddr {
        self.shared.stop.cancel();
        if let Some(accepting) = self.accepting.take() {
            let _ = accepting.await;
        }
        self.addr
    }

    /// The base URL to configure a client with.
    pub fn url(&self) -> String {
        format!("http://{}/v1", self.addr)
    }

    pub fn requests(&self) -> Vec<Recorded> {
        self.shared.requests.lock().expect("no panic while holding the lock").clone()
    }

    pub fn count(&self) -> usize {
        self.shared.requests.lock().expect("no panic while holding the lock").len()
    }

    /// The time between each request's arrival and the next one's.
    pub fn gaps(&self) -> Vec<Duration> {
        let at: Vec<Duration> = self.requests().iter().map(|r| r.at).collect();
        at.windows(2).map(|w| w[1].saturating_sub(w[0])).collect()
    }

    /// The most requests the server was working on at once.
    pub fn peak_in_flight(&self) -> usize {
        self.shared.peak.load(Ordering::SeqCst)
    }
}

impl Drop for FaultServer {
    fn drop(&mut self) {
        self.shared.stop.cancel();
    }
}

/// Counts a request in flight for as long as it is alive.
struct InFlight(Arc<Shared>);

impl InFlight {
    fn enter(shared: &Arc<Shared>) -> InFlight {
        let now = shared.in_flight.fetch_add(1, Ordering::SeqCst) + 1;
        shared.peak.fetch_max(now, Ordering::SeqCst);
        InFlight(shared.clone())
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.in_flight.fetch_sub(1, Ordering::SeqCst);
    }
}

type Body = BoxBody<Bytes, std::io::Error>;

async fn handle(shared: Arc<Shared>, req: Request<Incoming>) -> Result<Response<Body>, std::io::Error> {
    let path = req.uri().path().to_string();
    if req.method() == hyper::Method::GET && path.ends_with("/models") {
        shared.models_asked.fetch_add(1, Ordering::SeqCst);
        let listed = shared.models.lock().expect("no panic while holding the lock").clone();
        return Ok(match listed {
            Some(ids) => {
                let data: Vec<Value> = ids.iter().map(|id| json!({"id": id, "object": "model"})).collect();
                respond(200, &[], json!({"object": "list", "data": data}).to_string())
            }
            None => respond(404, &[], "no model list here".into()),
        });
    }
    let guard = InFlight::enter(&shared);
    let at = shared.started.elapsed();
    let headers = req
        .headers()
        .iter()
        .map(|(k, v)| (k.as_str().to_string(), String::from_utf8_lossy(v.as_bytes()).into_owned()))
        .collect();
    let bytes = req.into_body().collect().await.map(|b| b.to_bytes()).unwrap_or_default();
    let recorded = Recorded { at, path, headers, body: serde_json::from_slice(&bytes).unwrap_or(Value::Null) };
    shared.requests.lock().expect("no panic while holding the lock").push(recorded.clone());
    let scripted = shared.script.lock().expect("no panic while holding the lock").pop_front();
    let step = scripted
        .or_else(|| shared.responder.as_ref().map(|f| f(&recorded)))
        .unwrap_or_else(|| Reply::status(500, "the fault server's script has no more replies").into());
    if !step.delay.is_zero() {
        tokio::select! {
            _ = tokio::time::sleep(step.delay) => {}
            _ = shared.stop.cancelled() => {}
        }
    }
    let response = match step.reply {
        Reply::Hang => {
            shared.stop.cancelled().await;
            respond(503, &[], "stopped".into())
        }
        Reply::Close => return Err(std::io::Error::other("connection closed by the fault server")),
        Reply::ResetMidBody => {
            let start = Bytes::from_static(b"{\"choices\": [{\"message\": {\"content\": \"The ans");
            let parts = vec![Ok(Frame::data(start)), Err(std::io::Error::other("connection cut by the fault server"))];
            Response::builder()
                .status(200)
                .header("content-type", "application/json")
                .header("content-length", "4096")
                .body(BodyExt::boxed(StreamBody::new(futures::stream::iter(parts))))
                .expect("a valid response")
        }
        Reply::EchoHeaders { status } => {
            let dump = recorded.headers.iter().map(|(k, v)| format!("{k}: {v}")).collect::<Vec<_>>().join("\n");
            match status {
                200 => respond(200, &[], chat_body(&recorded, &Reply::text(dump)).to_string()),
                _ => respond(status, &[], dump),
            }
        }
        Reply::Status { status, headers, body } => respond(status, &headers, body),
        chat @ Reply::Chat { .. } => respond(200, &[], chat_body(&recorded, &chat).to_string()),
    };
    drop(guard);
    Ok(response)
}

fn respond(status: u16, headers: &[(String, String)], body: String) -> Response<Body> {
    let mut builder = Response::builder().status(status).header("content-type", "application/json");
    for (k, v) in headers {
        builder = builder.header(k.as_str(), v.as_str());
    }
    builder.body(Full::new(Bytes::from(body)).map_err(|never| match never {}).boxed()).expect("a valid response")
}

fn chat_body(request: &Recorded, reply: &Reply) -> Value {
    let Reply::Chat { content, refusal, finish_reason, top_logprobs, usage } = reply else {
        unreachable!("only chat replies have a chat body")
    };
    let mut message = json!({"role": "assistant", "content": content});
    if let Some(r) = refusal {
        message["refusal"] = json!(r);
    }
    let logprobs = top_logprobs.as_ref().map(|top| {
        let alternatives: Vec<Value> =
            top.iter().map(|(t, l)| json!({"token": t, "logprob": l, "bytes": null})).collect();
        let (token, logprob) = top.first().cloned().unwrap_or_default();
        json!({"content": [{"token": token, "logprob": logprob, "bytes": null, "top_logprobs": alternatives}]})
    });
    let mut body = json!({
        "id": format!("fault-{}", request.at.as_nanos()),
        "object": "chat.completion",
        "created": 0,
        "model": request.body["model"],
        "choices": [{"index": 0, "message": message, "logprobs": logprobs, "finish_reason": finish_reason}],
    });
    if *usage {
        // Deterministic counts that grow with the texts, like a tokenizer's.
        let prompt = request.body["messages"].to_string().len() as u64 / 4;
        let completion = content.as_deref().map_or(0, str::len) as u64 / 4 + 1;
        body["usage"] =
            json!({"prompt_tokens": prompt, "completion_tokens": completion, "total_tokens": prompt + completion});
    }
    body
}
