//! The editor's autosave (every change kept beside the file, offered back when the editor opens
//! on it, checked field by field, gone once saved or discarded) and its Ctrl-C box.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use super::autosave::{self, Found};
use super::command::Command;
use super::keys::command_for;
use super::state::{Action, Editor, Effect, Modal, update};
use super::tests::{add, editor, key, said, small_case, snapshot, temp};
use super::{open, step};
use crate::fridge::Home;
use crate::fridge::testing::*;

/// Presses `code` as the loop does, carrying out what it leads to on `file`.
fn press(e: &mut Editor, code: KeyCode, file: &std::path::Path) {
    press_event(e, KeyEvent::from(code), file);
}

fn press_event(e: &mut Editor, event: KeyEvent, file: &std::path::Path) {
    if let Some((c, typed)) = command_for(e, event) {
        step(e, Action::Command(c, typed), file);
    }
}

fn ctrl_c() -> KeyEvent {
    KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)
}

/// Adds `name` (typed into the catalog) on half-shelf `at`, already there, through the loop.
fn add_on(e: &mut Editor, name: &str, at: crate::fridge::Location, file: &std::path::Path) {
    press(e, KeyCode::Char('a'), file);
    name.chars().for_each(|c| press(e, KeyCode::Char(c), file));
    press(e, KeyCode::Enter, file);
    e.target = at;
    press(e, KeyCode::Enter, file);
}

