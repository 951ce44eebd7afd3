//! Episodes: record → load → re-simulate, determinism, cut files, bad input.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use cobot::ai::{ModelKind, ModelParams};
use cobot::episode::{Completeness, Footer, Header, HumanSpec, RecordingSession, check, load, parse};
use cobot::human::{HumanKind, HumanParams};
use cobot::level::Level;
use cobot::session::Outcome;
use cobot::shipped::{self, ShippedLevel};
use cobot::sim::{Sim, untimed};
use cobot::solver::{Par, Solver};
use cobot::world::{Action, Collisions, JointAction, JointState};

mod common;
use common::scratch;

const START: &str = "2026-12-12T05:41:06Z";

/// Model parameters with a fixed number of MCTS simulations: the search
/// must not depend on the machine's speed for files to be reproducible.
fn params() -> ModelParams {
    ModelParams { rollouts: Some(48), ..ModelParams::default() }
}

fn header(level: &Level, file: &str, model: ModelKind, human: HumanKind, seed: u64, start: &str) -> Header {
    let human = HumanSpec::Simulated { model: human, params: HumanParams::default() };
    Header::new(level, Some(format!("levels/{file}")), model, params(), human, seed, start.into())
}

/// What a recording produced, and the live session's states to compare with.
struct Recorded {
    path: PathBuf,
    states: Vec<JointState>,
    footer: Footer,
}

/// Plays `model` with `human` on a shipped level and records it into `dir`;
/// decision times are a function of t so that files are reproducible.
fn record_sim(dir: &Path, sl: &ShippedLevel, solver: &Arc<Solver>, t_star: u32, model: ModelKind, human: HumanKind, seed: u64) -> Recorded {
    let h = header(solver.level(), sl.file, model, human, seed, START);
    let mut rec = RecordingSession::create_in(dir, solver.clone(), h).unwrap();
    let mut sim = Sim::build(solver.clone(), model, human, &params(), &HumanParams::default(), seed);
    while let Some(p) = sim.step(&mut untimed) {
        rec.step(p.action, &p.decision.explanation, 10 + p.t as u64).unwrap();
    }
    assert_eq!(rec.states(), sim.session().states(), "the recorder's session follows the sim's");
    let states = rec.states().to_vec();
    let path = rec.path().to_path_buf();
    let footer = rec.finish_with(t_star).unwrap();
    Recorded { path, states, footer }
}

#[test]
fn every_shipped_level_records_loads_and_replays_every_state() {
    let dir = scratch("every_level");
    let pairs = [
        (ModelKind::Joint, HumanKind::Joint),
        (ModelKind::Goal, HumanKind::Greedy),
        (ModelKind::Replan, HumanKind::Boltzmann),
        (ModelKind::Static, HumanKind::None),
        (ModelKind::Bayes, HumanKind::Random),
        (ModelKind::Mcts, HumanKind::Fickle),
    ];
    for sl in shipped::LEVELS {
        let level = shipped::load(sl).unwrap();
        let solver = Arc::new(Solver::new(&level));
        let t_star = solver.joint_optimum().cost();
        for (k, &(model, human)) in pairs.iter().enumerate() {
            let r = record_sim(&dir, sl, &solver, t_star, model, human, 11 + k as u64);
            let ep = load(&r.path).unwrap_or_else(|e| panic!("{}: {e}", sl.file));
            assert!(ep.is_complete(), "{}: {:?}", sl.file, ep.completeness);
            assert_eq!(ep.attempts.len(), 1);
            assert_eq!(ep.last().states, r.states, "{} {model:?}/{human:?}", sl.file);
            assert_eq!(ep.footer.as_ref(), Some(&r.footer));
            assert_eq!(ep.level, level);
            assert_eq!(ep.models(), vec![model]);
            let report = check(&ep).unwrap();
            assert_eq!((report.t, report.par), (r.footer.t, Par::Exact(t_star)));
            assert_eq!(report.steps_checked, r.states.len() - 1);
        }
    }
}

fn shipped_level(stem: &str) -> (&'static ShippedLevel, Arc<Solver>, u32) {
    let sl = shipped::find(stem).unwrap();
    let solver = Arc::new(Solver::new(&shipped::load(sl).unwrap()));
    let t_star = solver.joint_optimum().cost();
    (sl, solver, t_star)
}

