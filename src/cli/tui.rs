//! `apricot tui` (and `apricot` alone): the operator console's flags, its settings file and
//! journal, the case it starts on (picked from a file, built in the editor or resumed) and its
//! log file; then it hands over to `crate::tui`.

use std::path::PathBuf;

use anyhow::{Context as _, Result};
use clap::Args;

use super::args::EngineArgs;
use super::new_case;
use crate::bench::Method;
use crate::dataset;
use crate::dataset::bundled::{bundled_cases, scenario_of};
use crate::fridge::Home;
use crate::values;

#[derive(Args)]
pub struct TuiArgs {
    /// The case: FILE or FILE:ID (default: the bundled dataset's first case).
    #[arg(long)]
    pub case: Option<String>,
    /// Build a case in the editor (objects from the catalog put on half-shelves), save it to
    /// FILE (a new file, or a dataset to add it to) and learn from it.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["case", "resume"])]
    pub new: Option<PathBuf>,
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// Line by line, no full-screen drawing: for screen readers and logs (also used when there
    /// is no terminal). Each line is a key's letter or its whole word, in any case: y/yes,
    /// n/no, s/skip, u/undo, a/accept, q/quit, ?/help (and the rest in docs/console.md).
    #[arg(long)]
    pub plain: bool,
    /// `default`, `light`, `mono` or a theme file; NO_COLOR forces `mono` (config: theme).
    #[arg(long)]
    pub theme: Option<String>,
    /// Bring back the last session from its journal: the case and every answer.
    #[arg(long)]
    pub resume: bool,
    /// The session journal (config: journal; default $XDG_STATE_HOME/apricot/journal.json).
    #[arg(long)]
    pub journal: Option<PathBuf>,
    /// The simulated robot's time per placement, in milliseconds (config: robot_step_ms) (from 0
    /// to 60000).
    #[arg(long, value_parser = values::ROBOT_STEP_MS.parser(), allow_negative_numbers = true)]
    pub robot_step_ms: Option<usize>,
    /// Where accepted plans go: sim, or a robot bridge's address such as http://127.0.0.1:8765
    /// (config: robot; the token from APRICOT_BRIDGE_TOKEN).
    #[arg(long)]
    pub robot: Option<String>,
    /// The log file (config: log_file; default $XDG_STATE_HOME/apricot/console.log).
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// error, warn, info, debug or trace (config: log_level).
    #[arg(long)]
    pub log_level: Option<String>,
    /// The settings file (default: $APRICOT_CONFIG, else $XDG_CONFIG_HOME/apricot/config.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    #[command(flatten)]
    pub engine: EngineArgs,
}

pub(super) async fn tui(mut args: TuiArgs) -> Result<()> {
    use crate::tui::config::Config;
    let config_path = args.config.clone().or_else(crate::tui::config::user_path);
    let config = Config::load(config_path.as_deref()).map_err(anyhow::Error::msg)?;
    let robot_step_ms = match args.robot_step_ms {
        Some(ms) => ms,
        None => values::ROBOT_STEP_MS.check(config.robot_step_ms).map_err(|why| {
            let file =
                config_path.as_ref().map_or("built-in console settings".into(), |p| format!("config {}", p.display()));
            anyhow::anyhow!("{file}: robot_step_ms = {}: {why}", config.robot_step_ms)
        })?,
    };
    let robot_step = std::time::Duration::from_millis(robot_step_ms as u64);
    let robot = crate::bridge::link::Target::parse(args.robot.as_deref().unwrap_or(&config.robot))
        .map_err(|e| anyhow::anyhow!("--robot (config: robot): {e}"))?;
    let journal = args.journal.clone().unwrap_or_else(|| Config::state_path(&config.journal, "journal.json"));
    let log = args.log.clone().unwrap_or_else(|| Config::state_path(&config.log_file, "console.log"));
    let level = match &args.log_level {
        Some(l) => {
            l.parse().map_err(|_| anyhow::anyhow!("--log-level: '{l}' is not error, warn, info, debug or trace"))?
        }
        None => config.level().unwrap_or(tracing::Level::INFO),
    };
    let _log_guard = start_log(&log, level)?;
    tracing::info!(journal = %journal.display(), "console starting");
    let catalog_flag = args.engine.objects.catalog.clone();
    if catalog_flag.is_none() && !config.catalog.is_empty() {
        args.engine.objects.catalog = Some(PathBuf::from(&config.catalog));
    }
    let (spec, bundled_id, scenario, replay, done) = if args.resume {
        let (j, answers) = crate::tui::journal::read(&journal).map_err(anyhow::Error::msg)?;
        if args.case.is_some() {
            eprintln!("warning: --resume takes the case from the journal; --case is ignored");
        }
        args.engine.apply(&j.engine)?;
        let journalled = args.engine.objects.catalog.as_deref().and_then(|p| std::path::absolute(p).ok());
        if catalog_flag.is_some_and(|flag| std::path::absolute(flag).ok() != journalled) {
            eprintln!("warning: --resume takes the catalog from the journal; --catalog is ignored");
        }
        let case = if j.case.is_empty() { None } else { Some(j.case.clone()) };
        (case, j.bundled_id.clone(), j.scenario, answers, Some(j))
    } else {
        (args.case.clone(), None, args.scenario, Vec::new(), None)
    };
    let theme = new_case::theme(args.theme.as_deref().unwrap_or(&config.theme))?;
    let plain = args.plain || !new_case::on_a_terminal();
    let no_terminal = plain.then_some("run it in one, without --plain");
    let home = match &args.new {
        Some(file) => args.engine.objects.home(Some(file))?,
        None => args.engine.objects.home_of_case(spec.as_deref())?,
    };
    // A file of several cases without an id: let the operator choose one, or make a new one.
    use crate::tui::picker::Pick;
    let spec = match &args.new {
        Some(file) => {
            let Some(spec) = new_case::edit(file, home, &theme, no_terminal).await? else { return Ok(()) };
            Some(spec)
        }
        None => spec,
    };
    let spec = match spec {
        Some(s) if dataset::format::case_spec(&s)?.1.is_none() => {
            let cases = dataset::load(std::path::Path::new(&s), home)?;
            let chosen = match cases.len() {
                1 => Some(Pick::Case(0)),
                _ if plain => crate::tui::picker::choose_plain(&s, &cases, home)?.map(Pick::Case),
                _ => crate::tui::picker::choose(&s, &cases, home, &theme).await?,
            };
            match chosen {
                None => return Ok(()),
                Some(Pick::Case(i)) => Some(format!("{s}:{}", cases[i].id)),
                Some(Pick::New) => {
                    let Some(spec) = new_case::edit(std::path::Path::new(&s), home, &theme, no_terminal).await? else {
                        return Ok(());
                    };
                    Some(spec)
                }
            }
        }
        other => other,
    };
    let series = console_series(home, spec.as_deref(), bundled_id.as_deref())
        .map_err(|e| if args.resume { e.context(format!("journal {}", journal.display())) } else { e })?;
    scenario_of(&series.cases[series.index], scenario, spec.as_deref())?;
    // What the robot finished before the resume: the plan is for the rest.
    let placed = match &done {
        Some(j) => j.placements(&journal, home).map_err(anyhow::Error::msg)?,
        None => Vec::new(),
    };
    // A plan the console before left running: followed, never sent again.
    let running = match &done {
        Some(j) => j.running(&journal, home).map_err(anyhow::Error::msg)?,
        None => None,
    };
    crate::tui::run(crate::tui::Options {
        series,
        home,
        scenario,
        reasoner: Method::Apricot.chosen(&args.engine.backend()?)?,
        learner: args.engine.learner()?,
        theme,
        plain,
        journal,
        replay,
        engine_settings: args.engine.settings(),
        robot_step,
        robot,
        placed,
        running,
    })
    .await
}

