//! The Chat Completions client: one `POST {url}/chat/completions` per call, in the dialect the
//! config names, through the cache, the bound on requests in flight, and retries for timeouts,
//! refused, reset or cut connections, 429 and 5xx (every request is a question without side
//! effects, so asking again is safe; 401, 403, 404 and other 4xx fail at once, saying what to
//! fix). On top of single
//! calls: `ask_json` (read and check a JSON answer, re-asking at most twice with the problem fed
//! back) and `p_yes` (log-probabilities, else k sampled answers). Every text that came from the
//! server is scrubbed of the API key before it reaches an error or a log line.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::{Map, Value, json};

use super::cache::Cache;
use super::config::{LlmConfig, StructuredOutput};
use super::error::excerpt;
use super::limit::{CancellationToken, Limiter};
use super::logprobs::{TokenLogprobs, p_yes_from_logprobs, p_yes_from_samples, tokens_of, yes_or_no};
use super::message::Message;
use super::prompts::Prompts;
use super::reader::read_json_values;
use super::retry::{Backoff, Sleep, TokioSleep, retry_after};
use super::{LlmError, Role};
use crate::usage::{RoleUsage, Usage, estimate_tokens};

/// How much of a model's or server's text an error quotes.
const EXCERPT: usize = 160;
/// Asks per JSON answer: the first and at most two re-asks.
pub const MAX_ASKS: u32 = 3;

/// One call: the role decides the model, the length cap and the temperature (from the config);
/// the rest is per call.
#[derive(Clone, Debug, PartialEq)]
pub struct ChatRequest {
    pub role: Role,
    pub messages: Vec<Message>,
    /// The answer's JSON schema, sent as `response_format` when the config allows.
    pub schema: Option<Value>,
    pub logprobs: bool,
    /// Distinguishes samples of the same request (and seeds servers that take one).
    pub seed: Option<u64>,
}

impl ChatRequest {
    pub fn new(role: Role, messages: Vec<Message>) -> ChatRequest {
        ChatRequest { role, messages, schema: None, logprobs: false, seed: None }
    }

    pub fn with_schema(mut self, schema: Option<Value>) -> ChatRequest {
        self.schema = schema;
        self
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ChatResponse {
    pub content: String,
    pub finish_reason: Option<String>,
    /// The answer's tokens with their alternatives, when asked for and sent.
    pub logprobs: Option<Vec<TokenLogprobs>>,
    /// What this call cost (zero calls when it came from the cache).
    pub usage: RoleUsage,
}

/// P(yes) and how it was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PYes {
    pub p: f64,
    pub source: PYesSource,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PYesSource {
    Logprobs,
    /// Estimated from this many answers that said yes or no.
    Samples(usize),
}

/// A shared handle: clones share the HTTP connections, the cache, the bound on requests in
/// flight and the usage meter.
#[derive(Clone)]
pub struct LlmClient {
    inner: Arc<Inner>,
    limiter: Limiter,
}

struct Inner {
    http: reqwest::Client,
    config: LlmConfig,
    cache: Option<Cache>,
    usage: Mutex<Usage>,
    sleep: Arc<dyn Sleep>,
    backoff: Backoff,
    prompts: Prompts,
    /// Index into `FORMATS` of the structured-output form in use: it starts at the configured
    /// one and moves down when the server rejects it.
    format: AtomicUsize,
    /// Whether likelihood requests still ask for logprobs: off once the server rejects them.
    logprobs: AtomicBool,
    /// The models each base URL lists at `GET /models` (`None`: it lists none), asked once, for
    /// the cache's scope.
    served: tokio::sync::Mutex<HashMap<String, Option<Vec<String>>>>,
    /// Unusable answers sent back to the model with the problem.
    reasks: AtomicU64,
}

/// The cache's record that the server rejected a part of a request (never a field of a Chat
/// Completions answer): `{"apricot_rejected": {"field": ..., "problem": ...}}`.
const REJECTED: &str = "apricot_rejected";

/// Parts of a request that a server may not take; once it rejects one, the client sends a less
/// exact form of it, or none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Feature {
    ResponseFormat,
    Logprobs,
}

impl Feature {
    const ALL: [Feature; 2] = [Feature::ResponseFormat, Feature::Logprobs];

    fn field(self) -> &'static str {
        match self {
            Feature::ResponseFormat => "response_format",
            Feature::Logprobs => "logprobs",
        }
    }