#[test]
fn every_change_is_kept_beside_the_file_and_the_next_editor_offers_it_back() {
    let file = temp("autosave");
    let kept = autosave::path(&file);
    assert_eq!(kept.file_name().unwrap(), "case.json.autosave.json");
    let mut e = open(Home::paper(), &file).unwrap();
    assert_eq!(e.modal, None, "no autosave: nothing to offer");
    add_on(&mut e, "apple", TOP_LEFT, &file);
    assert!(kept.exists(), "kept after the first change");
    add_on(&mut e, "whole milk", MIDDLE_RIGHT, &file);
    press(&mut e, KeyCode::Char('p'), &file);
    // The terminal closes: the next editor on the file offers the case back as it was.
    let mut next = open(Home::paper(), &file).unwrap();
    assert_eq!(next.modal, Some(Modal::Restore));
    let Some(Found { kept: Ok(found), .. }) = &next.found else { panic!("{:?}", next.found) };
    assert_eq!(found.doc, e.doc);
    // The box takes only its own keys.
    press(&mut next, KeyCode::Char('a'), &file);
    assert_eq!((next.modal.clone(), next.doc.sheets[0].world.placed.len()), (Some(Modal::Restore), 0));
    press(&mut next, KeyCode::Char('r'), &file);
    assert_eq!((&next.doc, next.modal.clone()), (&e.doc, None));
    assert!(next.unsaved() && said(&next).starts_with("restored case 1 from"), "{}", said(&next));
    // u takes the restore back; the autosave follows the case (gone when nothing is unsaved).
    press(&mut next, KeyCode::Char('u'), &file);
    assert!(!next.unsaved() && !kept.exists());
    press(&mut next, KeyCode::Char('u'), &file);
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

#[test]
fn a_save_removes_the_autosave_and_a_later_one_replaces_the_case_it_was_saved_as() {
    let file = temp("autosave-save");
    let kept = autosave::path(&file);
    let mut e = open(Home::paper(), &file).unwrap();
    e.doc.sheets = small_case().doc.sheets;
    step(&mut e, Action::Command(Command::Save, None), &file);
    assert_eq!(e.modal, Some(Modal::Saved), "{:?}", e.said);
    press(&mut e, KeyCode::Esc, &file);
    add_on(&mut e, "pear", BOTTOM_RIGHT, &file);
    assert!(kept.exists());
    let Some(Found { kept: Ok(found), .. }) = autosave::find(&file, Home::paper()) else { panic!() };
    assert_eq!(found.replaces.as_deref(), Some("1"), "the case it was saved as");
    // Restored in another editor and saved: the case is replaced, not refused as taken.
    let mut next = open(Home::paper(), &file).unwrap();
    press(&mut next, KeyCode::Char('r'), &file);
    step(&mut next, Action::Command(Command::Save, None), &file);
    assert_eq!(next.modal, Some(Modal::Saved), "{:?}", next.said);
    assert!(!kept.exists(), "saved: nothing left to restore");
    let cases = crate::dataset::format::load(&file, Home::paper()).unwrap();
    assert_eq!(cases, [next.doc.case().unwrap()]);
    assert_eq!(open(Home::paper(), &file).unwrap().modal, None);
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

#[test]
fn an_autosave_that_does_not_read_is_named_and_nothing_of_it_is_taken() {
    let file = temp("autosave-bad");
    let kept = autosave::path(&file);
    let apple = r#"{"object": "apple", "location": "left side of top shelf", "x": 0.0}"#;
    let sheets = |first: &str| {
        format!(r#"{{"file": "case.json", "id": "1", "sheets": [{first}, {{"placed": []}}, {{"placed": []}}]}}"#)
    };
    let bad = [
        ("not json", "expected".to_string()),
        (r#"{"file": "case.json", "id": "1", "sheets": []}"#, "sheets: 3 fridges expected, found 0".to_string()),
        (
            r#"{"placed": [{"object": "durian", "location": "left side of top shelf", "x": 0.0}]}"#,
            "sheets[0].placed[0].object".into(),
        ),
        (&format!(r#"{{"placed": [{apple}, {apple}]}}"#), "sheets[0].placed[1]: apple at x = 0 does not fit".into()),
        (
            &format!(r#"{{"placed": [{apple}], "marked": [1]}}"#),
            "sheets[0].marked[0]: 1 is not an object placed".into(),
        ),
        (r#"{"placed": [], "waiting": ["apple"]}"#, "sheets[0].waiting[0]: only the fridge to solve".into()),
    ];
    for (text, names) in bad {
        let text = if text.starts_with("{\"placed\"") { sheets(text) } else { text.to_string() };
        std::fs::write(&kept, &text).unwrap();
        let e = open(Home::paper(), &file).unwrap();
        let Some(Found { kept: Err(why), .. }) = &e.found else { panic!("{text}: {:?}", e.found) };
        assert!(why.contains(&kept.display().to_string()) && why.contains(&names), "{text}: {why}");
        assert_eq!(command_for(&e, KeyEvent::from(KeyCode::Char('r'))), None, "nothing to restore");
    }
    let mut e = open(Home::paper(), &file).unwrap();
    let mut shown = editor();
    let Some(Found { kept: Err(why), .. }) = &e.found else { panic!() };
    let named = "my-fridge.json.autosave.json";
    shown.offer(Found { path: named.into(), kept: Err(why.replace(&kept.display().to_string(), named)) });
    snapshot("editor_autosave_unread", &shown);
    // q quits and keeps it; d discards it (the file goes) and the case starts empty.
    let mut quitting = e.clone();
    press(&mut quitting, KeyCode::Char('q'), &file);
    assert!(quitting.quit && kept.exists());
    press(&mut e, KeyCode::Char('d'), &file);
    assert!(e.modal.is_none() && !kept.exists() && !e.unsaved());
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

#[test]
fn ctrl_c_with_unsaved_changes_opens_the_box_and_a_second_ctrl_c_quits_keeping_the_autosave() {
    let file = temp("autosave-ctrl-c");
    let kept = autosave::path(&file);
    let mut e = open(Home::paper(), &file).unwrap();
    add_on(&mut e, "apple", TOP_LEFT, &file);
    // In the catalog too, one Ctrl-C does not drop the case: the box asks.
    press(&mut e, KeyCode::Char('a'), &file);
    press_event(&mut e, ctrl_c(), &file);
    assert_eq!((e.modal.clone(), e.quit), (Some(Modal::Quit), false));
    // n keeps editing; Ctrl-C again opens the box again.
    press(&mut e, KeyCode::Char('n'), &file);
    assert_eq!((e.modal.clone(), e.quit, e.sheet().world.placed.len()), (None, false, 1));
    press_event(&mut e, ctrl_c(), &file);
    let mut choosing = e.clone();
    // A second Ctrl-C in the box quits as an interrupt, the changes kept for next time.
    press_event(&mut e, ctrl_c(), &file);
    assert!(e.quit && e.interrupted && kept.exists());
    // y quits without saving, and the autosave goes with the changes.
    press(&mut choosing, KeyCode::Char('y'), &file);
    assert!(choosing.quit && !choosing.interrupted && !kept.exists());
    std::fs::remove_dir_all(file.parent().unwrap()).ok();
}

#[test]
fn the_quit_box_says_what_ctrl_c_and_y_do_with_the_autosave_and_the_restore_box_what_it_holds() {
    let mut e = small_case();
    update(&mut e, Action::Command(Command::Interrupt, None));
    assert_eq!(e.modal, Some(Modal::Quit));
    snapshot("editor_ctrl_c_box", &e);
    let mut restoring = editor();
    let doc = small_case().doc;
    restoring
        .offer(Found { path: "my-fridge.json.autosave.json".into(), kept: Ok(autosave::Kept { doc, replaces: None }) });
    snapshot("editor_restore", &restoring);
    assert_eq!(update(&mut restoring, Action::Command(Command::Discard, None)), vec![Effect::ForgetAutosave]);
    // An edit is kept; undoing back to nothing unsaved forgets it.
    let mut e = editor();
    add(&mut e, "apple", TOP_LEFT, false);
    key(&mut e, KeyCode::Char('x'));
    assert_eq!(update(&mut e, Action::Command(Command::Undo, None)).len(), 1);
    assert!(matches!(update(&mut e, Action::Command(Command::Undo, None)).as_slice(), [Effect::ForgetAutosave]));
}
