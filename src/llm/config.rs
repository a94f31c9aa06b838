//! How to reach a language model: the server's base URL, the model per role, the API key, timeouts,
//! the request's dialect (the `max_tokens` field's name, structured output, log-probabilities,
//! vendor fields) and the client's limits (requests in flight, tries, the cache). Built-in
//! defaults, then the config file (`$APRICOT_LLM_CONFIG`, else `$XDG_CONFIG_HOME/apricot/llm.toml`,
//! else `~/.config/apricot/llm.toml`), then the environment (`APRICOT_LLM_URL`, `APRICOT_LLM_MODEL`,
//! `APRICOT_LLM_KEY`, `APRICOT_LLM_CACHE_DIR`); a face applies its flags over that. The key comes
//! only from the environment or the file, and nothing here can print it.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::Deserialize;

use super::{LlmError, Role, RoleTokens};

/// A secret: it can be read into the config and sent in a header, and that is all. Its `Debug`
/// says `<redacted>`; it has no `Display` and no `Serialize`.
#[derive(Clone, PartialEq, Eq, Deserialize)]
#[serde(transparent)]
pub struct ApiKey(String);

impl ApiKey {
    pub fn new(key: impl Into<String>) -> ApiKey {
        ApiKey(key.into())
    }

    /// The key itself, for the `Authorization` header and for scrubbing text that might echo it.
    pub(crate) fn expose(&self) -> &str {
        &self.0
    }
}

impl fmt::Debug for ApiKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ApiKey(<redacted>)")
    }
}

/// The request field that caps the answer's length: OpenAI's newer models take only
/// `max_completion_tokens`; llama.cpp, vLLM and Ollama read `max_tokens`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaxTokensField {
    #[default]
    MaxTokens,
    MaxCompletionTokens,
}

impl MaxTokensField {
    pub fn name(self) -> &'static str {
        match self {
            MaxTokensField::MaxTokens => "max_tokens",
            MaxTokensField::MaxCompletionTokens => "max_completion_tokens",
        }
    }
}

/// How a role that answers in JSON asks the server to keep to its schema.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StructuredOutput {
    /// `{"type": "json_schema", "json_schema": {...}}`: OpenAI, vLLM, Ollama, llama.cpp's own server.
    #[default]
    JsonSchema,
    /// `{"type": "json_object", "schema": {...}}`: llama-cpp-python's server.
    JsonObjectSchema,
    /// `{"type": "json_object"}`: valid JSON, any shape.
    JsonObject,
    /// No `response_format`; the prompt and the tolerant reader do the work.
    Off,
}

impl StructuredOutput {
    /// The name the config file uses.
    pub fn name(self) -> &'static str {
        match self {
            StructuredOutput::JsonSchema => "json_schema",
            StructuredOutput::JsonObjectSchema => "json_object_schema",
            StructuredOutput::JsonObject => "json_object",
            StructuredOutput::Off => "off",
        }
    }
}