    /// Whether a server's error message (lower-cased) is about this part of the request.
    fn named_in(self, message: &str) -> bool {
        match self {
            Feature::ResponseFormat => message.contains("response_format") || message.contains("json_schema"),
            Feature::Logprobs => message.contains("logprobs") || message.contains("logits_all"),
        }
    }
}

/// Structured-output forms from the most to the least exact.
const FORMATS: [StructuredOutput; 4] = [
    StructuredOutput::JsonSchema,
    StructuredOutput::JsonObjectSchema,
    StructuredOutput::JsonObject,
    StructuredOutput::Off,
];

impl std::fmt::Debug for LlmClient {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LlmClient").field("config", &self.inner.config).field("limiter", &self.limiter).finish()
    }
}

/// Why one try failed, before deciding whether to try again.
enum Failure {
    Timeout,
    /// The connection was refused, reset, or cut before the whole answer came.
    Broken(String),
    /// A status other than 2xx, with its (scrubbed) body.
    Status {
        status: u16,
        retry_after: Option<Duration>,
        body: String,
    },
    /// Not worth another try: the error as the operator will see it.
    Final(LlmError),
    /// The server does not take this part of the request.
    Rejected(Feature, LlmError),
}

/// What the HTTP exchange came to, short of an error.
enum Sent {
    Answer(Value, RoleUsage),
    /// The server does not take this part of the request. `lasting`: it said so with a 4xx (or
    /// the cache remembers it did), not with a 5xx that may pass, which is never cached.
    Rejected {
        feature: Feature,
        error: LlmError,
        lasting: bool,
    },
}

impl LlmClient {
    pub fn new(config: LlmConfig) -> Result<LlmClient, LlmError> {
        config.check()?;
        let http = reqwest::Client::builder()
            .timeout(config.timeout)
            .connect_timeout(config.connect_timeout)
            .user_agent(concat!("apricot/", env!("CARGO_PKG_VERSION")))
            .build()
            .map_err(|e| {
                LlmError::configuration(format!("cannot set up HTTP: {e}"), "check the TLS setup of this machine")
            })?;
        let cache = config.cache_dir.clone().map(Cache::new);
        let limiter = Limiter::new(config.max_in_flight);
        let prompts = match &config.prompts_dir {
            Some(dir) => Prompts::with_overrides(dir)?,
            None => Prompts::builtin(),
        };
        let inner = Inner {
            http,
            cache,
            usage: Mutex::new(Usage::default()),
            sleep: Arc::new(TokioSleep),
            backoff: Backoff::unseeded(Duration::from_millis(500), Duration::from_secs(8)),
            prompts,
            format: AtomicUsize::new(FORMATS.iter().position(|f| *f == config.structured_output).unwrap_or(0)),
            logprobs: AtomicBool::new(config.logprobs),
            served: tokio::sync::Mutex::new(HashMap::new()),
            reasks: AtomicU64::new(0),
            config,
        };
        // Once per server a process: a benchmark makes a client per scenario.
        static WARNED: Mutex<Vec<String>> = Mutex::new(Vec::new());
        let unnamed = Role::ALL.into_iter().find(|r| inner.config.model_for(*r) == "default");
        let first_time = |url: &str| {
            let mut warned = WARNED.lock().expect("no panic while holding the lock");
            let new = !warned.iter().any(|w| w == url);
            if new {
                warned.push(url.to_string());
            }
            new
        };
        if let Some(role) = unnamed.filter(|r| first_time(inner.config.base_url_for(*r))) {
            tracing::warn!(
                role = %role,
                "the model name is `default`: the server picks the model, and cached answers are told apart only by the model it lists at /models (where it lists one); set APRICOT_LLM_MODEL (or model in the LLM config file) to the model's name"
            );
        }
        Ok(LlmClient { inner: Arc::new(inner), limiter })
    }

    /// Waits between retries through `sleep`, with this backoff: tests record instead of waiting.
    /// Call before cloning the client.
    pub fn with_waits(mut self, sleep: Arc<dyn Sleep>, backoff: Backoff) -> LlmClient {
        let inner = Arc::get_mut(&mut self.inner).expect("with_waits is called before the client is shared");
        inner.sleep = sleep;
        inner.backoff = backoff;
        self
    }

    /// The same client, its calls stopped by `token` (the bound on requests stays shared).
    pub fn with_cancellation(&self, token: CancellationToken) -> LlmClient {
        LlmClient { inner: self.inner.clone(), limiter: self.limiter.with_token(token) }
    }

    pub fn config(&self) -> &LlmConfig {
        &self.inner.config
    }

    pub fn prompts(&self) -> &Prompts {
        &self.inner.prompts
    }

