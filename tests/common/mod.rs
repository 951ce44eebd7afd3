//! What the integration tests share: the real binary, its output as text,
//! and scratch directories. Each test crate uses some of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The crate's directory, where `levels/`, `assets/` and the fixtures are.
pub fn manifest_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `cobot ARGS`, run from the crate's directory.
pub fn cobot_cmd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cobot"));
    c.args(args).current_dir(manifest_dir());
    c
}

/// Runs `cobot ARGS` from the crate's directory.
pub fn cobot(args: &[&str]) -> Output {
    cobot_cmd(args).output().expect("the binary runs")
}

/// Runs `cobot ARGS` from `dir`.
pub fn cobot_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cobot")).args(args).current_dir(dir).output().expect("the binary runs")
}

/// The output, which is always UTF-8 (file contents are escaped first).
pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("UTF-8 error output")
}

/// Polls `done` every few milliseconds until it gives a value or `limit`
/// passes; the panic names `what` was awaited. The limit is generous (a
/// slow, shared machine must not fail a test): it bounds a hang, it does
/// not measure speed.
pub fn poll<T>(what: &str, limit: std::time::Duration, mut done: impl FnMut() -> Option<T>) -> T {
    let deadline = std::time::Instant::now() + limit;
    loop {
        if let Some(v) = done() {
            return v;
        }
        assert!(std::time::Instant::now() < deadline, "waited {limit:?} for {what}");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

/// A fresh empty directory for one test, under cargo's temporary directory
/// and the test crate's name (test crates run at the same time).
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

/// A child process killed when the test ends, passed or not.
pub struct Killed(pub std::process::Child);
impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts `cobot serve ARGS` (logging to `log`); returns it once it
/// listens, with the `http://` address it printed.
pub fn serve(args: &[&str], log: &Path) -> (Killed, String) {
    use std::io::{BufRead, BufReader};
    let mut child = cobot_cmd(&["serve", "--log", log.to_str().expect("a UTF-8 path")])
        .args(args)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("cobot serve starts");
    let mut line = String::new();
    BufReader::new(child.stderr.take().expect("stderr")).read_line(&mut line).expect("reads the first line");
    let url = line.split_whitespace().find(|w| w.starts_with("http://")).unwrap_or_else(|| panic!("no address in {line:?}")).to_string();
    (Killed(child), url)
}
