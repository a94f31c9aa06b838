//! The case editor's state (placing flush, refusing with the reason, marking put away and the
//! order, undo, the quit box, saving and loading back equal, bad files) and its screens at 80×24
//! and 120×40 (ratatui's TestBackend and insta; the `.snap` files are committed).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

use super::command::Command;
use super::doc::{Part, Row};
use super::keys::command_for;
use super::state::{Action, Editor, Focus, Modal, Said, update};
use super::{open, save, step};
use crate::dataset::format;
use crate::fridge::testing::*;
use crate::fridge::{Home, Location};
use crate::tui::theme::Theme;

pub(super) fn editor() -> Editor {
    Editor::new(Home::paper(), "my-fridge.json", "1")
}

/// Presses `key` as the loop does: through the key table.
pub(super) fn key(e: &mut Editor, code: KeyCode) {
    let event = KeyEvent::from(code);
    if let Some((c, typed)) = command_for(e, event) {
        update(e, Action::Command(c, typed));
    }
}

pub(super) fn typed(e: &mut Editor, text: &str) {
    text.chars().for_each(|ch| key(e, KeyCode::Char(ch)));
}

/// Adds the best match of `query` on half-shelf `at`: already there, or put away.
pub(super) fn add(e: &mut Editor, query: &str, at: Location, away: bool) {
    key(e, KeyCode::Char('a'));
    typed(e, query);
    key(e, KeyCode::Enter);
    e.target = at;
    key(e, if away { KeyCode::Char('p') } else { KeyCode::Enter });
}

pub(super) fn said(e: &Editor) -> String {
    match &e.said {
        Some(Said::Done(t) | Said::Refused(t) | Said::Failed(t)) => t.clone(),
        None => String::new(),
    }
}

/// A small case: two demonstrations of three objects each (two put away) and a fridge to solve
/// holding one object, with two to put away.
pub(super) fn small_case() -> Editor {
    let mut e = editor();
    add(&mut e, "apple", TOP_LEFT, false);
    add(&mut e, "whole milk", MIDDLE_RIGHT, true);
    add(&mut e, "ketchup", BOTTOM_LEFT, true);
    key(&mut e, KeyCode::Tab);
    add(&mut e, "pear", TOP_LEFT, false);
    add(&mut e, "yogurt", MIDDLE_RIGHT, true);
    add(&mut e, "mustard", BOTTOM_LEFT, true);
    key(&mut e, KeyCode::Tab);
    add(&mut e, "orange", TOP_LEFT, false);
    add(&mut e, "cheese block", TOP_LEFT, true);
    add(&mut e, "hot sauce", TOP_LEFT, true);
    e
}

/// `case.json` in a fresh folder of its own (not there yet).
pub(super) fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("apricot-editor-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("case.json")
}

#[test]
fn objects_are_packed_flush_and_what_does_not_fit_is_refused_saying_why() {
    let mut e = editor();
    for _ in 0..2 {
        add(&mut e, "watermelon", TOP_LEFT, false);
    }
    let xs: Vec<f64> = e.sheet().world.placed.iter().map(|p| p.rect.x).collect();
    assert_eq!(xs, [0.0, 0.2], "left to right, flush");
    // A third 0.2-wide watermelon does not fit in the 0.1 left: refused, the room named, the
    // case unchanged and the map still open to choose another half-shelf.
    let before = e.doc.clone();
    add(&mut e, "watermelon", TOP_LEFT, false);
    assert_eq!(e.doc, before);
    assert!(matches!(e.said, Some(Said::Refused(_))), "{:?}", e.said);
    assert_eq!(
        said(&e),
        "watermelon cannot go on the left side of the top shelf: no free stretch wide enough: it needs 0.2; the \
         widest free stretch on the left side of the top shelf is 0.1 (0.1 free in all)"
    );
    assert!(matches!(e.focus, Focus::Place(_)));
    key(&mut e, KeyCode::Right);
    key(&mut e, KeyCode::Enter);
    assert_eq!(e.sheet().world.placed[2].location, TOP_RIGHT);
    assert_eq!(e.sheet().world.placed[2].rect.x, 0.5);
}

