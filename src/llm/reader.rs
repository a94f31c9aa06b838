//! Reading what a model wrote. `read_json` finds the JSON in an answer and forgives what models
//! commonly get wrong: a code fence around it, prose before and after, trailing commas, single
//! quotes where a string plainly begins and ends, Python's `True`/`False`/`None`, raw line breaks
//! inside strings. The `read_*` functions then check the JSON against what the role needs and the
//! home (objects of this scenario, its layout's places and general locations, its categories
//! through the preference parser), with messages meant to be fed back to the model when it is
//! asked again. `schema` gives each role's JSON schema for servers that constrain output (a
//! plan's locations are the home's places). Nothing here panics on any input
//! (`tests/llm_reader_prop.rs`).

use serde_json::{Value, json};

use super::Role;
use super::logprobs::yes_or_no;
use crate::fridge::{Home, ObjectId};
use crate::plan::{Action, SemanticPlan};
use crate::preference::{Preference, text};

/// Why no JSON could be read: fed back to the model, so it says what to send instead.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ReadError(pub String);

/// How many places in the text a JSON value may start at before the reader gives up: enough for
/// any honest answer, and a bound on the work for a hostile one.
const MAX_STARTS: usize = 64;

/// The first JSON object or array in `text`, inside a code fence if there is one.
pub fn read_json(text: &str) -> Result<Value, ReadError> {
    let mut first_error: Option<String> = None;
    for region in fenced_blocks(text).into_iter().chain(std::iter::once(text)) {
        let starts = region.char_indices().filter(|(_, c)| *c == '{' || *c == '[').map(|(i, _)| i).take(MAX_STARTS);
        for start in starts {
            let Some(end) = balanced_end(region, start) else { continue };
            let candidate = repair(&region[start..end]);
            match serde_json::from_str::<Value>(&candidate) {
                Ok(v) => return Ok(v),
                Err(e) => {
                    first_error.get_or_insert_with(|| format!("the JSON is not valid ({e})"));
                }
            }
        }
    }
    Err(ReadError(first_error.unwrap_or_else(|| "the answer holds no JSON object or array".into())))
}

/// Every JSON object or array in `text`, in the order they appear (one inside another is part
/// of it, not listed apart), repaired as `read_json` repairs them; or why there is none. A model
/// that reasons before it answers may quote fragments of JSON on the way: the caller takes the
/// last value that passes its role's check (`LlmClient::ask_json`).
pub fn read_json_values(text: &str) -> Result<Vec<Value>, ReadError> {
    let mut values = Vec::new();
    let mut first_error: Option<String> = None;
    let mut after = 0;
    let starts = text.char_indices().filter(|(_, c)| *c == '{' || *c == '[').map(|(i, _)| i).take(MAX_STARTS);
    for start in starts {
        if start < after {
            continue;
        }
        let Some(end) = balanced_end(text, start) else { continue };
        match serde_json::from_str::<Value>(&repair(&text[start..end])) {
            Ok(v) => {
                values.push(v);
                after = end;
            }
            Err(e) => {
                first_error.get_or_insert_with(|| format!("the JSON is not valid ({e})"));
            }
        }
    }
    if values.is_empty() {
        return Err(ReadError(first_error.unwrap_or_else(|| "the answer holds no JSON object or array".into())));
    }
    Ok(values)
}

/// The contents of each ``` fence (with or without a language tag), in order. Fences are
/// lines of their own, so a string that holds three backticks does not end one.
fn fenced_blocks(text: &str) -> Vec<&str> {
    let mut blocks = Vec::new();
    let mut open: Option<usize> = None;
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        if line.trim_start().starts_with("```") {
            match open.take() {
                Some(body) => blocks.push(&text[body..offset]),
                None => open = Some(offset + line.len()),
            }
        }
        offset += line.len();
    }
    if let Some(body) = open {
        blocks.push(&text[body..]);
    }
    blocks
}

/// Whether a quote at `i` opens a string: a value or a key may start here.
fn at_value_start(bytes: &[u8], i: usize) -> bool {
    let before = bytes[..i].iter().rev().find(|b| !b.is_ascii_whitespace());
    matches!(before, None | Some(b'{' | b'[' | b',' | b':'))
}

