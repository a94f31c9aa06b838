//! The case editor (`apricot tui --new FILE`, or `n` in the case picker): the operator builds a
//! case without writing JSON (two demonstrations and the fridge to solve) by picking objects
//! from the catalog and putting them in the fridge's places, saves it to FILE, and learns from
//! it in the console. `state` holds the state and its update, `keys` the keys, `view` the drawing,
//! `filter` the catalog's filter and `autosave` the half-built case kept beside the file; this
//! file opens the file, runs the loop and saves.

pub mod autosave;
pub mod command;
pub mod doc;
pub mod filter;
pub mod keys;
pub mod state;
pub mod view;

#[cfg(test)]
mod autosave_tests;
#[cfg(test)]
mod tests;

use std::path::Path;

use super::theme::Theme;
use crate::dataset::{Case, format};
use crate::fridge::Home;
use state::{Action, Editor, Effect, update};

/// The editor for a new case in `file`: a file that does not exist yet, or a dataset to add the
/// case to (its id then the next free number). Anything else (a folder, a file the loader
/// refuses) is refused now, naming the file, before any editing can be lost. An autosave beside
/// the file, left by an editor that did not save, is offered back.
pub fn open(home: &'static Home, file: &Path) -> Result<Editor, String> {
    let name = file.display().to_string();
    if file.is_dir() {
        return Err(format!("{name}: it is a folder; --new takes a file to write the case to"));
    }
    let id = if file.exists() {
        let cases = format::load(file, home)
            .map_err(|e| format!("{e} (--new adds a case to a dataset, or makes a new file)"))?;
        let last = cases.iter().filter_map(|c| c.id.parse::<u64>().ok()).max();
        last.map_or(1, |n| n + 1).to_string()
    } else {
        "1".to_string()
    };
    let mut editor = Editor::new(home, &name, &id);
    if let Some(found) = autosave::find(file, home) {
        editor.offer(found);
    }
    Ok(editor)
}

/// Runs `editor` (from `open`) full screen on `file`. Returns the saved case as FILE:ID when the
/// operator chooses to learn from it, `None` when they quit, `Interrupted` for Ctrl-C.
pub async fn run(mut editor: Editor, file: &Path, theme: &Theme) -> anyhow::Result<Option<String>> {
    super::screen::run(
        &mut editor,
        |f, e| view::draw(f, e, theme),
        |e, width, height| step(e, Action::Drawn { width, height }, file),
        |e, key| {
            let (command, typed) = keys::command_for(e, key)?;
            step(e, Action::Command(command, typed), file);
            e.quit.then_some(())
        },
    )
    .await?;
    if editor.interrupted {
        if editor.unsaved() {
            eprintln!(
                "the unsaved case is kept in {}: `apricot tui --new {}` offers it again",
                autosave::path(file).display(),
                file.display()
            );
        }
        return Err(super::Interrupted.into());
    }
    Ok(editor.saved_as.filter(|_| editor.learn))
}

/// Takes `action` in and carries out the work it leads to (saving, the autosave) at once.
pub fn step(e: &mut Editor, action: Action, file: &Path) {
    let mut work = update(e, action);
    while !work.is_empty() {
        for effect in std::mem::take(&mut work) {
            let done = match effect {
                Effect::Save { case, replacing } => Action::Saved(save(file, e.home, &case, replacing.as_deref())),
                Effect::Autosave { doc, replaces } => {
                    Action::Autosaved(autosave::write(file, e.home, &doc, replaces.as_deref()))
                }
                Effect::ForgetAutosave => Action::Autosaved(autosave::remove(file)),
            };
            work.extend(update(e, done));
        }
    }
}

/// Writes `case` to `file`, beside the cases already there and in place of the one this editor
/// saved before (`replacing`), atomically and only once the whole text reads back with the
/// project's loader; then reads the file back and checks that every case is the same. Returns
/// the case as FILE:ID.
pub fn save(file: &Path, home: &Home, case: &Case, replacing: Option<&str>) -> Result<String, String> {
    let name = file.display().to_string();
    let mut cases = if file.exists() { format::load(file, home).map_err(|e| e.to_string())? } else { Vec::new() };
    cases.retain(|c| Some(c.id.as_str()) != replacing);
    if cases.iter().any(|c| c.id == case.id) {
        return Err(format!("{name} already has a case {}; i sets another id", case.id));
    }
    cases.push(case.clone());
    let mut json = format::to_json(&cases, home);
    // The file names its world, so that later commands need no --fridge or --catalog.
    format::name_world(&mut json, home, file.parent().unwrap_or(Path::new(".")));
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n";
    // Nothing that would not read back replaces the file.
    reads_back(&name, &text, &cases, home)?;
    super::journal::replace("case file", file, &text)?;
    let written = std::fs::read_to_string(file).map_err(|e| format!("{name}: cannot read it back: {e}"))?;
    reads_back(&name, &written, &cases, home)?;
    Ok(format!("{name}:{}", case.id))
}

/// Whether `text` reads, with the project's loader and `home`, as exactly `cases`.
fn reads_back(name: &str, text: &str, cases: &[Case], home: &Home) -> Result<(), String> {
    let read = format::parse(name, text, home).map_err(|e| format!("the case would not load: {e}"))?;
    let same = read.len() == cases.len() && cases.iter().all(|c| read.contains(c));
    if same { Ok(()) } else { Err(format!("{name}: the cases do not read back as they were written")) }
}
