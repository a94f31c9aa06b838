//! The console as a person uses it: the real binary in tmux, keys sent with `send-keys`, the
//! screen read with `capture-pane`. Needs tmux (`.ci/run` installs it).

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

struct Tmux {
    name: String,
}

impl Tmux {
    fn start(name: &str, args: &[&str]) -> Tmux {
        let bin = env!("CARGO_BIN_EXE_apricot");
        let name = format!("{name}-{}", std::process::id());
        let _ = Command::new("tmux").args(["kill-session", "-t", &name]).output();
        // Logs go to a temporary file, never to the tester's home.
        let log = std::env::temp_dir().join(format!("{name}.log"));
        let cmd = std::iter::once(bin.to_string())
            .chain(args.iter().map(|a| a.to_string()))
            .chain(["--log".to_string(), log.display().to_string()])
            .collect::<Vec<_>>()
            .join(" ");
        let ok = Command::new("tmux")
            .args(["new-session", "-d", "-s", &name, "-x", "120", "-y", "40", &format!("{cmd}; sleep 60")])
            .env("TERM", "xterm-256color")
            .status()
            .expect("tmux must be installed for this test (.ci/run installs it)");
        assert!(ok.success());
        Tmux { name }
    }

    fn screen(&self) -> String {
        let out = Command::new("tmux").args(["capture-pane", "-p", "-t", &self.name]).output().unwrap();
        String::from_utf8_lossy(&out.stdout).to_string()
    }

    fn keys(&self, keys: &str) {
        Command::new("tmux").args(["send-keys", "-t", &self.name, keys]).status().unwrap();
    }

    /// Waits until the screen shows `text`, and returns the screen.
    fn wait_for(&self, text: &str) -> String {
        let start = Instant::now();
        loop {
            let s = self.screen();
            if s.contains(text) {
                return s;
            }
            assert!(start.elapsed() < Duration::from_secs(20), "waited for {text:?}; the screen shows:\n{s}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    fn kill(&self) {
        let _ = Command::new("tmux").args(["kill-session", "-t", &self.name]).output();
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        self.kill();
    }
}

fn journal(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("apricot-e2e-{name}-{}.json", std::process::id()))
}

#[test]
fn an_operator_answers_accepts_and_watches_the_robot_finish() {
    let j = journal("accept");
    let t = Tmux::start("apricot-accept", &["tui", "--robot-step-ms", "30", "--journal", j.to_str().unwrap()]);
    t.wait_for("Question 1");
    let mut asked = 0;
    while !t.screen().contains("Stopped after") {
        assert!(asked < 12, "never stopped:\n{}", t.screen());
        t.keys("y");
        asked += 1;
        // The next question, or the stop.
        let start = Instant::now();
        while !(t.screen().contains(&format!("Question {}", asked + 1)) || t.screen().contains("Stopped after")) {
            assert!(start.elapsed() < Duration::from_secs(20), "stuck after answer {asked}:\n{}", t.screen());
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    let s = t.wait_for("plan ready");
    assert!(s.contains("[a] accept"), "{s}");
    t.keys("a");
    let s = t.wait_for("✓ the robot placed all");
    assert!(s.contains("robot: every placement done"), "{s}");
    assert!(s.contains("✓ 1."), "the plan list marks placed objects:\n{s}");
    t.keys("q");
    let start = Instant::now();
    while t.screen().contains("Shelf map") {
        assert!(start.elapsed() < Duration::from_secs(10), "did not quit");
        std::thread::sleep(Duration::from_millis(100));
    }
    std::fs::remove_file(&j).ok();
}

#[test]
fn a_killed_session_resumes_with_its_answers() {
    let j = journal("resume");
    let args = ["tui", "--journal", j.to_str().unwrap()];
    let t = Tmux::start("apricot-kill", &args);
    t.wait_for("Question 1");
    t.keys("n");
    t.wait_for("1 asked");
    t.keys("y");
    let before = t.wait_for("Question 3");
    t.kill();
    let saved = std::fs::read_to_string(&j).expect("the journal was written");
    assert!(saved.contains("\"no\"") && saved.contains("\"yes\""), "{saved}");

    let mut resumed_args = args.to_vec();
    resumed_args.push("--resume");
    let t = Tmux::start("apricot-resume", &resumed_args);
    let after = t.wait_for("Question 3");
    assert!(after.contains("— no") && after.contains("— yes"), "the transcript is back:\n{after}");
    // The same question is waiting, with the same candidates as before the kill.
    let question = |s: &str| s.lines().find(|l| l.contains("Question 3")).map(str::to_string);
    assert_eq!(question(&before), question(&after), "before:\n{before}\nafter:\n{after}");
    let candidates = |s: &str| s.lines().take(13).map(|l| l.chars().skip(50).collect::<String>()).collect::<Vec<_>>();
    assert_eq!(candidates(&before), candidates(&after));
    t.keys("q");
    std::fs::remove_file(&j).ok();
}

#[test]
fn answers_typed_ahead_are_all_kept_or_refused_visibly() {
    let j = journal("ahead");
    let t = Tmux::start("apricot-ahead", &["tui", "--journal", j.to_str().unwrap()]);
    t.wait_for("Question 1");
    // Twelve answers at once: the engine is still working on the first when the others arrive.
    t.keys("nnnnnnnnnnnn");
    let s = t.wait_for("Stopped after");
    let asked: usize = s
        .split("Stopped after ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("how many were asked?\n{s}"));
    let saved = std::fs::read_to_string(&j).expect("the journal was written");
    let journal: serde_json::Value = serde_json::from_str(&saved).unwrap();
    assert_eq!(journal["answers"].as_array().unwrap().len(), asked, "every answer used is saved:\n{saved}");
    assert!(journal["answers"].as_array().unwrap().iter().all(|a| a == "no"), "{saved}");
    // The default limit is 10 questions: what was typed past the stop is said, not lost.
    t.wait_for(&format!("{} answers typed ahead were not used", 12 - asked));
    t.keys("q");
    std::fs::remove_file(&j).ok();
}

#[test]
fn plain_mode_warns_that_answers_are_not_saved_before_the_first_question() {
    use std::io::Write;
    // A journal under a regular file can never be written, whoever runs the test.
    let blocker = std::env::temp_dir().join(format!("apricot-e2e-blocker-{}", std::process::id()));
    std::fs::write(&blocker, "").unwrap();
    let log = blocker.with_extension("log");
    let journal = blocker.join("journal.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["tui", "--plain", "--journal", journal.to_str().unwrap(), "--log", log.to_str().unwrap()])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"n\n").unwrap();
    let out = String::from_utf8(child.wait_with_output().unwrap().stdout).unwrap();
    let warning = out.find("answers are not being saved").unwrap_or_else(|| panic!("no warning:\n{out}"));
    let first = out.find("Q1:").unwrap_or_else(|| panic!("no question:\n{out}"));
    assert!(warning < first, "the warning comes before the first question:\n{out}");
    assert!(out[..warning].contains(journal.to_str().unwrap()), "it names the journal:\n{out}");
    assert_eq!(out.matches("answers are not being saved").count(), 1, "said once:\n{out}");
    std::fs::remove_file(&blocker).ok();
    std::fs::remove_file(&log).ok();
}