    pub fn limiter(&self) -> &Limiter {
        &self.limiter
    }

    /// What the calls made through this client and its clones cost so far.
    pub fn usage(&self) -> Usage {
        self.inner.usage.lock().expect("no panic while holding the lock").clone()
    }

    fn record(&self, role: Role, usage: RoleUsage) {
        self.inner.usage.lock().expect("no panic while holding the lock").record(role, usage);
    }

    /// `text` with the API key cut out, for anything the server or model said.
    fn scrub(&self, text: &str) -> String {
        match &self.inner.config.api_key {
            Some(key) if !key.expose().is_empty() => text.replace(key.expose(), "<redacted>"),
            _ => text.to_string(),
        }
    }

    /// The request body, exactly as sent and as the cache keys it.
    pub fn body(&self, req: &ChatRequest) -> Value {
        let config = &self.inner.config;
        let mut body = Map::new();
        body.insert("model".into(), json!(config.model_for(req.role)));
        body.insert("messages".into(), json!(req.messages));
        if let Some(t) = config.temperature_for(req.role) {
            body.insert("temperature".into(), json!(t));
        }
        body.insert(config.max_tokens_field.name().into(), json!(config.max_tokens_for(req.role)));
        if let Some(schema) = &req.schema {
            let format = match self.structured_output() {
                StructuredOutput::JsonSchema => Some(
                    json!({"type": "json_schema", "json_schema": {"name": req.role.name(), "schema": schema, "strict": true}}),
                ),
                StructuredOutput::JsonObjectSchema => Some(json!({"type": "json_object", "schema": schema})),
                StructuredOutput::JsonObject => Some(json!({"type": "json_object"})),
                StructuredOutput::Off => None,
            };
            if let Some(format) = format {
                body.insert("response_format".into(), format);
            }
        }
        if req.logprobs && self.inner.logprobs.load(Ordering::Relaxed) {
            body.insert("logprobs".into(), json!(true));
            body.insert("top_logprobs".into(), json!(config.top_logprobs));
        }
        if let Some(seed) = self.seed(req) {
            body.insert("seed".into(), json!(seed));
        }
        for (k, v) in &config.extra {
            body.insert(k.clone(), v.clone());
        }
        Value::Object(body)
    }

    /// The request's seed: its own (a sample's number), mixed with the run's `sample_seed` when
    /// the role samples (a temperature other than 0), so that runs with other seeds draw other
    /// samples, and their answers are cached apart.
    fn seed(&self, req: &ChatRequest) -> Option<u64> {
        let config = &self.inner.config;
        let samples = config.temperature_for(req.role) != Some(0.0);
        match config.sample_seed.filter(|_| samples) {
            // Below 2³¹: servers read the seed as a 32-bit integer.
            Some(run) => Some(crate::rng::Rng::new(run).fork(req.seed.unwrap_or(0)).next_u64() >> 33),
            None => req.seed,
        }
    }

    /// Where a request of `role` is cached: the server's scheme, host and port, and the model it
    /// lists at `/models` under the name asked for (or its only one), when it lists any.
    async fn scope(&self, role: Role) -> Value {
        let base = self.inner.config.base_url_for(role).to_string();
        let server = reqwest::Url::parse(&base).map_or_else(|_| base.clone(), |u| u.origin().ascii_serialization());
        let model = self.inner.config.model_for(role);
        let served = match self.served_models(&base).await.as_deref() {
            Some(ids) if ids.iter().any(|id| id == model) => Some(model.to_string()),
            Some([only]) => Some(only.clone()),
            _ => None,
        };
        json!({ "server": server, "served": served })
    }

    async fn served_models(&self, base: &str) -> Option<Vec<String>> {
        let mut known = self.inner.served.lock().await;
        if let Some(ids) = known.get(base) {
            return ids.clone();
        }
        let ids = self.list_models(base).await;
        tracing::debug!(base, models = ?ids, "the models the server lists");
        known.insert(base.to_string(), ids.clone());
        ids
    }

    /// `GET {base}/models`, one try within the request timeout (a busy local server answers it
    /// only between generations, seconds later): a server that lists nothing is no error (the
    /// cache then keys by the name asked for alone).
    async fn list_models(&self, base: &str) -> Option<Vec<String>> {
        let request = self.inner.http.get(format!("{base}/models")).timeout(self.inner.config.timeout);
        let response = self.authorised(request).ok()?.send().await.ok()?;
        if !response.status().is_success() {
            return None;
        }
        let listed: Value = serde_json::from_str(&response.text().await.ok()?).ok()?;
        let ids = listed.get("data")?.as_array()?.iter();
        Some(ids.filter_map(|m| Some(m.get("id")?.as_str()?.to_string())).collect())
    }

