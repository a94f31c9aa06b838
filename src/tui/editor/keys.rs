//! The case editor's keys, declared once with the console's key machinery (`tui::keys`): this
//! table handles the key presses and makes the status line and the help, so they never drift.
//! Where the operator is decides what a key means: the list of a fridge's objects (letters are
//! commands), the catalog (letters filter it), the map (arrows choose a place), or a box.

use crossterm::event::{KeyCode, KeyEvent};

use super::command::Command;
use super::doc::Row;
use super::state::{Editor, Focus, Modal};
use crate::tui::keys::{Binding, CTRL_C, typed_or_bound};

fn listing(e: &Editor) -> bool {
    e.modal.is_none() && e.focus == Focus::List
}
fn in_catalog(e: &Editor) -> bool {
    e.modal.is_none() && e.focus == Focus::Home
}
fn placing(e: &Editor) -> bool {
    e.modal.is_none() && matches!(e.focus, Focus::Place(_))
}
fn list_or_catalog(e: &Editor) -> bool {
    listing(e) || in_catalog(e)
}
fn a_row(e: &Editor) -> bool {
    listing(e) && e.row().is_some()
}
/// In the list, `p` marks what was there as put away, unmarks a demonstration's object put
/// away, and makes an object of the fridge to solve one to put away.
fn can_mark(e: &Editor) -> bool {
    match e.row() {
        Some(Row::There(_)) => listing(e),
        Some(Row::Away(_)) => listing(e) && e.part.is_demonstration(),
        None => false,
    }
}
fn can_move_earlier(e: &Editor) -> bool {
    listing(e) && matches!(e.row(), Some(Row::Away(k)) if k > 0)
}
fn can_move_later(e: &Editor) -> bool {
    listing(e) && matches!(e.row(), Some(Row::Away(k)) if k + 1 < e.sheet().put_away())
}
fn can_undo(e: &Editor) -> bool {
    listing(e) && e.can_undo()
}
fn typing(e: &Editor) -> bool {
    in_catalog(e) || matches!(e.modal, Some(Modal::Id { .. }))
}
fn can_pick(e: &Editor) -> bool {
    in_catalog(e) && e.picked().is_some()
}
fn open_box(e: &Editor) -> bool {
    matches!(e.modal, Some(Modal::Help | Modal::Id { .. }))
}
/// `?` is help everywhere but in the id's box: no object's name holds it, so the filter never
/// needs it.
fn help_key(e: &Editor) -> bool {
    matches!(e.modal, None | Some(Modal::Help))
}
fn asking_to_quit(e: &Editor) -> bool {
    e.modal == Some(Modal::Quit)
}
fn naming(e: &Editor) -> bool {
    matches!(e.modal, Some(Modal::Id { .. }))
}
fn saved(e: &Editor) -> bool {
    e.modal == Some(Modal::Saved)
}
fn restoring(e: &Editor) -> bool {
    e.modal == Some(Modal::Restore)
}
fn can_restore(e: &Editor) -> bool {
    restoring(e) && e.found.as_ref().is_some_and(|f| f.kept.is_ok())
}
fn can_quit(e: &Editor) -> bool {
    listing(e) || saved(e)
}
fn always(_: &Editor) -> bool {
    true
}

const fn key(
    key: KeyCode,
    label: &'static str,
    command: Command,
    hint: &'static str,
    does: &'static str,
    active: fn(&Editor) -> bool,
) -> Binding<Editor, Command> {
    Binding { key, label, command, hint, does, active }
}

use Command as C;
use KeyCode as K;

