//! Hostile conditions for the library: a disk that fills up mid-episode.

use std::io::{self, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use cobot::ai::{ModelKind, ModelParams};
use cobot::episode::{Completeness, Header, HumanSpec, RecordingSession, Sink, check, parse};
use cobot::human::{HumanKind, HumanParams};
use cobot::shipped;
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;

/// A disk with `room` bytes left: a write takes what fits and then fails
/// with ENOSPC, as `write(2)` does on a full file system.
#[derive(Clone, Default)]
struct Disk {
    bytes: Arc<Mutex<Vec<u8>>>,
    room: Arc<AtomicUsize>,
}

impl Write for Disk {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let room = self.room.load(Ordering::SeqCst);
        if room == 0 {
            return Err(io::Error::from_raw_os_error(libc::ENOSPC));
        }
        let n = buf.len().min(room);
        self.room.fetch_sub(n, Ordering::SeqCst);
        self.bytes.lock().unwrap().extend_from_slice(&buf[..n]);
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Sink for Disk {
    fn truncate(&mut self, len: u64) -> io::Result<()> {
        self.bytes.lock().unwrap().truncate(len as usize);
        Ok(())
    }
    fn sync(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Records a whole simulated episode of `07-garden-salad` on `disk`; when
/// `free_at` is given, the disk gets its space back before that step.
/// Returns the errors the recorder gave.
fn record(disk: &Disk, free_at: Option<usize>) -> Vec<String> {
    let sl = shipped::find("07-garden-salad").unwrap();
    let solver = Arc::new(Solver::new(&shipped::load(sl).unwrap()));
    let params = ModelParams { rollouts: Some(32), ..ModelParams::default() };
    let human = HumanSpec::Simulated { model: HumanKind::Greedy, params: HumanParams::default() };
    let h = Header::new(solver.level(), None, ModelKind::Goal, params.clone(), human, 5, "2026-12-12T05:41:06Z".into());
    let mut rec = RecordingSession::start(Box::new(disk.clone()), PathBuf::from("full.jsonl"), solver.clone(), h).unwrap();
    let mut sim = Sim::build(solver, ModelKind::Goal, HumanKind::Greedy, &params, &HumanParams::default(), 5);
    let mut errors = Vec::new();
    while let Some(p) = sim.step(&mut untimed) {
        if Some(p.t) == free_at {
            disk.room.store(usize::MAX / 2, Ordering::SeqCst);
        }
        if let Err(e) = rec.step(p.action, &p.decision.explanation, 3) {
            errors.push(e.to_string());
        }
    }
    if let Err(e) = rec.finish() {
        errors.push(e.to_string());
    }
    errors
}

#[test]
fn a_full_disk_mid_game_keeps_every_whole_line_and_writes_nothing_after() {
    let whole = Disk { room: Arc::new(AtomicUsize::new(usize::MAX / 2)), ..Disk::default() };
    assert!(record(&whole, None).is_empty());
    let whole = whole.bytes.lock().unwrap().clone();
    let lines: Vec<usize> = whole.iter().enumerate().filter(|(_, b)| **b == b'\n').map(|(i, _)| i + 1).collect();
    assert!(lines.len() > 12, "a long enough episode");

    // The disk fills in the middle of the line of step t=10 (line 12), and
    // space comes back a few steps later, as in the issue.
    let cut = lines[10] + 40;
    let full = Disk { room: Arc::new(AtomicUsize::new(cut)), ..Disk::default() };
    let errors = record(&full, Some(16));
    let bytes = full.bytes.lock().unwrap().clone();

    assert_eq!(bytes, whole[..lines[10]], "exactly the whole lines before the failed one, nothing glued on");
    assert!(!errors.is_empty());
    assert!(errors[0].starts_with("recording stopped (no storage space): step t=10 could not be written"), "{}", errors[0]);
    assert!(errors[0].ends_with("the episode up to there is kept, incomplete, in full.jsonl"), "{}", errors[0]);
    assert!(errors.iter().all(|e| *e == errors[0]), "every later write says the same: {errors:?}");

    let ep = parse(&bytes, "full.jsonl").unwrap();
    assert!(matches!(ep.completeness, Completeness::Incomplete(_)));
    assert_eq!(ep.last().t(), 10);
    let report = check(&ep).unwrap();
    assert!(!report.complete);
}

#[test]
fn a_disk_full_at_the_header_says_so() {
    let disk = Disk::default();
    let sl = shipped::find("01-first-salad").unwrap();
    let solver = Arc::new(Solver::new(&shipped::load(sl).unwrap()));
    let h = Header::new(solver.level(), None, ModelKind::Goal, ModelParams::default(), HumanSpec::Person, 1, "2026-12-12T05:41:06Z".into());
    let e = RecordingSession::start(Box::new(disk.clone()), PathBuf::from("x.jsonl"), solver, h).err().unwrap();
    assert!(e.to_string().contains("the header could not be written"), "{e}");
    assert!(disk.bytes.lock().unwrap().is_empty());
}

/// Records `level` played along its joint optimum, with a person as the human.
fn record_perfect(dir: &std::path::Path, level: &cobot::Level) {
    let solver = Arc::new(Solver::new(level));
    let h = Header::new(level, None, ModelKind::Joint, ModelParams::default(), HumanSpec::Person, 1, "2026-12-12T05:41:06Z".into());
    let mut rec = RecordingSession::create_in(dir, solver.clone(), h).unwrap();
    for a in solver.joint_optimum().steps {
        rec.step(a, &Default::default(), 1).unwrap();
    }
    let footer = rec.finish().unwrap();
    assert_eq!(footer.c, Some(1.0));
}

#[test]
fn the_best_score_is_the_level_s_own_not_its_namesake_s() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("reliability-best");
    let _ = std::fs::remove_dir_all(&dir);
    let shipped = shipped::load(shipped::find("01-first-salad").unwrap()).unwrap();
    let namesake = cobot::Level::parse("name = \"First salad\"\nmap = \"\"\"\nRl.H\n..G.\n\"\"\"\n", "namesake.toml").unwrap();
    assert_eq!(namesake.name, shipped.name);
    record_perfect(&dir, &namesake);
    let best = cobot::episode::best_scores(&dir);
    assert_eq!(best.get(&cobot::episode::level_key(&namesake)), Some(&1.0));
    assert_eq!(best.get(&cobot::episode::level_key(&shipped)), None, "another level's episode does not count");
    // A level whose par proves nothing (the game does not solve a level it does not show) gives no best C.
    let unproved = cobot::episode::best_scores_with(&dir, &mut |_| cobot::solver::Par::Bounds { lower: 0, upper: None });
    assert!(unproved.is_empty(), "{unproved:?}");
}

#[test]
fn a_level_with_fewer_steps_than_its_optimum_has_no_score_above_one() {
    let level = cobot::Level::parse("name = \"Short\"\nmax_steps = 3\nmap = \"\"\"\nR.....a\nG.....H\n\"\"\"\n", "short.toml").unwrap();
    let t_star = Solver::new(&level).joint_optimum().cost();
    assert!(t_star > 3);
    let why = level.too_few_steps(t_star).unwrap();
    assert!(why.starts_with("max_steps = 3 is below the joint optimum T* = "), "{why}");
    assert_eq!(cobot::episode::Footer::new(cobot::session::Outcome::OutOfSteps, 3, t_star).c, None);
    assert_eq!(cobot::session::benchmark_score(cobot::session::Outcome::OutOfSteps, 3, t_star), 1.0, "T*/T capped at 1");
    let fine = shipped::load(shipped::find("01-first-salad").unwrap()).unwrap();
    assert_eq!(fine.too_few_steps(Solver::new(&fine).joint_optimum().cost()), None);
}

#[test]
fn blank_lines_before_the_map_are_dropped_at_once_and_odd_spaces_named_where_they_are() {
    // 200 KB of blank lines used to take 30 s (removed one at a time).
    let text = format!("name = \"x\"\nmap = \"\"\"{}Ra.\nG.H\n\"\"\"\n", "\n".repeat(200_000));
    assert_eq!(cobot::Level::parse(&text, "blank.toml").unwrap().height, 2);
    for (c, code) in [('\u{a0}', "U+00A0"), ('\u{200b}', "U+200B")] {
        let e = cobot::Level::parse(&format!("name = \"x\"\nmap = \"\"\"\nRa.\nG{c}H\n\"\"\"\n"), "odd.toml").unwrap_err();
        assert_eq!((e.line, e.col), (Some(4), Some(2)), "{e}");
        assert!(e.message.starts_with(&format!("unknown map character '{c}' ({code})")), "{e}");
    }
}

/// A recorded episode of the first level, as lines.
fn sample_lines(name: &str) -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("reliability-sample").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    let level = shipped::load(shipped::find("01-first-salad").unwrap()).unwrap();
    record_perfect(&dir, &level);
    let file = std::fs::read_dir(&dir).unwrap().next().unwrap().unwrap().path();
    std::fs::read_to_string(file).unwrap().lines().map(str::to_string).collect()
}

#[test]
fn a_byte_order_mark_is_accepted_and_a_key_given_twice_is_not() {
    let lines = sample_lines("bom");
    let text = lines.join("\n") + "\n";
    let ep = parse(format!("\u{feff}{text}").as_bytes(), "bom.jsonl").unwrap();
    assert!(ep.is_complete());
    let mut twice = lines.clone();
    let footer = twice.pop().unwrap();
    twice.push(footer.replacen('{', "{\"C\":99.0,", 1));
    let e = parse((twice.join("\n") + "\n").as_bytes(), "twice.jsonl").unwrap_err();
    assert_eq!(e.line, Some(lines.len()));
    assert!(e.message.contains("the key \"C\" appears twice"), "{e}");
}

#[test]
fn an_episode_has_at_most_its_level_s_worth_of_lines() {
    let lines = sample_lines("long");
    let ep = parse((lines.join("\n") + "\n").as_bytes(), "ok.jsonl").unwrap();
    let cap = cobot::episode::max_lines(&ep.level);
    let mut long = vec![lines[0].clone()];
    long.extend(std::iter::repeat_n(r#"{"kind":"event","event":"pause","t":0}"#.to_string(), cap));
    let e = parse((long.join("\n") + "\n").as_bytes(), "long.jsonl").unwrap_err();
    assert_eq!(e.line, Some(cap + 1));
    assert!(e.message.starts_with(&format!("more than {cap} lines")), "{e}");
    // A line may be long, but not without end.
    let endless = format!("{}\n{}", lines[0], "x".repeat(cobot::episode::MAX_LINE_BYTES + 1));
    let e = parse(endless.as_bytes(), "endless.jsonl").unwrap_err();
    assert!(e.message.starts_with("the line is longer than 8 MB"), "{e}");
}

/// `01-first-salad` played along its joint optimum and finished with `par`
/// as the recorder knew it: the file's text.
fn perfect_with_par(par: cobot::solver::Par) -> (String, u32) {
    let level = shipped::load(shipped::find("01-first-salad").unwrap()).unwrap();
    let solver = Arc::new(Solver::new(&level));
    let h = Header::new(&level, None, ModelKind::Joint, ModelParams::default(), HumanSpec::Person, 1, "2026-12-12T05:41:06Z".into());
    let disk = Disk { room: Arc::new(AtomicUsize::new(usize::MAX / 2)), ..Disk::default() };
    let mut rec = RecordingSession::start(Box::new(disk.clone()), PathBuf::from("bounded.jsonl"), solver.clone(), h).unwrap();
    let plan = solver.joint_optimum();
    for a in &plan.steps {
        rec.step(*a, &Default::default(), 1).unwrap();
    }
    rec.finish_with(par).unwrap();
    let text = String::from_utf8(disk.bytes.lock().unwrap().clone()).unwrap();
    (text, plan.cost())
}

#[test]
fn a_footer_scored_against_bounds_says_so_and_checks_against_the_exact_t_star() {
    use cobot::solver::Par;
    let t_star = Solver::new(&shipped::load(shipped::find("01-first-salad").unwrap()).unwrap()).joint_optimum().cost();
    let (text, t) = perfect_with_par(Par::Bounds { lower: t_star - 2, upper: Some(t_star + 5) });
    let footer = text.lines().last().unwrap();
    assert!(
        footer.contains(&format!("\"T*\":{},", t_star - 2))
            && footer.contains(&format!("\"T*_bounds\":{{\"lower\":{},\"upper\":{}}}", t_star - 2, t_star + 5)),
        "{footer}"
    );
    let ep = parse(text.as_bytes(), "bounded.jsonl").unwrap();
    let f = ep.footer.as_ref().unwrap();
    assert_eq!(f.par(), Par::Bounds { lower: t_star - 2, upper: Some(t_star + 5) });
    assert_eq!(f.c, Some(((t_star - 2) as f64 / t as f64 * 1e6).round() / 1e6), "scored against the lower bound");
    // A check that finds T* itself takes the bounds for what they say: no mismatch.
    let report = check(&ep).unwrap();
    assert_eq!((report.par, report.c), (Par::Exact(t_star), Some(1.0)));

    // Bounds that leave T* out are a mismatch; so is a footer whose T* is not its lower bound.
    let (above, _) = perfect_with_par(Par::Bounds { lower: t_star + 1, upper: None });
    let e = check(&parse(above.as_bytes(), "above.jsonl").unwrap()).unwrap_err();
    assert_eq!(e.message, format!("the footer says T* ≥ {} but the level's joint optimum is {t_star}", t_star + 1));
    let torn = text.replace(&format!("\"lower\":{}", t_star - 2), &format!("\"lower\":{}", t_star - 3));
    let e = parse(torn.as_bytes(), "torn.jsonl").unwrap_err();
    assert!(e.message.starts_with(&format!("footer says T*={} but its bounds are T* ≥ {}", t_star - 2, t_star - 3)), "{e}");
    // An exact par writes no bounds: the footer of files older than the field.
    let (exact, _) = perfect_with_par(Par::Exact(t_star));
    assert!(!exact.contains("T*_bounds"));
}
