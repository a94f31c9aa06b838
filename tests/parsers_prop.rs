//! Property tests for every parser of the project: preference sentences, question text, case
//! JSON, the planner dataset's JSON, PLY (ASCII and binary), theme and settings TOML, and the
//! console's journal. Random input and mutations of valid input give a value or an error, never
//! a panic; and everything the program writes reads back equal. Case counts are kept small so
//! the whole file runs in a few seconds.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::common::paper::*;
use apricot::dataset;
use apricot::fridge::{Category, Home};
use apricot::generator::planner as planner_cases;
use apricot::learner::Answer;
use apricot::preference::{Preference, Rule, all_rules, text};
use apricot::question::Query;
use apricot::tui::journal::Exchange;
use apricot::tui::{config::Config, journal, theme::Theme};
use apricot::world::ply::{self, Format};
use nalgebra::Point3;
use proptest::prelude::*;
use serde_json::Value;

const SHIPPED: &str = include_str!("../assets/benchmark-seed1.json");
const PLANNER: &str = include_str!("../assets/planner-seed1.json");
const CONSOLE_TOML: &str = include_str!("../assets/console.toml");
const THEME_TOML: &str = include_str!("../themes/default.toml");

/// `cases` per property; `PROPTEST_CASES=N` runs N instead, for a deeper search by hand.
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|n| n.parse().ok()).unwrap_or(cases);
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

// ---- mutations of valid input ----

/// One edit of a text or byte string, at a position given as a fraction of its length.
#[derive(Clone, Debug)]
enum Edit {
    Delete {
        at: f64,
        len: usize,
    },
    Insert {
        at: f64,
        what: Vec<u8>,
    },
    Replace {
        at: f64,
        with: u8,
    },
    /// Copies a slice of the input to another place.
    Duplicate {
        from: f64,
        len: usize,
        to: f64,
    },
    Truncate {
        at: f64,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    prop_oneof![
        (at.clone(), 1..8usize).prop_map(|(at, len)| Edit::Delete { at, len }),
        (at.clone(), proptest::collection::vec(any::<u8>(), 1..6)).prop_map(|(at, what)| Edit::Insert { at, what }),
        (at.clone(), any::<u8>()).prop_map(|(at, with)| Edit::Replace { at, with }),
        (at.clone(), 1..40usize, at.clone()).prop_map(|(from, len, to)| Edit::Duplicate { from, len, to }),
        at.prop_map(|at| Edit::Truncate { at }),
    ]
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    proptest::collection::vec(edit(), 1..5)
}

/// `base` with the edits applied, byte by byte.
fn mutate_bytes(base: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut out = base.to_vec();
    let pos = |out: &Vec<u8>, at: f64| ((out.len() as f64) * at) as usize;
    for e in edits {
        match e {
            Edit::Delete { at, len } => {
                let start = pos(&out, *at);
                out.drain(start..(start + len).min(out.len()));
            }
            Edit::Insert { at, what } => {
                let start = pos(&out, *at);
                out.splice(start..start, what.iter().copied());
            }
            Edit::Replace { at, with } => {
                let start = pos(&out, *at);
                if let Some(b) = out.get_mut(start) {
                    *b = *with;
                }
            }
            Edit::Duplicate { from, len, to } => {
                let start = pos(&out, *from);
                let piece: Vec<u8> = out[start..(start + len).min(out.len())].to_vec();
                let to = pos(&out, *to);
                out.splice(to..to, piece);
            }
            Edit::Truncate { at } => {
                let end = pos(&out, *at);
                out.truncate(end);
            }
        }
    }
    out
}

/// `base` with the edits applied, as text (invalid UTF-8 from an edit is replaced).
fn mutate_text(base: &str, edits: &[Edit]) -> String {
    String::from_utf8_lossy(&mutate_bytes(base.as_bytes(), edits)).into_owned()
}

/// Any JSON value, a few levels deep.
fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(Value::from),
        (-2.0..2.0f64).prop_map(Value::from),
        "[a-z ]{0,12}".prop_map(Value::String),
        Just(Value::String("left side of top shelf".into())),
        Just(Value::String("apple".into())),
    ];
    leaf.prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            proptest::collection::vec(("[a-z_]{1,8}", inner), 0..4)
                .prop_map(|kv| Value::Object(kv.into_iter().collect())),
        ]
    })
}