/// Per-role overrides (`[roles.propose]` in the file).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoleSettings {
    /// Another server for this role (e.g. one that sends logprobs for the likelihood).
    pub url: Option<String>,
    pub model: Option<String>,
    pub max_tokens: Option<u32>,
    pub temperature: Option<f64>,
    /// This role's whole-request timeout, instead of `timeout_secs` (a reasoning model's propose
    /// may need minutes, a one-token likelihood seconds).
    pub timeout_secs: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LlmConfig {
    /// The OpenAI-compatible base URL, up to and including `/v1`.
    pub url: String,
    /// The model for every role without its own.
    pub model: String,
    pub api_key: Option<ApiKey>,
    pub max_tokens_field: MaxTokensField,
    pub structured_output: StructuredOutput,
    /// Ask for `logprobs`/`top_logprobs` in likelihood requests; off for servers without them
    /// (then P(yes) is estimated from `likelihood_samples` sampled answers).
    pub logprobs: bool,
    pub top_logprobs: u8,
    pub likelihood_samples: usize,
    /// Sampling temperature (the paper uses 0.7 for every role); `None` sends none.
    pub temperature: Option<f64>,
    /// Candidate preferences to propose (the paper's N).
    pub candidates: usize,
    /// Questions asked for each pair of candidates (the paper's M).
    pub questions_per_pair: usize,
    /// Fill the categories a candidate leaves out with the engine's most probable rule (`complete`
    /// in the file, `--llm-complete on|off`); off scores the model's candidates as it said them.
    pub complete: bool,
    /// Calibrate the model's P(yes) against the engine's exact answers in the same case
    /// (`calibrate` in the file; see `reasoner::llm::calibration`); off takes it as said.
    pub calibrate: bool,
    /// The whole request, from connecting to the last byte of the answer.
    pub timeout: Duration,
    pub connect_timeout: Duration,
    pub max_in_flight: usize,
    /// Tries per request for timeouts, 429 and 5xx (1 = no retry).
    pub max_tries: u32,
    /// The longest `Retry-After` worth waiting for; a longer one fails at once, saying so.
    pub max_retry_wait: Duration,
    /// `None`: no cache. The default is the XDG cache folder (`Cache::default_dir`).
    pub cache_dir: Option<PathBuf>,
    /// Ask the server again and replace what the cache holds (`--llm-cache refresh`).
    pub cache_refresh: bool,
    /// The run's seed (`bench --seed`), mixed into every sampled request's seed, so that runs
    /// with other seeds draw other samples; `None` sends only a sample's own number.
    pub sample_seed: Option<u64>,
    /// Vendor fields merged into every request body; a field named here replaces apricot's own.
    pub extra: serde_json::Map<String, serde_json::Value>,
    /// A folder of templates that replace the shipped prompts of the same name
    /// (`APRICOT_PROMPTS_DIR`).
    pub prompts_dir: Option<PathBuf>,
    pub roles: BTreeMap<Role, RoleSettings>,
}

impl Default for LlmConfig {
    fn default() -> Self {
        LlmConfig {
            url: String::new(),
            model: "default".into(),
            api_key: None,
            max_tokens_field: MaxTokensField::default(),
            structured_output: StructuredOutput::default(),
            logprobs: true,
            top_logprobs: 20,
            likelihood_samples: 5,
            temperature: Some(0.7),
            candidates: 5,
            complete: true,
            calibrate: true,
            questions_per_pair: 2,
            timeout: Duration::from_secs(120),
            connect_timeout: Duration::from_secs(10),
            max_in_flight: 8,
            max_tries: 3,
            max_retry_wait: Duration::from_secs(60),
            cache_dir: default_cache_dir(),
            cache_refresh: false,
            sample_seed: None,
            extra: serde_json::Map::new(),
            prompts_dir: None,
            roles: BTreeMap::new(),
        }
    }
}

/// The file's shape: every field optional, unknown fields an error.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileConfig {
    url: Option<String>,
    model: Option<String>,
    api_key: Option<ApiKey>,
    max_tokens_field: Option<MaxTokensField>,
    structured_output: Option<StructuredOutput>,
    logprobs: Option<bool>,
    top_logprobs: Option<u8>,
    likelihood_samples: Option<usize>,
    /// A number, or `"none"` to send no temperature (models that accept only their default).
    temperature: Option<Temperature>,
    candidates: Option<usize>,
    questions_per_pair: Option<usize>,
    complete: Option<bool>,
    calibrate: Option<bool>,
    timeout_secs: Option<f64>,
    connect_timeout_secs: Option<f64>,
    max_in_flight: Option<usize>,
    max_tries: Option<u32>,
    max_retry_wait_secs: Option<f64>,
    /// `false` turns the cache off.
    cache: Option<bool>,
    cache_dir: Option<PathBuf>,
    extra: Option<toml::Table>,
    roles: Option<BTreeMap<Role, RoleSettings>>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Temperature {
    Value(f64),
    Word(String),
}

impl LlmConfig {
    /// The user's config file, if `APRICOT_LLM_CONFIG` names one or one exists in the usual place.
    pub fn user_path(env: &dyn Fn(&str) -> Option<String>) -> Option<PathBuf> {
        if let Some(p) = env("APRICOT_LLM_CONFIG") {
            return Some(PathBuf::from(p));
        }
        let base = xdg_base(env, "XDG_CONFIG_HOME", ".config")?;
        Some(base.join("apricot").join("llm.toml")).filter(|p| p.exists())
    }