/// Logs go to a file, never to the terminal the console draws on.
fn start_log(path: &std::path::Path, level: tracing::Level) -> Result<tracing_appender::non_blocking::WorkerGuard> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("log {}: cannot create its folder", path.display()))?;
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("log {}: cannot open", path.display()))?;
    let (writer, guard) = tracing_appender::non_blocking(file);
    // A second console in the same process (tests) keeps the first subscriber.
    let _ = tracing_subscriber::fmt().with_writer(writer).with_max_level(level).with_ansi(false).try_init();
    Ok(guard)
}

/// The console's series: every case of the file `spec` names (or of the bundled set, at the
/// case `bundled` names by id, else its first), at the case `spec` or `bundled` names.
fn console_series(home: &Home, spec: Option<&str>, bundled: Option<&str>) -> Result<crate::tui::series::Series> {
    use crate::tui::series::{Series, Source};
    let Some(spec) = spec else {
        let cases = bundled_cases(home)?;
        let index = match bundled {
            None => 0,
            Some(id) => cases.iter().position(|c| c.id == id).with_context(|| {
                format!(
                    "its case {id} of the bundled set is not in this build's set; start a new session without --resume"
                )
            })?,
        };
        return Ok(Series::new(Source::Bundled, cases, index));
    };
    let picked = dataset::format::load_case_in(spec, home)?;
    Ok(Series::new(Source::File(picked.file.to_string()), picked.cases, picked.index))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::bundled::BUNDLED_TEXT;

    /// The console's series starts at the case asked for, read from one file or the bundled set,
    /// and a bundled case this build does not have is refused with what to do instead.
    #[test]
    fn the_console_series_starts_at_the_named_case() {
        let home = Home::paper();
        let bundled = console_series(home, None, None).unwrap();
        assert_eq!(bundled.index, 0);
        let id = bundled.cases[3].id.clone();
        assert_eq!(console_series(home, None, Some(&id)).unwrap().index, 3);
        let err = console_series(home, None, Some("no-such-case")).unwrap_err().to_string();
        assert!(err.contains("no-such-case") && err.contains("without --resume"), "{err}");

        let file = std::env::temp_dir().join(format!("apricot-series-{}.json", std::process::id()));
        std::fs::write(&file, BUNDLED_TEXT).unwrap();
        let path = file.to_str().unwrap();
        let series = console_series(home, Some(&format!("{path}:{id}")), None).unwrap();
        assert_eq!((series.index, series.cases.len()), (3, bundled.cases.len()));
        assert!(matches!(&series.source, crate::tui::series::Source::File(f) if f == path));
        assert_eq!(console_series(home, Some(path), None).unwrap().index, 0);
        let err = console_series(home, Some(&format!("{path}:no-such-case")), None).unwrap_err().to_string();
        assert!(err.contains("no case with id 'no-such-case'"), "{err}");
        std::fs::remove_file(&file).unwrap();
    }
}
