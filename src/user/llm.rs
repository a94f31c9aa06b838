//! The paper's simulated user on a language model: the model role-plays a person who holds the
//! case's ground-truth preference (given to it in words, as the paper does) and answers each
//! question yes or no, so that questions the project's own readers cannot parse still get an
//! answer. A joined question is put to it one part at a time and the parts combined, as the
//! other simulated users do. The learner still sees only the question and the answer.

use tokio::runtime::Handle;

use super::{Gone, User};
use crate::fridge::Home;
use crate::joined;
use crate::learner::Answer;
use crate::llm::{ChatRequest, LlmClient, LlmError, reader};
use crate::preference::{Preference, text};
use crate::usage::{Role, Usage};

pub struct LlmUser {
    client: LlmClient,
    /// The ground truth in words: all the model knows.
    truth: String,
    /// The JSON schema of an answer.
    schema: Option<serde_json::Value>,
    /// Why the user stopped answering, when it did (a server fault, not an unreadable answer).
    failure: Option<String>,
}

impl LlmUser {
    /// A person holding `truth`, which the model is told in `home`'s words.
    pub fn new(client: LlmClient, home: &Home, truth: &Preference) -> LlmUser {
        let schema = reader::schema(home, Role::User, &[]);
        LlmUser { client, truth: text::render(home, truth), schema, failure: None }
    }

    /// What the role-played person's answers cost.
    pub fn usage(&self) -> Usage {
        self.client.usage()
    }

    /// The fault that made the user stop answering, if one did.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }

    /// One plain question put to the model: its yes or no, or `None` when it answered nothing
    /// readable even after the re-asks.
    async fn ask(&self, question: &str) -> Result<Option<bool>, LlmError> {
        let messages = self.client.prompts().user(&self.truth, question)?;
        let req = ChatRequest::new(Role::User, messages).with_schema(self.schema.clone());
        match self.client.ask_json(req, reader::read_answer).await {
            Ok(yes) => Ok(Some(yes)),
            Err(LlmError::InvalidOutput { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    async fn truthful(&self, question: &str) -> Result<Option<bool>, LlmError> {
        let Some((mode, parts)) = joined::split(question) else { return self.ask(question).await };
        let mut answers = Vec::with_capacity(parts.len());
        for part in &parts {
            match self.ask(part).await? {
                Some(a) => answers.push(a),
                None => return Ok(None),
            }
        }
        Ok(Some(joined::combine(mode, answers)))
    }
}

impl User for LlmUser {
    /// Needs a multi-threaded runtime (the binary's): the call blocks this worker, not the others.
    fn answer(&mut self, question: &str) -> Result<Option<Answer>, Gone> {
        let said = tokio::task::block_in_place(|| Handle::current().block_on(self.truthful(question)));
        match said {
            Ok(Some(yes)) => Ok(Some(if yes { Answer::Yes } else { Answer::No })),
            Ok(None) => Ok(None),
            Err(e) => {
                eprintln!("error: --user llm: {e}");
                self.failure = Some(e.to_string());
                Err(Gone)
            }
        }
    }
}
