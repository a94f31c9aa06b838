//! The half-built case kept beside its file, as `FILE.autosave.json`, after every change, so that
//! a closed terminal, a crash or Ctrl-C loses nothing: written atomically (as the journal is),
//! read back when the editor opens on the same file with every field checked (an entry that does
//! not read is named, and nothing is restored), and removed once the case is saved, or when the
//! operator discards it or quits choosing to lose the changes. Beside the file rather than in the
//! state folder: it goes where the case goes, the operator finds it there, and `--new` has
//! already checked that the folder takes a file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::doc::{Doc, Part, Sheet};
use crate::fridge::Home;
use crate::tui::journal::{self, Placed};
use crate::world::World;

/// The autosave of the case the editor writes to `file`.
pub fn path(file: &Path) -> PathBuf {
    let mut name = file.as_os_str().to_owned();
    name.push(".autosave.json");
    PathBuf::from(name)
}

/// What the autosave holds: the case as the editor has it (its id, and the id of the case it
/// replaces in the file if it was saved before), a fridge at a time.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saved {
    /// The file the case is for, as the operator named it (for whoever reads this file).
    file: String,
    id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    replaces: Option<String>,
    /// Demo 1, Demo 2 and the fridge to solve.
    sheets: Vec<SavedSheet>,
}

/// One fridge: what stands in it, in the order placed; which of those a demonstration's person
/// put away (indices, in the order put away); the fridge to solve's objects to put away.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SavedSheet {
    placed: Vec<Placed>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    marked: Vec<usize>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    waiting: Vec<String>,
}

/// A case read back from its autosave, and the case of the file it replaces (if any).
#[derive(Clone, Debug, PartialEq)]
pub struct Kept {
    pub doc: Doc,
    pub replaces: Option<String>,
}

/// An autosave found when the editor opens: where, and what it holds (or why it does not read).
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    pub path: PathBuf,
    pub kept: Result<Kept, String>,
}

/// Writes `doc` (which replaces case `replaces` of the file, if it was saved) to `file`'s
/// autosave.
pub fn write(file: &Path, home: &Home, doc: &Doc, replaces: Option<&str>) -> Result<(), String> {
    let sheets = doc
        .sheets
        .iter()
        .map(|s| SavedSheet {
            placed: journal::placed(home, &s.world.placed),
            marked: s.marked.clone(),
            waiting: s.waiting.iter().map(|&o| home.name(o).to_string()).collect(),
        })
        .collect();
    let saved =
        Saved { file: file.display().to_string(), id: doc.id.clone(), replaces: replaces.map(str::to_string), sheets };
    let text = serde_json::to_string_pretty(&saved).map_err(|e| format!("autosave: {e}"))?;
    journal::replace("autosave", &path(file), &text)
}

/// Removes `file`'s autosave (there is none afterwards, whether or not there was one).
pub fn remove(file: &Path) -> Result<(), String> {
    let path = path(file);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(format!("autosave {}: cannot remove it: {e}", path.display()))
        }
        _ => Ok(()),
    }
}

/// `file`'s autosave, if there is one, read back in `home`'s catalog and fridge.
pub fn find(file: &Path, home: &Home) -> Option<Found> {
    let path = path(file);
    path.exists().then(|| Found { kept: read(&path, home), path })
}

fn read(path: &Path, home: &Home) -> Result<Kept, String> {
    let at = format!("autosave {}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| format!("{at}: {e}"))?;
    let saved: Saved = serde_json::from_str(&text).map_err(|e| format!("{at}: {e}"))?;
    if saved.sheets.len() != Part::ALL.len() {
        return Err(format!("{at}: sheets: {} fridges expected, found {}", Part::ALL.len(), saved.sheets.len()));
    }
    let mut doc = Doc::new(&saved.id, &home.layout);
    for ((i, s), part) in saved.sheets.iter().enumerate().zip(Part::ALL) {
        doc.sheets[i] = sheet(home, s, part, &format!("{at}: sheets[{i}]"))?;
    }
    Ok(Kept { doc, replaces: saved.replaces })
}

/// One fridge read back, as the editor could have built it: each object inside its place and
/// clear of those before it, marks naming objects placed (each once), and objects to put away
/// not placed, in the fridge to solve only.
fn sheet(home: &Home, s: &SavedSheet, part: Part, at: &str) -> Result<Sheet, String> {
    let mut world = World::empty(&home.layout);
    for (k, p) in journal::read_placed(&s.placed, &format!("{at}.placed"), home)?.into_iter().enumerate() {
        let area = world.area(p.location);
        let within = p.rect.x >= area.left - 1e-9 && p.rect.x + p.rect.w <= area.right + 1e-9;
        if !within || !world.fits(&p.rect) {
            return Err(format!(
                "{at}.placed[{k}]: {} at x = {} does not fit on the {} beside what is there",
                home.name(p.object),
                p.rect.x,
                home.place_name(p.location)
            ));
        }
        world.placed.push(p);
    }
    for (k, &m) in s.marked.iter().enumerate() {
        if m >= world.placed.len() || s.marked[..k].contains(&m) || !part.is_demonstration() {
            return Err(format!(
                "{at}.marked[{k}]: {m} is not an object placed in {} that is not marked already",
                part.name()
            ));
        }
    }
    let waiting = s
        .waiting
        .iter()
        .enumerate()
        .map(|(k, name)| match home.id(name) {
            Some(_) if part.is_demonstration() => {
                Err(format!("{at}.waiting[{k}]: only the fridge to solve has objects waiting to be put away"))
            }
            Some(id) => Ok(id),
            None => Err(format!("{at}.waiting[{k}]: {}", home.unknown(name))),
        })
        .collect::<Result<_, _>>()?;
    Ok(Sheet { world, marked: s.marked.clone(), waiting })
}
