//! End to end: the real binary in a detached tmux session of fixed size.
//! Plays a shipped level to the end by typing the human's actions of
//! `cobot solve --json` while the AI is `joint`, checks the end screen, the
//! recorded episode (`cobot replay FILE --check`), a model hotkey, and that
//! quitting gives the shell back.
//!
//! Without tmux the test prints a notice and passes, except under CI
//! (`CI=true`), which installs tmux: there a missing tmux fails the test, so
//! the end-to-end game can never go untested silently.
#![cfg(feature = "tui")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_cobot");
const LEVEL: &str = "02-thesis-example";
const PROMPT: &str = "cobot-test$";

/// A tmux server of our own (its own socket), killed when the test ends.
struct Tmux {
    socket: String,
}

impl Tmux {
    fn cmd(&self, args: &[&str]) -> Output {
        Command::new("tmux").arg("-L").arg(&self.socket).args(args).output().expect("tmux runs")
    }

    fn send(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "game"];
        args.extend_from_slice(keys);
        let out = self.cmd(&args);
        assert!(out.status.success(), "send-keys {keys:?}: {}", String::from_utf8_lossy(&out.stderr));
    }

    fn screen(&self) -> String {
        String::from_utf8_lossy(&self.cmd(&["capture-pane", "-p", "-t", "game"]).stdout).into_owned()
    }

    /// Runs `line` in the game's pane instead of what runs there: the
    /// session and its server stay up (a kill-session of the last session
    /// ends the server, and a new-session racing with its exit fails).
    fn respawn(&self, line: &str) {
        let out = self.cmd(&["respawn-pane", "-k", "-t", "game", &format!("env TERM=xterm-256color {line}")]);
        assert!(out.status.success(), "tmux respawn-pane: {}", String::from_utf8_lossy(&out.stderr));
    }

    /// Polls the screen until `pred` holds; fails with the last screen after `timeout`.
    fn wait_for(&self, what: &str, timeout: Duration, pred: impl Fn(&str) -> bool) -> String {
        let start = Instant::now();
        loop {
            let s = self.screen();
            if pred(&s) {
                return s;
            }
            if start.elapsed() > timeout {
                panic!("timed out waiting for {what}; the screen:\n{s}");
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.cmd(&["kill-server"]);
    }
}

/// Under CI, as CI services and `.ci/run` say with `CI=true`.
fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v.eq_ignore_ascii_case("true") || v == "1")
}

fn tmux_available() -> bool {
    Command::new("tmux").arg("-V").output().is_ok_and(|o| o.status.success())
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cobot-tmux-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The tmux key that types an action on the play screen.
fn key_of(action: &str) -> &'static str {
    match action {
        "Up" => "Up",
        "Down" => "Down",
        "Left" => "Left",
        "Right" => "Right",
        "Wait" => ".",
        "Interact" => "Space",
        other => panic!("unknown action {other}"),
    }
}

fn human_plan(level: &str) -> Vec<String> {
    let out = Command::new(BIN).args(["solve", level, "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    v["plan"].as_array().unwrap().iter().map(|ja| ja["human"].as_str().unwrap().to_string()).collect()
}

fn episode_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "jsonl"))
        .collect();
    v.sort();
    v
}

/// A shell at its prompt in a 100x30 tmux session of its own; `None` (with
/// a notice) when tmux is missing outside CI.
fn shell(name: &str) -> Option<Tmux> {
    shell_sized(name, 100, 30)
}

fn shell_sized(name: &str, w: u16, h: u16) -> Option<Tmux> {
    if !tmux_available() {
        assert!(!under_ci(), "tmux is not installed, and CI=true: CI must run the end-to-end game tests");
        println!("NOTICE: tmux is not installed; skipping the end-to-end game test {name} (CI installs it)");
        return None;
    }
    let tmux = Tmux { socket: format!("cobot-test-{name}-{}", std::process::id()) };
    let out = tmux.cmd(&[
        "new-session",
        "-d",
        "-s",
        "game",
        "-x",
        &w.to_string(),
        "-y",
        &h.to_string(),
        &format!("env PS1='{PROMPT} ' TERM=xterm-256color sh"),
    ]);
    assert!(out.status.success(), "tmux new-session: {}", String::from_utf8_lossy(&out.stderr));
    tmux.wait_for("the shell prompt", Duration::from_secs(30), |s| s.contains(PROMPT));
    Some(tmux)
}

