//! The case editor's state and the only place it changes, `update(editor, action)`: the case
//! being built (two demonstrations and the fridge to solve), where the operator is (which
//! fridge, the list, the catalog or the map), every change kept for undo, and what was said
//! last. The world model packs each object and refuses what does not fit. Saving, and keeping
//! the case in its autosave after each change, are `Effect`s that the loop carries out, their
//! results coming back as `Action`s; nothing here draws or touches a file.

use super::autosave::{Found, Kept};
use super::command::Command;
use super::doc::{Doc, Part, Row, Sheet};
use super::filter;
use crate::dataset::Case;
use crate::fridge::{Home, Location, ObjectId};
use crate::tui::places::{self, Arrow};
use crate::world::{NoRoom, Placement, Rect};

/// Where the operator is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Focus {
    /// The fridge's list of objects: letters are commands.
    List,
    /// The catalog: letters filter it.
    Home,
    /// The map, placing this object: arrows choose a place.
    Place(ObjectId),
}

/// A box over the editor that takes only its own keys.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Modal {
    Help,
    /// `q` with unsaved changes: quit anyway?
    Quit,
    /// The case was saved and read back: learn from it?
    Saved,
    /// The case id being typed, and why the last one was refused.
    Id {
        text: String,
        problem: Option<String>,
    },
    /// An autosave of an unsaved case was found when the editor opened: restore it?
    Restore,
}

/// What the editor said last.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Said {
    Done(String),
    Refused(String),
    Failed(String),
}

#[derive(Clone, Debug)]
pub enum Action {
    /// A key's command, with the character typed for `Command::Type`.
    Command(Command, Option<char>),
    /// The save finished: the case as FILE:ID, read back equal; or why not.
    Saved(Result<String, String>),
    /// The autosave was written (or removed), or why not.
    Autosaved(Result<(), String>),
    /// The editor was drawn at this size: keys are judged against what was drawn.
    Drawn { width: u16, height: u16 },
}

/// Work the loop must do.
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Write `case` to the file (replacing the case this editor saved before, `replacing`).
    Save { case: Case, replacing: Option<String> },
    /// Keep `doc` in the autosave beside the file (it replaces case `replaces` there, if any).
    Autosave { doc: Doc, replaces: Option<String> },
    /// Remove the autosave: nothing unsaved is left, or the operator chose to lose it.
    ForgetAutosave,
}

#[derive(Clone)]
pub struct Editor {
    pub home: &'static Home,
    /// The file the case goes to, as the operator named it.
    pub file: String,
    pub doc: Doc,
    /// Every change, with the case as it was before and what the change did.
    history: Vec<(Doc, String)>,
    /// The case as last saved (empty before the first save).
    saved: Doc,
    /// The id the case was last saved under: a later save replaces that case.
    pub saved_id: Option<String>,
    /// The saved case as FILE:ID, for learning from it.
    pub saved_as: Option<String>,
    pub part: Part,
    pub focus: Focus,
    pub filter: String,
    /// The chosen match of the filter.
    pub chosen: usize,
    /// The place chosen on the map.
    pub target: Location,
    /// The chosen row of the list.
    pub selected: usize,
    pub said: Option<Said>,
    pub modal: Option<Modal>,
    /// The terminal was last drawn below the minimum size: the screen is one status line, and
    /// only `q` and Ctrl-C act (`keys::command_for`).
    pub cramped: bool,
    pub quit: bool,
    /// Quit with Ctrl-C: the program ends as an interrupted one.
    pub interrupted: bool,
    /// Start learning from the saved case.
    pub learn: bool,
    /// The autosave found when the editor opened, until the operator restores or discards it.
    pub found: Option<Found>,
    /// The last autosave failed: the changes are only in memory until a save.
    pub autosave_failed: bool,
}

impl Editor {
    /// An empty case `id` for `file`.
    pub fn new(home: &'static Home, file: &str, id: &str) -> Editor {
        Editor {
            home,
            file: file.to_string(),
            doc: Doc::new(id, &home.layout),
            history: Vec::new(),
            saved: Doc::new(id, &home.layout),
            saved_id: None,
            saved_as: None,
            part: Part::First,
            focus: Focus::List,
            filter: String::new(),
            chosen: 0,
            target: places::first(&home.layout),
            selected: 0,
            said: None,
            modal: None,
            cramped: false,
            quit: false,
            interrupted: false,
            learn: false,
            found: None,
            autosave_failed: false,
        }
    }