/// Where a single-quoted string that opens at `i` closes (the index of its quote): the first
/// unescaped `'` followed by what may follow a JSON string. `None` when there is no such quote,
/// so that an apostrophe in prose is never mistaken for a string.
fn single_quoted_end(bytes: &[u8], i: usize) -> Option<usize> {
    let mut j = i + 1;
    while j < bytes.len() {
        match bytes[j] {
            b'\\' => j += 2,
            b'\'' => {
                let next = bytes[j + 1..].iter().find(|b| !b.is_ascii_whitespace());
                if matches!(next, None | Some(b':' | b',' | b'}' | b']')) {
                    return Some(j);
                }
                j += 1;
            }
            _ => j += 1,
        }
    }
    None
}

/// The end (exclusive) of the object or array that opens at `start`, skipping over strings in
/// either quote; `None` if it never closes or closes with the wrong bracket.
fn balanced_end(text: &str, start: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let mut closers: Vec<u8> = Vec::new();
    let mut i = start;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => i = double_quoted_end(bytes, i)?,
            b'\'' if at_value_start(bytes, i) => i = single_quoted_end(bytes, i).unwrap_or(i),
            b'{' => closers.push(b'}'),
            b'[' => closers.push(b']'),
            b @ (b'}' | b']') => {
                if closers.pop() != Some(b) {
                    return None;
                }
                if closers.is_empty() {
                    return Some(i + 1);
                }
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// The index of the quote that closes the double-quoted string opening at `i`.
fn double_quoted_end(bytes: &[u8], i: usize) -> Option<usize> {
    let mut j = i + 1;
    while j < bytes.len() {
        match bytes[j] {
            b'\\' => j += 2,
            b'"' => return Some(j),
            _ => j += 1,
        }
    }
    None
}

/// Strict JSON from what a model wrote: see the module's comment for what is mended.
fn repair(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = String::with_capacity(text.len() + 8);
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' => match double_quoted_end(bytes, i) {
                Some(end) => {
                    push_string(&mut out, &text[i + 1..end], '"');
                    i = end + 1;
                }
                None => {
                    out.push_str(&text[i..]);
                    break;
                }
            },
            b'\'' if at_value_start(bytes, i) => match single_quoted_end(bytes, i) {
                Some(end) => {
                    push_string(&mut out, &text[i + 1..end], '\'');
                    i = end + 1;
                }
                None => {
                    out.push('\'');
                    i += 1;
                }
            },
            b',' => {
                let next = bytes[i + 1..].iter().find(|b| !b.is_ascii_whitespace());
                if !matches!(next, Some(b'}' | b']')) {
                    out.push(',');
                }
                i += 1;
            }
            b if b.is_ascii_alphabetic() => {
                let len = bytes[i..].iter().take_while(|b| b.is_ascii_alphanumeric() || **b == b'_').count();
                let word = &text[i..i + len];
                out.push_str(match word {
                    "True" => "true",
                    "False" => "false",
                    "None" => "null",
                    other => other,
                });
                i += len;
            }
            _ => {
                let ch = text[i..].chars().next().expect("i is at a character boundary");
                out.push(ch);
                i += ch.len_utf8();
            }
        }
    }
    out
}

/// A string's body, written as a JSON string: raw control characters escaped, and for a body
/// that was single-quoted, its double quotes escaped and `\'` unescaped.
fn push_string(out: &mut String, body: &str, quote: char) {
    out.push('"');
    let mut chars = body.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => match chars.next() {
                Some('\'') => out.push('\''),
                Some(next) => {
                    out.push('\\');
                    out.push(next);
                }
                None => out.push_str("\\\\"),
            },
            '"' if quote == '\'' => out.push_str("\\\""),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
}

/// The list a role answers with: `{"<field>": [...]}`, a bare list, or an object whose only
/// value is a list (a small model's own name for the field).
fn list<'a>(v: &'a Value, field: &str) -> Result<&'a Vec<Value>, String> {
    if let Some(items) = v.get(field).and_then(Value::as_array).or_else(|| v.as_array()) {
        return Ok(items);
    }
    match v.as_object().map(|m| m.values().filter_map(Value::as_array).collect::<Vec<_>>()) {
        Some(lists) if lists.len() == 1 => Ok(lists[0]),
        _ => Err(format!("expected a JSON object with a list \"{field}\"")),
    }
}