#[test]
fn play_a_level_to_the_end_in_tmux() {
    let Some(tmux) = shell("e2e") else { return };
    let dir = temp_dir("e2e");
    let episodes = dir.join("episodes");
    let plan = human_plan(LEVEL);
    let t = Duration::from_secs(30);

    let line = format!(
        "{BIN} play {LEVEL} --model joint --episodes '{}' --log '{}'; echo COBOT-EXIT=$?",
        episodes.display(),
        dir.join("cobot.log").display()
    );
    tmux.send(&["-l", &line]);
    tmux.send(&["Enter"]);
    tmux.wait_for("the play screen", t, |s| s.contains("steps 0 ·") && s.contains("AI 4 joint"));

    for (i, action) in plan.iter().enumerate() {
        tmux.send(&[key_of(action)]);
        let want = format!("steps {} ·", i + 1);
        tmux.wait_for(&want, t, |s| s.contains(&want));
    }
    let end = tmux.wait_for("the end screen", t, |s| s.contains("Level complete"));
    assert!(end.contains("C = T*/T = 1.00"), "the joint partner with an optimal human reaches C = 1.00:\n{end}");
    assert!(end.contains("Recorded to"), "{end}");

    let files = episode_files(&episodes);
    assert_eq!(files.len(), 1, "one episode file: {files:?}");
    let check = Command::new(BIN).arg("replay").arg(&files[0]).arg("--check").output().unwrap();
    let report = String::from_utf8_lossy(&check.stdout);
    assert!(check.status.success(), "replay --check: {report}{}", String::from_utf8_lossy(&check.stderr));
    assert!(report.contains("outcome success") && report.contains("C = 1.000"), "{report}");
    let name = files[0].file_name().unwrap().to_string_lossy().into_owned();
    assert!(end.contains(&name), "the end screen names {name}:\n{end}");

    // Retry, then a model hotkey: the panel names the new model.
    tmux.send(&["r"]);
    tmux.wait_for("a new episode", t, |s| s.contains("steps 0 ·") && !s.contains("Level complete"));
    tmux.send(&["3"]);
    tmux.wait_for("the goal model in the panel", t, |s| s.contains("AI 3 goal") && s.contains("Goal-Predicting Agent"));

    // Quit: the terminal is the shell's again.
    tmux.send(&["q"]);
    // The echo's own line, not the command line that contains `COBOT-EXIT=$?`.
    let exited = |s: &str| {
        s.lines().any(|l| l.trim_start().strip_prefix("COBOT-EXIT=").is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit())))
    };
    let prompt_last = |s: &str| s.lines().rev().find(|l| !l.trim().is_empty()).is_some_and(|l| l.starts_with(PROMPT));
    let back = tmux.wait_for("the shell after quitting", t, |s| exited(s) && prompt_last(s));
    assert!(back.contains("COBOT-EXIT=0"), "cobot exits with status 0:\n{back}");
    assert!(!back.contains("kitchen"), "the game's screen is gone:\n{back}");
    let last = back.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("");
    assert!(last.starts_with(PROMPT), "the prompt is back on the last line, got {last:?}:\n{back}");
    assert_eq!(episode_files(&episodes).len(), 1, "the retry, left before its first step, leaves no file");
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every signal that ends a process and can be caught, sent mid-game:
/// the terminal is given back (cooked mode with echo, the main screen, the
/// cursor shown) and the episode gets its footer, as on q, so that
/// `cobot replay --check` passes. (SIGINT, SIGQUIT, SIGUSR1, SIGALRM and
/// SIGPIPE once killed the game at once, leaving the terminal raw.)
#[test]
fn every_signal_restores_the_terminal_and_records_a_quit() {
    let Some(tmux) = shell("signals") else { return };
    let dir = temp_dir("signals");
    let pid_file = dir.join("pid");
    let t = Duration::from_secs(30);
    let signals = [
        ("TERM", libc::SIGTERM),
        ("HUP", libc::SIGHUP),
        ("INT", libc::SIGINT),
        ("QUIT", libc::SIGQUIT),
        ("USR1", libc::SIGUSR1),
        ("ALRM", libc::SIGALRM),
        ("PIPE", libc::SIGPIPE),
    ];
    for (name, sig) in signals {
        let episodes = dir.join(name);
        let _ = std::fs::remove_file(&pid_file);
        tmux.respawn(&format!(
            "sh -c 'echo $$ > {}; exec {BIN} play {LEVEL} --model joint --episodes {} --log {}'; echo COBOT-EXIT=$?; echo MODES: $(stty -a | tr ' ;' '\\n\\n' | grep -xE -- '-?(icanon|echo)'); sleep 600",
            pid_file.display(),
            episodes.display(),
            dir.join("cobot.log").display()
        ));
        tmux.wait_for("the play screen", t, |s| s.contains("steps 0 ·"));
        tmux.send(&["Right"]);
        tmux.wait_for("one step", t, |s| s.contains("steps 1 ·"));
        let pid: i32 = std::fs::read_to_string(&pid_file).unwrap().trim().parse().unwrap();
        // SAFETY: a plain kill(2) of the game we started.
        assert_eq!(unsafe { libc::kill(pid, sig) }, 0);
        let back = tmux.wait_for(&format!("the shell after SIG{name}"), t, |s| s.lines().any(|l| l.starts_with("MODES:")));
        let modes = back.lines().find(|l| l.starts_with("MODES:")).unwrap();
        assert_eq!(modes.split_whitespace().collect::<Vec<_>>(), ["MODES:", "icanon", "echo"], "SIG{name}: cooked mode with echo:\n{back}");
        assert!(!back.contains("kitchen"), "SIG{name}: the game's screen is gone:\n{back}");
        let flags = tmux.cmd(&["display-message", "-p", "-t", "game", "#{alternate_on} #{cursor_flag}"]);
        assert_eq!(String::from_utf8_lossy(&flags.stdout).trim(), "0 1", "SIG{name}: the main screen, the cursor shown");

        let files = episode_files(&episodes);
        assert_eq!(files.len(), 1, "SIG{name}: {files:?}");
        let text = std::fs::read_to_string(&files[0]).unwrap();
        let footer = text.lines().last().unwrap();
        assert!(footer.contains("\"kind\":\"footer\"") && footer.contains("\"outcome\":\"quit\""), "SIG{name}: {footer}");
        let check = Command::new(BIN).arg("replay").arg(&files[0]).arg("--check").output().unwrap();
        assert!(check.status.success(), "SIG{name}: replay --check: {}", String::from_utf8_lossy(&check.stderr));
    }
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Ctrl-Z suspends as terminal programs do (the shell's prompt, the main
/// screen, the cursor shown) and `fg` resumes with the whole screen drawn
/// again and the game going on. It once did nothing.
#[test]
fn ctrl_z_suspends_and_fg_resumes_with_the_screen_redrawn() {
    let Some(tmux) = shell_sized("suspend", 80, 24) else { return };
    let dir = temp_dir("suspend");
    let t = Duration::from_secs(30);
    tmux.send(&["-l", &format!("{BIN} play {LEVEL} --model joint --no-record --log {}", dir.join("cobot.log").display())]);
    tmux.send(&["Enter"]);
    tmux.wait_for("the play screen", t, |s| s.contains("steps 0 ·"));
    tmux.send(&["Right"]);
    tmux.wait_for("one step", t, |s| s.contains("steps 1 ·"));
    tmux.send(&["C-z"]);
    let s = tmux.wait_for("the shell after Ctrl-Z", t, |s| s.contains("Stopped") && !s.contains("kitchen"));
    let flags = tmux.cmd(&["display-message", "-p", "-t", "game", "#{alternate_on} #{cursor_flag}"]);
    assert_eq!(String::from_utf8_lossy(&flags.stdout).trim(), "0 1", "the main screen, the cursor shown:\n{s}");
    // The screen is cleared first, so the redraw must be whole to show the kitchen.
    tmux.send(&["-l", "clear; fg"]);
    tmux.send(&["Enter"]);
    let s = tmux.wait_for("the game again", t, |s| s.contains("kitchen") && s.contains("steps 1 ·") && s.contains("q quit"));
    assert!(!s.contains(PROMPT), "the whole screen is the game's:\n{s}");
    tmux.send(&["Right"]);
    tmux.wait_for("a step after fg", t, |s| s.contains("steps 2 ·"));
    tmux.send(&["q"]);
    tmux.wait_for("the shell", t, |s| s.lines().rev().find(|l| !l.trim().is_empty()).is_some_and(|l| l.starts_with(PROMPT)));
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Realtime: five keys typed at once during the countdown are five steps,
/// in order, and the panel lists them while they wait. The queue once held
/// three and a fourth key overwrote the last: `Left Left Left Left Up` ran
/// as `Left, Left, Up`.
#[test]
fn realtime_keeps_five_fast_keys_in_order() {
    let Some(tmux) = shell("realtime") else { return };
    let dir = temp_dir("realtime");
    let t = Duration::from_secs(30);
    tmux.respawn(&format!(
        "{BIN} play {LEVEL} --model static --realtime 200 --no-record --log {}; sleep 600",
        dir.join("cobot.log").display()
    ));
    tmux.wait_for("the countdown", t, |s| s.contains("get ready"));
    tmux.send(&["Left", "Left", "Left", "Left", "Up"]);
    let s = tmux.wait_for("the keys waiting", t, |s| s.contains("next: 5 keys ← ← ← ← ↑") || s.contains("steps 1 ·"));
    assert!(s.contains("next: 5 keys ← ← ← ← ↑"), "the panel lists the five keys:\n{s}");
    let steps = |s: &str| s.split("steps ").nth(1).and_then(|r| r.split_whitespace().next()?.parse::<usize>().ok());
    let s = tmux.wait_for("six steps", t, |s| steps(s).is_some_and(|n| n >= 6));
    let human: Vec<(usize, String)> = s
        .lines()
        .filter_map(|l| {
            // The log is the panel's, the last box on the line.
            let l = l.split('│').rev().find(|p| !p.trim().is_empty())?;
            let mut w = l.split_whitespace();
            let t: usize = w.next()?.parse().ok()?;
            let rest: Vec<&str> = w.collect();
            let h = rest.iter().position(|x| *x == "H")?;
            Some((t, rest.get(h + 1)?.to_string()))
        })
        .collect();
    for (t, want) in [(1, "Left"), (2, "Left"), (3, "Left"), (4, "Left"), (5, "Up"), (6, "Wait")] {
        assert!(human.contains(&(t, want.to_string())), "step {t} is the human's {want}: {human:?}\n{s}");
    }
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A 2 x 1 study (two partners, one kitchen) run as a participant would in
/// a real terminal: killed with SIGKILL in the middle of trial 2 and run
/// again, which resumes at trial 2; then the questions, the free text and
/// the thank-you page. Checks the blinding on the real screen and the files
/// written: the answers, the torn episode kept beside the replayed one,
/// every episode replaying to its recorded states, and the report's rows.
#[test]
fn a_two_by_one_study_in_tmux_survives_a_kill() {
    let Some(tmux) = shell_sized("study", 80, 24) else { return };
    let dir = temp_dir("study");
    let protocol = dir.join("study.toml");
    std::fs::write(&protocol, STUDY_2X1).unwrap();
    let data = dir.join("data");
    let t = Duration::from_secs(30);
    let run = |tmux: &Tmux| {
        tmux.respawn(&format!(
            "sh -c 'echo $$ > {pid}; exec {BIN} study run {protocol} --participant P2 --dir {data}'; r=$?; printf '\\r\\nCOBOT-EXIT=%s\\r\\n' $r; sleep 600",
            pid = dir.join("pid").display(),
            protocol = protocol.display(),
            data = data.display()
        ));
    };
    run(&tmux);
    tmux.wait_for("the instructions", t, |s| s.contains("Cook with two partners.") && s.contains("Press Enter to begin"));
    tmux.send(&["Enter"]);
    // P2 meets Partner B first (row 2 of the Williams square for two conditions).
    tmux.wait_for("trial 1's page", t, |s| s.contains("Trial 1 of 2") && s.contains("Your partner in this kitchen: Partner B."));
    tmux.send(&["Enter"]);
    play_study_trial(&tmux, "Partner B");
    // The first arrow chooses the middle of the scale (4), not an end.
    answer(&tmux, "Trial 1 of 2", &["Right", "Right", "Right", "Left"], "[5]");
    tmux.wait_for("trial 2's page", t, |s| s.contains("Trial 2 of 2") && s.contains("Partner A."));
    tmux.send(&["Enter"]);
    tmux.wait_for("trial 2's kitchen", t, |s| s.contains("steps 0 ·"));
    tmux.send(&["Up"]);
    tmux.wait_for("one step of trial 2", t, |s| s.contains("steps 1 ·"));
    let pid: i32 = std::fs::read_to_string(dir.join("pid")).unwrap().trim().parse().unwrap();
    // SAFETY: a plain kill(2) of the study we started.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGKILL) }, 0);
    tmux.wait_for("the kill", t, |s| s.contains("COBOT-EXIT=137"));

    run(&tmux);
    tmux.wait_for("the resume note", t, |s| s.contains("resuming at trial 2 of 2"));
    tmux.send(&["Enter"]);
    tmux.wait_for("trial 2's page again", t, |s| s.contains("Trial 2 of 2") && s.contains("Partner A."));
    tmux.send(&["Enter"]);
    play_study_trial(&tmux, "Partner A");
    answer(&tmux, "Trial 2 of 2", &["3"], "[3]");
    answer(&tmux, "End of the session", &["4"], "[4]");
    tmux.wait_for("the free-text question", t, |s| s.contains("Anything else?"));
    tmux.send(&["-l", "B was quickerr"]);
    tmux.send(&["BSpace"]);
    tmux.wait_for("the typed text", t, |s| s.contains("B was quicker_"));
    tmux.send(&["Enter"]);
    tmux.wait_for("the thank-you page", t, |s| s.contains("Thank you for taking part!"));
    tmux.send(&["Enter"]);
    tmux.wait_for("the exit", t, |s| s.contains("COBOT-EXIT="));
    assert!(tmux.screen().contains("COBOT-EXIT=0"), "{}", tmux.screen());

    let pdir = data.join("P2");
    for f in ["trial-01.jsonl", "trial-02.jsonl", "trial-02-2.jsonl"] {
        let check = Command::new(BIN).arg("replay").arg(pdir.join(f)).arg("--check").output().unwrap();
        assert!(check.status.success(), "replay {f} --check: {}", String::from_utf8_lossy(&check.stderr));
    }
    let session = std::fs::read_to_string(pdir.join("session.jsonl")).unwrap();
    assert!(session.contains(r#"{"kind":"torn","trial":2,"file":"trial-02.jsonl"}"#), "{session}");
    assert!(session.contains(r#""kind":"resume""#) && session.contains(r#""kind":"finished""#), "{session}");
    let out = Command::new(BIN).args(["study", "report"]).arg(&data).args(["--csv", "-"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "a header and two trials:\n{csv}");
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap_or_else(|| panic!("no column {name}:\n{csv}"));
    let cells = |r: &[&str]| ["trial", "condition", "model", "outcome", "smooth", "fun", "comments"].map(|c| r[col(c)].to_string());
    assert_eq!(cells(&rows[1]), ["1", "Partner B", "joint", "success", "5", "4", "B was quicker"]);
    assert_eq!(cells(&rows[2]), ["2", "Partner A", "goal", "success", "3", "4", "B was quicker"]);
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `study run` stopped before its end says so with a non-zero status, where
/// it will resume and why it stopped: on SIGTERM, and when a file cannot be
/// written (the episode past `ulimit -f`, as on a full disk). Before, both
/// exited 0.
#[test]
fn a_study_stopped_before_its_end_exits_non_zero_and_says_why() {
    let Some(tmux) = shell_sized("study-stop", 80, 24) else { return };
    let dir = temp_dir("study-stop");
    let protocol = dir.join("study.toml");
    std::fs::write(&protocol, STUDY_2X1).unwrap();
    let t = Duration::from_secs(30);
    let run = |data: &str, limit: &str| {
        tmux.respawn(&format!(
            "sh -c 'echo $$ > {pid}; {limit} exec {BIN} study run {protocol} --participant P1 --dir {data} 2> {err}'; r=$?; printf '\\r\\nCOBOT-EXIT=%s\\r\\n' $r; sleep 600",
            pid = dir.join("pid").display(),
            protocol = protocol.display(),
            data = dir.join(data).display(),
            err = dir.join(format!("{data}.err")).display(),
        ));
        tmux.wait_for("the instructions", t, |s| s.contains("Press Enter to begin"));
        tmux.send(&["Enter"]);
        tmux.wait_for("trial 1's page", t, |s| s.contains("Trial 1 of 2"));
        tmux.send(&["Enter"]);
        tmux.wait_for("trial 1's kitchen", t, |s| s.contains("steps 0 ·"));
    };
    run("term", "");
    tmux.send(&["Up"]);
    tmux.wait_for("one step", t, |s| s.contains("steps 1 ·"));
    let pid: i32 = std::fs::read_to_string(dir.join("pid")).unwrap().trim().parse().unwrap();
    // SAFETY: a plain kill(2) of the study we started.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    tmux.wait_for("the exit", t, |s| s.contains("COBOT-EXIT="));
    assert!(tmux.screen().contains("COBOT-EXIT=1"), "{}", tmux.screen());
    let err = std::fs::read_to_string(dir.join("term.err")).unwrap();
    assert!(
        err.contains("P1's session stopped before its end. Run the same command again") && err.contains("it will resume at trial 1 of 2"),
        "{err}"
    );

    // 4 blocks of 512 bytes a file: the episode's lines soon pass it; SIGXFSZ ignored, the write fails.
    run("full", "trap \"\" XFSZ; ulimit -f 4;");
    for _ in 0..12 {
        tmux.send(&["."]);
    }
    tmux.wait_for("the stop page", t, |s| s.contains("The session stopped"));
    tmux.send(&["Enter"]);
    tmux.wait_for("the exit", t, |s| s.contains("COBOT-EXIT="));
    assert!(tmux.screen().contains("COBOT-EXIT=1"), "{}", tmux.screen());
    let err = std::fs::read_to_string(dir.join("full.err")).unwrap();
    assert!(err.contains("P1's session stopped before its end: ") && err.contains("trial-01.jsonl"), "{err}");
    assert!(dir.join("full").join("P1").join("trial-01.jsonl").is_file(), "the message names a file that is there");
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

const STUDY_2X1: &str = r#"name = "Two partners"
version = "1"
instructions = "Cook with two partners."
levels = ["01-first-salad"]

[[condition]]
label = "Partner A"
model = "goal"

[[condition]]
label = "Partner B"
model = "joint"

[[question]]
id = "smooth"
text = "How smooth was cooperation with your partner?"
scale = [1, 7]
anchors = ["not smooth at all", "very smooth"]

[[end_question]]
id = "fun"
text = "Playing the game was fun."
scale = [1, 5]
anchors = ["no", "yes"]

[free_text]
id = "comments"
text = "Anything else?"
"#;

/// Plays first-salad's human part (the tomato; the robot takes the lettuce),
/// then waits until the kitchen is done, checking on every screen that the
/// partner is named only by its label; then the card that says how the
/// kitchen ended, and Enter to the questions.
fn play_study_trial(tmux: &Tmux, label: &str) {
    let t = Duration::from_secs(30);
    let first = tmux.wait_for("the study's kitchen", t, |s| s.contains("steps 0 ·"));
    assert!(first.contains(&format!("AI partner: {label}")), "{first}");
    let keys = ["Up", "Left", "Space", "Down", "Down", "Down", "Left", "Space", "Right"];
    for step in 1..=40 {
        tmux.send(&[keys.get(step - 1).copied().unwrap_or(".")]);
        let want = format!("steps {step} ·");
        let s = tmux.wait_for(&want, t, |s| s.contains(&want) || s.contains(END_CARD));
        for word in ["joint", "Joint", "Goal-Predicting", "Best Shared-Reward", "guesses", "plans the best", "belief", "AI 3", "AI 4"] {
            assert!(!s.contains(word), "the study's screen shows \"{word}\":\n{s}");
        }
        if s.contains(END_CARD) {
            assert!(s.contains("Kitchen done") && s.contains("Every vegetable delivered, in "), "{s}");
            tmux.send(&["Enter"]);
            tmux.wait_for("the questions", t, |s| s.contains("How smooth"));
            return;
        }
    }
    panic!("the kitchen did not end in 40 steps:\n{}", tmux.screen());
}

/// What the card at the end of a study's kitchen asks.
const END_CARD: &str = "Press Enter to answer";

/// Answers the rating question on the page titled `title` with `keys`,
/// checks the point marked, and confirms; Enter before any choice does nothing.
fn answer(tmux: &Tmux, title: &str, keys: &[&str], marked: &str) {
    let t = Duration::from_secs(30);
    tmux.wait_for(title, t, |s| s.contains(title) && s.contains("Choose with a digit key or the arrows."));
    tmux.send(&["Enter"]);
    for k in keys {
        tmux.send(&[k]);
    }
    let s = tmux.wait_for(marked, t, |s| s.contains(marked) && s.contains("Press Enter to confirm."));
    assert!(s.contains(title), "Enter without a choice stayed on the question:\n{s}");
    tmux.send(&["Enter"]);
    tmux.wait_for("the next page", t, |s| !s.contains(marked));
}

/// The status line: the screen's line just above the footer's hints.
fn status_line(screen: &str) -> String {
    let lines: Vec<&str> = screen.lines().collect();
    let footer = lines.iter().position(|l| l.starts_with("arrows/wasd")).expect("the play footer");
    // It may take two rows.
    let start = lines[..footer].iter().rposition(|l| l.starts_with('└')).map_or(footer - 1, |i| i + 1);
    lines[start..footer].iter().map(|l| l.trim()).collect::<Vec<_>>().join(" ")
}

/// The tutorial level at 80x24, played by a person's keys against the
/// `static` robot (it follows its plan, so the game is the same each run):
/// the status line says what each rule did, after a bump into the kitchen's
/// edge, a pick-up, a bump into the goal the robot stands on, and the delivery.
#[test]
fn the_tutorial_at_80x24_says_what_each_rule_did() {
    let Some(tmux) = shell_sized("tutorial", 80, 24) else { return };
    let dir = temp_dir("tutorial");
    let t = Duration::from_secs(30);
    let line = format!("{BIN} play 01-first-salad --model static --no-record --log '{}'", dir.join("cobot.log").display());
    tmux.send(&["-l", &line]);
    tmux.send(&["Enter"]);
    let s = tmux.wait_for("the play screen", t, |s| s.contains("steps 0 ·"));
    assert!(s.contains("Tutorial 1/4") && !s.contains("too small"), "{s}");
    let mut step = 0;
    let mut key = |k: &str| -> String {
        tmux.send(&[k]);
        step += 1;
        let want = format!("steps {step} ·");
        let s = tmux.wait_for(&want, t, |s| s.contains(&want));
        status_line(&s)
    };
    let status = key("Right");
    assert!(status.contains("The edge of the kitchen: you stay"), "a bump into the edge: {status}");
    key("Left");
    key("Up");
    let status = key("Space");
    assert!(status.contains("You picked up the tomato"), "{status}");
    for k in ["Down", "Down", "Down"] {
        key(k);
    }
    let status = key("Left");
    assert!(status.contains("The goal is taken: the robot stands on it"), "a bump into the taken goal: {status}");
    let status = key("Left");
    assert!(!status.contains("taken"), "the robot has left the goal: {status}");
    tmux.send(&["Space"]);
    let end = tmux.wait_for("the end screen", t, |s| s.contains("Level complete"));
    let status = status_line(&end.replace("r retry", "arrows/wasd"));
    assert!(status.contains("You delivered the tomato (2/2)"), "the delivery: {status}\n{end}");
    assert!(end.contains("C = T*/T = 1.00"), "{end}");
    tmux.send(&["q"]);
    tmux.wait_for("the shell", t, |s| s.lines().rev().find(|l| !l.trim().is_empty()).is_some_and(|l| l.starts_with(PROMPT)));
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The issue's target: the example protocol (3 conditions x 3 levels, a
/// practice level) run in tmux for six participants, who play the human's
/// part of each level's joint optimum and then wait, and answer every
/// question by digit keys; `study report`'s CSV then has 54 trial rows and
/// no empty cell. About two minutes, so run by hand:
/// `cargo test --release --test tui_tmux -- --ignored six_participants`.
#[test]
#[ignore]
fn six_participants_of_the_example_study_in_tmux() {
    let Some(tmux) = shell_sized("study6", 120, 40) else { return };
    let dir = temp_dir("study6");
    let data = dir.join("data");
    let protocol = std::fs::canonicalize("assets/study-example.toml").unwrap();
    let p = cobot::study::Protocol::load(&protocol).unwrap();
    let plans: Vec<(String, Vec<String>)> =
        p.practice.iter().chain(&p.levels).map(|l| (l.level.name.clone(), human_plan(&l.name))).collect();
    let t = Duration::from_secs(60);
    for n in 1..=6 {
        tmux.respawn(&format!(
            "{BIN} study run {} --participant P{n} --dir {}; r=$?; printf '\\r\\nCOBOT-EXIT=%s\\r\\n' $r; sleep 600",
            protocol.display(),
            data.display()
        ));
        tmux.wait_for("the instructions", t, |s| s.contains("Press Enter to begin"));
        tmux.send(&["Enter"]);
        tmux.wait_for("the practice page", t, |s| s.contains("Practice 1 of 1"));
        tmux.send(&["Enter"]);
        play_by_plan(&tmux, &plans, "Trial 1 of 9");
        for trial in 1..=9 {
            tmux.wait_for("a trial's page", t, |s| s.contains(&format!("Trial {trial} of 9")) && s.contains("Press Enter to start"));
            tmux.send(&["Enter"]);
            play_by_plan(&tmux, &plans, "Choose with a digit key");
            for q in 0..p.questions.len() {
                let digit = (1 + (n + trial + q) % 7).to_string();
                answer(&tmux, &format!("Trial {trial} of 9"), &[&digit], &format!("[{digit}]"));
            }
        }
        answer(&tmux, "End of the session", &["6"], "[6]");
        tmux.wait_for("the free-text question", t, |s| s.contains(&p.free_text.as_ref().unwrap().text));
        tmux.send(&["-l", &format!("participant {n} says thanks")]);
        tmux.send(&["Enter"]);
        tmux.wait_for("the thank-you page", t, |s| s.contains("Thank you for taking part!"));
        tmux.send(&["Enter"]);
        tmux.wait_for("the exit", t, |s| s.contains("COBOT-EXIT=0"));
    }
    let csv = dir.join("trials.csv");
    let out = Command::new(BIN).args(["study", "report"]).arg(&data).arg("--csv").arg(&csv).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    println!("{}", String::from_utf8_lossy(&out.stdout));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 54, "{text}");
    for r in &rows {
        assert!(r.iter().all(|c| !c.is_empty()), "an empty cell: {r:?}");
    }
    println!("{text}");
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Plays the level on screen (known by its name) with the human's part of
/// its joint optimum, then waits, until `until` is on the screen.
fn play_by_plan(tmux: &Tmux, plans: &[(String, Vec<String>)], until: &str) {
    let t = Duration::from_secs(60);
    let first = tmux.wait_for("a kitchen", t, |s| s.contains("steps 0 ·"));
    let (_, plan) = plans.iter().find(|(name, _)| first.contains(&format!(" {name} "))).unwrap_or_else(|| panic!("which level?\n{first}"));
    for step in 1..=400 {
        tmux.send(&[plan.get(step - 1).map_or(".", |a| key_of(a))]);
        let want = format!("steps {step} ·");
        let s = tmux.wait_for(&want, t, |s| s.contains(&want) || s.contains("Press Enter to"));
        if s.contains("Press Enter to") {
            // The partner need not play its part of the plan (bayes on
            // 07 may leave the human holding the carrot): out of steps then.
            assert!(s.contains("Kitchen done") || s.contains("Out of steps"), "{s}");
            tmux.send(&["Enter"]);
            tmux.wait_for(until, t, |s| s.contains(until));
            return;
        }
    }
    panic!("the kitchen did not end:\n{}", tmux.screen());
}