    /// The request with the API key in its header, if there is one.
    fn authorised(&self, request: reqwest::RequestBuilder) -> Result<reqwest::RequestBuilder, LlmError> {
        let Some(key) = &self.inner.config.api_key else {
            return Ok(request);
        };
        let mut value = reqwest::header::HeaderValue::from_str(&format!("Bearer {}", key.expose())).map_err(|_| {
            LlmError::configuration(
                "the API key holds characters a header cannot carry",
                "check APRICOT_LLM_KEY (or api_key in the config file) for stray spaces or quotes",
            )
        })?;
        value.set_sensitive(true);
        Ok(request.header(reqwest::header::AUTHORIZATION, value))
    }

    /// How many unusable answers were sent back to the model to be said again.
    pub fn reasks(&self) -> u64 {
        self.inner.reasks.load(Ordering::Relaxed)
    }

    /// What the client sends less exactly than configured because the server did not take it.
    pub fn downgrades(&self) -> Vec<String> {
        let config = &self.inner.config;
        let mut out = Vec::new();
        if self.structured_output() != config.structured_output {
            out.push(format!(
                "structured output {} instead of {}",
                self.structured_output().name(),
                config.structured_output.name()
            ));
        }
        if config.logprobs && !self.asks_for_logprobs() {
            out.push("likelihoods sampled: the server sends no logprobs".to_string());
        }
        out
    }

    /// The structured-output form requests are sent with now.
    pub fn structured_output(&self) -> StructuredOutput {
        FORMATS[self.inner.format.load(Ordering::Relaxed)]
    }

    /// Whether likelihood requests ask for logprobs (the config's choice, until the server rejects them).
    pub fn asks_for_logprobs(&self) -> bool {
        self.inner.logprobs.load(Ordering::Relaxed)
    }

    /// Sends a less exact form of a rejected part from now on (the next structured-output form,
    /// no logprobs); false when there is nothing less to send. `format` is the form the rejected
    /// request used: another call may have moved on already, and then this one just follows.
    fn do_without(&self, role: Role, feature: Feature, format: usize) -> bool {
        match feature {
            Feature::ResponseFormat => {
                if format + 1 >= FORMATS.len() {
                    return false;
                }
                let _ = self.inner.format.compare_exchange(format, format + 1, Ordering::Relaxed, Ordering::Relaxed);
            }
            Feature::Logprobs => self.inner.logprobs.store(false, Ordering::Relaxed),
        }
        tracing::warn!(
            role = %role,
            "the server rejected {}; from now on: structured output {:?}, logprobs {}",
            feature.field(),
            self.structured_output(),
            self.asks_for_logprobs()
        );
        true
    }

    /// One answer: from the cache, else from the server (with retries), then cached. A server
    /// that rejects the structured-output form gets the next less exact one, down to none, and
    /// one that rejects logprobs gets none (P(yes) then comes from samples).
    pub async fn chat(&self, req: &ChatRequest) -> Result<ChatResponse, LlmError> {
        let role = req.role;
        let scope = match &self.inner.cache {
            Some(_) => self.scope(role).await,
            None => Value::Null,
        };
        let (body, answer, mut usage) = loop {
            let format = self.inner.format.load(Ordering::Relaxed);
            let body = self.body(req);
            let cached = match &self.inner.cache {
                Some(cache) if !self.inner.config.cache_refresh => cache.get(&scope, &body),
                _ => None,
            };
            let sent = match cached {
                // The server rejected a part of exactly this request before: learn it again for free.
                Some(answer) if answer.get(REJECTED).is_some() => {
                    let field = answer[REJECTED]["field"].as_str().unwrap_or_default();
                    let feature =
                        Feature::ALL.into_iter().find(|f| f.field() == field).unwrap_or(Feature::ResponseFormat);
                    let problem = answer[REJECTED]["problem"].as_str().unwrap_or_default();
                    let error = LlmError::configuration(problem, format!("leave {field} out of the requests")).of(role);
                    Sent::Rejected { feature, error, lasting: true }
                }
                Some(answer) => {
                    let usage = RoleUsage { cache_hits: 1, ..RoleUsage::default() };
                    self.record(role, usage);
                    tracing::debug!(role = %role, "llm answer from the cache");
                    return self.response(role, &answer, req, usage);
                }
                None => self.send(role, &body).await?,
            };
            match sent {
                Sent::Answer(answer, usage) => break (body, answer, usage),
                Sent::Rejected { feature, error, lasting } => {
                    if lasting {
                        let rejected = json!({ REJECTED: {"field": feature.field(), "problem": error.to_string()} });
                        self.store(role, &scope, &body, &rejected);
                    }
                    if !self.do_without(role, feature, format) {
                        return Err(error);
                    }
                }
            }
        };
        self.count_tokens(&answer, req, &mut usage);
        self.record(role, usage);
        let response = self.response(role, &answer, req, usage)?;
        self.store(role, &scope, &body, &answer);
        Ok(response)
    }