#[test]
fn an_object_too_tall_for_the_shelf_is_refused_saying_so() {
    let text = "name\tcategory\tsubcategory\twidth\theight\ntall bottle\tjuice and soft drinks\tjuice\t0.1\t0.36\n";
    let paper = Home::paper();
    let catalog = paper.catalog.with_file("tall.tsv", text).unwrap();
    let home: &'static Home = Box::leak(Box::new(Home::new((*paper.layout).clone(), catalog).unwrap()));
    let mut e = Editor::new(home, "tall.json", "1");
    add(&mut e, "tall", TOP_LEFT, false);
    assert_eq!(
        said(&e),
        "tall bottle cannot go on the left side of the top shelf: too tall for the left side of the top shelf: it is 0.36 high \
         and there is room for 0.34"
    );
    assert!(e.sheet().world.placed.is_empty());
}

#[test]
fn the_map_is_a_three_by_two_grid_of_half_shelves() {
    let mut e = editor();
    key(&mut e, KeyCode::Char('a'));
    key(&mut e, KeyCode::Enter);
    assert_eq!(e.target, TOP_LEFT);
    let moves = [
        (KeyCode::Up, TOP_LEFT),
        (KeyCode::Down, MIDDLE_LEFT),
        (KeyCode::Right, MIDDLE_RIGHT),
        (KeyCode::Right, MIDDLE_RIGHT),
        (KeyCode::Down, BOTTOM_RIGHT),
        (KeyCode::Down, BOTTOM_RIGHT),
        (KeyCode::Left, BOTTOM_LEFT),
    ];
    for (code, at) in moves {
        key(&mut e, code);
        assert_eq!(e.target, at, "{code:?}");
    }
    // Esc goes back one step at a time: the catalog, then the list.
    key(&mut e, KeyCode::Esc);
    assert_eq!(e.focus, Focus::Home);
    key(&mut e, KeyCode::Esc);
    assert_eq!(e.focus, Focus::List);
}

#[test]
fn letters_filter_the_catalog_and_are_never_commands_there() {
    let mut e = editor();
    key(&mut e, KeyCode::Char('a'));
    typed(&mut e, "quw");
    assert_eq!((e.filter.as_str(), e.modal.clone(), e.quit), ("quw", None, false));
    assert!(e.matches().is_empty());
    key(&mut e, KeyCode::Backspace);
    key(&mut e, KeyCode::Backspace);
    key(&mut e, KeyCode::Backspace);
    typed(&mut e, "Ketch");
    assert_eq!(e.picked().map(|o| e.home.name(o)), Some("ketchup"));
    key(&mut e, KeyCode::Char('?'));
    assert_eq!(e.modal, Some(Modal::Help), "? is help even in the catalog");
}

#[test]
fn put_away_objects_keep_the_order_marked_and_a_demonstration_starts_without_them() {
    let mut e = editor();
    add(&mut e, "apple", TOP_LEFT, false);
    add(&mut e, "whole milk", MIDDLE_RIGHT, true);
    add(&mut e, "ketchup", BOTTOM_LEFT, false);
    // Ketchup was put away too, after the milk: marked in the list.
    assert_eq!(e.row(), Some(Row::There(2)));
    key(&mut e, KeyCode::Char('p'));
    assert_eq!(e.row(), Some(Row::Away(1)), "the choice follows the object");
    let names = |e: &Editor| e.sheet().order().iter().map(|&o| e.home.name(o)).collect::<Vec<_>>();
    assert_eq!(names(&e), ["whole milk", "ketchup"]);
    // Reordered: ketchup first.
    key(&mut e, KeyCode::Char('<'));
    assert_eq!(names(&e), ["ketchup", "whole milk"]);
    assert_eq!(e.row(), Some(Row::Away(0)));
    key(&mut e, KeyCode::Char('<'));
    assert_eq!(names(&e), ["ketchup", "whole milk"], "nothing comes before the first");
    // The case: the fridge before is the fridge after without what was put away.
    let demo = &small_case().doc.case().unwrap().demonstrations[0];
    let home = Home::paper();
    let before: Vec<&str> = demo.initial.items().map(|(_, it)| home.name(it.object)).collect();
    let after: Vec<&str> = demo.final_state.items().map(|(_, it)| home.name(it.object)).collect();
    assert_eq!(before, ["apple"]);
    assert_eq!(after, ["apple", "whole milk", "ketchup"]);
    // Unmarked, it was there before.
    key(&mut e, KeyCode::Char('p'));
    assert_eq!(names(&e), ["whole milk"]);
    assert_eq!(e.row(), Some(Row::There(2)));
}