    /// Offers the autosave `found` beside the file: a box asks whether to restore it.
    pub fn offer(&mut self, found: Found) {
        self.found = Some(found);
        self.modal = Some(Modal::Restore);
    }

    /// Takes the case kept in the autosave in place of this one (`u` takes it back); a later
    /// save replaces the case it had been saved as.
    fn restore(&mut self) {
        let Some(Found { path, kept: Ok(Kept { doc, replaces }) }) = self.found.take() else { return };
        let what = format!("restored case {} from {}", doc.id, path.display());
        self.history.push((self.doc.clone(), what.clone()));
        self.doc = doc;
        self.saved_id = replaces;
        self.modal = None;
        self.selected = 0;
        self.said = Some(Said::Done(format!("{what}; u takes it back")));
    }

    pub fn sheet(&self) -> &Sheet {
        &self.doc.sheets[self.part.index()]
    }

    /// Whether the case differs from what was last saved (an empty new case has nothing to lose).
    pub fn unsaved(&self) -> bool {
        self.doc != self.saved
    }

    pub fn can_undo(&self) -> bool {
        !self.history.is_empty()
    }

    pub fn rows(&self) -> Vec<Row> {
        self.sheet().rows()
    }

    /// The chosen row of the list.
    pub fn row(&self) -> Option<Row> {
        self.rows().get(self.selected).copied()
    }

    /// The catalog's objects that the filter matches, best first.
    pub fn matches(&self) -> Vec<ObjectId> {
        filter::matching(self.home, &self.filter)
    }

    /// The catalog's chosen object.
    pub fn picked(&self) -> Option<ObjectId> {
        self.matches().get(self.chosen).copied()
    }

    /// Where the object being placed would stand on the chosen place, or why it cannot.
    pub fn preview(&self) -> Option<(ObjectId, Result<Rect, NoRoom>)> {
        let Focus::Place(object) = self.focus else { return None };
        let info = self.home.get(object);
        Some((object, self.sheet().world.flush(self.target, info.width, info.height)))
    }

    /// Makes a change to the case, kept for undo and said as `what`.
    fn edit(&mut self, what: String, change: impl FnOnce(&mut Sheet)) {
        self.history.push((self.doc.clone(), what.clone()));
        change(&mut self.doc.sheets[self.part.index()]);
        self.said = Some(Said::Done(what));
    }