/// `root` with the node reached by `path` (child indices, taken modulo each node's size)
/// replaced by `with`.
fn replace_node(node: &mut Value, path: &[usize], with: Value) {
    let child = match (node, path.first()) {
        (Value::Array(items), Some(&i)) if !items.is_empty() => {
            let n = items.len();
            &mut items[i % n]
        }
        (Value::Object(map), Some(&i)) if !map.is_empty() => {
            let n = map.len();
            map.values_mut().nth(i % n).expect("in range")
        }
        (node, _) => {
            *node = with;
            return;
        }
    };
    replace_node(child, &path[1..], with);
}

// ---- preference sentences ----

fn rule_for(c: Category) -> impl Strategy<Value = Rule> {
    let home = apricot::fridge::Home::paper();
    let rules = all_rules(home, c);
    (0..rules.len(), 1..=u8::MAX).prop_map(move |(i, limit)| match rules[i] {
        // Any limit the language can write, not only the generator's 1 to 3.
        Rule::IfSpace { first, otherwise, .. } => Rule::IfSpace { limit, first, otherwise },
        rule => rule,
    })
}

/// A preference with a rule for some of the categories (possibly all).
fn preference() -> impl Strategy<Value = Preference> {
    let home = apricot::fridge::Home::paper();
    let per_category: Vec<_> = home.categories().map(|c| proptest::option::of(rule_for(c))).collect();
    per_category.prop_filter_map("at least one rule", |rules| {
        let mut p = Preference::new();
        for (c, rule) in home.categories().zip(rules) {
            if let Some(rule) = rule {
                p.set(c, rule);
            }
        }
        p.rules().next().is_some().then_some(p)
    })
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn a_written_preference_reads_back_equal(p in preference()) {
        let home = apricot::fridge::Home::paper();
        let sentence = text::render(home, &p);
        prop_assert_eq!(text::parse(home, &sentence), Ok(p), "{}", sentence);
    }

    #[test]
    fn any_text_is_a_preference_or_an_error(s in "\\PC{0,80}") {
        let _ = text::parse(apricot::fridge::Home::paper(), &s);
    }

    #[test]
    fn a_mutated_sentence_is_a_preference_or_an_error(p in preference(), edits in edits()) {
        let home = apricot::fridge::Home::paper();
        let _ = text::parse(home, &mutate_text(&text::render(home, &p), &edits));
    }
}

// ---- question text ----

fn query() -> impl Strategy<Value = Query> {
    let home = apricot::fridge::Home::paper();
    let all: Vec<Query> = home.categories().flat_map(|c| Query::all_for(home, c)).collect();
    (0..all.len()).prop_map(move |i| all[i])
}

proptest! {
    #![proptest_config(config(128))]

    /// Case and spacing do not matter to the parser.
    #[test]
    fn a_written_question_reads_back_equal_however_it_is_cased(q in query(), upper in any::<bool>(), pad in 0..3usize) {
        let home = apricot::fridge::Home::paper();
        let text = q.text(home);
        let text = if upper { text.to_uppercase() } else { text };
        let spaced = text.replace(' ', &" ".repeat(pad + 1));
        prop_assert_eq!(Query::parse(home, &spaced), Some(q));
    }

    #[test]
    fn any_or_mutated_text_is_a_question_or_none(q in query(), edits in edits(), s in "\\PC{0,60}") {
        let home = apricot::fridge::Home::paper();
        let _ = Query::parse(home, &s);
        let _ = Query::parse(home, &mutate_text(&q.text(home), &edits));
    }
}

// ---- case JSON and the planner dataset's JSON ----

proptest! {
    #![proptest_config(config(12))]

    /// Generated datasets written in the reference format read back as the same cases.
    #[test]
    fn a_written_dataset_reads_back_equal(seed in any::<u64>()) {
        let cases =
            apricot::generator::generate(apricot::generator::Profile::Households, seed, 1, Home::paper()).unwrap();
        let text = dataset::format::to_json(&cases, Home::paper()).to_string();
        prop_assert_eq!(dataset::format::parse("generated.json", &text, Home::paper()).unwrap(), cases);
    }

    /// The planner dataset reads back as the same cases and the same levels.
    #[test]
    fn a_written_planner_dataset_reads_back_equal(seed in 0..1000u64) {
        let cases = planner_cases::generate(seed, 1, Home::paper()).unwrap();
        let json = planner_cases::to_json(&cases, Home::paper());
        let read = dataset::format::parse("planner.json", &json.to_string(), Home::paper()).unwrap();
        prop_assert_eq!(&read, &cases.iter().map(|(c, _)| c.clone()).collect::<Vec<_>>());
        let levels = planner_cases::levels(&json);
        for (case, level) in &cases {
            prop_assert_eq!(levels.get(&case.id), Some(level));
        }
    }
}

