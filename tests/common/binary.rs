//! Running the real binary from an integration test (`common::binary` of tests/suite.rs).

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// Runs the binary in `dir` with `input` on stdin; its state (journal, log) and settings are
/// looked for in `dir` only, so no user's settings take part. (success, stdout, stderr).
pub fn run(dir: &Path, args: &[&str], input: &str) -> (bool, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_apricot"))
        .args(args)
        .current_dir(dir)
        .env("XDG_STATE_HOME", dir)
        .env("XDG_CONFIG_HOME", dir)
        .env_remove("APRICOT_CONFIG")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}