    fn name(&self, object: ObjectId) -> &'static str {
        self.home.name(object)
    }

    /// Puts `object` on the chosen place, packed flush, or refuses it saying why; `away`
    /// marks it put away (the fridge to solve: to put away, so it is not placed at all).
    fn put(&mut self, object: ObjectId, away: bool) {
        let name = self.name(object);
        if away && !self.part.is_demonstration() {
            let k = self.sheet().put_away();
            self.edit(format!("{name}: to put away (number {})", k + 1), |s| s.waiting.push(object));
            self.placed();
            self.select(Row::Away(k));
            return;
        }
        let l = self.target;
        let place = self.home.place_words(l);
        let info = self.home.get(object);
        let rect = match self.sheet().world.flush(l, info.width, info.height) {
            Ok(rect) => rect,
            Err(why) => {
                self.said = Some(Said::Refused(format!("{name} cannot go on the {place}: {why}")));
                return;
            }
        };
        let i = self.sheet().world.placed.len();
        let how =
            if away { format!("put away (number {})", self.sheet().marked.len() + 1) } else { "already there".into() };
        self.edit(format!("{name} on the {place} at x = {}: {how}", rect.x), |s| {
            s.world.placed.push(Placement { object, location: l, rect });
            if away {
                s.marked.push(i);
            }
        });
        self.placed();
        self.select(self.sheet().row_of(i));
    }

    /// After an object is put somewhere: back to the list, and a fresh filter for the next.
    fn placed(&mut self) {
        self.focus = Focus::List;
        self.filter.clear();
        self.chosen = 0;
    }

    /// `p` in the list: marks what was there as put away (the fridge to solve: takes it out, to
    /// be put away), or unmarks a demonstration's object put away. The choice follows the object.
    fn mark(&mut self) {
        let Some(row) = self.row() else { return };
        let name = self.name(self.sheet().object(row));
        let next = self.sheet().put_away();
        match row {
            Row::There(i) if self.part.is_demonstration() => {
                self.edit(format!("{name}: put away (number {})", next + 1), |s| s.marked.push(i));
                self.select(Row::Away(next));
            }
            Row::There(_) => {
                let object = self.sheet().object(row);
                self.edit(format!("{name}: out of the fridge, to put away (number {})", next + 1), |s| {
                    s.take_out(row);
                    s.waiting.push(object);
                });
                self.select(Row::Away(next));
            }
            Row::Away(k) if self.part.is_demonstration() => {
                let i = self.sheet().marked[k];
                self.edit(format!("{name}: already there, not put away"), |s| {
                    s.marked.remove(k);
                });
                self.select(Row::There(i));
            }
            Row::Away(_) => {}
        }
    }

    /// Moves the chosen object put away one place earlier or later in the order.
    fn reorder(&mut self, earlier: bool) {
        let Some(Row::Away(k)) = self.row() else { return };
        let to = if earlier { k.checked_sub(1) } else { Some(k + 1).filter(|&t| t < self.sheet().put_away()) };
        let Some(to) = to else { return };
        let name = self.name(self.sheet().away(k).0);
        self.edit(format!("{name}: put away as number {}", to + 1), |s| s.swap_away(k.min(to)));
        self.select(Row::Away(to));
    }

    /// Chooses row `r` of the list.
    fn select(&mut self, r: Row) {
        self.selected = self.rows().iter().position(|&x| x == r).unwrap_or(0);
    }

    fn take_out(&mut self) {
        let Some(row) = self.row() else { return };
        let name = self.name(self.sheet().object(row));
        let part = self.part.name();
        self.edit(format!("{name}: taken out of {part}"), |s| s.take_out(row));
        self.selected = self.selected.min(self.rows().len().saturating_sub(1));
    }

    fn undo(&mut self) {
        let Some((doc, what)) = self.history.pop() else { return };
        self.doc = doc;
        self.selected = self.selected.min(self.rows().len().saturating_sub(1));
        self.said = Some(Said::Done(format!("undone: {what}")));
    }

    /// Moves the map's choice of place to the one beside it, or to the row above or below (see
    /// `places::step`).
    fn aim(&mut self, c: Command) {
        let arrow = match c {
            Command::Up => Arrow::Up,
            Command::Down => Arrow::Down,
            Command::Left => Arrow::Left,
            _ => Arrow::Right,
        };
        self.target = places::step(&self.home.layout, self.target, arrow);
    }

    /// The id typed, once checked: it names the case in FILE:ID, so it cannot be empty or hold
    /// `:` or `/`.
    fn set_id(&mut self, text: &str) {
        let id = text.trim();
        let problem = if id.is_empty() {
            Some("the id cannot be empty".to_string())
        } else if id.contains([':', '/']) {
            Some("the id cannot hold ':' or '/' (it names the case as FILE:ID)".to_string())
        } else {
            None
        };
        if let Some(problem) = problem {
            self.modal = Some(Modal::Id { text: text.to_string(), problem: Some(problem) });
            return;
        }
        self.modal = None;
        if id != self.doc.id {
            self.history.push((self.doc.clone(), format!("case id {}", self.doc.id)));
            self.doc.id = id.to_string();
            self.said = Some(Said::Done(format!("case id {id}")));
        }
    }

    fn save(&mut self) -> Vec<Effect> {
        match self.doc.case() {
            Ok(case) => vec![Effect::Save { case, replacing: self.saved_id.clone() }],
            Err(why) => {
                self.said = Some(Said::Refused(format!("not saved: {why}")));
                Vec::new()
            }
        }
    }

    /// A choice among `len` items moved one down or up, staying among them.
    fn moved(at: usize, len: usize, down: bool) -> usize {
        if down { (at + 1).min(len.saturating_sub(1)) } else { at.saturating_sub(1) }
    }
}

/// The one place the editor changes. Returns the work to do: after any change to the case, it
/// is kept in the autosave (removed once nothing is unsaved).
pub fn update(e: &mut Editor, action: Action) -> Vec<Effect> {
    let before = e.doc.clone();
    let mut effects = apply(e, action);
    if e.doc != before {
        effects.push(match e.unsaved() {
            true => Effect::Autosave { doc: e.doc.clone(), replaces: e.saved_id.clone() },
            false => Effect::ForgetAutosave,
        });
    }
    effects
}