#[test]
fn the_same_seed_gives_the_same_file_but_for_the_start_time() {
    let (sl, solver, t_star) = shipped_level("07-garden-salad");
    let a = record_sim(&scratch("same_seed_a"), sl, &solver, t_star, ModelKind::Goal, HumanKind::Boltzmann, 42);
    let b = record_sim(&scratch("same_seed_b"), sl, &solver, t_star, ModelKind::Goal, HumanKind::Boltzmann, 42);
    assert_eq!(std::fs::read(&a.path).unwrap(), std::fs::read(&b.path).unwrap());

    // Another start time changes the header's time and nothing else.
    let dir = scratch("same_seed_c");
    let h = header(solver.level(), sl.file, ModelKind::Goal, HumanKind::Boltzmann, 42, "2031-01-02T03:04:05Z");
    let mut rec = RecordingSession::create_in(&dir, solver.clone(), h).unwrap();
    let mut sim = Sim::build(solver.clone(), ModelKind::Goal, HumanKind::Boltzmann, &params(), &HumanParams::default(), 42);
    while let Some(p) = sim.step(&mut untimed) {
        rec.step(p.action, &p.decision.explanation, 10 + p.t as u64).unwrap();
    }
    let c_path = rec.path().to_path_buf();
    rec.finish_with(t_star).unwrap();
    assert!(c_path.file_name().unwrap().to_str().unwrap().ends_with("07-garden-salad-20310102-030405.jsonl"), "{c_path:?}");
    let a_text = std::fs::read_to_string(&a.path).unwrap();
    let c_text = std::fs::read_to_string(&c_path).unwrap();
    assert_ne!(a_text, c_text);
    assert_eq!(a_text.replace(START, "2031-01-02T03:04:05Z"), c_text);
}

/// An episode with every kind of line: a model change, a pause, a restart.
fn eventful(dir: &Path) -> (PathBuf, Arc<Solver>) {
    let (sl, solver, t_star) = shipped_level("02-thesis-example");
    let h = header(solver.level(), sl.file, ModelKind::Replan, HumanKind::Greedy, 5, START);
    let mut rec = RecordingSession::create_in(dir, solver.clone(), h).unwrap();
    let mut sim = Sim::build(solver.clone(), ModelKind::Replan, HumanKind::Greedy, &params(), &HumanParams::default(), 5);
    for _ in 0..3 {
        let p = sim.step(&mut untimed).unwrap();
        rec.step(p.action, &p.decision.explanation, 3).unwrap();
    }
    rec.pause().unwrap();
    rec.pause().unwrap();
    rec.resume().unwrap();
    rec.restart().unwrap();
    let mut sim = Sim::build(solver.clone(), ModelKind::Replan, HumanKind::Greedy, &params(), &HumanParams::default(), 5);
    for k in 0.. {
        if k == 2 {
            rec.set_model(ModelKind::Joint).unwrap();
        }
        let Some(p) = sim.step(&mut untimed) else { break };
        // The sim keeps its own model; the recorder only needs the actions.
        rec.step(p.action, &p.decision.explanation, 3).unwrap();
    }
    let path = rec.path().to_path_buf();
    rec.finish_with(t_star).unwrap();
    (path, solver)
}

#[test]
fn events_restarts_and_model_changes_load_back() {
    let dir = scratch("eventful");
    let (path, solver) = eventful(&dir);
    let ep = load(&path).unwrap();
    assert!(ep.is_complete());
    assert_eq!(ep.attempts.len(), 2);
    assert_eq!(ep.attempts[0].t(), 3);
    assert_eq!(ep.attempts[0].events.len(), 3, "one pause (the second is a no-op), a resume, the restart");
    assert_eq!(ep.attempts[1].states[0], JointState::start(solver.level()));
    assert_eq!(ep.models(), vec![ModelKind::Replan, ModelKind::Joint]);
    assert!(ep.attempts[1].steps[..2].iter().all(|s| s.model == ModelKind::Replan));
    assert!(ep.attempts[1].steps[2..].iter().all(|s| s.model == ModelKind::Joint));
    assert_eq!(ep.outcome(), Some(Outcome::Success));
    assert_eq!(ep.footer.as_ref().unwrap().t, ep.attempts[1].t());
}

