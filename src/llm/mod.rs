//! The language-model back end's parts, below any `Reasoner`: a Chat Completions client for any
//! OpenAI-compatible server (`client`, configured by `config`), its error kinds (`error`),
//! retries (`retry`), per-role usage (`usage`), the on-disk response cache (`cache`), the bound on
//! requests in flight (`limit`), the chat messages (`message`), the prompts (`prompts`, templates in `prompts/`), the tolerant
//! reader of model output (`reader`), P(yes) from log-probabilities (`logprobs`) and a scripted
//! HTTP server for fault tests (`fault`). It knows the fridge, the preference language and plans;
//! it must not import the reasoner, the learner or any face: they call down into it.

pub mod cache;
pub mod client;
pub mod config;
pub mod error;
pub mod fault;
pub mod limit;
pub mod logprobs;
pub mod message;
pub mod prompts;
pub mod reader;
pub mod retry;

pub use crate::usage::{Role, RoleUsage, Usage, estimate_tokens};
pub use cache::Cache;
pub use client::{ChatRequest, ChatResponse, LlmClient};
pub use config::{ApiKey, LlmConfig, MaxTokensField, StructuredOutput};
pub use error::LlmError;
pub use limit::Limiter;
pub use logprobs::{p_yes_from_logprobs, p_yes_from_samples};
pub use message::Message;
pub use prompts::Prompts;
pub use reader::read_json;

/// Default room for each role's answer (the config may say otherwise).
pub trait RoleTokens {
    fn default_max_tokens(self) -> u32;
}

impl RoleTokens for Role {
    /// Room for the answer unless the config says otherwise: proposals and plans think aloud
    /// before their JSON; a likelihood needs only its first word (three tokens leave room for a
    /// blank or a quote before it).
    fn default_max_tokens(self) -> u32 {
        match self {
            Role::Propose => 2048,
            Role::Plan | Role::Score => 1024,
            Role::Questions | Role::Read => 512,
            Role::User => 256,
            Role::Interview => 1024,
            Role::Likelihood => 3,
        }
    }
}