    fn store(&self, role: Role, scope: &Value, body: &Value, answer: &Value) {
        if let Some(cache) = &self.inner.cache
            && let Err(e) = cache.put(scope, body, answer)
        {
            tracing::warn!(role = %role, dir = %cache.dir().display(), "cannot write the llm cache: {e}");
        }
    }

    /// Tokens from the answer's `usage`, else estimated from the text (and marked).
    fn count_tokens(&self, answer: &Value, req: &ChatRequest, usage: &mut RoleUsage) {
        let reported = |field: &str| answer.get("usage").and_then(|u| u.get(field)).and_then(Value::as_u64);
        match (reported("prompt_tokens"), reported("completion_tokens")) {
            (Some(p), Some(c)) => {
                usage.prompt_tokens = p;
                usage.completion_tokens = c;
            }
            _ => {
                let prompt: String = req.messages.iter().map(|m| m.content.as_str()).collect();
                usage.prompt_tokens = estimate_tokens(&prompt);
                usage.completion_tokens = estimate_tokens(content_of(answer).unwrap_or_default());
                usage.estimated = 1;
            }
        }
    }

    /// The first choice of a Chat Completions answer; a refusal is an error.
    fn response(
        &self,
        role: Role,
        answer: &Value,
        req: &ChatRequest,
        usage: RoleUsage,
    ) -> Result<ChatResponse, LlmError> {
        let url = self.scrub(&self.url(role));
        let Some(choice) = answer.get("choices").and_then(|c| c.get(0)) else {
            let detail = format!("the answer has no choices: {}", excerpt(&self.scrub(&answer.to_string()), EXCERPT));
            return Err(LlmError::Transport { role, url, detail });
        };
        let finish_reason = choice.get("finish_reason").and_then(Value::as_str).map(str::to_string);
        if let Some(refusal) = choice.get("message").and_then(|m| m.get("refusal")).and_then(Value::as_str) {
            return Err(LlmError::Refused { role, reason: excerpt(&self.scrub(refusal), EXCERPT) });
        }
        if finish_reason.as_deref() == Some("content_filter") {
            return Err(LlmError::Refused { role, reason: "the server's content filter stopped the answer".into() });
        }
        let logprobs = if req.logprobs { choice.get("logprobs").and_then(tokens_of) } else { None };
        Ok(ChatResponse { content: content_of(answer).unwrap_or_default().to_string(), finish_reason, logprobs, usage })
    }

    fn url(&self, role: Role) -> String {
        format!("{}/chat/completions", self.inner.config.base_url_for(role))
    }

    /// The HTTP exchange with retries: the answer's JSON and what the tries cost in calls and time.
    async fn send(&self, role: Role, body: &Value) -> Result<Sent, LlmError> {
        let config = &self.inner.config;
        let url = self.url(role);
        let mut usage = RoleUsage::default();
        for tries in 1..=config.max_tries {
            let started = Instant::now();
            let outcome = self.limiter.run(role, async { Ok(self.try_once(role, &url, body).await) }).await?;
            usage.time += started.elapsed();
            usage.calls += 1;
            let failure = match outcome {
                Ok(answer) => {
                    tracing::debug!(role = %role, tries, ms = started.elapsed().as_millis() as u64, "llm call answered");
                    return Ok(Sent::Answer(answer, usage));
                }
                Err(Failure::Final(e)) => return Err(self.failed(role, usage, e)),
                Err(Failure::Rejected(feature, e)) => {
                    return Ok(Sent::Rejected { feature, error: self.failed(role, usage, e), lasting: true });
                }
                Err(f) => f,
            };
            let (wait_for, last) = match &failure {
                Failure::Status { retry_after: Some(r), .. } if *r > config.max_retry_wait => (Some(*r), true),
                Failure::Status { retry_after, .. } => (*retry_after, tries == config.max_tries),
                _ => (None, tries == config.max_tries),
            };
            if last {
                // A server failing on every try while naming a part of the request: do without it
                // for this run, but do not remember it (a 5xx may pass).
                if let Failure::Status { status: status @ 500.., body: text, .. } = &failure
                    && let Some(feature) = named_feature(body, &text.to_lowercase())
                {
                    let error = self.status_error(role, *status, text);
                    return Ok(Sent::Rejected { feature, error: self.failed(role, usage, error), lasting: false });
                }
                let e = self.give_up(role, failure, tries, wait_for);
                return Err(self.failed(role, usage, e));
            }
            let wait = match &failure {
                Failure::Status { status: 429, retry_after: None, .. } => self.inner.backoff.rate_limited(tries),
                _ => self.inner.backoff.delay(tries, wait_for),
            };
            tracing::warn!(role = %role, tries, wait_ms = wait.as_millis() as u64, "llm call failed ({}); trying again", summary(&failure));
            usage.retries += 1;
            let sleep = self.inner.sleep.sleep(wait);
            let waited = self.limiter.unless_cancelled(role, async {
                sleep.await;
                Ok(())
            });
            waited.await.inspect_err(|_| self.record(role, usage))?;
        }
        unreachable!("the last try returns")
    }

