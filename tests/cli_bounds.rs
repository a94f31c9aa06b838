//! Every number on the command line is checked as it is parsed: a value outside its documented
//! range stops the command before any work starts, with clap's message naming the flag and the
//! range, whether the value is written `--flag -1` or `--flag=-1`, and never a panic.

use std::process::{Command, Output};

fn apricot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_apricot")).args(args).output().expect("run apricot")
}

/// The first line of the refusal, after checking it is clap's usage error and nothing ran.
fn refused(args: &[&str]) -> String {
    let out = apricot(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "apricot {args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "apricot {args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "apricot {args:?} did some work: {}", String::from_utf8_lossy(&out.stdout));
    stderr.lines().next().unwrap_or("").to_string()
}

#[test]
fn a_huge_scan_grid_is_refused_before_anything_is_allocated() {
    // Under a 1 GB address-space limit: were the grid built, the command would die, not refuse.
    let exe = env!("CARGO_BIN_EXE_apricot");
    let script = format!("ulimit -v 1000000; exec '{exe}' scan --object 'whole milk' --nx 100000 --nz 100000");
    let out = Command::new("sh").args(["-c", &script]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("error: invalid value '100000' for '--nx <NX>': expected a whole number from 1 to 1000"),
        "{stderr}"
    );
    assert!(refused(&["scan", "--object", "apple", "--nz", "0"]).contains("'--nz <NZ>'"));
}

#[test]
fn negative_values_get_the_same_message_with_a_space_or_an_equals_sign() {
    for (command, flag) in [
        (&["learn"][..], "--epsilon"),
        (&["learn"][..], "--answer-noise"),
        (&["learn"][..], "--max-questions"),
        (&["tui", "--plain"][..], "--robot-step-ms"),
        (&["scan", "--object", "apple"][..], "--margin"),
        (&["bench", "--dataset", "x.json"][..], "--noise"),
        (&["bench", "console"][..], "--idle-seconds"),
        (&["bench", "console"][..], "--frames"),
        (&["bench-speed", "--dataset", "x.json"][..], "--repeats"),
        (&["dataset", "generate", "--out", "x.json"][..], "--per-group"),
    ] {
        let spaced = refused(&[command, &[flag, "-1"]].concat());
        let joined = refused(&[command, &[&format!("{flag}=-1")[..]]].concat());
        assert_eq!(spaced, joined, "{flag}");
        assert!(spaced.starts_with(&format!("error: invalid value '-1' for '{flag} <")), "{spaced}");
        assert!(spaced.contains(": expected a "), "{spaced}");
    }
}

#[test]
fn the_issue_s_values_are_refused_with_their_range() {
    let cases: [(&[&str], &str); 9] = [
        (&["learn", "--epsilon", "nan"], "expected a number from 0 to 1"),
        (&["learn", "--epsilon", "inf"], "expected a number from 0 to 1"),
        (&["learn", "--answer-noise", "0.5"], "expected a number at least 0 and below 0.5"),
        (&["learn", "--max-questions", "101"], "expected a whole number from 0 to 100"),
        (&["tui", "--robot-step-ms", "60001"], "expected a whole number from 0 to 60000"),
        (&["scan", "--object", "apple", "--margin", "nan"], "expected a number from 0 to 0.1"),
        // Once a panic in Duration::from_secs_f64 that left a tmux session running.
        (&["bench", "console", "--idle-seconds", "nan"], "expected a number above 0 and at most 600"),
        // Once printed NaN%.
        (&["bench", "console", "--frames", "0"], "expected a whole number from 1 to 100000"),
        // Once silently became 1.
        (&["bench-speed", "--dataset", "x.json", "--repeats", "0"], "expected a whole number from 1 to 100"),
    ];
    for (args, expected) in cases {
        let line = refused(args);
        assert!(line.ends_with(expected), "{args:?}: {line}");
    }
}

#[test]
fn the_help_states_each_range() {
    let help = String::from_utf8_lossy(&apricot(&["scan", "--help"]).stdout).to_string();
    assert!(help.contains("(from 1 to 1000)"), "{help}");
    let help = String::from_utf8_lossy(&apricot(&["bench", "console", "--help"]).stdout).to_string();
    assert!(help.contains("(above 0 and at most 600)") && help.contains("(from 1 to 100000)"), "{help}");
}

/// Settings read back from a journal or a settings file are held to the same ranges as flags.
#[test]
fn settings_from_files_are_held_to_the_flags_ranges() {
    let dir = std::env::temp_dir().join(format!("apricot-bounds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let journal = dir.join("journal.json");
    let log = dir.join("console.log");
    std::fs::write(&journal, r#"{"case": "", "scenario": 0, "answers": [], "engine": [["epsilon", "nan"]]}"#).unwrap();
    let out = apricot(&[
        "tui",
        "--plain",
        "--resume",
        "--journal",
        journal.to_str().unwrap(),
        "--log",
        log.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("journal: engine setting epsilon = 'nan': expected a number from 0 to 1"), "{stderr}");
    let config = dir.join("config.toml");
    std::fs::write(&config, "robot_step_ms = 99999999\n").unwrap();
    let out = apricot(&["tui", "--plain", "--config", config.to_str().unwrap(), "--log", log.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("config.toml: robot_step_ms = 99999999: expected a whole number from 0 to 60000"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