    /// Defaults, the file at `path` (if any), then the environment as `env` reads it.
    pub fn load(path: Option<&Path>, env: &dyn Fn(&str) -> Option<String>) -> Result<LlmConfig, LlmError> {
        let mut config = LlmConfig { cache_dir: cache_dir(env), ..LlmConfig::default() };
        if let Some(path) = path {
            let text = std::fs::read_to_string(path).map_err(|e| {
                LlmError::configuration(
                    format!("cannot read the LLM config file {}: {e}", path.display()),
                    "fix the path in APRICOT_LLM_CONFIG or create the file",
                )
            })?;
            config.apply_file(&text).map_err(|e| match e {
                LlmError::Configuration { role, problem, fix } => LlmError::Configuration {
                    role,
                    problem: format!("LLM config file {}: {problem}", path.display()),
                    fix,
                },
                other => other,
            })?;
        }
        if let Some(url) = env("APRICOT_LLM_URL") {
            config.url = url;
        }
        if let Some(model) = env("APRICOT_LLM_MODEL") {
            config.model = model;
        }
        if let Some(key) = env("APRICOT_LLM_KEY").filter(|k| !k.trim().is_empty()) {
            config.api_key = Some(ApiKey::new(key.trim()));
        }
        if let Some(dir) = env("APRICOT_LLM_CACHE_DIR").filter(|d| !d.is_empty()) {
            config.cache_dir = Some(PathBuf::from(dir));
        }
        if let Some(dir) = env("APRICOT_PROMPTS_DIR").filter(|d| !d.is_empty()) {
            config.prompts_dir = Some(PathBuf::from(dir));
        }
        Ok(config)
    }

    /// `load` with the process environment and the usual config file.
    pub fn from_environment() -> Result<LlmConfig, LlmError> {
        let env = |name: &str| std::env::var(name).ok();
        LlmConfig::load(LlmConfig::user_path(&env).as_deref(), &env)
    }

    fn apply_file(&mut self, text: &str) -> Result<(), LlmError> {
        let file: FileConfig = toml::from_str(text).map_err(|e| {
            let e = crate::toml_error::explain(text, &e);
            LlmError::configuration(
                format!("{}: {}", e.at, without_key(&e.message, text)),
                "see docs/llm.md for the fields and their types",
            )
        })?;
        let secs = |v: f64, field: &str| {
            Duration::try_from_secs_f64(v).ok().filter(|d| !d.is_zero()).ok_or_else(|| {
                LlmError::configuration(format!("{field} = {v} is not a positive number of seconds"), "use e.g. 30")
            })
        };
        let FileConfig {
            url,
            model,
            api_key,
            max_tokens_field,
            structured_output,
            logprobs,
            top_logprobs,
            likelihood_samples,
            temperature,
            candidates,
            questions_per_pair,
            complete,
            calibrate,
            timeout_secs,
            connect_timeout_secs,
            max_in_flight,
            max_tries,
            max_retry_wait_secs,
            cache,
            cache_dir,
            extra,
            roles,
        } = file;
        set(&mut self.url, url);
        set(&mut self.model, model);
        if api_key.is_some() {
            self.api_key = api_key;
        }
        set(&mut self.max_tokens_field, max_tokens_field);
        set(&mut self.structured_output, structured_output);
        set(&mut self.logprobs, logprobs);
        set(&mut self.top_logprobs, top_logprobs);
        set(&mut self.likelihood_samples, likelihood_samples);
        set(&mut self.candidates, candidates);
        set(&mut self.questions_per_pair, questions_per_pair);
        set(&mut self.complete, complete);
        set(&mut self.calibrate, calibrate);
        set(&mut self.max_in_flight, max_in_flight);
        set(&mut self.max_tries, max_tries);
        match temperature {
            None => {}
            Some(Temperature::Value(t)) => self.temperature = Some(t),
            Some(Temperature::Word(w)) if w == "none" => self.temperature = None,
            Some(Temperature::Word(w)) => {
                return Err(LlmError::configuration(
                    format!("temperature = \"{w}\" is not a number"),
                    "write a number such as 0.7, or \"none\" to send no temperature",
                ));
            }
        }
        if let Some(v) = timeout_secs {
            self.timeout = secs(v, "timeout_secs")?;
        }
        if let Some(v) = connect_timeout_secs {
            self.connect_timeout = secs(v, "connect_timeout_secs")?;
        }
        if let Some(v) = max_retry_wait_secs {
            self.max_retry_wait = secs(v, "max_retry_wait_secs")?;
        }
        if cache_dir.is_some() {
            self.cache_dir = cache_dir;
        }
        if cache == Some(false) {
            self.cache_dir = None;
        }
        if let Some(extra) = extra {
            let value = serde_json::to_value(extra).map_err(|e| {
                LlmError::configuration(format!("[extra] cannot be sent as JSON: {e}"), "use plain values")
            })?;
            if let serde_json::Value::Object(map) = value {
                self.extra = map;
            }
        }
        if let Some(roles) = roles {
            self.roles = roles;
        }
        // The file's own values are checked here, so that an error names the file; whether a URL
        // is set is checked once every layer (environment, flags) is applied (`check`).
        self.check_values()
    }