    /// Records what a failed call cost and passes its error on.
    fn failed(&self, role: Role, usage: RoleUsage, e: LlmError) -> LlmError {
        self.record(role, usage);
        tracing::warn!(role = %role, "llm call failed: {e}");
        e
    }

    async fn try_once(&self, role: Role, url: &str, body: &Value) -> Result<Value, Failure> {
        let request = self
            .inner
            .http
            .post(url)
            .timeout(self.inner.config.timeout_for(role))
            .header("content-type", "application/json")
            .body(body.to_string());
        let request = self.authorised(request).map_err(|e| Failure::Final(e.of(role)))?;
        let response = request.send().await.map_err(|e| self.transport(role, url, &e))?;
        let status = response.status().as_u16();
        let retry_after = retry_after(response.headers());
        let text = response.text().await.map_err(|e| self.transport(role, url, &e))?;
        let text = self.scrub(&text);
        if !(200..300).contains(&status) {
            let lower = text.to_lowercase();
            // A 4xx naming a part of the request rejects it; so does a 5xx that says the part is
            // not taken (llama-cpp-python's way). Any other 5xx may pass, and is tried again.
            if let Some(f) = named_feature(body, &lower).filter(|_| status < 500 || refuses_a_part(&lower)) {
                return Err(Failure::Rejected(f, self.status_error(role, status, &text)));
            }
            // Worth another try: the server timing out (408), rate limits that pass, and its own
            // failures. Everything else needs the operator.
            let passing = status == 408 || status >= 500 || (status == 429 && !quota_exhausted(&text));
            return Err(match passing {
                true => Failure::Status { status, retry_after, body: text },
                false => Failure::Final(self.status_error(role, status, &text)),
            });
        }
        serde_json::from_str(&text).map_err(|_| {
            let detail = format!("the server's answer is not Chat Completions JSON: \"{}\"", excerpt(&text, EXCERPT));
            Failure::Final(LlmError::Transport { role, url: self.scrub(url), detail })
        })
    }

    /// A failed exchange: a timeout, a broken connection (worth another try: the request has no
    /// side effects), or a request that could not be built or sent at all.
    fn transport(&self, role: Role, url: &str, e: &reqwest::Error) -> Failure {
        if e.is_timeout() {
            return Failure::Timeout;
        }
        let mut detail = e.to_string();
        let mut source = std::error::Error::source(e);
        while let Some(s) = source {
            detail = format!("{detail}: {s}");
            source = s.source();
        }
        let fix = if e.is_connect() { " (is the server running, and is the URL right?)" } else { "" };
        let detail = format!("{}{fix}", self.scrub(&detail));
        if e.is_connect() || e.is_request() || e.is_body() || e.is_decode() {
            return Failure::Broken(detail);
        }
        Failure::Final(LlmError::Transport { role, url: self.scrub(url), detail })
    }