#[test]
fn the_fridge_to_solve_has_objects_in_it_and_objects_to_put_away_that_are_not_placed() {
    let mut e = editor();
    key(&mut e, KeyCode::BackTab);
    assert_eq!(e.part, Part::Solve);
    add(&mut e, "apple", TOP_LEFT, false);
    add(&mut e, "pear", TOP_LEFT, true);
    add(&mut e, "banana", TOP_LEFT, false);
    assert_eq!(e.sheet().world.placed.len(), 2, "the pear is to put away, not placed");
    // An object in the fridge made one to put away leaves the fridge.
    assert_eq!(e.row(), Some(Row::There(1)));
    key(&mut e, KeyCode::Char('p'));
    let scenario = e.doc.case().unwrap_err();
    assert!(scenario.starts_with("Demo 1: nothing is marked put away"), "{scenario}");
    let sheet = e.sheet();
    assert_eq!(sheet.world.placed.len(), 1);
    let waiting: Vec<&str> = sheet.waiting.iter().map(|&o| e.home.name(o)).collect();
    assert_eq!(waiting, ["pear", "banana"]);
    key(&mut e, KeyCode::Char('>'));
    assert_eq!(e.row(), Some(Row::Away(1)), "nothing comes after the last");
    key(&mut e, KeyCode::Char('<'));
    let waiting: Vec<&str> = e.sheet().waiting.iter().map(|&o| e.home.name(o)).collect();
    assert_eq!(waiting, ["banana", "pear"]);
}

#[test]
fn undo_takes_back_every_edit_one_at_a_time() {
    let mut e = editor();
    let mut docs = vec![e.doc.clone()];
    add(&mut e, "apple", TOP_LEFT, false);
    docs.push(e.doc.clone());
    add(&mut e, "banana", TOP_LEFT, true);
    docs.push(e.doc.clone());
    key(&mut e, KeyCode::Up);
    key(&mut e, KeyCode::Char('p'));
    docs.push(e.doc.clone());
    key(&mut e, KeyCode::Char('<'));
    docs.push(e.doc.clone());
    key(&mut e, KeyCode::Char('x'));
    docs.push(e.doc.clone());
    key(&mut e, KeyCode::Char('i'));
    key(&mut e, KeyCode::Backspace);
    typed(&mut e, "home");
    key(&mut e, KeyCode::Enter);
    assert_eq!(e.doc.id, "home");
    docs.push(e.doc.clone());
    assert!(e.unsaved());
    docs.pop();
    while let Some(doc) = docs.pop() {
        key(&mut e, KeyCode::Char('u'));
        assert_eq!(e.doc, doc);
        assert!(said(&e).starts_with("undone: "), "{}", said(&e));
    }
    assert!(!e.unsaved() && !e.can_undo(), "back to the empty case: nothing to lose");
}

#[test]
fn a_bad_case_id_is_refused_in_its_box() {
    let mut e = editor();
    key(&mut e, KeyCode::Char('i'));
    typed(&mut e, ":2");
    key(&mut e, KeyCode::Enter);
    assert!(matches!(&e.modal, Some(Modal::Id { problem: Some(p), .. }) if p.contains("':'")), "{:?}", e.modal);
    key(&mut e, KeyCode::Esc);
    assert_eq!((e.modal.clone(), e.doc.id.as_str()), (None, "1"));
}

