//! `--new FILE` (`tui`, `learn`, `plan`): the case editor builds a case, saves it to FILE (a new
//! file, or a dataset to add it to), and the command goes on with it as FILE:ID.

use std::io::IsTerminal;
use std::path::Path;

use anyhow::{Result, bail};

use super::args::CatalogArgs;
use super::out_file::check_writable;
use crate::fridge::Home;
use crate::tui::theme::Theme;

/// Whether standard input and output are both a terminal (the editor and the console draw on it).
pub(super) fn on_a_terminal() -> bool {
    std::io::stdout().is_terminal() && std::io::stdin().is_terminal()
}

/// The theme `name` (NO_COLOR forces `mono`).
pub(super) fn theme(name: &str) -> Result<Theme> {
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    Theme::choose(name, no_color).map_err(anyhow::Error::msg)
}

/// The case editor on `file` (a new file, or a dataset to add a case to): the saved case as
/// FILE:ID when the operator goes on with it, `None` when they leave. A file the case could not
/// be saved to is refused first, naming it, so that no editing is lost; so is a run that cannot
/// draw full screen (`no_terminal` then says what to do instead).
pub(super) async fn edit(
    file: &Path,
    home: &'static Home,
    theme: &Theme,
    no_terminal: Option<&str>,
) -> Result<Option<String>> {
    check_writable(file)?;
    let editor = crate::tui::editor::open(home, file).map_err(anyhow::Error::msg)?;
    if let Some(instead) = no_terminal {
        bail!("{}: the case editor needs a terminal (it draws full screen); {instead}", file.display());
    }
    crate::tui::editor::run(editor, file, theme).await
}

/// The case `learn` or `plan` runs on, as `--case` names it (`None`: the bundled set's first),
/// and the run's home; with `--new FILE` (`new`), the case the operator builds in the editor.
/// `None` when they leave the editor without going on.
pub(super) async fn case_to_run(
    case: Option<&str>,
    new: Option<&Path>,
    objects: &CatalogArgs,
) -> Result<Option<(Option<String>, &'static Home)>> {
    let Some(file) = new else {
        return Ok(Some((case.map(str::to_string), objects.home_of_case(case)?)));
    };
    let home = objects.home(Some(file))?;
    let no_terminal = (!on_a_terminal()).then_some("run it in one");
    let spec = edit(file, home, &theme("default")?, no_terminal).await?;
    Ok(spec.map(|spec| (Some(spec), home)))
}