/// A string field of an object, or a bare string.
fn text_of<'a>(v: &'a Value, field: &str) -> Option<&'a str> {
    v.get(field).and_then(Value::as_str).or_else(|| v.as_str()).map(str::trim)
}

/// Candidate preferences: at least one, at most `n`, each a non-empty sentence, no two alike.
pub fn read_preferences(v: &Value, n: usize) -> Result<Vec<String>, String> {
    let mut out: Vec<String> = Vec::new();
    for (i, item) in list(v, "preferences")?.iter().enumerate() {
        let sentence = text_of(item, "preference").filter(|s| !s.is_empty());
        let sentence = sentence.ok_or_else(|| format!("preference {} is not a non-empty string", i + 1))?;
        if out.iter().any(|o| o.eq_ignore_ascii_case(sentence)) {
            return Err(format!("preference {} repeats an earlier one: each must differ", i + 1));
        }
        out.push(sentence.to_string());
    }
    if out.is_empty() {
        return Err("the list of preferences is empty".into());
    }
    out.truncate(n);
    Ok(out)
}

/// A plan that puts each of `objects` away exactly once, at a place the fridge has.
pub fn read_plan(v: &Value, home: &Home, objects: &[ObjectId]) -> Result<SemanticPlan, String> {
    let names = || objects.iter().map(|o| home.name(*o)).collect::<Vec<_>>().join(", ");
    let mut left: Vec<ObjectId> = objects.to_vec();
    let mut actions = Vec::new();
    for (i, step) in list(v, "placements")?.iter().enumerate() {
        let object = text_of(step, "object").ok_or_else(|| format!("placement {} has no \"object\"", i + 1))?;
        let id = home
            .id(object)
            .filter(|id| objects.contains(id))
            .ok_or_else(|| format!("\"{object}\" is not one of the objects to put away ({})", names()))?;
        let Some(at) = left.iter().position(|o| *o == id) else {
            return Err(format!("\"{object}\" is placed more often than it is to be put away"));
        };
        left.remove(at);
        let place = step.get("location").and_then(Value::as_str).map(str::trim).unwrap_or_default();
        let region = home.layout.find_region(place).ok_or_else(|| {
            format!("\"{place}\" (for {object}) is not a place in the fridge; use one of: {}", places(home))
        })?;
        actions.push(Action { object: id, region });
    }
    if !left.is_empty() {
        let missing: Vec<&str> = left.iter().map(|o| home.name(*o)).collect();
        return Err(format!("the plan leaves out {}", missing.join(", ")));
    }
    Ok(SemanticPlan { actions })
}

/// The home's places, as a message lists them.
fn places(home: &Home) -> String {
    place_names(home).join(", ")
}

fn place_names(home: &Home) -> Vec<&str> {
    home.places().map(|l| home.place_name(l)).collect()
}

/// Per placement of `plan`, in order, whether it satisfies the preference.
pub fn read_judgements(v: &Value, home: &Home, plan: &SemanticPlan) -> Result<Vec<bool>, String> {
    let items = list(v, "judgements")?;
    if items.len() != plan.actions.len() {
        return Err(format!("expected one judgement per placement ({}), got {}", plan.actions.len(), items.len()));
    }
    let judge = |(i, (item, action)): (usize, (&Value, &Action))| {
        let expected = home.name(action.object);
        if let Some(named) = item.get("object").and_then(Value::as_str)
            && home.id(named) != Some(action.object)
        {
            return Err(format!("judgement {} is about \"{named}\", but placement {} is {expected}", i + 1, i + 1));
        }
        let answer = item.get("satisfied").or_else(|| item.get("answer")).unwrap_or(item);
        match answer {
            Value::Bool(b) => Ok(*b),
            Value::String(s) => yes_or_no(s).ok_or_else(|| format!("judgement {} is \"{s}\", not yes or no", i + 1)),
            _ => Err(format!("judgement {} ({expected}) has no \"satisfied\": yes or no", i + 1)),
        }
    };
    items.iter().zip(&plan.actions).enumerate().map(judge).collect()
}

/// Questions: at least one, at most `max`, each a non-empty question.
pub fn read_questions(v: &Value, max: usize) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    for (i, item) in list(v, "questions")?.iter().enumerate() {
        let q = text_of(item, "question").filter(|q| !q.is_empty());
        let q = q.ok_or_else(|| format!("question {} is not a non-empty string", i + 1))?;
        if !q.ends_with('?') {
            return Err(format!("\"{q}\" is not a question: end each with a question mark"));
        }
        out.push(q.to_string());
    }
    if out.is_empty() {
        return Err("the list of questions is empty".into());
    }
    out.truncate(max);
    Ok(out)
}