#[test]
fn quitting_with_unsaved_changes_asks_first_and_ctrl_c_interrupts() {
    let mut e = editor();
    key(&mut e, KeyCode::Char('q'));
    assert!(e.quit, "an empty case has nothing to lose");
    let mut e = editor();
    add(&mut e, "apple", TOP_LEFT, false);
    key(&mut e, KeyCode::Char('q'));
    assert_eq!((e.modal.clone(), e.quit), (Some(Modal::Quit), false));
    // The box takes only its own keys.
    key(&mut e, KeyCode::Char('a'));
    key(&mut e, KeyCode::Char('u'));
    assert_eq!((e.focus, e.sheet().world.placed.len()), (Focus::List, 1));
    key(&mut e, KeyCode::Char('n'));
    assert_eq!(e.modal, None);
    key(&mut e, KeyCode::Char('q'));
    key(&mut e, KeyCode::Esc);
    assert_eq!(e.modal, None);
    key(&mut e, KeyCode::Char('q'));
    key(&mut e, KeyCode::Char('y'));
    assert!(e.quit && !e.interrupted);
    let mut e = editor();
    key(&mut e, KeyCode::Char('a'));
    let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
    let (c, typed) = command_for(&e, ctrl_c).unwrap();
    update(&mut e, Action::Command(c, typed));
    assert!(e.quit && e.interrupted, "Ctrl-C ends the editor as an interrupt, even in the catalog");
}

/// Below 80×24 the editor is one status line and takes only `q` and Ctrl-C: at 40×10 `a`
/// used to open the catalog unseen, letters to filter it and Enter or `p` to place objects.
#[test]
fn a_terminal_too_small_drops_every_key_but_q_and_ctrl_c() {
    let theme = Theme::builtin("default").unwrap();
    let mut e = small_case();
    let before = e.clone();
    update(&mut e, Action::Drawn { width: 40, height: 10 });
    assert!(e.cramped);
    for code in [KeyCode::Char('a'), KeyCode::Char('p'), KeyCode::Char('x'), KeyCode::Char('u'), KeyCode::Char('w')]
        .into_iter()
        .chain([KeyCode::Enter, KeyCode::Tab, KeyCode::Up, KeyCode::Down, KeyCode::Esc, KeyCode::Char('?')])
    {
        assert_eq!(command_for(&e, KeyEvent::from(code)), None, "{code:?}");
    }
    // In the catalog (opened while the window was large) letters neither filter nor act.
    let mut cataloged = before.clone();
    key(&mut cataloged, KeyCode::Char('a'));
    update(&mut cataloged, Action::Drawn { width: 40, height: 10 });
    typed(&mut cataloged, "apple");
    key(&mut cataloged, KeyCode::Enter);
    assert_eq!((cataloged.filter.as_str(), cataloged.focus), ("", Focus::Home));
    // The screen: the case, that no robot is at work, and the keys that act.
    let mut terminal = Terminal::new(TestBackend::new(40, 10)).unwrap();
    terminal.draw(|f| super::view::draw(f, &e, &theme)).unwrap();
    insta::assert_snapshot!("editor_too_small_40x10", terminal.backend());
    let screen = format!("{}", terminal.backend());
    assert!(screen.contains("no robot at work") && screen.contains("q = quit"), "{screen}");
    // q asks, as it would on a larger screen (the box waits, and says so); Ctrl-C interrupts.
    key(&mut e, KeyCode::Char('q'));
    assert_eq!((e.modal.clone(), e.quit), (Some(Modal::Quit), false));
    key(&mut e, KeyCode::Char('y'));
    assert!(!e.quit, "the box's y is dropped while it cannot be seen");
    terminal.draw(|f| super::view::draw(f, &e, &theme)).unwrap();
    assert!(format!("{}", terminal.backend()).contains("a box waits"));
    let (c, typed) = command_for(&e, KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)).unwrap();
    update(&mut e, Action::Command(c, typed));
    assert!(e.quit && e.interrupted);
    // Large again: every key acts as before.
    let mut e = before.clone();
    update(&mut e, Action::Drawn { width: 40, height: 10 });
    update(&mut e, Action::Drawn { width: 80, height: 24 });
    key(&mut e, KeyCode::Char('a'));
    assert_eq!(e.focus, Focus::Home);
}