fn apply(e: &mut Editor, action: Action) -> Vec<Effect> {
    let (c, typed) = match action {
        Action::Saved(Ok(spec)) => {
            e.saved = e.doc.clone();
            e.saved_id = Some(e.doc.id.clone());
            e.said = Some(Said::Done(format!("saved case {} to {}, read back the same", e.doc.id, e.file)));
            e.modal = Some(Modal::Saved);
            e.saved_as = Some(spec);
            return vec![Effect::ForgetAutosave];
        }
        Action::Autosaved(Ok(())) => {
            e.autosave_failed = false;
            return Vec::new();
        }
        Action::Autosaved(Err(why)) => {
            if !e.autosave_failed {
                e.said = Some(Said::Failed(format!("{why}; the changes are kept in memory only, until w saves them")));
            }
            e.autosave_failed = true;
            return Vec::new();
        }
        Action::Saved(Err(why)) => {
            e.said = Some(Said::Failed(format!("not saved: {why}")));
            return Vec::new();
        }
        Action::Drawn { width, height } => {
            e.cramped = crate::tui::screen::too_small(width, height);
            return Vec::new();
        }
        Action::Command(c, typed) => (c, typed),
    };
    match c {
        // Unsaved changes are not dropped by one Ctrl-C: the box asks; a second one quits.
        Command::Interrupt if e.unsaved() && e.modal != Some(Modal::Quit) => e.modal = Some(Modal::Quit),
        Command::Interrupt => {
            e.quit = true;
            e.interrupted = true;
        }
        Command::Help => e.modal = if e.modal == Some(Modal::Help) { None } else { Some(Modal::Help) },
        Command::Quit if e.unsaved() && e.modal.is_none() => e.modal = Some(Modal::Quit),
        Command::QuitAnyway => {
            e.quit = true;
            return vec![Effect::ForgetAutosave];
        }
        Command::Quit => e.quit = true,
        Command::Restore => e.restore(),
        Command::Discard => {
            let path = e.found.take().map(|f| f.path.display().to_string()).unwrap_or_default();
            e.modal = None;
            e.said = Some(Said::Done(format!("discarded the autosave {path}; the case starts empty")));
            return vec![Effect::ForgetAutosave];
        }
        Command::KeepEditing => e.modal = None,
        Command::Learn => {
            e.learn = true;
            e.quit = true;
        }
        Command::Back if e.modal.is_some() => e.modal = None,
        Command::Back => {
            e.focus = match e.focus {
                Focus::Place(_) => Focus::Home,
                _ => Focus::List,
            }
        }
        Command::Id => e.modal = Some(Modal::Id { text: e.doc.id.clone(), problem: None }),
        Command::SetId => {
            if let Some(Modal::Id { text, .. }) = e.modal.clone() {
                e.set_id(&text);
            }
        }
        Command::Type | Command::Erase => {
            let text = match &mut e.modal {
                Some(Modal::Id { text, .. }) => text,
                _ if e.focus == Focus::Home => {
                    e.chosen = 0;
                    &mut e.filter
                }
                _ => return Vec::new(),
            };
            match (c, typed) {
                (Command::Erase, _) => drop(text.pop()),
                (_, Some(ch)) => text.push(ch),
                (_, None) => {}
            }
        }
        Command::Add => {
            e.focus = Focus::Home;
            e.filter.clear();
            e.chosen = 0;
        }
        Command::Pick => {
            if let Some(object) = e.picked() {
                e.focus = Focus::Place(object);
            }
        }
        Command::Up | Command::Down | Command::Left | Command::Right => {
            let down = c == Command::Down;
            match e.focus {
                Focus::List => e.selected = Editor::moved(e.selected, e.rows().len(), down),
                Focus::Home => e.chosen = Editor::moved(e.chosen, e.matches().len(), down),
                Focus::Place(_) => e.aim(c),
            }
        }
        Command::Put | Command::PutAway => match e.focus {
            Focus::Place(object) => e.put(object, c == Command::PutAway),
            _ => e.mark(),
        },
        Command::Earlier | Command::Later => e.reorder(c == Command::Earlier),
        Command::TakeOut => e.take_out(),
        Command::NextFridge | Command::PreviousFridge => {
            e.part = e.part.after(if c == Command::NextFridge { 1 } else { Part::ALL.len() - 1 });
            e.selected = 0;
        }
        Command::Undo => e.undo(),
        Command::Save => return e.save(),
    }
    Vec::new()
}