    /// The error for a failure that is worth retrying when no try is left, or when the server
    /// asks for a longer wait than allowed.
    fn give_up(&self, role: Role, failure: Failure, tries: u32, retry_after: Option<Duration>) -> LlmError {
        let url = self.scrub(&self.url(role));
        match failure {
            Failure::Timeout | Failure::Status { status: 408, .. } => {
                LlmError::Timeout { role, url, after: self.inner.config.timeout_for(role), tries }
            }
            Failure::Broken(detail) => LlmError::Transport {
                role,
                url,
                detail: match tries {
                    1 => detail,
                    n => format!("{detail} (on each of {n} tries)"),
                },
            },
            Failure::Status { status: 429, body, .. } => LlmError::RateLimited {
                role,
                quota_exhausted: false,
                retry_after,
                tries,
                detail: server_message(&body),
            },
            Failure::Status { status, body, .. } => LlmError::Transport {
                role,
                url,
                detail: format!(
                    "the server failed with HTTP {status} on {}: {}",
                    if tries == 1 { "the only try".to_string() } else { format!("each of {tries} tries") },
                    server_message(&body)
                ),
            },
            Failure::Final(e) | Failure::Rejected(_, e) => e,
        }
    }

    /// Sends `req` and reads its answer as JSON checked by `check`; an unusable answer is sent
    /// back with the problem, at most twice. Still unusable: `InvalidOutput` naming the role.
    pub async fn ask_json<T>(
        &self,
        mut req: ChatRequest,
        check: impl Fn(&Value) -> Result<T, String> + Send + Sync,
    ) -> Result<T, LlmError> {
        let mut last = (String::new(), String::new());
        for asks in 1..=MAX_ASKS {
            let response = self.chat(&req).await?;
            // The last JSON value that passes the role's check: what a model that reasons first
            // ends with, after any fragments it quoted on the way.
            let problem = match read_json_values(&response.content) {
                Ok(values) => {
                    let mut problem = String::new();
                    for v in values.iter().rev() {
                        match check(v) {
                            Ok(t) => return Ok(t),
                            // The last value's problem is the one fed back to the model.
                            Err(p) if problem.is_empty() => problem = p,
                            Err(_) => {}
                        }
                    }
                    problem
                }
                Err(e) if response.finish_reason.as_deref() == Some("length") => {
                    format!("{e}; the answer was cut off at the length limit, so keep it shorter")
                }
                Err(e) => e.0,
            };
            tracing::info!(role = %req.role, asks, "llm answer unusable: {}", self.scrub(&problem));
            if asks < MAX_ASKS {
                self.inner.reasks.fetch_add(1, Ordering::Relaxed);
                req.messages.push(Message::assistant(response.content.clone()));
                req.messages.push(self.inner.prompts.reask(&problem).map_err(|e| LlmError::from(e).of(req.role))?);
            }
            last = (problem, response.content);
        }
        Err(LlmError::InvalidOutput {
            role: req.role,
            problem: self.scrub(&last.0),
            excerpt: excerpt(&self.scrub(&last.1), EXCERPT),
            asks: MAX_ASKS,
        })
    }

    /// P(yes) for a likelihood prompt: from the first answer token's log-probabilities when the
    /// server sends them, else from `likelihood_samples` sampled answers (seeds 1..=k).
    pub async fn p_yes(&self, messages: Vec<Message>) -> Result<PYes, LlmError> {
        let config = &self.inner.config;
        let mut req = ChatRequest::new(Role::Likelihood, messages);
        let mut first_answer = None;
        if self.asks_for_logprobs() {
            req.logprobs = true;
            let response = self.chat(&req).await?;
            if let Some(p) = response.logprobs.as_deref().and_then(p_yes_from_logprobs) {
                return Ok(PYes { p, source: PYesSource::Logprobs });
            }
            // A server that takes the field and sends nothing back will not start to: stop
            // asking, so that each later likelihood costs k requests, not 1 + k.
            if response.logprobs.is_none() && self.inner.logprobs.swap(false, Ordering::Relaxed) {
                tracing::warn!(role = %Role::Likelihood, "the server sent no logprobs though asked; from now on P(yes) comes from sampled answers");
            }
            first_answer = Some(response.content);
            req.logprobs = false;
        }
        let k = config.likelihood_samples;
        let samples = (1..=k as u64).map(|seed| {
            let req = ChatRequest { seed: Some(seed), ..req.clone() };
            async move { self.chat(&req).await }
        });
        let mut answers: Vec<String> = first_answer.into_iter().collect();
        for response in futures::future::join_all(samples).await {
            answers.push(response?.content);
        }
        let said: Vec<Option<bool>> = answers.iter().map(|a| yes_or_no(a)).collect();
        match p_yes_from_samples(&said) {
            Some(p) => Ok(PYes { p, source: PYesSource::Samples(said.iter().flatten().count()) }),
            None => Err(LlmError::InvalidOutput {
                role: Role::Likelihood,
                problem: format!("none of {} answers began with yes or no", answers.len()),
                excerpt: excerpt(&self.scrub(answers.last().map_or("", String::as_str)), EXCERPT),
                asks: answers.len() as u32,
            }),
        }
    }

