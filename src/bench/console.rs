//! `apricot bench console`: how fast the console draws and what it costs when idle. Renders the
//! full layout at 200×60 into ratatui's test backend many times (a plan on the map, every panel
//! filled), then starts the real console in tmux, leaves it waiting on a question, and reads its
//! CPU time and resident memory from /proc.

use std::time::{Duration, Instant};

use ratatui::Terminal;
use ratatui::backend::TestBackend;

use crate::dataset::Case;
use crate::fridge::Home;
use crate::learner::LearnerConfig;
use crate::reasoner::embedded::Embedded;
use crate::tui::app::{Action, App, Effect, Phase, update};
use crate::tui::command::Command;
use crate::tui::theme::Theme;
use crate::tui::{Worker, settle, view};
use crate::world::World;

pub struct RenderTiming {
    pub frames: usize,
    pub median_us: f64,
    pub p90_us: f64,
}

/// A console that has asked until the engine stopped and shows its plan.
pub async fn plan_shown(case: Case, home: &'static Home) -> Result<App, String> {
    resumed_plan_shown(case, home, Vec::new()).await
}

/// The same, for a session whose robot had already finished `placed` (as `--resume` brings it
/// back): the plan keeps them and places the rest.
pub async fn resumed_plan_shown(
    case: Case,
    home: &'static Home,
    placed: Vec<crate::world::Placement>,
) -> Result<App, String> {
    let scenario = case.scenarios.first().ok_or("the case has no scenario")?;
    let world = World::from_state(home, &scenario.initial).map_err(|e| e.to_string())?;
    let worker =
        Worker::new(Embedded::default().into(), LearnerConfig::default(), home, case.clone(), 0, Duration::ZERO);
    let mut app = App::new(case, 0, home, world);
    app.robot.placed = placed;
    settle(&mut app, &worker, vec![Effect::Prepare]).await;
    while matches!(app.phase, Phase::Asking(_)) {
        let effects = update(&mut app, Action::Command(Command::Yes));
        settle(&mut app, &worker, effects).await;
    }
    match &app.error {
        Some(e) => Err(e.clone()),
        None => Ok(app),
    }
}

pub fn render(app: &App, frames: usize, (w, h): (u16, u16)) -> RenderTiming {
    let theme = Theme::builtin("default").expect("built-in theme");
    let mut terminal = Terminal::new(TestBackend::new(w, h)).expect("test backend");
    let mut times: Vec<f64> = (0..frames.max(1))
        .map(|_| {
            let start = Instant::now();
            terminal
                .draw(|f| {
                    view::draw(f, app, &theme);
                })
                .expect("test backend draws");
            start.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    times.sort_by(f64::total_cmp);
    RenderTiming { frames: times.len(), median_us: times[times.len() / 2], p90_us: times[times.len() * 9 / 10] }
}

pub struct Idle {
    pub seconds: f64,
    pub cpu_percent: f64,
    pub rss_mb: f64,
}

/// Starts `apricot tui` in a detached tmux session, waits for it to settle on a question, and
/// measures its CPU use over `seconds` and its resident memory. `seconds` must be a positive
/// duration; it is checked before tmux starts, so a bad value leaves nothing running.
pub fn idle(seconds: f64) -> Result<Idle, String> {
    let watch = Duration::try_from_secs_f64(seconds)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| format!("the idle console is watched for a positive number of seconds, not {seconds}"))?;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let journal = std::env::temp_dir().join(format!("apricot-bench-console-{}.json", std::process::id()));
    let session = format!("apricot-bench-{}", std::process::id());
    let log = journal.with_extension("log");
    let cmd = format!("exec {} tui --journal {} --log {}", exe.display(), journal.display(), log.display());
    let tmux = |args: &[&str]| {
        std::process::Command::new("tmux").args(args).output().map_err(|e| format!("tmux: {e} (is tmux installed?)"))
    };
    tmux(&["new-session", "-d", "-s", &session, "-x", "120", "-y", "40", &cmd])?;
    let result = (|| {
        let pid = String::from_utf8_lossy(&tmux(&["list-panes", "-t", &session, "-F", "#{pane_pid}"])?.stdout)
            .trim()
            .to_string();
        let started = Instant::now();
        while !String::from_utf8_lossy(&tmux(&["capture-pane", "-p", "-t", &session])?.stdout).contains("Question 1") {
            if started.elapsed() > Duration::from_secs(20) {
                return Err("the console did not reach its first question in 20 s".to_string());
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        std::thread::sleep(Duration::from_millis(500));
        let cpu = |pid: &str| -> Result<u64, String> {
            let stat =
                std::fs::read_to_string(format!("/proc/{pid}/stat")).map_err(|e| format!("/proc/{pid}/stat: {e}"))?;
            let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
            let field =
                |i: usize| fields.get(i).and_then(|v| v.parse::<u64>().ok()).ok_or("unexpected /proc stat format");
            Ok(field(11)? + field(12)?)
        };
        let before = cpu(&pid)?;
        std::thread::sleep(watch);
        let used = cpu(&pid)? - before;
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).map_err(|e| e.to_string())?;
        let rss_kb: f64 = status
            .lines()
            .find(|l| l.starts_with("VmRSS:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0.0);
        // Clock ticks are 1/100 s on Linux.
        Ok(Idle { seconds, cpu_percent: used as f64 / (seconds * 100.0) * 100.0, rss_mb: rss_kb / 1024.0 })
    })();
    let _ = tmux(&["kill-session", "-t", &session]);
    std::fs::remove_file(&journal).ok();
    std::fs::remove_file(&log).ok();
    result
}

#[cfg(test)]
mod tests {
    /// A bad duration is refused before tmux starts (it once panicked with the session running).
    #[test]
    fn a_bad_idle_duration_is_an_error_and_starts_nothing() {
        for seconds in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
            let err = super::idle(seconds).err().unwrap_or_else(|| panic!("{seconds} was accepted"));
            assert!(err.contains("positive number of seconds"), "{err}");
        }
    }
}
