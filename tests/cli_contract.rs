//! What the commands promise about the files a user names: `--new` builds a case in the editor
//! for `learn` and `plan` as for `tui` (and whatever would refuse the run is said before any
//! editing); `--case FILE[:ID]` is read, and refused, the same way by every command; an output
//! file that exists is replaced only with `--force`, and refused before any work without it.

use std::path::Path;

use crate::common::binary;
use crate::common::temp::temp_dir;

/// Runs `apricot args` in `dir` with nothing on standard input: (success, stdout, stderr).
fn run(dir: &Path, args: &[&str]) -> (bool, String, String) {
    binary::run(dir, args, "")
}

#[test]
fn learn_and_plan_new_refuse_what_a_case_from_the_editor_cannot_do_before_it_opens() {
    let dir = temp_dir("cli-new");
    let file = dir.join("mine.json");
    let f = file.to_str().unwrap();
    let refusals: [(&[&str], &str); 4] = [
        (
            &["learn", "--new", f],
            "--new: a case built in the editor has no answer key (gt_preference) for --user oracle",
        ),
        (&["learn", "--new", f, "--user", "coin"], "answer yourself with --user interactive"),
        (
            &["plan", "--new", f, "--preference", "gt"],
            "for --preference gt; plan for its demonstrations' most probable",
        ),
        (&["plan", "--new", f, "--preference", "learned"], "for --preference learned"),
    ];
    for (args, why) in refusals {
        let (ok, out, err) = run(&dir, args);
        assert!(!ok && err.contains(why), "{args:?}:\n{out}\n{err}");
    }
    // With what they can do, they open the editor, which needs a terminal: said, naming the
    // file, and nothing is written.
    for args in [&["learn", "--new", f, "--user", "interactive"][..], &["plan", "--new", f][..]] {
        let (ok, out, err) = run(&dir, args);
        assert!(!ok && err.contains(&format!("{f}: the case editor needs a terminal")), "{args:?}:\n{out}\n{err}");
        assert!(err.contains("run it in one") && !err.contains("--plain"), "{err}");
    }
    assert!(!file.exists());
    // --new and --case are one or the other.
    let (ok, _, err) = run(&dir, &["plan", "--new", f, "--case", f]);
    assert!(!ok && err.contains("cannot be used with"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_command_refuses_a_case_spec_without_its_id_in_the_same_words() {
    let dir = temp_dir("cli-case-spec");
    let file = dir.join("cases.json");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json"), &file).unwrap();
    let f = file.to_str().unwrap();
    let expected = format!("error: {f}: no case id after ':' (use FILE or FILE:ID)\n");
    for command in [&["tui", "--plain"][..], &["learn"], &["plan"]] {
        let spec = format!("{f}:");
        let (ok, out, err) = run(&dir, &[command, &["--case", &spec]].concat());
        assert!(!ok && err.ends_with(&expected), "{command:?}:\n{out}\n{err}");
        // A file that is not there gets the same: the spec is read before any file.
        let spec = format!("{f}.missing:");
        let (ok, _, err) = run(&dir, &[command, &["--case", &spec]].concat());
        assert!(!ok && err.ends_with(&format!("error: {spec} no case id after ':' (use FILE or FILE:ID)\n")), "{err}");
    }
    // The robot bridge's simulator starts from a case too.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(["bridge", "serve", "--sim", "--addr", "127.0.0.1:0", "--case", &format!("{f}:")])
        .env("APRICOT_BRIDGE_TOKEN", "t")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.ends_with(&expected), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_output_file_that_exists_is_refused_before_the_work_unless_forced() {
    let dir = temp_dir("cli-force");
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/benchmark-seed1.json");
    let planner = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/planner-seed1.json");
    let small_bench = ["--cases", "1", "--methods", "non-interactive"];
    let commands: [(Vec<&str>, &str, &str); 5] = [
        ([&["bench", "--dataset", shipped][..], &small_bench].concat(), "--out", "results.json"),
        (vec!["bench", "planner", "--dataset", planner], "--out", "planner.json"),
        (vec!["dataset", "generate", "--per-group", "1"], "--out", "cases.json"),
        (vec!["dataset", "generate", "--planner", "--per-level", "1"], "--out", "planner-cases.json"),
        (vec!["plan"], "--png", "plan.png"),
    ];
    for (command, flag, name) in commands {
        let file = dir.join(name);
        std::fs::write(&file, "old").unwrap();
        let f = file.to_str().unwrap();
        let (ok, out, err) = run(&dir, &[&command[..], &[flag, f]].concat());
        assert!(!ok && err == format!("error: {f}: the file exists; --force replaces it\n"), "{command:?}: {err}");
        assert!(out.is_empty(), "{command:?} worked first: {out}");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "old");
        if command[0] == "bench" && command[1] == "planner" {
            continue; // The whole planner benchmark: too long for this test (tests/planner_bench.rs runs it).
        }
        let (ok, out, err) = run(&dir, &[&command[..], &[flag, f, "--force"]].concat());
        assert!(ok && out.contains("wrote ") && out.contains(f), "{command:?} --force:\n{out}\n{err}");
        assert_ne!(std::fs::read(&file).unwrap(), b"old", "{command:?}: replaced");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A wrong type in each kind of TOML file a user writes is said with the file, the key's path
/// (nested tables, dotted keys and arrays of tables alike) and what the key takes.
#[test]
fn a_wrong_type_in_a_users_toml_names_the_file_the_key_path_and_the_type() {
    let dir = temp_dir("cli-toml-types");
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let console = write("apricot.toml", "theme = 3\n");
    let e = apricot::tui::config::Config::load(Some(&console)).unwrap_err();
    assert!(e.ends_with("apricot.toml: key `theme`: expected a string, found an integer"), "{e}");

    let llm = write("llm.toml", "url = \"http://x/v1\"\n[roles.plan]\ntimeout_secs = \"x\"\n");
    let e = apricot::llm::config::LlmConfig::load(Some(&llm), &|_: &str| None).unwrap_err().to_string();
    assert!(e.contains("llm.toml: key `roles.plan.timeout_secs`: expected a number, found a string"), "{e}");

    let paper = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/fridges/paper.toml")).unwrap();
    // The second place's short name (the first's is `top L`).
    let wrong = paper.replacen("short = \"top R\"", "short = 7", 1);
    assert_ne!(wrong, paper, "the second place has a short name");
    let e = apricot::fridge::layout::Layout::parse("paper.toml", &wrong).unwrap_err().to_string();
    assert!(e.starts_with("paper.toml: key `place[2].short`: expected a string, found an integer"), "{e}");

    let fridge = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/fridge3d.toml")).unwrap();
    let wrong = fridge.replacen("clearance = 0.24", "clearance = true", 1);
    assert_ne!(wrong, fridge, "the middle shelf's clearance is in the file");
    let e = apricot::world::fridge3d::Fridge3D::parse(&wrong, "fridge3d.toml").unwrap_err().to_string();
    assert!(e.starts_with("fridge3d.toml: key `shelves.middle.clearance`: expected a number, found a boolean"), "{e}");

    let prior = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/prior.toml")).unwrap();
    let wrong = prior.replacen("specific = 0.65", "specific = \"high\"", 1);
    assert_ne!(wrong, prior, "the prior's [household] table has `specific`");
    let path = write("prior.toml", &wrong);
    let e = apricot::reasoner::prior::Prior::load(&path).unwrap_err();
    assert!(e.ends_with("prior.toml: key `household.specific`: expected a number, found a string"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
