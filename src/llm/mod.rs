//! The language-model back end's parts, below any `Reasoner`: a Chat Completions client for any
//! OpenAI-compatible server (`client`, configured by `config`), its error kinds (`error`),
//! retries (`retry`), per-role usage (`usage`), the on-disk response cache (`cache`), the bound on
//! requests in flight (`limit`), the prompts (`prompts`, templates in `prompts/`), the tolerant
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
pub mod prompts;
pub mod reader;
pub mod retry;
pub mod usage;

pub use cache::Cache;
pub use client::{ChatRequest, ChatResponse, LlmClient, Message};
pub use config::{ApiKey, LlmConfig, MaxTokensField, StructuredOutput};
pub use error::LlmError;
pub use limit::Limiter;
pub use logprobs::{p_yes_from_logprobs, p_yes_from_samples};
pub use prompts::Prompts;
pub use reader::read_json;
pub use usage::{RoleUsage, Usage};

use std::fmt;

/// What a request is for: the paper's LLM roles, plus reading a sentence into the rule language
/// and role-playing the person (the simulated user). Usage is counted per role, each role can
/// have its own model, and an invalid-output error names its role.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Candidate preferences from the demonstrations, in plain language.
    Propose,
    /// A semantic plan for a scenario under one preference.
    Plan,
    /// Whether each placement of a plan satisfies a preference.
    Score,
    /// Yes/no questions that tell two candidates apart.
    Questions,
    /// Would a person holding a preference answer yes: P(yes) from log-probabilities.
    Likelihood,
    /// A preference sentence read into the rule language.
    Read,
    /// The simulated user: a person holding a preference answers a question.
    User,
}

impl Role {
    pub const ALL: [Role; 7] =
        [Role::Propose, Role::Plan, Role::Score, Role::Questions, Role::Likelihood, Role::Read, Role::User];

    /// The name used in the config file (`[roles.NAME]`), the prompt's file name and reports.
    pub fn name(self) -> &'static str {
        match self {
            Role::Propose => "propose",
            Role::Plan => "plan",
            Role::Score => "score",
            Role::Questions => "questions",
            Role::Likelihood => "likelihood",
            Role::Read => "read",
            Role::User => "user",
        }
    }

    /// Room for the answer unless the config says otherwise: proposals and plans think aloud
    /// before their JSON; a likelihood needs only its first word (three tokens leave room for a
    /// blank or a quote before it).
    pub fn default_max_tokens(self) -> u32 {
        match self {
            Role::Propose => 2048,
            Role::Plan | Role::Score => 1024,
            Role::Questions | Role::Read => 512,
            Role::User => 256,
            Role::Likelihood => 3,
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