#[test]
fn every_step_is_on_disk_as_it_happens() {
    let dir = scratch("on_disk");
    let (sl, solver, _) = shipped_level("03-split-the-work");
    let h = header(solver.level(), sl.file, ModelKind::Joint, HumanKind::Joint, 1, START);
    let mut rec = RecordingSession::create_in(&dir, solver.clone(), h).unwrap();
    let mut sim = Sim::build(solver.clone(), ModelKind::Joint, HumanKind::Joint, &params(), &HumanParams::default(), 1);
    let mut k = 0;
    while let Some(p) = sim.step(&mut untimed) {
        rec.step(p.action, &p.decision.explanation, 1).unwrap();
        k += 1;
        // Read while the recorder is alive, as after a kill -9.
        let ep = load(rec.path()).unwrap();
        assert_eq!(ep.last().t(), k);
        assert_eq!(ep.last().states, rec.states());
        assert!(matches!(ep.completeness, Completeness::Incomplete(_)));
        assert_eq!(ep.outcome(), None);
    }
    // Dropped without finish: still an incomplete, loadable file.
    let path = rec.path().to_path_buf();
    drop(rec);
    let ep = load(&path).unwrap();
    assert_eq!(ep.last().t(), k);
    assert!(!ep.is_complete());
    assert!(check(&ep).unwrap().outcome.is_none());
}

#[test]
fn recording_never_overwrites() {
    let dir = scratch("no_overwrite");
    let (sl, solver, _) = shipped_level("01-first-salad");
    let mk = || header(solver.level(), sl.file, ModelKind::Joint, HumanKind::Joint, 1, START);
    let a = RecordingSession::create_in(&dir, solver.clone(), mk()).unwrap();
    let b = RecordingSession::create_in(&dir, solver.clone(), mk()).unwrap();
    assert_ne!(a.path(), b.path());
    assert!(b.path().to_str().unwrap().ends_with("01-first-salad-20261212-054106-2.jsonl"));
    let err = RecordingSession::create(a.path(), solver.clone(), mk()).err().unwrap();
    assert!(err.to_string().contains("already exists"), "{err}");
    let bad = header(solver.level(), sl.file, ModelKind::Joint, HumanKind::Joint, 1, "noon");
    let err = RecordingSession::create_in(&dir, solver.clone(), bad).err().unwrap();
    assert!(err.to_string().contains("RFC 3339"), "{err}");
    let (_, other, _) = shipped_level("02-thesis-example");
    let err = RecordingSession::create(&dir.join("x.jsonl"), other, mk()).err().unwrap();
    assert!(err.to_string().contains("another level"), "{err}");
}

#[test]
fn a_file_cut_at_any_byte_loads_its_whole_steps_or_says_why_not() {
    let dir = scratch("cut");
    let (path, _) = eventful(&dir);
    let bytes = std::fs::read(&path).unwrap();
    let header_len = bytes.iter().position(|&b| b == b'\n').unwrap();
    // Where each step line's JSON ends.
    let mut step_ends = Vec::new();
    let mut at = 0;
    for line in bytes.split(|&b| b == b'\n') {
        if line.starts_with(br#"{"kind":"step""#) {
            step_ends.push(at + line.len());
        }
        at += line.len() + 1;
    }
    let full = load(&path).unwrap();
    for cut in 0..=bytes.len() {
        match parse(&bytes[..cut], "cut.jsonl") {
            Ok(ep) => {
                assert!(cut >= header_len, "cut at {cut} loaded without a whole header");
                let whole = step_ends.iter().filter(|&&e| e <= cut).count();
                assert_eq!(ep.total_steps(), whole, "cut at {cut}");
                // The states are the full episode's, as far as they go.
                for (a, f) in ep.attempts.iter().zip(&full.attempts) {
                    assert_eq!(a.states[..], f.states[..a.states.len()], "cut at {cut}");
                }
                assert_eq!(ep.is_complete(), cut + 1 >= bytes.len(), "cut at {cut}");
            }
            Err(e) => {
                assert!(cut < header_len, "cut at {cut}: {e}");
                let msg = e.to_string();
                assert!(msg.starts_with("cut.jsonl"), "{msg}");
                assert!(msg.contains("empty") || msg.contains("header line is cut off"), "cut at {cut}: {msg}");
            }
        }
    }
}

/// The lines of a small recorded episode, to break one at a time.
fn sample_lines() -> Vec<String> {
    let dir = scratch("sample_lines");
    let (sl, solver, t_star) = shipped_level("02-thesis-example");
    let r = record_sim(&dir, sl, &solver, t_star, ModelKind::Joint, HumanKind::Joint, 3);
    std::fs::read_to_string(&r.path).unwrap().lines().map(str::to_string).collect()
}

