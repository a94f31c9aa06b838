//! The files a command writes where the user says (`--out`, `--png`, a new case): checked before
//! any work is done, so that a path that cannot be written fails at once, naming it, and an
//! output file that exists is replaced only with `--force`.

use std::io::Write;
use std::path::Path;

use anyhow::{Context as _, Result, bail};

fn cannot_create(path: &std::path::Path) -> String {
    format!("{}: cannot create", path.display())
}

/// Fails now, naming `path`, if the file could not be written later, so that no work is done for
/// nothing. Neither creates nor changes the file.
pub(super) fn check_writable(path: &std::path::Path) -> Result<()> {
    let cannot = || cannot_create(path);
    if path.is_dir() {
        bail!("{}: it is a folder", cannot());
    }
    if path.exists() {
        std::fs::OpenOptions::new().append(true).open(path).with_context(cannot)?;
    } else {
        std::fs::OpenOptions::new().write(true).create_new(true).open(path).with_context(cannot)?;
        std::fs::remove_file(path).with_context(cannot)?;
    }
    Ok(())
}

/// [`check_writable`] for an output file the user named: one that exists is refused too, naming
/// it, unless `force` (`--force`) says to replace it.
pub(super) fn check_output(path: &Path, force: bool) -> Result<()> {
    if !force && path.exists() && !path.is_dir() {
        bail!("{}: the file exists; --force replaces it", path.display());
    }
    check_writable(path)
}

pub(super) fn write_json(path: &Path, value: &serde_json::Value) -> Result<()> {
    let mut f = std::fs::File::create(path).with_context(|| cannot_create(path))?;
    serde_json::to_writer_pretty(&mut f, value)?;
    writeln!(f)?;
    Ok(())
}