    /// A URL set, numbers in range and usable URLs: called once the file, the environment and
    /// the flags are all applied, and by the client before its first request.
    pub fn check(&self) -> Result<(), LlmError> {
        if self.url.trim().is_empty() {
            return Err(LlmError::configuration(
                "no language model URL is set",
                "set APRICOT_LLM_URL (or url in the LLM config file, or --llm-url) to the server's base URL, e.g. http://127.0.0.1:8080/v1",
            ));
        }
        self.check_values()
    }

    /// Numbers in range, and every URL given an http:// or https:// one.
    fn check_values(&self) -> Result<(), LlmError> {
        let urls = std::iter::once(self.url.as_str())
            .filter(|u| !u.trim().is_empty())
            .chain(self.roles.values().filter_map(|r| r.url.as_deref()));
        if let Some(url) = urls.map(str::trim).find(|u| !(u.starts_with("http://") || u.starts_with("https://"))) {
            return Err(LlmError::configuration(
                format!("the language model URL '{url}' is not an http:// or https:// URL"),
                "give the server's base URL, e.g. https://api.openai.com/v1",
            ));
        }
        let ranges = [
            ("max_in_flight", self.max_in_flight, 1, 256),
            ("max_tries", self.max_tries as usize, 1, 10),
            ("likelihood_samples", self.likelihood_samples, 1, 100),
            ("top_logprobs", self.top_logprobs as usize, 2, 20),
            ("candidates", self.candidates, 1, 50),
            ("questions_per_pair", self.questions_per_pair, 1, 20),
        ];
        for (field, value, low, high) in ranges {
            if !(low..=high).contains(&value) {
                return Err(LlmError::configuration(
                    format!("{field} = {value} is out of range"),
                    format!("use {low} to {high}"),
                ));
            }
        }
        for (role, settings) in &self.roles {
            if let Some(v) =
                settings.timeout_secs.filter(|v| Duration::try_from_secs_f64(*v).map_or(true, |d| d.is_zero()))
            {
                return Err(LlmError::configuration(
                    format!("[roles.{role}] timeout_secs = {v} is not a positive number of seconds"),
                    "use e.g. 30",
                ));
            }
        }
        if let Some(t) = self.temperature.filter(|t| !(0.0..=2.0).contains(t)) {
            return Err(LlmError::configuration(format!("temperature = {t} is out of range"), "use 0 to 2"));
        }
        Ok(())
    }

    /// The base URL without a trailing slash or a pasted `/chat/completions`.
    pub fn base_url(&self) -> &str {
        base(&self.url)
    }

    /// The role's own server if it has one, else the base URL.
    pub fn base_url_for(&self, role: Role) -> &str {
        self.roles.get(&role).and_then(|r| r.url.as_deref()).map_or_else(|| self.base_url(), base)
    }

