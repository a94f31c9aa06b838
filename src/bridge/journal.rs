//! The bridge's durable state (`bridge serve --state-dir DIR`): an append-only journal of JSON
//! lines in `DIR/journal.jsonl` — each plan accepted, each of its events, the emergency stop's
//! latch and every world revision — each line written and synced to disk before the bridge goes
//! on. `plans::Executor` reads it back on start, so that a restart or a crash keeps plan ids
//! idempotent, event ids continuing, the e-stop latched, and world revisions never repeating.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::{Event, PlanRequest};

/// The journal's name in its folder.
pub const FILE: &str = "journal.jsonl";
/// The lock a bridge holds on its folder while it runs (released by the system when the bridge
/// ends, a crash too): two bridges never write one journal.
pub const LOCK: &str = "journal.lock";

/// One line of the journal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "record", rename_all = "snake_case", deny_unknown_fields)]
pub enum Entry {
    /// A plan accepted, before it starts.
    Plan { request: PlanRequest },
    /// One of a plan's events, as it was emitted.
    Event { event: Event },
    /// The emergency stop latched (`on`) or released.
    Estop { on: bool },
    /// The world's revision was raised to this.
    Revision { revision: u64 },
}

/// An open journal, appended to under a lock.
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
    /// Held for as long as the journal is open.
    _lock: File,
}

/// Takes the folder's lock, or says which bridge-held file stands in the way.
fn lock(dir: &Path) -> Result<File, String> {
    let path = dir.join(LOCK);
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| format!("{}: cannot open: {e}", path.display()))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(format!(
            "--state-dir {}: another bridge is using it ({} is locked): stop it, or give this one a folder of its own",
            dir.display(),
            path.display()
        )),
        Err(std::fs::TryLockError::Error(e)) => Err(format!("{}: cannot lock: {e}", path.display())),
    }
}

impl Journal {
    /// Opens the journal in `dir` (created if missing) and reads what it holds. A last line cut
    /// short (a crash while writing) is dropped with a warning; any other line that does not
    /// read is an error naming the file and the line.
    pub fn open(dir: &Path) -> Result<(Journal, Vec<Entry>), String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("--state-dir {}: cannot create it: {e}", dir.display()))?;
        let held = lock(dir)?;
        let path = dir.join(FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(format!("{}: cannot read: {e}", path.display())),
        };
        let lines: Vec<&str> = text.lines().collect();
        let mut entries = Vec::with_capacity(lines.len());
        // Where the lines that read end: a line cut short is cut off the file.
        let mut keep = text.len();
        for (i, line) in lines.iter().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            match serde_json::from_str::<Entry>(line) {
                Ok(entry) => entries.push(entry),
                Err(e) if i + 1 == lines.len() && !text.ends_with('\n') => {
                    tracing::warn!("{}: line {}: cut short by a crash, dropped ({e})", path.display(), i + 1);
                    keep = text.rfind('\n').map_or(0, |n| n + 1);
                }
                Err(e) => return Err(format!("{}: line {}: {e}", path.display(), i + 1)),
            }
        }
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| format!("{}: cannot open for writing: {e}", path.display()))?;
        if keep < text.len() {
            file.set_len(keep as u64).map_err(|e| format!("{}: cannot drop the cut line: {e}", path.display()))?;
        } else if !text.is_empty() && !text.ends_with('\n') {
            // A whole last entry whose newline was not written: the next one starts a line.
            file.write_all(b"\n").map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok((Journal { path, file: Mutex::new(file), _lock: held }, entries))
    }

    /// Appends `entry` and syncs it to disk.
    pub fn append(&self, entry: &Entry) -> Result<(), String> {
        let mut line = serde_json::to_string(entry).map_err(|e| format!("{}: {e}", self.path.display()))?;
        line.push('\n');
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(line.as_bytes())
            .and_then(|()| file.sync_data())
            .map_err(|e| format!("{}: cannot write: {e}", self.path.display()))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("apricot-journal-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn entries_read_back_in_order_and_a_line_cut_by_a_crash_is_dropped() {
        let d = dir("cut");
        let (j, none) = Journal::open(&d).unwrap();
        assert!(none.is_empty());
        j.append(&Entry::Estop { on: true }).unwrap();
        j.append(&Entry::Revision { revision: 7 }).unwrap();
        drop(j);
        let mut f = OpenOptions::new().append(true).open(d.join(FILE)).unwrap();
        f.write_all(br#"{"record":"revis"#).unwrap();
        let (j, back) = Journal::open(&d).unwrap();
        assert_eq!(back, [Entry::Estop { on: true }, Entry::Revision { revision: 7 }]);
        j.append(&Entry::Estop { on: false }).unwrap();
        // While one bridge holds the folder, another is refused, naming it; once it ends, fine.
        let e = Journal::open(&d).err().unwrap();
        assert!(e.contains("another bridge is using it") && e.contains(LOCK), "{e}");
        drop(j);
        let (_, again) = Journal::open(&d).unwrap();
        assert_eq!(again.last(), Some(&Entry::Estop { on: false }));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_bad_line_inside_is_an_error_naming_the_file_and_line() {
        let d = dir("bad");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join(FILE),
            "{\"record\":\"estop\",\"on\":true}\nnot json\n{\"record\":\"estop\",\"on\":false}\n",
        )
        .unwrap();
        let e = Journal::open(&d).err().unwrap();
        assert!(e.contains("journal.jsonl: line 2"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