proptest! {
    #![proptest_config(config(128))]

    #[test]
    fn any_or_mutated_text_is_a_dataset_or_an_error(edits in edits(), s in "\\PC{0,80}") {
        let _ = dataset::format::parse("random.json", &s, Home::paper());
        // A small part of the shipped set, so that mutations reach every kind of field.
        let root: Value = serde_json::from_str(SHIPPED).unwrap();
        let one = serde_json::json!({ "3": root["3"] }).to_string();
        let _ = dataset::format::parse("mutated.json", &mutate_text(&one, &edits), Home::paper());
    }

    /// Any JSON value put anywhere in a valid case: a case or an error naming the file.
    #[test]
    fn a_case_with_any_node_replaced_is_a_case_or_an_error(
        id in prop_oneof![Just("0"), Just("42"), Just("81")],
        path in proptest::collection::vec(any::<usize>(), 0..7),
        with in json_value(),
    ) {
        let root: Value = serde_json::from_str(SHIPPED).unwrap();
        let mut one = serde_json::json!({ id: root[id] });
        replace_node(&mut one, &path, with);
        if let Err(e) = dataset::format::parse("replaced.json", &one.to_string(), Home::paper()) {
            prop_assert!(e.to_string().starts_with("replaced.json: "), "{}", e);
        }
    }

    #[test]
    fn levels_of_any_json_or_of_a_mutated_planner_set_are_read_without_panic(
        with in json_value(),
        path in proptest::collection::vec(any::<usize>(), 0..4),
    ) {
        let _ = planner_cases::levels(&with);
        let mut root: Value = serde_json::from_str(PLANNER).unwrap();
        replace_node(&mut root, &path, with);
        let _ = planner_cases::levels(&root);
        let _ = dataset::format::parse("planner.json", &root.to_string(), Home::paper());
    }
}

// ---- PLY ----

fn format() -> impl Strategy<Value = Format> {
    prop_oneof![Just(Format::Ascii), Just(Format::BinaryLittleEndian), Just(Format::BinaryBigEndian)]
}

/// Points whose coordinates are finite `f32` values: what a PLY of `float`s holds exactly.
fn points() -> impl Strategy<Value = Vec<Point3<f64>>> {
    let coordinate = any::<f32>().prop_filter("finite", |v| v.is_finite()).prop_map(f64::from);
    proptest::collection::vec((coordinate.clone(), coordinate.clone(), coordinate), 0..20)
        .prop_map(|ps| ps.into_iter().map(|(x, y, z)| Point3::new(x, y, z)).collect())
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn written_points_read_back_equal_in_every_format(points in points(), format in format()) {
        prop_assert_eq!(ply::parse(&ply::encode(&points, format), "mem.ply").unwrap(), points);
    }

    #[test]
    fn any_or_mutated_bytes_are_a_cloud_or_an_error(
        points in points(),
        format in format(),
        edits in edits(),
        bytes in proptest::collection::vec(any::<u8>(), 0..200),
    ) {
        let _ = ply::parse(&bytes, "random.ply");
        let mut header = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n".to_vec();
        header.extend(&bytes);
        let _ = ply::parse(&header, "random-body.ply");
        if let Err(e) = ply::parse(&mutate_bytes(&ply::encode(&points, format), &edits), "mutated.ply") {
            prop_assert!(e.to_string().starts_with("mutated.ply: "), "{}", e);
        }
    }

    /// Header lines of any counts and types (huge counts included) end in an answer at once.
    #[test]
    fn any_header_is_a_cloud_or_an_error(
        count in prop_oneof![Just(u64::MAX), Just(1u64 << 40), 0..5u64],
        ty in prop_oneof![Just("float"), Just("double"), Just("uchar"), Just("int"), Just("quad")],
        list in prop_oneof![Just(""), Just("property list uint uchar extra\n"), Just("property list float int bad\n")],
        format in format(),
        body in proptest::collection::vec(any::<u8>(), 0..64),
    ) {
        let keyword = match format {
            Format::Ascii => "ascii",
            Format::BinaryLittleEndian => "binary_little_endian",
            Format::BinaryBigEndian => "binary_big_endian",
        };
        let mut bytes = format!(
            "ply\nformat {keyword} 1.0\nelement vertex {count}\nproperty {ty} x\nproperty {ty} y\n{list}property {ty} z\nend_header\n"
        )
        .into_bytes();
        bytes.extend(body);
        let _ = ply::parse(&bytes, "header.ply");
    }
}