    /// The role's own timeout if it has one, else `timeout`.
    pub fn timeout_for(&self, role: Role) -> Duration {
        let own = self.roles.get(&role).and_then(|r| r.timeout_secs);
        own.and_then(|v| Duration::try_from_secs_f64(v).ok()).filter(|d| !d.is_zero()).unwrap_or(self.timeout)
    }

    pub fn model_for(&self, role: Role) -> &str {
        self.roles.get(&role).and_then(|r| r.model.as_deref()).unwrap_or(&self.model)
    }

    pub fn max_tokens_for(&self, role: Role) -> u32 {
        self.roles.get(&role).and_then(|r| r.max_tokens).unwrap_or_else(|| role.default_max_tokens())
    }

    pub fn temperature_for(&self, role: Role) -> Option<f64> {
        self.roles.get(&role).and_then(|r| r.temperature).or(self.temperature)
    }
}

fn base(url: &str) -> &str {
    let url = url.trim().trim_end_matches('/');
    url.strip_suffix("/chat/completions").unwrap_or(url)
}

fn set<T>(slot: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *slot = v;
    }
}

/// `message` with whatever the file's `api_key` line holds cut out: a parse error may quote it.
fn without_key(message: &str, text: &str) -> String {
    let values = text.lines().filter_map(|l| l.trim().strip_prefix("api_key")?.trim().strip_prefix('='));
    values
        .map(|v| v.trim().trim_matches(['"', '\'']).trim())
        .filter(|v| !v.is_empty())
        .fold(message.to_string(), |m, key| m.replace(key, "<redacted>"))
}

/// `$APRICOT_LLM_CACHE_DIR` is applied last by `load`; this is the XDG default under it.
fn cache_dir(env: &dyn Fn(&str) -> Option<String>) -> Option<PathBuf> {
    xdg_base(env, "XDG_CACHE_HOME", ".cache").map(|b| b.join("apricot").join("llm"))
}

/// `$VAR`, else `$HOME/fallback`.
fn xdg_base(env: &dyn Fn(&str) -> Option<String>, var: &str, fallback: &str) -> Option<PathBuf> {
    env(var)
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| env("HOME").map(|h| PathBuf::from(h).join(fallback)))
}

