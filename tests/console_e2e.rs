//! The console as a person uses it: the real binary in tmux, keys sent with `send-keys`, the
//! screen read with `capture-pane` (and, against a robot bridge, `apricot bridge serve --sim` on
//! loopback). Needs tmux (`.ci/run` installs it).

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use crate::common::temp;
use temp::temp_dir;

struct Tmux {
    name: String,
}

impl Tmux {
    fn start(name: &str, args: &[&str]) -> Tmux {
        Tmux::start_with(name, &[], args)
    }

    /// The log file of session `name` (as `start` was given it).
    fn log(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("{name}-{}.log", std::process::id()))
    }

    /// `start`, with `env` (NAME=value) set for the console.
    fn start_with(name: &str, env: &[&str], args: &[&str]) -> Tmux {
        let bin = env!("CARGO_BIN_EXE_apricot");
        // Logs go to a temporary file, never to the tester's home.
        let log = Tmux::log(name);
        let name = format!("{name}-{}", std::process::id());
        let _ = Command::new("tmux").args(["kill-session", "-t", &name]).output();
        let env = if env.is_empty() { String::new() } else { format!("env {} ", env.join(" ")) };
        // The console's log flag; the other commands log to standard error.
        let log =
            if args.first() == Some(&"tui") { vec!["--log".to_string(), log.display().to_string()] } else { vec![] };
        let cmd = std::iter::once(format!("{env}{bin}"))
            .chain(args.iter().map(|a| a.to_string()))
            .chain(log)
            .collect::<Vec<_>>()
            .join(" ");
        let ok = Command::new("tmux")
            .args([
                "new-session",
                "-d",
                "-s",
                &name,
                "-x",
                "120",
                "-y",
                "40",
                &format!("{cmd}; echo exit status $?; sleep 60"),
            ])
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

    /// Types `text` as it is (spaces and all), not as key names.
    fn type_text(&self, text: &str) {
        Command::new("tmux").args(["send-keys", "-t", &self.name, "-l", text]).status().unwrap();
    }

    /// Waits until the screen shows `text`, and returns the screen.
    fn wait_for(&self, text: &str) -> String {
        self.wait_until(&format!("{text:?}"), |s| s.contains(text))
    }

    /// Waits until the screen is one that `ok` accepts (`what` says what it waits for), and
    /// returns it. A screen caught half redrawn is simply read again.
    fn wait_until(&self, what: &str, ok: impl Fn(&str) -> bool) -> String {
        let start = Instant::now();
        loop {
            let s = self.screen();
            if ok(&s) {
                return s;
            }
            assert!(start.elapsed() < Duration::from_secs(20), "waited for {what}; the screen shows:\n{s}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Makes the window `width`×`height`, as an operator dragging its corner would.
    fn resize(&self, width: u16, height: u16) {
        let (w, h) = (width.to_string(), height.to_string());
        let ok = Command::new("tmux").args(["resize-window", "-t", &self.name, "-x", &w, "-y", &h]).status().unwrap();
        assert!(ok.success());
    }

    /// Waits until the session's log file holds `text`, and returns the log.
    fn wait_for_log(name: &str, text: &str) -> String {
        let start = Instant::now();
        loop {
            let log = std::fs::read_to_string(Tmux::log(name)).unwrap_or_default();
            if log.contains(text) {
                return log;
            }
            assert!(start.elapsed() < Duration::from_secs(20), "waited for {text:?} in the log:\n{log}");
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

/// Answers yes to every question until the engine stops.
fn answer_yes_until_stopped(t: &Tmux) {
    answer_until_stopped(t, "y");
}

/// Answers `key` to every question until the engine stops.
fn answer_until_stopped(t: &Tmux, key: &str) {
    t.wait_for("Question 1");
    let mut asked = 0;
    while !t.screen().contains("Stopped after") {
        assert!(asked < 12, "never stopped:\n{}", t.screen());
        t.keys(key);
        asked += 1;
        // The next question, or the stop.
        let start = Instant::now();
        while !(t.screen().contains(&format!("Question {}", asked + 1)) || t.screen().contains("Stopped after")) {
            assert!(start.elapsed() < Duration::from_secs(20), "stuck after answer {asked}:\n{}", t.screen());
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

#[test]
fn an_operator_answers_accepts_and_watches_the_robot_finish() {
    let j = journal("accept");
    let t = Tmux::start("apricot-accept", &["tui", "--robot-step-ms", "30", "--journal", j.to_str().unwrap()]);
    answer_yes_until_stopped(&t);
    let s = t.wait_for("plan ready");
    assert!(s.contains("[a] accept"), "{s}");
    t.keys("a");
    let s = t.wait_for("✓ the robot placed all");
    assert!(s.contains("robot: every placement done"), "{s}");
    assert!(s.contains("✓ 1."), "the plan list marks placed objects:\n{s}");
    // n starts the bundled set's next case: a new session, its journal written afresh.
    assert!(s.contains("[n] next") && s.contains("next: n starts case 1 (2 of 100 in the bundled set)"), "{s}");
    t.keys("n");
    t.wait_for("Demonstrations (case 1)");
    t.wait_for("Question 1");
    t.wait_for("robot: the simulator starts again");
    let saved = std::fs::read_to_string(&j).unwrap();
    assert!(saved.contains("\"bundled_id\": \"1\""), "{saved}");
    t.keys("n");
    t.wait_for("1 asked");
    t.keys("q");
    t.wait_for("exit status 0");
    // --resume brings back that case (not the set's first) with its answer.
    let t = Tmux::start("apricot-accept-resume", &["tui", "--resume", "--journal", j.to_str().unwrap()]);
    t.wait_for("Demonstrations (case 1)");
    let s = t.wait_for("1 asked");
    assert_eq!(s.matches(" no: ").count(), 1, "the answer is back:\n{s}");
    t.keys("q");
    t.wait_for("exit status 0");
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
    t.keys("n");
    let before = t.wait_for("Question 3");
    t.kill();
    let saved = std::fs::read_to_string(&j).expect("the journal was written");
    assert_eq!(saved.matches("\"no\"").count(), 2, "{saved}");

    let mut resumed_args = args.to_vec();
    resumed_args.push("--resume");
    let t = Tmux::start("apricot-resume", &resumed_args);
    let after = t.wait_for("Question 3");
    assert!(after.contains("Q1 no: ") && after.contains("Q2 no: "), "the transcript is back:\n{after}");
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
    let t = Tmux::start("apricot-ahead", &["tui", "--max-questions", "10", "--journal", j.to_str().unwrap()]);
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
    // At most 10 questions: what was typed past the stop is said, not lost.
    t.wait_for(&format!("{} answers typed ahead were not used", 12 - asked));
    t.keys("q");
    std::fs::remove_file(&j).ok();
}

#[test]
fn plain_mode_warns_that_answers_are_not_saved_before_the_first_question() {
    // A journal under a regular file can never be written, whoever runs the test.
    let blocker = std::env::temp_dir().join(format!("apricot-e2e-blocker-{}", std::process::id()));
    std::fs::write(&blocker, "").unwrap();
    let log = blocker.with_extension("log");
    let journal = blocker.join("journal.json");
    let args = ["--journal", journal.to_str().unwrap(), "--log", log.to_str().unwrap()];
    let (_, out, _) = plain_in(&std::env::temp_dir(), &args, "n\n");
    let warning = out.find("answers are not being saved").unwrap_or_else(|| panic!("no warning:\n{out}"));
    let first = out.find("Q1:").unwrap_or_else(|| panic!("no question:\n{out}"));
    assert!(warning < first, "the warning comes before the first question:\n{out}");
    assert!(out[..warning].contains(journal.to_str().unwrap()), "it names the journal:\n{out}");
    assert_eq!(out.matches("answers are not being saved").count(), 1, "said once:\n{out}");
    std::fs::remove_file(&blocker).ok();
    std::fs::remove_file(&log).ok();
}

#[test]
fn plain_mode_says_an_unfinished_journal_was_found_and_takes_f_or_q_first() {
    let j = journal("found-plain");
    let log = j.with_extension("log");
    let earlier = r#"{"case": "", "scenario": 0, "answers": ["no", "no"]}"#;
    std::fs::write(&j, earlier).unwrap();
    let args = ["--journal", j.to_str().unwrap(), "--log", log.to_str().unwrap()];
    // Input ends before f or q: the journal is kept as it was.
    let (ok, out, err) = plain_in(&std::env::temp_dir(), &args, "y\n");
    assert!(ok && out.contains("did not finish (case (the bundled one), scenario 0: 2 answers"), "{out}");
    assert!(out.contains("[f/q]") && out.contains("'y' does nothing now"), "{out}");
    assert!(err.contains("is kept: `apricot tui --resume` brings it back"), "{err}");
    assert_eq!(std::fs::read_to_string(&j).unwrap(), earlier);
    // f, then an answer: this session writes over it.
    let (ok, out, _) = plain_in(&std::env::temp_dir(), &args, "f\ny\n");
    assert!(ok && out.contains("writes over the unfinished one"), "{out}");
    let journal: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(journal["answers"], serde_json::json!(["yes"]), "{journal}");
    std::fs::remove_file(&j).ok();
    std::fs::remove_file(&log).ok();
}

#[test]
fn plain_mode_takes_whole_words_and_yellow_answers_nothing() {
    let j = journal("plain-words");
    let log = j.with_extension("log");
    let args = ["--journal", j.to_str().unwrap(), "--log", log.to_str().unwrap()];
    // `yellow` starts with y but is no answer: it is told what the console accepts, nothing acts.
    let (ok, out, _) = plain_in(&std::env::temp_dir(), &args, "yellow\n");
    assert!(ok && out.contains("'yellow' is not a key or word here; this accepts y/yes, n/no"), "{out}");
    assert!(out.contains("Q1:") && !out.contains("Q1 yes") && !out.contains("Q2:"), "nothing answered:\n{out}");
    // `YES` is a whole word: it answers. ` no ` is one too, but means nothing at the plan.
    let j2 = journal("plain-words-2");
    let args = ["--journal", j2.to_str().unwrap(), "--log", log.to_str().unwrap()];
    let (ok, out, _) = plain_in(&std::env::temp_dir(), &args, "YES\n no \n");
    assert!(ok && out.contains("Q1 yes:") && !out.contains("is not a key or word"), "{out}");
    assert!(out.contains("accept the plan?") && out.contains("'no' does nothing now"), "{out}");
    std::fs::remove_file(&j).ok();
    std::fs::remove_file(&j2).ok();
    std::fs::remove_file(&log).ok();
}

/// Runs the console line by line in `dir` with `input`; returns its exit status, output and errors.
fn plain_in(dir: &std::path::Path, args: &[&str], input: &str) -> (bool, String, String) {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["tui", "--plain"])
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn a_session_resumes_from_another_folder_and_a_moved_or_changed_case_is_named() {
    let root = std::env::temp_dir().join(format!("apricot-e2e-where-{}", std::process::id()));
    let (work, elsewhere) = (root.join("work"), root.join("elsewhere"));
    std::fs::create_dir_all(&work).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    let shipped = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json")).unwrap();
    std::fs::write(work.join("cases.json"), &shipped).unwrap();
    let journal = root.join("journal.json");
    let log = root.join("console.log");
    let common = ["--journal", journal.to_str().unwrap(), "--log", log.to_str().unwrap()];
    let with = |extra: &[&'static str]| -> Vec<String> {
        extra.iter().map(|s| s.to_string()).chain(common.iter().map(|s| s.to_string())).collect()
    };
    let run = |dir: &std::path::Path, args: Vec<String>| {
        plain_in(dir, &args.iter().map(String::as_str).collect::<Vec<_>>(), "n\n")
    };
    // Started with a relative path, answered once.
    let (ok, _, err) = run(&work, with(&["--case", "cases.json:3"]));
    assert!(ok, "{err}");
    // Resumed from another folder: the same case, the answer replayed.
    let (ok, out, err) = run(&elsewhere, with(&["--resume"]));
    assert!(ok && out.contains("Q1 no: "), "{out}\n{err}");
    // Another case of the file changed: still the same case, still resumes.
    let mut cases: serde_json::Value = serde_json::from_str(&shipped).unwrap();
    let reverse = |cases: &mut serde_json::Value, id: &str| {
        let objects = cases[id]["scenarios"][0]["objects_to_put_away"].as_array_mut().unwrap();
        objects.reverse();
    };
    reverse(&mut cases, "4");
    std::fs::write(work.join("cases.json"), cases.to_string()).unwrap();
    let (ok, _, err) = run(&elsewhere, with(&["--resume"]));
    assert!(ok, "{err}");
    // The case itself changed: said, naming the journal, and nothing is replayed.
    reverse(&mut cases, "3");
    std::fs::write(work.join("cases.json"), cases.to_string()).unwrap();
    let (ok, out, err) = run(&elsewhere, with(&["--resume"]));
    assert!(!ok && err.contains(journal.to_str().unwrap()) && err.contains("changed"), "{out}\n{err}");
    // The file moved away: said, naming the journal and where the case was.
    std::fs::rename(work.join("cases.json"), root.join("moved.json")).unwrap();
    let (ok, out, err) = run(&elsewhere, with(&["--resume"]));
    assert!(!ok && err.contains(journal.to_str().unwrap()) && err.contains("cases.json:3"), "{out}\n{err}");
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn an_unfinished_journal_found_at_start_is_said_and_kept_until_the_operator_says() {
    let j = journal("found");
    let args = ["tui", "--journal", j.to_str().unwrap()];
    // A session that did not finish: two answers, then q at the third question.
    let t = Tmux::start("apricot-found-first", &args);
    t.wait_for("Question 1");
    t.keys("n");
    t.wait_for("Question 2");
    t.keys("n");
    t.wait_for("Question 3");
    t.keys("q");
    t.wait_for("exit status 0");
    let saved = std::fs::read_to_string(&j).unwrap();
    // A plain start says so, with how to resume, and takes no answer meanwhile.
    let t = Tmux::start("apricot-found", &args);
    let s = t
        .wait_until("the box, whole", |s| s.contains("Unfinished session found") && s.contains("[q] quit, keeping it"));
    assert!(s.contains("2 answers") && s.contains("apricot tui --resume"), "{s}");
    t.keys("y");
    t.keys("n");
    t.keys("q");
    let s = t.wait_for("exit status 0");
    assert!(s.contains("is kept: `apricot tui --resume` brings it back"), "{s}");
    assert_eq!(std::fs::read_to_string(&j).unwrap(), saved, "the journal is as it was");
    // --resume takes it up: no box.
    let t = Tmux::start("apricot-found-resume", &["tui", "--resume", "--journal", j.to_str().unwrap()]);
    let s = t.wait_for("Question 3");
    assert!(!s.contains("Unfinished session found"), "{s}");
    t.keys("q");
    t.wait_for("exit status 0");
    // f starts afresh: this session's first answer writes over it.
    let t = Tmux::start("apricot-found-afresh", &args);
    t.wait_for("Unfinished session found");
    t.keys("f");
    t.wait_until("the box closed", |s| s.contains("Question 1") && !s.contains("Unfinished session found"));
    t.keys("y");
    t.wait_for("1 asked");
    t.keys("q");
    t.wait_for("exit status 0");
    let journal: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(journal["answers"], serde_json::json!(["yes"]), "{journal}");
    std::fs::remove_file(&j).ok();
}

#[test]
fn ctrl_c_ends_the_console_and_the_picker_as_an_interrupt() {
    let j = journal("ctrl-c");
    let t = Tmux::start("apricot-ctrl-c", &["tui", "--journal", j.to_str().unwrap()]);
    t.wait_for("Question 1");
    t.keys("C-c");
    t.wait_for("exit status 130");
    let cases = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json");
    let t = Tmux::start("apricot-ctrl-c-picker", &["tui", "--case", cases, "--journal", j.to_str().unwrap()]);
    t.wait_for("Enter open");
    t.keys("End");
    t.wait_for("▶   99");
    t.keys("C-c");
    t.wait_for("exit status 130");
    std::fs::remove_file(&j).ok();
}

#[test]
fn the_picker_filters_with_slash_and_takes_no_key_but_q_when_too_small() {
    let j = journal("picker-filter");
    let cases = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json");
    let t = Tmux::start("apricot-picker-filter", &["tui", "--case", cases, "--journal", j.to_str().unwrap()]);
    t.wait_for("Enter open");
    t.keys("/");
    t.wait_for("Enter keep the filter");
    // Letters go to the filter, q and n too.
    t.type_text("general cabbage");
    let s = t.wait_for("of 100 cases · filter /general cabbage");
    let listed: Vec<&str> = s.lines().filter(|l| l.contains("put away:")).collect();
    assert!(!listed.is_empty(), "{s}");
    assert!(listed.iter().all(|l| l.contains("general_location") && l.contains("cabbage")), "{s}");
    t.keys("Enter");
    t.wait_for("Esc clear the filter");
    // Too small: a status line, and j and Enter are dropped.
    t.resize(40, 10);
    t.wait_until("the picker's status line", |s| s.contains("case picker") && s.contains("q = quit"));
    t.keys("j");
    t.keys("Enter");
    t.resize(120, 40);
    let s = t.wait_for("of 100 cases · filter /general cabbage");
    assert!(s.lines().find(|l| l.contains('▶')).is_some_and(|l| *l == *listed[0]), "nothing moved:\n{s}");
    // j moves among the cases shown; Enter opens the one chosen.
    t.keys("j");
    let s = t.wait_until("the second case chosen", |s| s.lines().any(|l| l.contains('▶') && *l != *listed[0]));
    let chosen = s.lines().find(|l| l.contains('▶')).unwrap();
    let id = chosen.split_whitespace().nth(1).unwrap().to_string();
    assert!(listed.iter().any(|l| l.contains(&format!(" {id} "))), "{chosen}");
    t.keys("Enter");
    t.wait_for(&format!("Demonstrations (case {id})"));
    t.keys("C-c");
    t.wait_for("exit status 130");
    std::fs::remove_file(&j).ok();
}

/// In the case editor: adds `name` (typed into the catalog's filter) on the half-shelf at
/// `downs` shelves below the top on `side` ("Left" or "Right"), with `key` ("Enter": already
/// there; "p": put away), and waits for the editor to say it was placed.
fn add(t: &Tmux, name: &str, side: &str, downs: usize, key: &str, done: &str) {
    t.keys("a");
    t.wait_for("Catalog: type to filter");
    t.type_text(name);
    t.wait_for(&format!("filter: {name}▏"));
    t.keys("Enter");
    t.wait_for(&format!("Where does {name} go?"));
    for k in ["Up", "Up", side].into_iter().chain(std::iter::repeat_n("Down", downs)) {
        t.keys(k);
    }
    t.keys(key);
    t.wait_for(done);
}

#[test]
fn an_operator_builds_a_case_in_the_editor_saves_it_and_answers_a_question_about_it() {
    let dir = temp_dir("e2e-editor");
    let file = dir.join("my-fridge.json");
    let j = journal("editor");
    let t = Tmux::start("apricot-editor", &["tui", "--new", file.to_str().unwrap(), "--journal", j.to_str().unwrap()]);
    t.wait_for("Nothing here yet");
    add(&t, "apple", "Left", 0, "Enter", "✓ apple on the left side of the top shelf at x = 0: already there");
    add(
        &t,
        "whole milk",
        "Right",
        1,
        "p",
        "✓ whole milk on the right side of the middle shelf at x = 0.5: put away (number 1)",
    );
    add(&t, "ketchup", "Left", 2, "p", "✓ ketchup on the left side of the bottom shelf at x = 0: put away (number 2)");
    t.keys("Tab");
    t.wait_for("Demo 2: 0 objects");
    add(&t, "pear", "Left", 0, "Enter", "✓ pear on the left side of the top shelf at x = 0: already there");
    add(
        &t,
        "yogurt",
        "Right",
        1,
        "p",
        "✓ yogurt on the right side of the middle shelf at x = 0.5: put away (number 1)",
    );
    add(&t, "mustard", "Left", 2, "p", "✓ mustard on the left side of the bottom shelf at x = 0: put away (number 2)");
    t.keys("Tab");
    t.wait_for("Fridge to solve: 0 objects");
    add(&t, "orange", "Left", 0, "Enter", "✓ orange on the left side of the top shelf at x = 0: already there");
    add(&t, "cheese block", "Left", 0, "p", "✓ cheese block: to put away (number 1)");
    add(&t, "hot sauce", "Left", 0, "p", "✓ hot sauce: to put away (number 2)");
    let s = t.wait_for("Fridge to solve: 1 object, 2 to put away");
    assert!(s.contains("unsaved"), "{s}");
    t.keys("w");
    t.wait_for("reads back the same with");
    // What was saved is a case the project's loader reads, without type or answer key: the
    // file the editor's own test pins (and the schema test checks).
    assert_eq!(std::fs::read_to_string(&file).unwrap(), include_str!("data/editor-case.json"));
    let cases = apricot::dataset::load(&file, apricot::fridge::Home::paper()).unwrap();
    assert_eq!((cases.len(), cases[0].id.as_str(), cases[0].gt_preference.as_deref()), (1, "1", None));
    let demo = &cases[0].demonstrations[0];
    assert_eq!((demo.initial.total(), demo.final_state.total(), demo.objects_to_put_away.len()), (1, 3, 2));
    // Learning starts on it in the same console, and a question about it is answered.
    t.keys("Enter");
    let s = t.wait_for("Question 1");
    assert!(s.contains("Demonstrations (case 1)") && s.contains("+whole milk"), "{s}");
    t.keys("n");
    t.wait_for("1 asked");
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(saved["answers"], serde_json::json!(["no"]), "{saved}");
    assert!(saved["case"].as_str().unwrap().ends_with("my-fridge.json:1"), "{saved}");
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_file(&j).ok();
}

#[test]
fn the_editor_asks_before_losing_changes_ctrl_c_opens_a_box_and_the_autosave_is_offered_back() {
    let dir = temp_dir("e2e-editor-quit");
    let file = dir.join("unsaved.json");
    let j = journal("editor-quit");
    let args = ["tui", "--new", file.to_str().unwrap(), "--journal", j.to_str().unwrap()];
    let t = Tmux::start("apricot-editor-quit", &args);
    t.wait_for("Nothing here yet");
    add(&t, "apple", "Left", 0, "Enter", "✓ apple on the left side of the top shelf at x = 0: already there");
    t.keys("q");
    t.wait_for("Quit without saving?");
    t.keys("n");
    t.wait_for("a add");
    t.keys("q");
    t.wait_for("Quit without saving?");
    t.keys("y");
    t.wait_for("exit status 0");
    assert!(!file.exists(), "nothing was written");
    let kept = dir.join("unsaved.json.autosave.json");
    assert!(!kept.exists(), "quitting without saving loses the autosave too");
    // Nothing unsaved: Ctrl-C ends the editor at once, as an interrupt.
    let t = Tmux::start("apricot-editor-ctrl-c", &args);
    t.wait_for("Nothing here yet");
    t.keys("a");
    t.wait_for("Catalog: type to filter");
    t.keys("C-c");
    t.wait_for("exit status 130");
    // With unsaved changes, Ctrl-C opens the box; a second one quits with 130, keeping them.
    let t = Tmux::start("apricot-editor-ctrl-c-box", &args);
    t.wait_for("Nothing here yet");
    add(&t, "apple", "Left", 0, "Enter", "✓ apple on the left side of the top shelf at x = 0: already there");
    t.keys("C-c");
    t.wait_until("the quit box, whole", |s| s.contains("Quit without saving?") && s.contains("[n/Esc] keep editing"));
    t.keys("n");
    t.wait_until("the box closed", |s| !s.contains("Quit without saving?") && s.contains("a add"));
    t.keys("C-c");
    t.wait_for("Ctrl-C again quits");
    t.keys("C-c");
    let s = t.wait_for("exit status 130");
    assert!(s.contains("the unsaved case is kept in") && kept.exists(), "{s}");
    assert!(!file.exists(), "nothing was saved");
    // The next editor on the file offers the case back; r restores it.
    let t = Tmux::start("apricot-editor-restore", &args);
    t.wait_until("the restore box", |s| s.contains("Restore the unsaved case?") && s.contains("[r] restore it"));
    t.keys("r");
    t.wait_for("restored case 1 from");
    t.wait_for("apple → left side of the top shelf");
    t.keys("q");
    t.wait_for("Quit without saving?");
    t.keys("y");
    t.wait_for("exit status 0");
    assert!(!kept.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_picker_opens_the_editor_on_its_file_for_a_new_case() {
    let dir = temp_dir("e2e-editor-picker");
    let file = dir.join("cases.json");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json"), &file).unwrap();
    let j = journal("editor-picker");
    let t = Tmux::start(
        "apricot-editor-picker",
        &["tui", "--case", file.to_str().unwrap(), "--journal", j.to_str().unwrap()],
    );
    t.wait_for("n new case");
    t.keys("n");
    // The file's ids end at 99: the new case is the next.
    t.wait_for("✎ case 100 → ");
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_file_the_editor_could_not_save_to_is_refused_with_its_name_before_any_editing() {
    let dir = temp_dir("e2e-editor-bad");
    let log = dir.join("console.log");
    let not_json = dir.join("notes.json");
    std::fs::write(&not_json, "my shopping list").unwrap();
    let missing = dir.join("no-such-folder").join("case.json");
    let fine = dir.join("fine.json");
    let cases =
        [(&dir, "folder"), (&missing, "cannot create"), (&not_json, "malformed JSON"), (&fine, "needs a terminal")];
    for (file, why) in cases {
        let args = ["--new", file.to_str().unwrap(), "--log", log.to_str().unwrap()];
        let (ok, out, err) = plain_in(&dir, &args, "");
        assert!(!ok && err.contains(file.to_str().unwrap()) && err.contains(why), "{out}\n{err}");
    }
    assert_eq!(std::fs::read_to_string(&not_json).unwrap(), "my shopping list");
    assert!(!fine.exists(), "the check leaves no file behind");
    std::fs::remove_dir_all(&dir).ok();
}

/// Builds the smallest case the editor saves (one object put away in each demonstration, one to
/// put away in the fridge to solve), saves it and goes on with it (Enter).
fn build_and_go_on(t: &Tmux) {
    t.wait_for("Nothing here yet");
    add(
        t,
        "whole milk",
        "Right",
        1,
        "p",
        "✓ whole milk on the right side of the middle shelf at x = 0.5: put away (number 1)",
    );
    t.keys("Tab");
    t.wait_for("Demo 2: 0 objects");
    add(t, "yogurt", "Right", 1, "p", "✓ yogurt on the right side of the middle shelf at x = 0.5: put away (number 1)");
    t.keys("Tab");
    t.wait_for("Fridge to solve: 0 objects");
    add(t, "cheese block", "Left", 0, "p", "✓ cheese block: to put away (number 1)");
    t.keys("w");
    t.wait_for("reads back the same with");
    t.keys("Enter");
}

#[test]
fn plan_new_plans_for_the_case_built_in_the_editor() {
    let dir = temp_dir("e2e-plan-new");
    let file = dir.join("mine.json");
    let t = Tmux::start("apricot-plan-new", &["plan", "--new", file.to_str().unwrap()]);
    build_and_go_on(&t);
    let s = t.wait_for("exit status 0");
    assert!(s.contains("case 1 (unlabelled), scenario 0") && s.contains("preference (auto): "), "{s}");
    assert!(s.contains("cheese block") && s.contains("every object fits"), "{s}");
    assert_eq!(apricot::dataset::load(&file, apricot::fridge::Home::paper()).unwrap().len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn learn_new_learns_from_the_case_built_in_the_editor_asking_the_operator() {
    let dir = temp_dir("e2e-learn-new");
    let file = dir.join("mine.json");
    let f = file.to_str().unwrap();
    let args = ["learn", "--new", f, "--user", "interactive", "--epsilon", "0", "--max-questions", "1"];
    let t = Tmux::start("apricot-learn-new", &args);
    build_and_go_on(&t);
    let s = t.wait_for("[y/n/s]");
    assert!(s.contains("case 1 (unlabelled), scenario 0: put away cheese block"), "{s}");
    t.type_text("yes");
    t.keys("Enter");
    let s = t.wait_for("exit status 0");
    assert!(s.contains("Q1: ") && s.contains("answer: yes") && s.contains("pickandplace(cheese block, "), "{s}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `apricot bridge serve --sim` on a free loopback port, ended with the test.
struct Bridge {
    child: std::process::Child,
    url: String,
}

impl Bridge {
    fn serve(token: &str, args: &[&str]) -> Bridge {
        use std::io::BufRead;
        let mut child = Command::new(env!("CARGO_BIN_EXE_apricot"))
            .args(["bridge", "serve", "--sim", "--addr", "127.0.0.1:0"])
            .args(args)
            .env("APRICOT_BRIDGE_TOKEN", token)
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let mut line = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).unwrap();
        let url = line.trim().rsplit(' ').next().unwrap_or_default().to_string();
        assert!(url.starts_with("http://127.0.0.1:"), "{line}");
        Bridge { child, url }
    }
}

impl Drop for Bridge {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn a_person_who_changes_the_fridge_mid_plan_is_seen_and_the_rest_replanned_through_the_bridge() {
    let dir = temp_dir("e2e-bridge");
    let script = dir.join("person.json");
    // After the robot's second placement a person takes the mango out.
    std::fs::write(&script, r#"{"disturbances": [{"after_actions": 2, "remove": ["mango"]}]}"#).unwrap();
    let token = "e2e-token-51c2";
    let bridge = Bridge::serve(token, &["--step-ms", "300", "--script", script.to_str().unwrap()]);
    let j = dir.join("journal.json");
    let t = Tmux::start_with(
        "apricot-bridge",
        &[&format!("APRICOT_BRIDGE_TOKEN={token}")],
        &["tui", "--robot", &bridge.url, "--journal", j.to_str().unwrap()],
    );
    answer_yes_until_stopped(&t);
    t.wait_for("[a] accept");
    t.keys("a");
    let s = t.wait_for("robot working");
    assert!(s.contains("[e] E-STOP") && s.contains("[c] cancel plan"), "the robot's keys are offered:\n{s}");
    t.wait_for("robot: the fridge changed: removed mango");
    t.wait_for("replanned: ");
    let s = t.wait_for("✓ the robot placed all");
    assert!(s.contains("Shelf map: 6 of 6 placed"), "{s}");
    let log = std::fs::read_to_string(Tmux::log("apricot-bridge")).unwrap();
    for line in [
        "robot: the fridge changed: removed mango",
        "replanning the 4 objects left",
        "replanned: ",
        "robot: every placement done",
    ] {
        assert!(log.contains(line), "{line}:\n{log}");
    }
    // The journal holds every placement the robot finished.
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(saved["placed"].as_array().map(Vec::len), Some(6), "{saved}");
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_dir_all(&dir).ok();
}

/// What the bridge at `url` says now: its plans and whether its e-stop is latched.
fn bridge_state(url: &str, token: &str) -> (Vec<apricot::bridge::PlanStatus>, bool) {
    use apricot::bridge::RobotBridge;
    use apricot::bridge::client::{HttpBridge, Patience};
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    runtime.block_on(async {
        let b = HttpBridge::new(url, Some(token.to_string()), Patience::default()).unwrap();
        (b.plans(None).await.unwrap(), b.estopped().await.unwrap())
    })
}

/// The journal's placements, and the plan it names as running (if any).
fn journaled(j: &std::path::Path) -> (usize, Option<String>) {
    let saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(j).unwrap()).unwrap();
    let placed = saved["placed"].as_array().map_or(0, Vec::len);
    (placed, saved["running"]["plan"].as_str().map(str::to_string))
}

/// How many of the plan's actions the robot finished.
fn succeeded(plan: &apricot::bridge::PlanStatus) -> usize {
    plan.actions.iter().filter(|a| a.state == apricot::bridge::ActionState::Succeeded).count()
}

/// A console on a bridge (`--step-ms` per action) whose robot is working on its plan, with the
/// quit box open.
fn quitting_while_working(name: &str, dir: &std::path::Path, token: &str, keys: &[&str]) -> (Bridge, Tmux) {
    let bridge = Bridge::serve(token, &["--step-ms", "400"]);
    let j = dir.join(format!("{name}.json"));
    let t = Tmux::start_with(
        name,
        &[&format!("APRICOT_BRIDGE_TOKEN={token}")],
        &["tui", "--robot", &bridge.url, "--journal", j.to_str().unwrap()],
    );
    t.wait_for("robot ✓ sim");
    answer_yes_until_stopped(&t);
    t.wait_for("[a] accept");
    t.keys("a");
    t.wait_for("(1 of 6)");
    for k in keys {
        t.keys(k);
    }
    (bridge, t)
}

#[test]
fn quitting_while_the_robot_works_cancels_after_the_action_and_the_journal_has_what_was_placed() {
    let dir = temp_dir("e2e-quit-cancel");
    let token = "e2e-token-quit-cancel";
    let (bridge, t) = quitting_while_working("apricot-quit-cancel", &dir, token, &["q"]);
    let s = t.wait_for("Quit while the robot works?");
    for choice in ["[c] cancel after this action, then quit", "[e] e-stop now, then quit", "[l] leave it running"] {
        assert!(s.contains(choice), "{choice}:\n{s}");
    }
    t.keys("c");
    t.wait_for("exit status 0");
    let (plans, estopped) = bridge_state(&bridge.url, token);
    assert_eq!(plans.len(), 1);
    assert_eq!(plans[0].state, apricot::bridge::PlanState::Cancelled, "{plans:?}");
    assert!(!estopped);
    // Every placement the robot finished, the one under way at the quit too, is in the journal.
    let (placed, running) = journaled(&dir.join("apricot-quit-cancel.json"));
    assert!((2..6).contains(&placed), "{placed}");
    assert_eq!((placed, running), (succeeded(&plans[0]), None));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ctrl_c_twice_while_the_robot_works_stops_it_then_quits_as_an_interrupt() {
    let dir = temp_dir("e2e-quit-estop");
    let token = "e2e-token-quit-estop";
    let (bridge, t) = quitting_while_working("apricot-quit-estop", &dir, token, &["C-c"]);
    t.wait_for("Quit while the robot works?");
    t.keys("C-c");
    t.wait_for("exit status 130");
    let (plans, estopped) = bridge_state(&bridge.url, token);
    assert!(estopped, "the e-stop is latched at the bridge");
    assert_eq!(plans[0].state, apricot::bridge::PlanState::Cancelled, "{plans:?}");
    let log = std::fs::read_to_string(Tmux::log("apricot-quit-estop")).unwrap();
    assert!(log.contains("EMERGENCY STOP sent; quitting once the robot has stopped"), "{log}");
    assert!(log.contains("the emergency stop halted it while it put away"), "{log}");
    let (placed, running) = journaled(&dir.join("apricot-quit-estop.json"));
    assert_eq!((placed, running), (succeeded(&plans[0]), None));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_plan_left_running_is_followed_by_the_resumed_console_to_its_end() {
    let dir = temp_dir("e2e-quit-leave");
    let token = "e2e-token-quit-leave";
    let (bridge, t) = quitting_while_working("apricot-quit-leave", &dir, token, &["q"]);
    t.wait_for("[l] leave it running");
    t.keys("l");
    t.wait_for("exit status 0");
    let j = dir.join("apricot-quit-leave.json");
    let (placed, running) = journaled(&j);
    let plans = bridge_state(&bridge.url, token).0;
    assert_eq!(running.as_deref(), Some(plans[0].id.as_str()), "the journal names the plan left running");
    assert!(placed < 6);
    // The resumed console follows that plan (it sends no other) and journals what it placed.
    let t = Tmux::start_with(
        "apricot-quit-leave-resume",
        &[&format!("APRICOT_BRIDGE_TOKEN={token}")],
        &["tui", "--robot", &bridge.url, "--journal", j.to_str().unwrap(), "--resume"],
    );
    t.wait_for("robot: following plan apricot-");
    let s = t.wait_for("✓ the robot placed all");
    assert!(s.contains("Shelf map: 6 of 6 placed"), "{s}");
    let plans = bridge_state(&bridge.url, token).0;
    assert_eq!(plans.len(), 1, "no second plan was sent: {plans:?}");
    assert_eq!(journaled(&j), (6, None));
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_wrong_token_or_no_bridge_is_said_at_start_before_any_question_is_answered() {
    let bridge = Bridge::serve("e2e-token-right", &[]);
    let t = Tmux::start_with(
        "apricot-wrong-token",
        &["APRICOT_BRIDGE_TOKEN=e2e-token-wrong"],
        &["tui", "--robot", &bridge.url, "--journal", journal("wrong-token").to_str().unwrap()],
    );
    let s = t.wait_for("robot ✗ token refused");
    assert!(s.contains("refused the token"), "{s}");
    t.wait_for("Question 1");
    t.keys("q");
    t.wait_for("exit status 0");
    // Nothing listening: said as unreachable, with what to do.
    let free = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let url = format!("http://{free}");
    let t = Tmux::start_with(
        "apricot-no-bridge",
        &["APRICOT_BRIDGE_TOKEN=e2e-token-wrong"],
        &["tui", "--robot", &url, "--journal", journal("no-bridge").to_str().unwrap()],
    );
    t.wait_for("robot ✗ unreachable");
    // Accepting anyway says it is connecting, not that the robot works.
    answer_yes_until_stopped(&t);
    t.wait_for("[a] accept");
    t.keys("a");
    t.wait_for("connecting (try");
    // Ctrl-C asks; again sends the e-stop and waits for it; a third quits without waiting.
    t.keys("C-c");
    t.wait_for("Quit while the robot works?");
    t.keys("C-c");
    // (Unless the plan's own tries gave up first, which ends the wait by itself.)
    let start = Instant::now();
    while !t.screen().contains("exit status 130") {
        if t.screen().contains("quits when the robot has stopped") {
            t.keys("C-c");
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(20), "{}", t.screen());
        std::thread::sleep(Duration::from_millis(50));
    }
    t.wait_for("exit status 130");
}

#[test]
fn the_line_by_line_console_reads_e_while_the_robot_works() {
    let dir = temp_dir("e2e-plain-estop");
    let j = dir.join("journal.json");
    let args = ["--journal", j.to_str().unwrap(), "--robot-step-ms", "400"];
    // The answers, then `a` sends the plan, and `e` is read while the robot works.
    let (ok, out, err) = plain_in(&dir, &args, "y\ny\ny\ny\na\ne\n");
    assert!(ok, "{out}\n{err}");
    let sent = out.find("accepted: sending").unwrap_or_else(|| panic!("not sent:\n{out}"));
    let stop = out.find("robot: EMERGENCY STOP sent").unwrap_or_else(|| panic!("no e-stop:\n{out}"));
    assert!(sent < stop, "{out}");
    assert!(out.contains("robot: stopped (emergency-stopped) with "), "{out}");
    assert!(!out.contains("robot: every placement done"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Whether the help box's line for `key` (what it `does`) says it acts now; `None` if no line
/// of the screen is that key's.
fn acts_now(screen: &str, key: &str, does: &str) -> Option<bool> {
    let needle = format!(" {key:>7}  {does}");
    screen.lines().find(|l| l.contains(&needle)).map(|l| !l.contains("(not now)"))
}

/// Waits until help is open on `phase` with the keys of `now` marked as acting and those of
/// `not_now` marked as not, each a (key, what it does) pair; returns the screen.
fn help_shows(t: &Tmux, phase: &str, now: &[(&str, &str)], not_now: &[(&str, &str)]) -> String {
    let marked = |s: &str, keys: &[(&str, &str)], acts: bool| keys.iter().all(|(k, d)| acts_now(s, k, d) == Some(acts));
    t.wait_until(&format!("help on {phase}, {now:?} acting, {not_now:?} not"), |s| {
        s.contains(&format!("Keys now: {phase}")) && marked(s, now, true) && marked(s, not_now, false)
    })
}

/// How many rows of the help box list `key` (its keys right-aligned in their column).
fn help_rows_for(screen: &str, key: &str) -> usize {
    let lists = |cell: &str| cell.starts_with("  ") && cell.trim_start().starts_with(&format!("{key}  "));
    screen.lines().filter(|l| l.split('│').any(lists)).count()
}

#[test]
fn help_says_what_acts_at_each_phase_and_lists_each_key_once() {
    let j = journal("help");
    let t = Tmux::start("apricot-help", &["tui", "--robot-step-ms", "700", "--journal", j.to_str().unwrap()]);
    t.wait_for("Question 1");
    // Asking: the answers act; accepting does not.
    t.keys("?");
    let s = help_shows(&t, "asking", &[("y", "answer yes")], &[("a", "accept the plan")]);
    for key in ["c", "r", "s", "a", "n", "y", "Esc"] {
        assert_eq!(help_rows_for(&s, key), 1, "{key} once:\n{s}");
    }
    for group in ["Answering", "Plan", "Robot", "View"] {
        assert!(s.contains(&format!("│ {group} ")), "{group}:\n{s}");
    }
    // A key under help does nothing: y, pressed before Esc, has not answered once help is gone.
    t.keys("y");
    t.keys("Escape");
    let s = t.wait_until("help closed", |s| s.contains("[y] yes") && !s.contains("Keys now"));
    assert!(s.contains("0 asked"), "{s}");
    answer_yes_until_stopped(&t);
    // The plan is ready: accepting acts, answering does not.
    t.wait_for("[a] accept");
    t.keys("?");
    help_shows(&t, "plan ready", &[("a", "accept the plan")], &[("y", "answer yes")]);
    t.keys("Escape");
    t.wait_for("[a] accept");
    t.keys("a");
    // The robot works: the e-stop and cancel act.
    t.wait_for("robot working");
    t.keys("?");
    help_shows(&t, "robot working", &[("e", "emergency stop"), ("c", "cancel the robot's plan")], &[]);
    // Done, with the help still open: the next case acts, the e-stop no longer.
    help_shows(&t, "done", &[("n", "after a plan: the next scenario")], &[("e", "emergency stop")]);
    t.keys("Escape");
    t.wait_for("[n] next");
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_file(&j).ok();
}

#[test]
fn a_terminal_too_small_drops_every_key_but_e_q_and_ctrl_c_and_shows_the_robots_state() {
    // The plan ready at 40×10: a, y and u are dropped (a used to send the plan unseen); q,
    // pressed after them, quits at once, as it does when no robot works.
    let j = journal("small");
    let t = Tmux::start("apricot-small", &["tui", "--robot-step-ms", "1500", "--journal", j.to_str().unwrap()]);
    answer_yes_until_stopped(&t);
    t.wait_for("[a] accept");
    t.resize(40, 10);
    t.wait_until("the status line alone", |s| {
        s.contains("plan ready; robot idle") && s.contains("q = quit") && !s.contains("[a] accept")
    });
    for k in ["a", "y", "u", "?"] {
        t.keys(k);
    }
    t.keys("q");
    t.wait_for("exit status 0");
    let log = std::fs::read_to_string(Tmux::log("apricot-small")).unwrap();
    assert!(!log.contains("accepted: sending") && !log.contains("undone"), "{log}");

    std::fs::remove_file(&j).ok();

    // The robot working at 40×10: its state and the e-stop show; c is dropped, e stops it.
    let t = Tmux::start("apricot-small-e", &["tui", "--robot-step-ms", "1500", "--journal", j.to_str().unwrap()]);
    answer_yes_until_stopped(&t);
    t.wait_for("[a] accept");
    t.keys("a");
    t.wait_for("robot working");
    t.resize(40, 10);
    t.wait_until("the robot's state and the e-stop", |s| s.contains("robot working") && s.contains("e = E-STOP"));
    t.keys("c");
    t.keys("e");
    t.wait_for("robot E-STOPPED");
    let log = Tmux::wait_for_log("apricot-small-e", "robot: EMERGENCY STOP sent");
    assert!(!log.contains("cancelling the plan"), "c was dropped:\n{log}");
    // Large again, the screen and its keys come back.
    t.resize(120, 40);
    t.wait_until("the full screen again", |s| s.contains("reset stop") && s.contains("E-STOPPED"));
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_file(&j).ok();

    // The case editor at 40×10: a does not open the catalog unseen, so the q after it quits.
    let dir = temp_dir("e2e-small-editor");
    let file = dir.join("case.json");
    let t = Tmux::start("apricot-small-editor", &["tui", "--new", file.to_str().unwrap()]);
    t.wait_for("Nothing here yet");
    t.resize(40, 10);
    t.wait_until("the editor's status line", |s| s.contains("no robot at work") && s.contains("q = quit"));
    for k in ["a", "Enter", "p", "Enter"] {
        t.keys(k);
    }
    t.keys("q");
    t.wait_for("exit status 0");
    assert!(!file.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_quit_box_outlives_the_robots_plan_and_its_n_keeps_the_console_on_this_case() {
    let j = journal("quit-box");
    let t = Tmux::start("apricot-quit-box", &["tui", "--robot-step-ms", "500", "--journal", j.to_str().unwrap()]);
    answer_yes_until_stopped(&t);
    t.wait_for("[a] accept");
    t.keys("a");
    t.wait_for("robot working");
    t.keys("q");
    t.wait_for("Quit while the robot works?");
    // The plan ends under the box: the box stays, saying so, with its keys.
    t.wait_until("the box saying the plan has ended", |s| {
        s.contains("The robot's plan has ended with 6 of 6 placed")
            && s.contains("[y/q] quit now  [n/Esc] keep working")
    });
    // Its n keeps the console on this case; it does not start the next.
    t.keys("n");
    Tmux::wait_for_log("apricot-quit-box", "not quitting");
    t.wait_until("the box closed on case 0", |s| {
        s.contains("[n] next") && s.contains("Demonstrations (case 0)") && !s.contains("Quit?")
    });
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_file(&j).ok();
}

/// The issue's bananas (tests/data/banana-case.json): one demonstration puts fruit on the right
/// side of the middle shelf, and three 0.2-wide bananas are to be put away. The operator says no
/// to every exception; the plan puts the two that fit on the learned place, and marks the third
/// with why it is elsewhere.
#[test]
fn the_console_plans_the_bananas_on_the_place_the_demonstration_showed() {
    let j = journal("bananas");
    let case = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/banana-case.json");
    let t =
        Tmux::start("apricot-bananas", &["tui", "--case", case.to_str().unwrap(), "--journal", j.to_str().unwrap()]);
    answer_until_stopped(&t, "n");
    let s = t.wait_for("Plan (complete planner)");
    let on_mid_r = s
        .lines()
        .filter(|l| l.contains("banana → right side of the middle shelf") || l.contains("banana → mid R"))
        .count();
    assert_eq!(on_mid_r, 2, "{s}");
    assert_eq!(s.matches("⚠ no room on mid R").count(), 1, "{s}");
    assert!(s.contains("[a] accept"), "{s}");
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_file(&j).ok();
}

/// The rows of the pane whose title is `title` (after the focus mark, if any), as the screen
/// shows them, and its bottom border.
fn pane(screen: &str, title: &str) -> (Vec<String>, String) {
    let lines: Vec<Vec<char>> = screen.lines().map(|l| l.chars().collect()).collect();
    let starts = |l: &[char], x: usize, t: &str| l[x..].iter().collect::<String>().starts_with(t);
    let top = lines.iter().enumerate().find_map(|(y, l)| {
        (0..l.len())
            .find(|&x| starts(l, x, &format!("┌ {title}")) || starts(l, x, &format!("┌ ▸ {title}")))
            .map(|x| (y, x))
    });
    let Some((y0, x0)) = top else { return (Vec::new(), String::new()) };
    let x1 = (x0 + 1..lines[y0].len()).find(|&x| lines[y0][x] == '┐').unwrap_or(lines[y0].len());
    let mut rows = Vec::new();
    for l in &lines[y0 + 1..] {
        if l.get(x0) != Some(&'│') {
            return (rows, l.get(x0..=x1.min(l.len() - 1)).map(|c| c.iter().collect()).unwrap_or_default());
        }
        rows.push(l[x0 + 1..x1.min(l.len())].iter().collect::<String>().trim_end().to_string());
    }
    (rows, String::new())
}

/// At 80×24 the candidates hold more rows than their pane shows: Tab gives the pane the focus
/// (its title marked), ↓ and PgDn scroll it, and a row that was not on screen comes into view,
/// down to the last one (the bottom border no longer points down).
#[test]
fn at_80x24_tab_focuses_the_candidates_and_the_arrows_show_the_rows_below() {
    let j = journal("focus");
    let t = Tmux::start("apricot-focus", &["tui", "--journal", j.to_str().unwrap()]);
    t.wait_for("Question 1");
    t.resize(80, 24);
    let s = t.wait_until("the candidates cut at 80×24", |s| pane(s, "Candidates").1.contains('↓'));
    let (before, _) = pane(&s, "Candidates");
    assert!(!before.is_empty(), "{s}");
    t.keys("Tab");
    t.wait_for("┌ ▸ Candidates");
    t.keys("Down");
    t.keys("PageDown");
    for _ in 0..20 {
        t.keys("Down");
    }
    let s = t.wait_until("the candidates scrolled to their last row", |s| {
        let (_, bottom) = pane(s, "Candidates");
        bottom.contains('↑') && !bottom.contains('↓')
    });
    let (after, _) = pane(&s, "Candidates");
    let new: Vec<&String> = after.iter().filter(|r| !r.trim().is_empty() && !before.contains(r)).collect();
    assert!(!new.is_empty(), "a row not shown before:\nbefore {before:?}\n{s}");
    // The log kept its place, and the question its keys: y still answers.
    assert!(s.contains("┌ Log") && !s.contains("┌ ▸ Log"), "{s}");
    t.keys("y");
    t.wait_for("1 asked");
    t.keys("q");
    t.wait_for("exit status 0");
    std::fs::remove_file(&j).ok();
}