    /// The error for a status that no retry can fix: what to change, by status.
    fn status_error(&self, role: Role, status: u16, body: &str) -> LlmError {
        self.status_problem(role, status, body).of(role)
    }

    fn status_problem(&self, role: Role, status: u16, body: &str) -> LlmError {
        let config = &self.inner.config;
        let url = self.scrub(&self.url(role));
        let model = config.model_for(role);
        let said = server_message(body);
        let lower = body.to_lowercase();
        match status {
            401 => {
                let problem = format!("the server at {url} refused the API key (HTTP 401)");
                match config.api_key {
                    None => LlmError::configuration(
                        problem,
                        "no key was sent: set APRICOT_LLM_KEY (or api_key in the LLM config file)",
                    ),
                    Some(_) => LlmError::configuration(
                        problem,
                        "set APRICOT_LLM_KEY (or api_key in the LLM config file) to a valid key for this server",
                    ),
                }
            }
            403 => LlmError::configuration(
                format!("the API key may not use model '{model}' at {url} (HTTP 403)"),
                "check the key's permissions, or choose another model (APRICOT_LLM_MODEL, or model in the LLM config file)",
            ),
            404 if lower.contains("model") => LlmError::configuration(
                format!("the server at {url} has no model '{model}' (HTTP 404: {said})"),
                "set APRICOT_LLM_MODEL (or model, or [roles.NAME] model in the LLM config file) to a model the server serves",
            ),
            404 => LlmError::configuration(
                format!("{url} does not exist (HTTP 404: {said})"),
                "check APRICOT_LLM_URL: it is the base URL up to and including /v1 (OpenAI, vLLM, llama.cpp and Ollama all serve /v1/chat/completions)",
            ),
            429 => LlmError::RateLimited { role, quota_exhausted: true, retry_after: None, tries: 1, detail: said },
            _ => {
                let fix = if lower.contains("max_tokens") || lower.contains("max_completion_tokens") {
                    "set max_tokens_field in the LLM config file to the other name (max_tokens or max_completion_tokens)"
                } else if lower.contains("response_format") || lower.contains("json_schema") || lower.contains("schema")
                {
                    "set structured_output in the LLM config file to another form, or to \"off\""
                } else if lower.contains("logprobs") {
                    "set logprobs = false in the LLM config file: P(yes) is then estimated from sampled answers"
                } else {
                    "check the request fields in the LLM config file ([extra] is sent as is)"
                };
                LlmError::configuration(
                    format!("the server at {url} rejected the request (HTTP {status}: {said})"),
                    fix,
                )
            }
        }
    }
}

/// The part of the request `body` that a server's error message (lower-cased) is about, if any.
fn named_feature(body: &Value, message: &str) -> Option<Feature> {
    Feature::ALL.into_iter().find(|f| body.get(f.field()).is_some() && f.named_in(message))
}

/// Whether a server's error message (lower-cased) says that something it was sent is not taken,
/// as against a failure that may pass.
fn refuses_a_part(message: &str) -> bool {
    ["not supported", "unsupported", "should be", "invalid", "not allowed", "unrecognized", "unknown"]
        .iter()
        .any(|words| message.contains(words))
}

/// The text of a Chat Completions answer's first choice.
fn content_of(answer: &Value) -> Option<&str> {
    answer.get("choices")?.get(0)?.get("message")?.get("content")?.as_str()
}

/// The server's own message in an error body (`{"error": {"message": ...}}` or `{"error": "..."}`),
/// else the start of the body.
fn server_message(body: &str) -> String {
    let parsed: Option<Value> = serde_json::from_str(body).ok();
    let error = parsed.as_ref().and_then(|v| v.get("error"));
    let message = error.and_then(|e| e.get("message").and_then(Value::as_str).or_else(|| e.as_str()));
    excerpt(message.unwrap_or(body), EXCERPT)
}

/// A used-up quota, as OpenAI and others say it: waiting for it will not help.
fn quota_exhausted(body: &str) -> bool {
    let lower = body.to_lowercase();
    lower.contains("insufficient_quota")
        || lower.contains("exceeded your current quota")
        || lower.contains("quota exceeded")
}

fn summary(f: &Failure) -> String {
    match f {
        Failure::Timeout => "timed out".into(),
        Failure::Broken(detail) => detail.clone(),
        Failure::Status { status, .. } => format!("HTTP {status}"),
        Failure::Final(e) | Failure::Rejected(_, e) => e.to_string(),
    }
}