/// Every key the editor knows, in the order help lists them.
pub const KEYS: &[Binding<Editor, Command>] = &[
    key(K::Char('a'), "a", C::Add, "add", "add an object from the catalog", listing),
    key(K::Up, "↑", C::Up, "", "the previous object", listing),
    key(K::Down, "↓", C::Down, "", "the next object", listing),
    key(K::Char('p'), "p", C::PutAway, "put away", "mark or unmark the object as put away", can_mark),
    key(K::Char('<'), "<", C::Earlier, "order", "put away earlier", can_move_earlier),
    key(K::Char('>'), ">", C::Later, "order", "put away later", can_move_later),
    key(K::Char('x'), "x", C::TakeOut, "take out", "take the object out of the fridge", a_row),
    key(K::Tab, "Tab", C::NextFridge, "fridge", "the next fridge (Demo 1, Demo 2, to solve)", list_or_catalog),
    key(K::BackTab, "Shift-Tab", C::PreviousFridge, "", "the previous fridge", list_or_catalog),
    key(K::Char('u'), "u", C::Undo, "undo", "undo the last change", can_undo),
    key(K::Char('i'), "i", C::Id, "", "set the case id", listing),
    key(K::Char('w'), "w", C::Save, "save", "save the case, checked by loading it back", listing),
    key(K::Null, "letters", C::Type, "", "filter the catalog by name, category or subcategory", in_catalog),
    key(K::Backspace, "Backspace", C::Erase, "erase", "erase the last letter", typing),
    key(K::Up, "↑", C::Up, "choose", "the previous match", in_catalog),
    key(K::Down, "↓", C::Down, "choose", "the next match", in_catalog),
    key(K::Enter, "Enter", C::Pick, "to the map", "put the chosen object on the map", can_pick),
    key(K::Esc, "Esc", C::Back, "back", "back to the list", in_catalog),
    key(K::Up, "↑", C::Up, "half-shelf", "the place above", placing),
    key(K::Down, "↓", C::Down, "half-shelf", "the place below", placing),
    key(K::Left, "←", C::Left, "half-shelf", "the place to the left", placing),
    key(K::Right, "→", C::Right, "half-shelf", "the place to the right", placing),
    key(K::Enter, "Enter", C::Put, "already there", "put it here: it was already there", placing),
    key(K::Char('p'), "p", C::PutAway, "put away", "put it here as put away (to solve: to put away)", placing),
    key(K::Esc, "Esc", C::Back, "back", "back to the catalog", placing),
    key(K::Enter, "Enter", C::SetId, "set", "set the case id typed", naming),
    key(K::Char('y'), "y", C::QuitAnyway, "quit without saving", "quit, losing the changes", asking_to_quit),
    key(K::Char('n'), "n", C::KeepEditing, "keep editing", "do not quit", asking_to_quit),
    key(K::Esc, "Esc", C::KeepEditing, "keep editing", "do not quit", asking_to_quit),
    key(K::Enter, "Enter", C::Learn, "learn from it", "start learning from the saved case", saved),
    key(K::Esc, "Esc", C::KeepEditing, "keep editing", "go on editing", saved),
    key(K::Char('?'), "?", C::Help, "help", "show or hide these keys", help_key),
    key(K::Esc, "Esc", C::Back, "close", "close this", open_box),
    key(K::Char('q'), "q", C::Quit, "quit", "quit (asks first when there are unsaved changes)", can_quit),
    key(K::Char('r'), "r", C::Restore, "restore it", "restore the unsaved case kept in the autosave", can_restore),
    key(K::Char('d'), "d", C::Discard, "discard it", "discard the autosave and start empty", restoring),
    key(K::Char('q'), "q", C::Quit, "quit, keeping it", "quit, keeping the autosave for next time", restoring),
    key(CTRL_C, "Ctrl-C", C::Interrupt, "quit", "quit (with unsaved changes, a box asks first)", always),
];

/// The command a key press means now, if any: a binding of `KEYS`, else a character typed into
/// the filter or the case id. Letters typed there are never commands (`?` in the filter aside).
/// While the terminal is too small to show the editor, only `WHEN_TOO_SMALL` act, and nothing
/// is typed.
pub fn command_for(e: &Editor, key: KeyEvent) -> Option<(Command, Option<char>)> {
    typed_or_bound(KEYS, e, key, (e.cramped, typing(e)), Command::Type)
}
