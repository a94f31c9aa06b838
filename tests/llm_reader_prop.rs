//! Property tests for the reader of model output (`apricot::llm::reader`) and the log-probability
//! arithmetic: random and mutated text never panics, what serde_json writes reads back equal,
//! wrapped in prose or a code fence too, and P(yes) is always a probability.
//! `PROPTEST_CASES=5000 cargo test --release --test llm_reader_prop` searches deeper.

use crate::common::paper::*;
use apricot::fridge::{Home, Region};
use apricot::llm::logprobs::{TokenLogprobs, p_yes_from_logprobs, p_yes_from_samples};
use apricot::llm::reader::{
    read_answer, read_json, read_json_values, read_judgements, read_plan, read_preferences, read_questions, read_rules,
};
use apricot::plan::{Action, SemanticPlan};
use proptest::prelude::*;
use serde_json::Value;

/// JSON without floats (serde_json's float text does not always read back to the same bits).
fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(Value::from),
        any::<String>().prop_map(Value::String),
        "[a-z' ]{0,12}".prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 48, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map("[a-zA-Z_' ]{0,8}", inner, 0..6)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

fn container() -> impl Strategy<Value = Value> {
    json_value().prop_filter("an object or an array", |v| v.is_object() || v.is_array())
}

/// Text made of what JSON and prose are made of, so that mutations hit the reader's corners.
const ALPHABET: &str = "[\\[\\]{}\"',:\\\\`a-zA-Z0-9 \\n\\t.TrueFalsNn-]{0,120}";

/// Every reader of a role, on any JSON: none may panic.
fn read_everything(v: &Value) {
    let home = Home::paper();
    let objects: Vec<_> = home.ids().take(3).collect();
    let plan = SemanticPlan {
        actions: objects.iter().map(|o| Action { object: *o, region: Region::Specific(TOP_LEFT) }).collect(),
    };
    let _ = read_preferences(v, 5);
    let _ = read_plan(v, home, &objects);
    let _ = read_judgements(v, home, &plan);
    let _ = read_questions(v, 2);
    let _ = read_rules(v, home);
    let _ = read_answer(v);
}

proptest! {
    // The search is cheap: 1024 cases a property by default (PROPTEST_CASES overrides), and
    // failures are reported, not stored, as in tests/parsers_prop.rs.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(1024),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_text_reads_without_panicking(text in any::<String>()) {
        if let Ok(v) = read_json(&text) {
            read_everything(&v);
        }
        for v in read_json_values(&text).unwrap_or_default() {
            read_everything(&v);
        }
    }

    #[test]
    fn json_like_text_reads_without_panicking(text in ALPHABET) {
        if let Ok(v) = read_json(&text) {
            prop_assert!(v.is_object() || v.is_array());
            read_everything(&v);
        }
        for v in read_json_values(&text).unwrap_or_default() {
            prop_assert!(v.is_object() || v.is_array());
            read_everything(&v);
        }
    }

    #[test]
    fn strict_json_reads_back_equal(v in container()) {
        let compact = serde_json::to_string(&v).unwrap();
        prop_assert_eq!(read_json(&compact).unwrap(), v.clone());
        let pretty = serde_json::to_string_pretty(&v).unwrap();
        prop_assert_eq!(read_json(&pretty).unwrap(), v.clone());
        let fenced = format!("Here it is:\n```json\n{pretty}\n```\nThat is all.");
        prop_assert_eq!(read_json(&fenced).unwrap(), v.clone());
        let prose = format!("My answer is {compact} and I stand by it.");
        prop_assert_eq!(read_json(&prose).unwrap(), v);
    }

    #[test]
    fn mutated_json_reads_without_panicking(
        v in container(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0u8..4, "[\\[\\]{}\"',:`\\\\ a]"), 1..6),
    ) {
        let mut text: Vec<char> = serde_json::to_string(&v).unwrap().chars().collect();
        for (at, kind, insert) in edits {
            let c = insert.chars().next().unwrap();
            match kind {
                0 if !text.is_empty() => { text.remove(at.index(text.len())); }
                1 => text.insert(at.index(text.len() + 1), c),
                2 if !text.is_empty() => { let i = at.index(text.len()); text[i] = c; }
                _ => text.truncate(at.index(text.len() + 1)),
            }
        }
        let text: String = text.into_iter().collect();
        if let Ok(v) = read_json(&text) {
            read_everything(&v);
        }
    }

    #[test]
    fn any_json_is_safe_for_every_role(v in json_value()) {
        read_everything(&v);
    }

    #[test]
    fn p_yes_is_a_probability_or_none(
        tokens in prop::collection::vec(
            ("[ a-zA-Z\"*.]{0,6}", -50.0f64..0.0, prop::collection::vec(("(yes|no|Yes|No| yes| NO|maybe|\\.)", -50.0f64..0.0), 0..6)),
            0..4,
        ),
        samples in prop::collection::vec(prop::option::of(any::<bool>()), 0..12),
    ) {
        let tokens: Vec<TokenLogprobs> = tokens
            .into_iter()
            .map(|(token, logprob, top)| TokenLogprobs { token, logprob, top })
            .collect();
        if let Some(p) = p_yes_from_logprobs(&tokens) {
            prop_assert!((0.0..=1.0).contains(&p), "{p}");
        }
        if let Some(p) = p_yes_from_samples(&samples) {
            prop_assert!(p > 0.0 && p < 1.0, "{p}");
        }
    }

    /// A model that reasons first may quote JSON on the way ("a list like [1, 2]", an object it
    /// considered): the answer is the last value that passes the role's check, whatever came
    /// before it, in prose or in a fence.
    #[test]
    fn reasoning_with_json_fragments_then_the_answer_reads_the_answer(
        fragments in prop::collection::vec((container(), "[a-zA-Z ,.:\n]{0,40}"), 0..5),
        preferences in prop::collection::vec("[a-z]([a-z ]{0,30}[a-z])?", 1..6),
        fenced in any::<bool>(),
        after in "[a-zA-Z ,.\n]{0,40}",
    ) {
        let mut distinct: Vec<String> = Vec::new();
        for p in preferences {
            if !distinct.iter().any(|d| d.eq_ignore_ascii_case(&p)) {
                distinct.push(p);
            }
        }
        let answer = serde_json::json!({ "reasoning": "done", "preferences": distinct });
        let mut text = String::from("Let me think category by category.\n");
        for (fragment, prose) in &fragments {
            text += &format!("{prose} {} ", serde_json::to_string(fragment).unwrap());
        }
        let body = serde_json::to_string_pretty(&answer).unwrap();
        text += &if fenced { format!("\n```json\n{body}\n```\n") } else { format!("\n{body}\n") };
        text += &after;
        let values = read_json_values(&text).unwrap();
        let read = values.iter().rev().find_map(|v| read_preferences(v, 10).ok());
        prop_assert_eq!(read, Some(distinct));
        prop_assert_eq!(values.last(), Some(&answer));
    }
}