// ---- theme and settings TOML, and the journal ----

/// A fresh file path under the system's temp folder, unique to this process and call.
/// The first case of the shipped benchmark set.
fn bundled() -> dataset::Case {
    dataset::format::parse("bundled", include_str!("../assets/benchmark-seed1.json"), Home::paper())
        .unwrap()
        .swap_remove(0)
}

fn temp_file(name: &str) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("apricot-prop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(format!("{}-{name}", NEXT.fetch_add(1, Ordering::SeqCst)))
}

fn answer() -> impl Strategy<Value = Option<Answer>> {
    prop_oneof![Just(Some(Answer::Yes)), Just(Some(Answer::No)), Just(None)]
}

/// A placement the robot finished: any catalog object, any half-shelf, any left edge in the fridge.
fn placed() -> impl Strategy<Value = journal::Placed> {
    let names: Vec<String> = Home::paper().ids().map(|id| Home::paper().name(id).to_string()).collect();
    (proptest::sample::select(names), proptest::sample::select(PLACES.to_vec()), 0.0..=1.0f64)
        .prop_map(|(object, l, x)| journal::Placed { object, location: Home::paper().place_name(l).to_string(), x })
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn any_or_mutated_theme_text_is_a_theme_or_an_error(edits in edits(), s in "\\PC{0,80}") {
        let _ = Theme::parse("random", &s);
        let _ = Theme::parse("mutated", &mutate_text(THEME_TOML, &edits));
    }

    #[test]
    fn any_or_mutated_settings_file_is_settings_or_an_error(edits in edits(), s in "\\PC{0,80}") {
        for text in [s.into_bytes(), mutate_bytes(CONSOLE_TOML.as_bytes(), &edits)] {
            let path = temp_file("config.toml");
            std::fs::write(&path, text).unwrap();
            let _ = Config::load(Some(&path));
            std::fs::remove_file(&path).ok();
        }
    }

    /// What the console writes to its journal reads back equal: scenario, settings and every
    /// question with its answer (for a case of the bundled set, named by its id).
    #[test]
    fn a_written_journal_reads_back_equal(
        scenario in any::<usize>(),
        engine in proptest::collection::vec(("[a-z_]{1,12}", "\\PC{0,12}"), 0..4),
        transcript in proptest::collection::vec(("\\PC{0,40}", answer()), 0..6),
        placed in proptest::collection::vec(placed(), 0..4),
    ) {
        let path = temp_file("journal.json");
        let exchanges: Vec<Exchange> =
            transcript.iter().map(|(question, answer)| Exchange { question: question.clone(), answer: *answer }).collect();
        let series = apricot::tui::series::Series::single(bundled());
        journal::Target::new(path.clone(), (&series, Home::paper()), scenario, engine.clone())
            .write(&exchanges, placed.clone(), None)
            .unwrap();
        let (read, answers) = journal::read(&path).unwrap();
        std::fs::remove_file(&path).ok();
        // The placements read back as the ones they were.
        let back = read.placements(&path, Home::paper()).unwrap();
        prop_assert_eq!(&journal::placed(Home::paper(), &back), &placed);
        prop_assert_eq!(&read.placed, &placed);
        prop_assert_eq!((read.case, read.scenario, read.engine), (String::new(), scenario, engine));
        prop_assert_eq!(read.bundled_id, Some(bundled().id));
        prop_assert_eq!(read.case_hash, Some(journal::fingerprint(&bundled(), Home::paper())));
        prop_assert_eq!(answers, transcript);
    }

    #[test]
    fn any_or_mutated_journal_is_a_journal_or_an_error(
        edits in edits(),
        transcript in proptest::collection::vec(("\\PC{0,20}", answer()), 0..4),
    ) {
        let path = temp_file("journal.json");
        let exchanges: Vec<Exchange> =
            transcript.into_iter().map(|(question, answer)| Exchange { question, answer }).collect();
        let series = apricot::tui::series::Series::single(bundled());
        journal::Target::new(path.clone(), (&series, Home::paper()), 0, vec![("epsilon".into(), "0.04".into())])
            .write(&exchanges, vec![journal::Placed { object: "pepsi".into(), location: "left side of top shelf".into(), x: 0.25 }], None)
            .unwrap();
        let written = std::fs::read(&path).unwrap();
        std::fs::write(&path, mutate_bytes(&written, &edits)).unwrap();
        let _ = journal::read(&path);
        std::fs::remove_file(&path).ok();
    }
}