/// The interviewer's next step (`{"question": "…?"}` or `{"done": true}`): the question, or
/// `None` when it knows enough.
pub fn read_next_question(v: &Value) -> Result<Option<String>, String> {
    if v.get("done").and_then(Value::as_bool) == Some(true) {
        return Ok(None);
    }
    match v.get("question").and_then(Value::as_str).map(str::trim) {
        Some(q) if q.ends_with('?') => Ok(Some(q.to_string())),
        Some(q) if !q.is_empty() => Err(format!("\"{q}\" is not a question: end it with a question mark")),
        _ => Err("expected {\"question\": \"...?\"} or {\"done\": true}".into()),
    }
}

/// A preference stated in words (`{"preference": "…"}`).
pub fn read_stated(v: &Value) -> Result<String, String> {
    text_of(v, "preference")
        .filter(|s| !s.is_empty())
        .map(str::to_string)
        .ok_or_else(|| "expected {\"preference\": \"...\"} with the preference in words".into())
}

/// The number of the chosen candidate (`{"choice": k}`, 1 to `n`), from 0.
pub fn read_choice(v: &Value, n: usize) -> Result<usize, String> {
    let k = v.get("choice").unwrap_or(v);
    let k = k.as_u64().or_else(|| k.as_str().and_then(|s| s.trim().parse().ok()));
    match k {
        Some(k) if (1..=n as u64).contains(&k) => Ok(k as usize - 1),
        _ => Err(format!("expected {{\"choice\": k}} with k a whole number from 1 to {n}")),
    }
}

/// A preference in the rule language, from its clauses; `None` when the model said (with an
/// empty list) that the sentence cannot be put in the rule language: it stays free text.
pub fn read_rules(v: &Value, home: &Home) -> Result<Option<Preference>, String> {
    let clauses: Vec<&str> =
        list(v, "clauses")?.iter().filter_map(|c| text_of(c, "clause")).filter(|c| !c.is_empty()).collect();
    if clauses.is_empty() {
        return Ok(None);
    }
    text::parse(home, &format!("I want {}.", clauses.join(", "))).map(Some).map_err(|e| e.to_string())
}

/// A yes or no answer.
pub fn read_answer(v: &Value) -> Result<bool, String> {
    let answer = v.get("answer").unwrap_or(v);
    match answer {
        Value::Bool(b) => Ok(*b),
        Value::String(s) => yes_or_no(s).ok_or_else(|| format!("the answer \"{s}\" is not yes or no")),
        _ => Err("expected {\"answer\": \"yes\"} or {\"answer\": \"no\"}".into()),
    }
}