fn parse_lines(lines: &[String]) -> Result<cobot::episode::Episode, String> {
    let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
    parse(text.as_bytes(), "bad.jsonl").map_err(|e| e.to_string())
}

fn edit(line: &str, f: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
    f(&mut v);
    serde_json::to_string(&v).unwrap()
}

fn assert_err(r: Result<cobot::episode::Episode, String>, expect: &[&str]) {
    let msg = r.expect_err("an error");
    for e in expect {
        assert!(msg.contains(e), "expected {e:?} in: {msg}");
    }
}

#[test]
fn the_sample_is_fine_before_it_is_broken() {
    let ep = parse_lines(&sample_lines()).unwrap();
    assert!(ep.is_complete());
    check(&ep).unwrap();
}

#[test]
fn missing_files_directories_and_empty_files_are_named() {
    let dir = scratch("bad_files");
    let missing = dir.join("nope.jsonl");
    let e = load(&missing).unwrap_err().to_string();
    assert!(e.contains("nope.jsonl") && e.contains("no such episode file"), "{e}");
    let e = load(&dir).unwrap_err().to_string();
    assert!(e.contains("bad_files") && e.contains("is a directory"), "{e}");
    let empty = dir.join("empty.jsonl");
    std::fs::write(&empty, "").unwrap();
    let e = load(&empty).unwrap_err().to_string();
    assert!(e.contains("empty.jsonl") && e.contains("is empty"), "{e}");
}