#[test]
fn a_saved_case_loads_back_equal_and_another_save_replaces_it() {
    let file = temp("save");
    let mut e = small_case();
    let case = e.doc.case().unwrap();
    step(&mut e, Action::Command(Command::Save, None), &file);
    assert_eq!(e.modal, Some(Modal::Saved), "{:?}", e.said);
    assert!(!e.unsaved());
    assert_eq!(e.saved_as, Some(format!("{}:1", file.display())));
    let loaded = format::load(&file, Home::paper()).unwrap();
    assert_eq!(loaded, [case]);
    assert!(loaded[0].gt_preference.is_none() && loaded[0].kind.is_none());
    // Edited and saved again, under another id: the file still holds the one case.
    key(&mut e, KeyCode::Esc);
    key(&mut e, KeyCode::Char('x'));
    key(&mut e, KeyCode::Char('i'));
    typed(&mut e, "0");
    key(&mut e, KeyCode::Enter);
    step(&mut e, Action::Command(Command::Save, None), &file);
    let loaded = format::load(&file, Home::paper()).unwrap();
    assert_eq!(loaded, [e.doc.case().unwrap()]);
    assert_eq!(loaded[0].id, "10");
    // A second editor on the same file adds a case beside it, with the next id.
    let mut other = open(Home::paper(), &file).unwrap();
    assert_eq!(other.doc.id, "11");
    other.doc.sheets = small_case().doc.sheets;
    assert_eq!(save(&file, Home::paper(), &other.doc.case().unwrap(), None).map(|_| ()), Ok(()));
    let ids: Vec<String> = format::load(&file, Home::paper()).unwrap().into_iter().map(|c| c.id).collect();
    assert_eq!(ids, ["10", "11"]);
    // Its id taken, a case is refused, and the file is left as it was.
    let text = std::fs::read_to_string(&file).unwrap();
    let refused = save(&file, Home::paper(), &other.doc.case().unwrap(), None).unwrap_err();
    assert!(refused.contains("already has a case 11"), "{refused}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), text);
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

/// What the editor writes is the reference format: `tests/data/editor-case.json` is this very
/// file, so `tests/case_schema.rs` also checks it against `assets/case.schema.json`.
#[test]
fn the_saved_file_is_the_reference_format_that_the_schema_test_checks() {
    let file = temp("format");
    let mut e = small_case();
    step(&mut e, Action::Command(Command::Save, None), &file);
    let written = std::fs::read_to_string(&file).unwrap();
    assert_eq!(written, include_str!("../../../tests/data/editor-case.json"), "written to {}", file.display());
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

#[test]
fn an_incomplete_case_is_not_saved_and_says_what_it_lacks() {
    let file = temp("incomplete");
    let mut e = editor();
    add(&mut e, "apple", TOP_LEFT, false);
    step(&mut e, Action::Command(Command::Save, None), &file);
    assert!(said(&e).starts_with("not saved: Demo 1: nothing is marked put away"), "{}", said(&e));
    let mut e = small_case();
    key(&mut e, KeyCode::Up);
    key(&mut e, KeyCode::Char('x'));
    key(&mut e, KeyCode::Char('x'));
    step(&mut e, Action::Command(Command::Save, None), &file);
    assert!(said(&e).starts_with("not saved: the fridge to solve has nothing to put away"), "{}", said(&e));
    assert!(!file.exists() && e.unsaved());
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

#[test]
fn a_file_that_cannot_take_the_case_is_refused_with_its_name_and_a_failed_save_loses_nothing() {
    let file = temp("bad");
    let folder = file.parent().unwrap().to_path_buf();
    let refused = open(Home::paper(), &folder).map(|_| ()).unwrap_err();
    assert!(refused.contains(&folder.display().to_string()) && refused.contains("folder"), "{refused}");
    std::fs::write(&file, "not json").unwrap();
    let refused = open(Home::paper(), &file).map(|_| ()).unwrap_err();
    assert!(refused.contains(&file.display().to_string()) && refused.contains("malformed JSON"), "{refused}");
    // The file broke while the editor was open: the save says why and the case stays.
    let mut e = small_case();
    step(&mut e, Action::Command(Command::Save, None), &file);
    assert!(matches!(e.said, Some(Said::Failed(_))) && e.unsaved() && e.modal.is_none(), "{:?}", e.said);
    assert!(said(&e).contains("malformed JSON"), "{}", said(&e));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not json");
    std::fs::remove_dir_all(&folder).ok();
}

/// Any keys at all, in any order: the editor never panics, its marks always name objects in the
/// fridge, its choice stays in its list, and a case it can build reads back equal.
mod any_keys {
    use proptest::prelude::*;

    use super::*;

    /// Mostly the keys that build a case (so that cases get built), and now and then any other.
    fn a_key() -> impl Strategy<Value = KeyCode> {
        let building = [
            KeyCode::Char('a'),
            KeyCode::Enter,
            KeyCode::Enter,
            KeyCode::Char('p'),
            KeyCode::Up,
            KeyCode::Down,
            KeyCode::Left,
            KeyCode::Right,
            KeyCode::Tab,
        ];
        let other = [
            KeyCode::Esc,
            KeyCode::BackTab,
            KeyCode::Backspace,
            KeyCode::Null,
            KeyCode::Char('u'),
            KeyCode::Char('w'),
            KeyCode::Char('i'),
            KeyCode::Char('x'),
            KeyCode::Char('q'),
            KeyCode::Char('<'),
            KeyCode::Char('>'),
            KeyCode::Char('?'),
            KeyCode::Char('y'),
            KeyCode::Char('n'),
            KeyCode::Char(':'),
            KeyCode::Char('e'),
            KeyCode::Char(' '),
        ];
        prop_oneof![6 => proptest::sample::select(building.to_vec()), 1 => proptest::sample::select(other.to_vec())]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(128))]
        #[test]
        fn keep_the_editor_whole(keys in proptest::collection::vec(a_key(), 0..300)) {
            let mut e = editor();
            for code in keys {
                key(&mut e, code);
                for sheet in &e.doc.sheets {
                    prop_assert!(sheet.marked.iter().all(|&i| i < sheet.world.placed.len()));
                    prop_assert!(sheet.world.violations().is_empty(), "{:?}", sheet.world.violations());
                }
                prop_assert!(e.rows().is_empty() || e.selected < e.rows().len());
            }
            if let Ok(case) = e.doc.case() {
                let text = format::to_json(std::slice::from_ref(&case), e.home).to_string();
                prop_assert_eq!(format::parse("any keys", &text, e.home).unwrap(), vec![case]);
            }
            let theme = Theme::builtin("default").unwrap();
            let mut terminal = Terminal::new(TestBackend::new(80, 24)).unwrap();
            terminal.draw(|f| super::super::view::draw(f, &e, &theme)).unwrap();
        }
    }
}

// The screens.

const SIZES: [(u16, u16); 2] = [(80, 24), (120, 40)];

pub(super) fn snapshot(name: &str, e: &Editor) {
    let theme = Theme::builtin("default").unwrap();
    for (w, h) in SIZES {
        let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
        terminal.draw(|f| super::view::draw(f, e, &theme)).unwrap();
        insta::assert_snapshot!(format!("{name}_{w}x{h}"), terminal.backend());
    }
}

#[test]
fn screen_empty() {
    snapshot("editor_empty", &editor());
}

#[test]
fn screen_with_objects() {
    let mut e = small_case();
    key(&mut e, KeyCode::Tab);
    key(&mut e, KeyCode::Up);
    snapshot("editor_objects", &e);
}

#[test]
fn screen_catalog_filtered() {
    let mut e = small_case();
    key(&mut e, KeyCode::Char('a'));
    typed(&mut e, "chee");
    key(&mut e, KeyCode::Down);
    snapshot("editor_catalog", &e);
}

#[test]
fn screen_refused() {
    let mut e = editor();
    add(&mut e, "watermelon", BOTTOM_RIGHT, false);
    add(&mut e, "pumpkin", BOTTOM_RIGHT, false);
    add(&mut e, "watermelon", BOTTOM_RIGHT, false);
    assert!(matches!(e.said, Some(Said::Refused(_))));
    snapshot("editor_refused", &e);
}

#[test]
fn screen_unsaved_quit() {
    let mut e = small_case();
    key(&mut e, KeyCode::Char('q'));
    snapshot("editor_unsaved_quit", &e);
}

#[test]
fn screen_saved_and_help() {
    let mut e = small_case();
    update(&mut e, Action::Saved(Ok("my-fridge.json:1".into())));
    snapshot("editor_saved", &e);
    let mut e = small_case();
    key(&mut e, KeyCode::Char('?'));
    snapshot("editor_help", &e);
}

#[test]
fn no_size_panics() {
    let theme = Theme::builtin("default").unwrap();
    let mut e = small_case();
    key(&mut e, KeyCode::Char('a'));
    key(&mut e, KeyCode::Enter);
    for w in 0..130 {
        for h in [0, 1, 10, 23, 24, 40] {
            let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
            terminal.draw(|f| super::view::draw(f, &e, &theme)).unwrap();
        }
    }
}

#[test]
fn any_layout_is_edited_by_its_geometry_and_drawn_whole() {
    let home = crate::tui::places::testing::home();
    let at = |name: &str| home.layout.find(name).unwrap();
    let mut e = Editor::new(home, "mine.json", "1");
    key(&mut e, KeyCode::Char('a'));
    typed(&mut e, "apple");
    key(&mut e, KeyCode::Enter);
    assert_eq!(e.target, at("upper left"), "the top left place first");
    let moves = [
        (KeyCode::Right, "upper right"),
        (KeyCode::Right, "door bin"),
        (KeyCode::Right, "door bin"),
        (KeyCode::Up, "door bin"),
        (KeyCode::Down, "crisper"),
        (KeyCode::Left, "crisper"),
        (KeyCode::Up, "upper left"),
        (KeyCode::Right, "upper right"),
        (KeyCode::Right, "door bin"),
    ];
    for (code, name) in moves {
        key(&mut e, code);
        assert_eq!(e.target, at(name), "{code:?}");
    }
    key(&mut e, KeyCode::Enter);
    assert_eq!(said(&e), "apple on the door bin at x = 1: already there");
    let theme = Theme::builtin("default").unwrap();
    for (w, h) in SIZES {
        let mut terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
        terminal.draw(|f| super::view::draw(f, &e, &theme)).unwrap();
        let screen = format!("{}", terminal.backend());
        for floor in ["▔UL · UR · bin▔", "▔crisper▔", "apple → door bin at x = 1"] {
            assert!(screen.contains(floor), "{floor:?} at {w}x{h}:\n{screen}");
        }
    }
}

/// A household fridge in the editor: the cabinet and its door side by side on the map, the
/// arrows crossing from one to the other, an object about to go in a door bin.
#[test]
fn screen_household() {
    let home = Home::bundled("top-freezer").unwrap();
    let at = |name: &str| home.layout.find(name).unwrap();
    let mut e = Editor::new(home, "my-fridge.json", "1");
    add(&mut e, "apple", at("left side of the top shelf"), false);
    add(&mut e, "dozen eggs", at("right side of the middle shelf"), false);
    add(&mut e, "gallon of milk", at("bottom door bin"), true);
    add(&mut e, "strawberries", at("left crisper drawer"), true);
    key(&mut e, KeyCode::Char('a'));
    typed(&mut e, "yogurt cup");
    key(&mut e, KeyCode::Enter);
    assert_eq!(
        Editor::new(home, "x.json", "1").target,
        at("left side of the top shelf"),
        "the cabinet's top left first"
    );
    e.target = at("left side of the top shelf");
    let moves = [
        (KeyCode::Right, "right side of the top shelf"),
        (KeyCode::Right, "top door bin"),
        (KeyCode::Right, "top door bin"),
        (KeyCode::Down, "upper door bin"),
        (KeyCode::Left, "right side of the middle shelf"),
        (KeyCode::Right, "upper door bin"),
    ];
    for (code, name) in moves {
        key(&mut e, code);
        assert_eq!(e.target, at(name), "{code:?}");
    }
    snapshot("editor_household", &e);
}