/// The XDG cache folder from the process environment.
pub(crate) fn default_cache_dir() -> Option<PathBuf> {
    cache_dir(&|name| std::env::var(name).ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env_of(vars: &'static [(&'static str, &'static str)]) -> impl Fn(&str) -> Option<String> {
        move |name| vars.iter().find(|(k, _)| *k == name).map(|(_, v)| v.to_string())
    }

    #[test]
    fn the_environment_goes_over_the_file_and_the_file_over_the_defaults() {
        let dir = std::env::temp_dir().join(format!("apricot-llm-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("llm.toml");
        std::fs::write(
            &file,
            r#"
url = "http://file:1/v1/"
model = "file-model"
api_key = "file-key"
max_tokens_field = "max_completion_tokens"
structured_output = "off"
temperature = "none"
timeout_secs = 2.5
cache = false
[extra]
top_k = 40
[roles.propose]
model = "big"
max_tokens = 4096
[roles.likelihood]
url = "http://other:2/v1"
timeout_secs = 20
"#,
        )
        .unwrap();
        let env = env_of(&[("APRICOT_LLM_MODEL", "env-model"), ("HOME", "/home/x")]);
        let c = LlmConfig::load(Some(&file), &env).unwrap();
        assert_eq!(c.base_url(), "http://file:1/v1");
        assert_eq!(c.base_url_for(Role::Score), "http://file:1/v1");
        assert_eq!(c.base_url_for(Role::Likelihood), "http://other:2/v1");
        assert_eq!(c.model, "env-model");
        assert_eq!(c.model_for(Role::Propose), "big");
        assert_eq!(c.model_for(Role::Score), "env-model");
        assert_eq!(c.max_tokens_for(Role::Propose), 4096);
        assert_eq!(c.max_tokens_for(Role::Likelihood), 3);
        assert_eq!(c.max_tokens_field.name(), "max_completion_tokens");
        assert_eq!(c.structured_output, StructuredOutput::Off);
        assert_eq!(c.temperature, None);
        assert_eq!(c.timeout, Duration::from_millis(2500));
        assert_eq!(c.timeout_for(Role::Likelihood), Duration::from_secs(20));
        assert_eq!(c.timeout_for(Role::Propose), Duration::from_millis(2500));
        assert_eq!(c.cache_dir, None);
        assert_eq!(c.extra["top_k"], 40);
        assert_eq!(c.api_key, Some(ApiKey::new("file-key")));
        let env = env_of(&[("APRICOT_LLM_KEY", " env-key "), ("HOME", "/home/x")]);
        let c = LlmConfig::load(Some(&file), &env).unwrap();
        assert_eq!(c.api_key, Some(ApiKey::new("env-key")));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_cache_goes_under_the_xdg_cache_folder() {
        let env = env_of(&[("XDG_CACHE_HOME", "/xdg")]);
        assert_eq!(LlmConfig::load(None, &env).unwrap().cache_dir, Some(PathBuf::from("/xdg/apricot/llm")));
        let env = env_of(&[("APRICOT_LLM_CACHE_DIR", "/mine")]);
        assert_eq!(LlmConfig::load(None, &env).unwrap().cache_dir, Some(PathBuf::from("/mine")));
    }

    #[test]
    fn the_key_never_shows_in_debug_output_or_file_errors() {
        let c = LlmConfig { api_key: Some(ApiKey::new("sk-planted-1234")), ..LlmConfig::default() };
        assert!(!format!("{c:?}").contains("sk-planted-1234"));
        let mut c = LlmConfig::default();
        let e = c.apply_file("api_key = \"sk-planted-1234\"\nnot_a_field = 1\n").unwrap_err();
        assert!(!e.to_string().contains("sk-planted-1234"), "{e}");
        let e = c.apply_file("api_key = sk-planted-1234\n").unwrap_err();
        assert!(!e.to_string().contains("sk-planted-1234"), "{e}");
    }

    /// A file without `url` is fine when the environment (or a flag, applied after `load`) gives
    /// one: the URL is checked once, after every layer.
    #[test]
    fn a_file_without_a_url_takes_the_environments() {
        let dir = std::env::temp_dir().join(format!("apricot-llm-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("llm.toml");
        std::fs::write(&path, "model = \"small\"\nmax_tries = 2\n").unwrap();
        let env = env_of(&[("APRICOT_LLM_URL", "http://127.0.0.1:8080/v1")]);
        let c = LlmConfig::load(Some(&path), &env).unwrap();
        assert_eq!((c.url.as_str(), c.model.as_str(), c.max_tries), ("http://127.0.0.1:8080/v1", "small", 2));
        c.check().unwrap();
        let c = LlmConfig::load(Some(&path), &env_of(&[])).unwrap();
        assert!(c.check().unwrap_err().to_string().contains("--llm-url"));
        let c = LlmConfig { url: "http://flag/v1".into(), ..c };
        c.check().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_values_say_which_field_and_what_to_use() {
        let mut c = LlmConfig::default();
        let e = c.apply_file("url = \"http://x/v1\"\nmax_in_flight = 0\n").unwrap_err();
        assert!(e.to_string().contains("max_in_flight = 0 is out of range; use 1 to 256"), "{e}");
        let e = c.apply_file("url = \"http://x/v1\"\ntimeout_secs = -1\n").unwrap_err();
        assert!(e.to_string().contains("timeout_secs"), "{e}");
        let e = LlmConfig::default().apply_file("[roles.plan]\ntimeout_secs = 0\n").unwrap_err();
        assert!(e.to_string().contains("[roles.plan] timeout_secs = 0"), "{e}");
        let e = LlmConfig::default().check().unwrap_err();
        assert!(e.to_string().contains("APRICOT_LLM_URL"), "{e}");
        let e = LlmConfig { url: "localhost:8080".into(), ..LlmConfig::default() }.check().unwrap_err();
        assert!(e.to_string().contains("not an http"), "{e}");
    }
}
