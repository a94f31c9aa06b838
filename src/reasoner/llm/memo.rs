//! What the model said for free-text candidates, kept per prompt for the reasoner's life, so
//! that the learner's repeated asks cost one request (`free_text` asks and keeps).

use std::collections::HashMap;
use std::sync::Mutex;

use crate::llm::Message;
use crate::plan::SemanticPlan;

/// The model's plans and rewards for free-text candidates, by the prompt that asked for them.
#[derive(Default)]
pub(super) struct Memo {
    pub(super) plans: Mutex<HashMap<String, Option<SemanticPlan>>>,
    pub(super) scores: Mutex<HashMap<String, f64>>,
}

/// A prompt as a memo key: the same messages ask the same thing.
pub(super) fn key(messages: &[Message]) -> String {
    serde_json::to_string(messages).unwrap_or_default()
}

/// A value kept in a memo, if any (a poisoned lock is a miss: the model is asked again).
pub(super) fn recall<V: Clone>(memo: &Mutex<HashMap<String, V>>, k: &str) -> Option<V> {
    memo.lock().ok()?.get(k).cloned()
}

pub(super) fn keep<V>(memo: &Mutex<HashMap<String, V>>, k: String, v: V) {
    if let Ok(mut m) = memo.lock() {
        m.insert(k, v);
    }
}