#[test]
fn not_json_and_the_wrong_shape_are_refused_with_the_line() {
    assert_err(parse_lines(&["name = \"a level\"".into()]), &["bad.jsonl:1:", "not an episode file", "not JSON"]);
    assert_err(parse_lines(&["[1, 2, 3]".into()]), &["bad.jsonl:1:", "no \"kind\": \"header\""]);
    let mut lines = sample_lines();
    lines.remove(0);
    assert_err(parse_lines(&lines), &["bad.jsonl:1:", "is a \"step\" line, not the header"]);
    assert_err(parse_lines(&[r#"{"kind":"header","format":1}"#.into()]), &["bad.jsonl:1:", "not a valid header", "missing field"]);
    let mut lines = sample_lines();
    lines[3] = edit(&lines[3], |v| v["robot"] = "Jump".into());
    assert_err(parse_lines(&lines), &["bad.jsonl:4:", "not a valid \"step\" line", "Jump"]);
    let mut lines = sample_lines();
    lines[2] = "this is not json".into();
    assert_err(parse_lines(&lines), &["bad.jsonl:3:", "is not JSON"]);
    let mut lines = sample_lines();
    lines[2] = String::new();
    assert_err(parse_lines(&lines), &["bad.jsonl:3:", "is empty"]);
    let mut lines = sample_lines();
    let h = lines[0].clone();
    lines.insert(2, h);
    assert_err(parse_lines(&lines), &["bad.jsonl:3:", "a second header"]);
    let mut lines = sample_lines();
    let last = lines.last().unwrap().clone();
    lines.push(last);
    assert_err(parse_lines(&lines), &["more lines after the footer"]);
}

#[test]
fn a_newer_format_says_so() {
    let mut lines = sample_lines();
    lines[0] = edit(&lines[0], |v| {
        v["format"] = 2.into();
        v["cobot"] = "9.0.0".into();
        v["model"] = "a model from the future".into();
    });
    assert_err(parse_lines(&lines), &["bad.jsonl:1:", "written by a newer cobot 9.0.0", "format 2", "upgrade"]);
}

#[test]
fn an_invalid_or_edited_embedded_level_is_refused() {
    let mut lines = sample_lines();
    lines[0] = edit(&lines[0], |v| {
        let text = v["level"].as_str().unwrap().replace('R', ".");
        v["level_hash"] = format!("{:016x}", cobot::level::level_hash(&text)).into();
        v["level"] = text.into();
    });
    assert_err(parse_lines(&lines), &["bad.jsonl:1:", "the embedded level is invalid", "robot"]);
    let mut lines = sample_lines();
    lines[0] = edit(&lines[0], |v| v["level"] = v["level"].as_str().unwrap().replace("max_steps = 100", "max_steps = 99").into());
    assert_err(parse_lines(&lines), &["bad.jsonl:1:", "does not match its hash", "edited"]);
}

#[test]
fn a_torn_line_in_the_middle_is_damage() {
    let mut lines = sample_lines();
    let half = lines[4].len() / 2;
    lines[4].truncate(half);
    assert_err(parse_lines(&lines), &["bad.jsonl:5:", "cut off (torn), but more lines follow"]);
}

#[test]
fn a_tampered_step_names_the_step_and_what_differs() {
    let lines = sample_lines();
    // Another action than the one that led to the recorded state.
    let mut bad = lines.clone();
    bad[3] = edit(&bad[3], |v| {
        let other = if v["robot"] == "Wait" { "Interact" } else { "Wait" };
        v["robot"] = other.into();
    });
    let ep_ok = parse_lines(&lines).unwrap();
    let e = parse_lines(&bad).err().unwrap();
    assert!(e.starts_with("bad.jsonl:4: step t=2: the recorded state is not the rules'"), "{e}");
    assert!(e.contains("recorded") && e.contains("re-simulated"), "{e}");
    drop(ep_ok);
    // An edited state: the position is named.
    let mut bad = lines.clone();
    bad[2] = edit(&bad[2], |v| {
        let x = v["state"]["human"]["pos"]["x"].as_u64().unwrap();
        v["state"]["human"]["pos"]["x"] = (if x == 0 { 1 } else { x - 1 }).into();
    });
    assert_err(parse_lines(&bad), &["bad.jsonl:3: step t=1", "human at (", "recorded", "re-simulated"]);
    // An edited hash.
    let mut bad = lines.clone();
    bad[5] = edit(&bad[5], |v| v["hash"] = "0000000000000000".into());
    assert_err(parse_lines(&bad), &["bad.jsonl:6: step t=4", "state hash 0000000000000000 recorded"]);
    // A step left out.
    let mut bad = lines.clone();
    bad.remove(3);
    assert_err(parse_lines(&bad), &["bad.jsonl:4:", "step t=3 where step t=2 was expected"]);
    // A step played by a model that was never switched to.
    let mut bad = lines.clone();
    bad[3] = edit(&bad[3], |v| v["model"] = "static".into());
    assert_err(parse_lines(&bad), &["bad.jsonl:4:", "played by model static but the model in use is joint"]);
}

#[test]
fn a_tampered_footer_is_caught() {
    let lines = sample_lines();
    let n = lines.len() - 1;
    let mut bad = lines.clone();
    bad[n] = edit(&bad[n], |v| v["T"] = 3.into());
    assert_err(parse_lines(&bad), &[&format!("bad.jsonl:{}:", n + 1), "footer says T=3"]);
    let mut bad = lines.clone();
    bad[n] = edit(&bad[n], |v| v["outcome"] = "quit".into());
    assert_err(parse_lines(&bad), &["footer says quit but the steps end in success"]);
    let mut bad = lines.clone();
    bad[n] = edit(&bad[n], |v| v["T*"] = 1.into());
    let ep = parse_lines(&bad).unwrap();
    let e = check(&ep).unwrap_err().to_string();
    assert!(e.contains(&format!("bad.jsonl:{}:", n + 1)) && e.contains("T*=1 but the level's joint optimum is 10"), "{e}");
    let mut bad = lines.clone();
    bad[n] = edit(&bad[n], |v| v["C"] = 0.5.into());
    let ep = parse_lines(&bad).unwrap();
    let e = check(&ep).unwrap_err().to_string();
    assert!(e.contains("C=0.500000 but T*/T gives 1.000000"), "{e}");
    // Steps beyond the end of the episode.
    let mut bad = lines.clone();
    let last_step = bad[n - 1].clone();
    bad.insert(n, edit(&last_step, |v| v["t"] = (v["t"].as_u64().unwrap() + 1).into()));
    assert_err(parse_lines(&bad), &["after the episode ended (success)"]);
}

#[test]
fn an_unfinished_last_line_of_any_bytes_is_torn_not_an_error() {
    let lines = sample_lines();
    let mut text: String = lines[..4].iter().map(|l| format!("{l}\n")).collect();
    text.push_str("\0\0\0\0\0\0");
    let ep = parse(text.as_bytes(), "zeros.jsonl").unwrap();
    assert_eq!(ep.total_steps(), 3);
    assert_eq!(ep.completeness, Completeness::Incomplete("the last line (line 5) is cut off".into()));
    // With its newline the same line is damage.
    text.push('\n');
    assert_err(parse(text.as_bytes(), "zeros.jsonl").map_err(|e| e.to_string()), &["zeros.jsonl:5:", "not JSON"]);
}

#[test]
fn quitting_early_records_a_quit_without_a_score() {
    let dir = scratch("quit");
    let (sl, solver, t_star) = shipped_level("07-garden-salad");
    let h = header(solver.level(), sl.file, ModelKind::Goal, HumanKind::Goal, 2, START);
    let mut rec = RecordingSession::create_in(&dir, solver.clone(), h).unwrap();
    let mut sim = Sim::build(solver.clone(), ModelKind::Goal, HumanKind::Goal, &params(), &HumanParams::default(), 2);
    for _ in 0..3 {
        let p = sim.step(&mut untimed).unwrap();
        rec.step(p.action, &p.decision.explanation, 1).unwrap();
    }
    let path = rec.path().to_path_buf();
    let footer = rec.finish().unwrap();
    assert_eq!(footer, Footer { outcome: Outcome::Quit, t: 3, t_star, c: None, bounds: None });
    let ep = load(&path).unwrap();
    assert_eq!(ep.outcome(), Some(Outcome::Quit));
    let r = check(&ep).unwrap();
    assert_eq!((r.t, r.c), (3, None));
    // Out of steps has no C (tests/score.rs).
    assert_eq!(Footer::new(Outcome::OutOfSteps, 150, 20).c, None);
    assert_eq!(Footer::new(Outcome::Success, 12, 10).c, Some(0.833333));
}

/// A recorded episode on a level where the cooks meet on (1,0) in the first
/// step, under `collisions`.
fn meeting(dir: &Path, collisions: Collisions) -> PathBuf {
    let level = Level::from_map("meet", "", 50, "R.H\n...\nb.G", Default::default()).unwrap().with_collisions(collisions, "meet").unwrap();
    let solver = Arc::new(Solver::new(&level));
    let h = header(&level, "meet.toml", ModelKind::Joint, HumanKind::Joint, 1, START);
    let mut rec = RecordingSession::create_in(dir, solver, h).unwrap();
    rec.step(JointAction::new(Action::Right, Action::Left), &Default::default(), 1).unwrap();
    rec.step(JointAction::new(Action::Down, Action::Wait), &Default::default(), 1).unwrap();
    let path = rec.path().to_path_buf();
    drop(rec);
    path
}

#[test]
fn an_episode_without_collisions_records_its_rule_and_replays_under_it() {
    let dir = scratch("collisions_none");
    let path = meeting(&dir, Collisions::None);
    let lines: Vec<String> = std::fs::read_to_string(&path).unwrap().lines().map(str::to_string).collect();
    assert!(lines[0].contains("\"collisions\":\"none\""), "{}", lines[0]);
    let ep = parse_lines(&lines).unwrap();
    assert_eq!(ep.level.collisions, Collisions::None);
    assert_eq!(ep.attempts[0].states[1].robot.unwrap().pos, ep.attempts[0].states[1].human.unwrap().pos, "they shared a cell");
    check(&ep).unwrap();
    // The same steps read under `block` disagree with the recorded states.
    let mut as_block = lines.clone();
    as_block[0] = edit(&lines[0], |v| v["collisions"] = "block".into());
    assert_err(parse_lines(&as_block), &["step t=0", "robot at (1,0) recorded, (0,0) re-simulated"]);
}

#[test]
fn an_old_episode_without_the_rule_loads_and_checks_as_block() {
    let dir = scratch("collisions_old");
    let path = meeting(&dir, Collisions::Block);
    let lines: Vec<String> = std::fs::read_to_string(&path).unwrap().lines().map(str::to_string).collect();
    let old: Vec<String> = std::iter::once(edit(&lines[0], |v| {
        v.as_object_mut().unwrap().remove("collisions");
    }))
    .chain(lines[1..].iter().cloned())
    .collect();
    assert!(!old[0].contains("collisions"));
    let ep = parse_lines(&old).unwrap();
    assert_eq!(ep.header.collisions, Collisions::Block);
    assert_eq!(ep.level.collisions, Collisions::Block);
    check(&ep).unwrap();
    // The shipped samples were written before the rule existed.
    for sample in ["assets/sample-02-thesis-example.jsonl", "assets/sample-05-kitchen-counter.jsonl"] {
        let ep = load(Path::new(sample)).unwrap();
        assert_eq!(ep.level.collisions, Collisions::Block, "{sample}");
        assert!(ep.attempts[0].steps.iter().all(|s| s.ms.is_none() && !s.idle), "{sample}: no times, no idle ticks");
        check(&ep).unwrap();
    }
}