/// The JSON schema of each role's answer, for servers that constrain output to it. `objects`
/// narrows the plan's and the score's object names to those of the request, and a plan's
/// locations are `home`'s places; `None` for the likelihood, which answers with a bare word, and
/// for the baselines' interview.
pub fn schema(home: &Home, role: Role, objects: &[&str]) -> Option<Value> {
    let strings = json!({"type": "array", "items": {"type": "string"}, "minItems": 1});
    let object_name = if objects.is_empty() { json!({"type": "string"}) } else { json!({"enum": objects}) };
    let list_of = |field: &str, items: Value| json!({"type": "object", "properties": {field: items}, "required": [field], "additionalProperties": false});
    Some(match role {
        // The propose prompt asks the model to reason first: a leading free-text field leaves it
        // room to, under a strict schema too.
        Role::Propose => json!({
            "type": "object",
            "properties": {"reasoning": {"type": "string"}, "preferences": strings},
            "required": ["reasoning", "preferences"],
            "additionalProperties": false
        }),
        Role::Questions => list_of("questions", strings),
        Role::Read => list_of("clauses", strings),
        Role::Plan => {
            let place = json!({
                "type": "object",
                "properties": {"object": object_name, "location": {"enum": place_names(home)}},
                "required": ["object", "location"],
                "additionalProperties": false
            });
            list_of("placements", json!({"type": "array", "items": place}))
        }
        Role::Score => {
            let judgement = json!({
                "type": "object",
                "properties": {"object": object_name, "satisfied": {"enum": ["yes", "no"]}},
                "required": ["object", "satisfied"],
                "additionalProperties": false
            });
            list_of("judgements", json!({"type": "array", "items": judgement}))
        }
        Role::User => json!({
            "type": "object",
            "properties": {"reasoning": {"type": "string"}, "answer": {"enum": ["yes", "no"]}},
            "required": ["reasoning", "answer"],
            "additionalProperties": false
        }),
        // A bare word; and the interview's answers take two shapes (a question, or the end).
        Role::Likelihood | Role::Interview => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fridge::Region;
    use crate::fridge::testing::*;
    use crate::preference::Rule;

    #[test]
    fn json_is_found_in_fences_prose_and_sloppy_syntax() {
        let want = json!({"a": [1, 2], "b": "it's"});
        let cases = [
            r#"{"a": [1, 2], "b": "it's"}"#,
            "Sure! Here you go:\n```json\n{\"a\": [1, 2,], \"b\": \"it's\",}\n```\nAnything else?",
            "```\n{'a': [1, 2], 'b': 'it\\'s'}\n```",
            "The answer is {\"a\": [1, 2], \"b\": \"it's\"} as requested.",
            "I think {'a': [1,2], 'b': \"it's\"}",
        ];
        for text in cases {
            assert_eq!(read_json(text), Ok(want.clone()), "{text}");
        }
        assert_eq!(read_json("{'ok': True, 'none': None}"), Ok(json!({"ok": true, "none": null})));
        assert_eq!(read_json("{\"a\": \"line\nbreak\"}"), Ok(json!({"a": "line\nbreak"})));
        // Prose with brackets before the JSON, and a broken first attempt.
        assert_eq!(read_json("See [note] and {bad} then [\"x\"]"), Ok(json!(["x"])));
        assert_eq!(read_json("a quote ' in prose {\"k\": 1}"), Ok(json!({"k": 1})));
        // Three backticks inside a string neither open nor close a fence.
        assert_eq!(read_json("```json\n[\n  [],\n  \"```\"\n]\n```"), Ok(json!([[], "```"])));
        assert_eq!(read_json("So [[], \"```\"] it is"), Ok(json!([[], "```"])));
    }

    #[test]
    fn what_cannot_be_read_says_why() {
        assert_eq!(read_json("no json here").unwrap_err().0, "the answer holds no JSON object or array");
        assert!(read_json("{\"a\": }").unwrap_err().0.starts_with("the JSON is not valid"));
        assert!(read_json("{\"a\": [1, 2}").is_err());
        assert!(read_json("").is_err());
    }

    fn some_objects() -> Vec<ObjectId> {
        let home = Home::paper();
        let fruit = home.ids().find(|i| home.category(*i) == FRUITS).unwrap();
        let dairy = home.ids().find(|i| home.category(*i) == DAIRY).unwrap();
        vec![fruit, dairy]
    }

    #[test]
    fn plans_are_checked_against_the_scenario_and_the_fridge() {
        let home = Home::paper();
        let objects = some_objects();
        let (a, b) = (home.name(objects[0]), home.name(objects[1]));
        let v = json!({"placements": [
            {"object": a, "location": "left side of the top shelf"},
            {"object": b, "location": "middle shelf"}
        ]});
        let plan = read_plan(&v, home, &objects).unwrap();
        assert_eq!(plan.actions[0].region, Region::Specific(TOP_LEFT));
        assert_eq!(plan.actions[1].region, home.layout.find_region("middle shelf").unwrap());
        let bare = json!([{"object": a, "location": "left side of top shelf"}, {"object": b, "location": "right side of top shelf"}]);
        assert!(read_plan(&bare, home, &objects).is_ok());
        let unknown = json!({"placements": [{"object": "banana split", "location": "top shelf"}]});
        let e = read_plan(&unknown, home, &objects).unwrap_err();
        assert!(e.contains("\"banana split\" is not one of the objects to put away") && e.contains(a), "{e}");
        let nowhere =
            json!({"placements": [{"object": a, "location": "freezer"}, {"object": b, "location": "top shelf"}]});
        let e = read_plan(&nowhere, home, &objects).unwrap_err();
        assert!(e.contains("\"freezer\"") && e.contains("left side of top shelf"), "{e}");
        let short = json!({"placements": [{"object": a, "location": "top shelf"}]});
        assert!(read_plan(&short, home, &objects).unwrap_err().contains("leaves out"));
        let twice =
            json!({"placements": [{"object": a, "location": "top shelf"}, {"object": a, "location": "top shelf"}]});
        assert!(read_plan(&twice, home, &objects).unwrap_err().contains("more often"));
    }

    #[test]
    fn judgements_follow_the_plan() {
        let home = Home::paper();
        let objects = some_objects();
        let plan = SemanticPlan {
            actions: objects.iter().map(|o| Action { object: *o, region: Region::Specific(TOP_LEFT) }).collect(),
        };
        let (a, b) = (home.name(objects[0]), home.name(objects[1]));
        let v = json!({"judgements": [{"object": a, "satisfied": "Yes"}, {"object": b, "satisfied": false}]});
        assert_eq!(read_judgements(&v, home, &plan), Ok(vec![true, false]));
        let swapped = json!({"judgements": [{"object": b, "satisfied": "yes"}, {"object": a, "satisfied": "no"}]});
        assert!(read_judgements(&swapped, home, &plan).unwrap_err().contains("is about"));
        let short = json!({"judgements": [{"object": a, "satisfied": "yes"}]});
        assert!(read_judgements(&short, home, &plan).unwrap_err().contains("one judgement per placement"));
        let vague = json!({"judgements": [{"satisfied": "maybe"}, {"satisfied": "no"}]});
        assert!(read_judgements(&vague, home, &plan).unwrap_err().contains("not yes or no"));
    }

    #[test]
    fn proposals_questions_rules_and_answers() {
        let v = json!({"preferences": ["Fruits on top.", "Fruits on the left side."]});
        assert_eq!(read_preferences(&v, 5).unwrap().len(), 2);
        assert_eq!(read_preferences(&v, 1).unwrap().len(), 1);
        assert!(read_preferences(&json!({"preferences": ["a", "A"]}), 5).unwrap_err().contains("repeats"));
        assert!(read_preferences(&json!({"preferences": []}), 5).is_err());
        assert!(read_preferences(&json!({"preferences": [""]}), 5).is_err());
        assert_eq!(read_preferences(&json!({"candidates": ["x"]}), 5), Ok(vec!["x".to_string()]));

        assert_eq!(read_questions(&json!(["Do you keep fruits on top?"]), 2).unwrap().len(), 1);
        assert!(read_questions(&json!({"questions": ["Fruits on top"]}), 2).unwrap_err().contains("question mark"));

        let home = Home::paper();
        let p = read_rules(
            &json!({"clauses": ["fruits on the top shelf", "dairy products on the left side of the middle shelf"]}),
            home,
        )
        .unwrap()
        .unwrap();
        assert_eq!(read_rules(&json!({"clauses": []}), home), Ok(None));
        assert_eq!(read_rules(&json!({"clauses": [""]}), home), Ok(None));
        assert_eq!(p.rule(FRUITS), Some(Rule::General(TOP_SHELF)));
        assert_eq!(p.rule(DAIRY), Some(Rule::Specific(MIDDLE_LEFT)));
        let e = read_rules(&json!({"clauses": ["snacks on the top shelf"]}), home).unwrap_err();
        assert!(e.contains("unknown category 'snacks'"), "{e}");

        assert_eq!(read_answer(&json!({"reasoning": "...", "answer": "No"})), Ok(false));
        assert_eq!(read_answer(&json!("yes")), Ok(true));
        assert!(read_answer(&json!({"answer": "perhaps"})).is_err());
    }

    #[test]
    fn every_json_role_has_a_schema_and_plans_name_their_objects() {
        let home = Home::paper();
        for role in Role::ALL {
            assert_eq!(
                schema(home, role, &[]).is_some(),
                !matches!(role, Role::Likelihood | Role::Interview),
                "{role}"
            );
        }
        let s = schema(home, Role::Plan, &["whole milk"]).unwrap();
        assert_eq!(s["properties"]["placements"]["items"]["properties"]["object"]["enum"][0], "whole milk");
        let locations = &s["properties"]["placements"]["items"]["properties"]["location"]["enum"];
        assert_eq!(locations.as_array().unwrap().len(), PLACES.len());
        assert_eq!(locations[0], home.place_name(TOP_LEFT));
    }
}
