//! Studies: protocol files, the order of trials, a participant's session
//! across crashes.

use std::path::Path;
use std::sync::Arc;

use cobot::episode::{Footer, HumanSpec, RecordingSession, StepTiming};
use cobot::human::{HumanKind, HumanParams};
use cobot::sim::{Sim, untimed};
use cobot::solver::Solver;
use cobot::study::participant::{LogRecord, SESSION_FILE};
use cobot::study::report::{StudyData, summarise};
use cobot::study::{Design, Next, ParticipantSession, Protocol, schedule};

const BASE: &str = r#"name = "t"
version = "1"
levels = ["02-thesis-example", "03-split-the-work"]

[[condition]]
label = "Partner A"
model = "goal"

[[condition]]
label = "Partner B"
model = "joint"
"#;

fn parse(text: &str) -> Result<Protocol, String> {
    Protocol::parse(text, "s.toml", Path::new(".")).map_err(|e| e.to_string())
}

#[test]
fn the_shipped_example_parses() {
    let p = Protocol::load(Path::new("assets/study-example.toml")).unwrap();
    assert_eq!(p.conditions.len(), 3);
    assert_eq!(p.levels.len(), 3);
    assert_eq!(p.design, Design::Within);
    assert_eq!(p.questions.iter().map(|q| q.id.as_str()).collect::<Vec<_>>(), ["fluent", "smooth"]);
    assert_eq!(p.end_questions.len(), 1);
    assert!(p.free_text.is_some());
}

#[test]
fn defaults_are_hoffmans_items_and_overcookeds_question() {
    let p = parse(BASE).unwrap();
    assert!(p.questions.iter().all(|q| (q.min, q.max) == (1, 7)));
    assert!(p.questions.iter().any(|q| q.text == "How smooth was cooperation with your partner?"));
    assert!(p.questions.iter().any(|q| q.text.contains("fluently")));
    assert!(p.practice.is_empty() && p.end_questions.is_empty() && p.free_text.is_none());
}

#[test]
fn bad_protocols_name_the_line_and_column() {
    let cases: &[(&str, &str, &str)] = &[
        ("model = \"joint\"", "model = \"oracle\"", "s.toml:11:9: unknown model \"oracle\""),
        ("label = \"Partner B\"", "label = \"Partner A\"", "s.toml:10:9: duplicate condition label \"Partner A\""),
        ("levels = [\"02-thesis-example\", \"03-split-the-work\"]", "levels = []", "s.toml:3:10: `levels` is empty"),
        ("levels = [\"02-thesis-example\", \"03-split-the-work\"]", "levels = [\"nope\"]", "s.toml:3:11: \"nope\" is neither"),
    ];
    for (from, to, want) in cases {
        let err = parse(&BASE.replace(from, to)).unwrap_err();
        assert!(err.starts_with(want), "{err}\n  wanted {want}");
    }
    let scale = format!("{BASE}\n[[question]]\nid = \"q\"\ntext = \"Q?\"\nscale = [7, 1]\nanchors = [\"lo\", \"hi\"]\n");
    let err = parse(&scale).unwrap_err();
    assert!(err.starts_with("s.toml:16:9: scale [7, 1]: the minimum must be below the maximum"), "{err}");
    let err = parse("name = \"t\"\nversion = \"1\"\nlevels = [\"02-thesis-example\"]\n").unwrap_err();
    assert!(err.contains("no [[condition]]"), "{err}");
    let err = parse(&BASE.replace("model = \"goal\"", "model = \"goal\"\nbeat = 2")).unwrap_err();
    assert!(err.starts_with("s.toml:8:1: unknown field `beat`"), "{err}");
    let err = parse(&format!("design = \"mixed\"\n{BASE}")).unwrap_err();
    assert!(err.contains("mixed"), "{err}");
}

#[test]
fn the_binary_refuses_a_bad_protocol_with_status_2() {
    let dir = tempdir();
    std::fs::write(dir.join("protocol.toml"), BASE.replace("model = \"joint\"", "model = \"oracle\"")).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).args(["study", "report"]).arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("protocol.toml:11:9: unknown model \"oracle\""), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn within_subjects_every_participant_meets_every_condition_on_every_level() {
    let p = Protocol::load(Path::new("assets/study-example.toml")).unwrap();
    let mut first = std::collections::BTreeMap::new();
    for n in 1..=6 {
        let s = schedule(&p, n);
        assert_eq!(s.len(), 9);
        let mut cells: Vec<(usize, usize)> = s.iter().map(|t| (t.condition, t.level)).collect();
        cells.sort_unstable();
        cells.dedup();
        assert_eq!(cells.len(), 9, "participant {n}");
        *first.entry(s[0].condition).or_insert(0) += 1;
        assert!(s.windows(2).all(|w| w[1].trial == w[0].trial + 1));
    }
    // Six participants, three conditions: each comes first twice.
    assert_eq!(first.values().copied().collect::<Vec<_>>(), [2, 2, 2]);
}

/// A within-subject protocol of `k` goal partners on the first `l` of
/// `LEVELS`.
fn grid_protocol(k: usize, l: usize, design: &str) -> Protocol {
    const LEVELS: [&str; 4] = ["01-first-salad", "02-thesis-example", "03-split-the-work", "04-human-corner"];
    let levels: Vec<String> = LEVELS[..l].iter().map(|n| format!("\"{n}\"")).collect();
    let mut text = format!("name = \"t\"\nversion = \"1\"\ndesign = \"{design}\"\nlevels = [{}]\n", levels.join(", "));
    for c in 0..k {
        text.push_str(&format!("[[condition]]\nlabel = \"Partner {c}\"\nmodel = \"goal\"\n"));
    }
    parse(&text).unwrap()
}

/// Counts of `key` over the trials of participants `1..=n`.
fn counts(p: &Protocol, n: u64, key: impl Fn(&cobot::study::Trial) -> Vec<usize>) -> std::collections::BTreeMap<Vec<usize>, u64> {
    let mut out = std::collections::BTreeMap::new();
    for who in 1..=n {
        for t in schedule(p, who) {
            *out.entry(key(&t)).or_insert(0) += 1;
        }
    }
    out
}

/// Every count equal, and as many cells as `cells` (none missing).
fn balanced(what: &str, c: &std::collections::BTreeMap<Vec<usize>, u64>, cells: usize) {
    let values: std::collections::BTreeSet<u64> = c.values().copied().collect();
    assert_eq!(c.len(), cells, "{what}: cells {c:?}");
    assert_eq!(values.len(), 1, "{what}: counts {c:?}");
}

/// Over any multiple of the design's participants ([`cobot::study::cycle`]),
/// each condition meets each level equally often at every trial position
/// and at every place of its block, each condition is at every block
/// position equally often, and each level at every trial position: level
/// order is no longer confounded with condition. The shipped example (3 x
/// 3) is balanced over 18 participants, and its level orders per condition
/// already over 6 (the old rotation gave one condition one level order 4
/// times in 6).
#[test]
fn levels_are_counterbalanced_with_conditions() {
    let example = Protocol::load(Path::new("assets/study-example.toml")).unwrap();
    assert_eq!(cobot::study::cycle(&example), 18);
    let mut protocols = vec![example];
    for (k, l) in [(2, 2), (2, 3), (3, 2), (4, 3), (2, 4), (5, 2)] {
        protocols.push(grid_protocol(k, l, "within"));
    }
    for p in &protocols {
        let (k, l) = (p.conditions.len(), p.levels.len());
        let cycle = cobot::study::cycle(p);
        let what = |w: &str| format!("{k} conditions x {l} levels, {w}");
        for n in [cycle, 2 * cycle] {
            let per = |t: &cobot::study::Trial| (t.trial as usize - 1) % l;
            balanced(&what("condition x level x trial"), &counts(p, n, |t| vec![t.condition, t.level, t.trial as usize]), k * l * k * l);
            balanced(&what("condition x level x place in block"), &counts(p, n, |t| vec![t.condition, t.level, per(t)]), k * l * l);
            balanced(&what("condition x block position"), &counts(p, n, |t| vec![t.condition, t.position as usize]), k * k);
            balanced(&what("level x trial"), &counts(p, n, |t| vec![t.level, t.trial as usize]), l * k * l);
            for who in 1..=n {
                let s = schedule(p, who);
                let mut cells: Vec<(usize, usize)> = s.iter().map(|t| (t.condition, t.level)).collect();
                cells.sort_unstable();
                cells.dedup();
                assert_eq!(cells.len(), k * l, "participant {who} meets every condition on every level once");
            }
        }
    }
    // The example's first Williams pass (6 participants): each condition
    // plays each of the 3 level orders twice.
    let p = &protocols[0];
    let orders = |n: u64| {
        let mut out = std::collections::BTreeMap::new();
        for who in 1..=n {
            let s = schedule(p, who);
            for c in 0..3 {
                let order: Vec<usize> = s.iter().filter(|t| t.condition == c).map(|t| t.level).collect();
                *out.entry((c, order)).or_insert(0u64) += 1;
            }
        }
        out
    };
    let six = orders(6);
    assert_eq!(six.len(), 9, "{six:?}");
    assert!(six.values().all(|&x| x == 2), "{six:?}");
    // Between subjects: each condition with each level order once per k x l.
    for (k, l) in [(2, 3), (3, 2)] {
        let p = grid_protocol(k, l, "between");
        let cycle = cobot::study::cycle(&p);
        assert_eq!(cycle, (k * l) as u64);
        balanced("between: condition x level x trial", &counts(&p, 2 * cycle, |t| vec![t.condition, t.level, t.trial as usize]), k * l * l);
    }
}

#[test]
fn between_subjects_each_participant_meets_one_condition() {
    let p = parse(&format!("design = \"between\"\n{BASE}")).unwrap();
    for n in 1..=4 {
        let s = schedule(&p, n);
        assert_eq!(s.len(), 2);
        assert!(s.iter().all(|t| t.condition == (n as usize - 1) % 2));
    }
}

pub fn tempdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("cobot-study-{}-{}", std::process::id(), rand_suffix()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn rand_suffix() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

const T0: &str = "2026-12-13T10:00:00Z";

#[test]
fn a_session_resumes_after_a_crash_where_it_stopped() {
    let dir = tempdir();
    let p = parse(&format!("practice = [\"01-first-salad\"]\n{BASE}[[end_question]]\nid = \"fun\"\ntext = \"Fun?\"\nscale = [1, 5]\nanchors = [\"no\", \"yes\"]\n"))
        .unwrap();
    let n_q = p.questions.len();
    {
        let mut s = ParticipantSession::open(&dir, p.clone(), "P2", T0).unwrap();
        assert!(!s.is_resumed());
        assert_eq!(s.next(), Next::Practice);
        // A second run for the same participant is refused while this one lives.
        let again = ParticipantSession::open(&dir, p.clone(), "P2", T0).err().unwrap();
        assert!(again.to_string().contains("already running"), "{again}");
        s.practice_done(T0).unwrap();
        assert_eq!(s.next(), Next::Play(0));
        let f = s.begin_trial(0, T0).unwrap();
        assert!(f.ends_with("P2/trial-01.jsonl"));
        s.end_trial(0, cobot::session::Outcome::Success, T0).unwrap();
        s.answer(Some(0), &p.questions[0].id, 5, T0).unwrap();
        assert_eq!(s.next(), Next::Question { trial: 0, question: 1 });
        // The crash: the process dies here (the lock goes with it).
    }
    let mut s = ParticipantSession::open(&dir, p.clone(), "P2", T0).unwrap();
    assert!(s.is_resumed());
    assert_eq!(s.next(), Next::Question { trial: 0, question: 1 });
    assert!(s.resume_note().contains("questions after trial 1"), "{}", s.resume_note());
    for q in &p.questions[1..] {
        s.answer(Some(0), &q.id, 3, T0).unwrap();
    }
    assert_eq!(s.next(), Next::Play(1));
    s.begin_trial(1, T0).unwrap();
    drop(s);
    // Killed during trial 2: it is played again from its start, in a new
    // file, and the torn one is marked.
    let mut s = ParticipantSession::open(&dir, p.clone(), "P2", T0).unwrap();
    assert_eq!(s.next(), Next::Play(1));
    assert!(s.resume_note().contains("trial 2 of 4"), "{}", s.resume_note());
    let f = s.begin_trial(1, T0).unwrap();
    assert!(f.ends_with("trial-02-2.jsonl"), "{}", f.display());
    assert_eq!(s.progress().torn, ["trial-02.jsonl"]);
    s.end_trial(1, cobot::session::Outcome::OutOfSteps, T0).unwrap();
    for i in 1..4 {
        for q in &p.questions {
            s.answer(Some(i), &q.id, 4, T0).unwrap();
        }
        if i < 3 {
            s.begin_trial(i + 1, T0).unwrap();
            s.end_trial(i + 1, cobot::session::Outcome::Success, T0).unwrap();
        }
    }
    assert_eq!(s.next(), Next::EndQuestion(0));
    s.answer(None, "fun", 4, T0).unwrap();
    assert_eq!(s.next(), Next::Done);
    s.finish(T0).unwrap();
    // Every answer is in the file, one line each.
    let log = std::fs::read_to_string(dir.join("P2").join(SESSION_FILE)).unwrap();
    let answers = log.lines().filter(|l| serde_json::from_str::<LogRecord>(l).is_ok_and(|r| matches!(r, LogRecord::Answer { .. }))).count();
    assert_eq!(answers, 4 * n_q + 1);
    drop(s);
    // A torn last line (killed while writing) is skipped and cut off.
    std::fs::write(dir.join("P2").join(SESSION_FILE), format!("{log}{{\"kind\":\"answ")).unwrap();
    let mut s = ParticipantSession::open(&dir, p, "P2", T0).unwrap();
    assert_eq!(s.next(), Next::Done);
    s.log_resume(T0).unwrap();
    assert!(cobot::study::Progress::read(&dir.join("P2").join(SESSION_FILE)).unwrap().finished);
    drop(s);
    // A finished participant is not run again (a mistyped id, most likely).
    let again = cobot(&[
        "study",
        "run",
        &dir.join("protocol.toml").display().to_string(),
        "--participant",
        "P2",
        "--dir",
        &dir.display().to_string(),
    ]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{err}");
    assert!(err.contains("P2's session in") && err.contains("is already complete"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A condition's `deadline_ms` is its model's decision deadline, as
/// `--deadline-ms` sets it, and goes into the episode header; without it the
/// default holds.
#[test]
fn a_conditions_deadline_reaches_its_model() {
    let dir = tempdir();
    let p = parse(&BASE.replace("model = \"joint\"", "model = \"joint\"\ndeadline_ms = 40")).unwrap();
    assert_eq!(p.conditions[1].params.deadline_ms, 40.0);
    assert_eq!(p.conditions[0].params.deadline_ms, cobot::ai::deadline::DEFAULT_DEADLINE_MS);
    let s = ParticipantSession::open(&dir, p, "P1", T0).unwrap();
    for (i, t) in s.trials.iter().enumerate() {
        let h = s.trial_header(i, HumanSpec::Person, T0);
        let want = if t.condition == 1 { 40.0 } else { 16.0 };
        assert_eq!(h.model_params.deadline_ms, want, "trial {}", t.trial);
    }
    let err = parse(&BASE.replace("model = \"joint\"", "model = \"joint\"\ndeadline_ms = 0")).unwrap_err();
    assert!(err.starts_with("s.toml:12:15: deadline_ms must be between 1 and 60000, found 0"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_directory_of_another_protocol_is_refused() {
    let dir = tempdir();
    ParticipantSession::open(&dir, parse(BASE).unwrap(), "P1", T0).unwrap();
    let other = parse(&BASE.replace("version = \"1\"", "version = \"2\"")).unwrap();
    let err = ParticipantSession::open(&dir, other, "P1", T0).err().unwrap();
    assert!(err.to_string().contains("another protocol"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Plays trial `i` of a session headless with a simulated human, as
/// `study run` records it, and logs its end.
pub fn play_trial(s: &mut ParticipantSession, i: usize, human: HumanKind) -> Footer {
    let path = s.begin_trial(i, T0).unwrap();
    let params = HumanParams::default();
    let header = s.trial_header(i, HumanSpec::Simulated { model: human, params: params.clone() }, T0);
    let seed = header.seed;
    let t = s.trials[i];
    let solver = Arc::new(Solver::new(&s.protocol.levels[t.level].level));
    let c = s.protocol.conditions[t.condition].clone();
    let mut rec = RecordingSession::create(&path, solver.clone(), header).unwrap();
    let mut sim = Sim::build(solver, c.model, human, &c.params, &params, seed);
    // As a person plays it: a step every 400 ms of the trial's clock.
    let mut ms = 0;
    while let Some(p) = sim.step(&mut untimed) {
        ms += 400;
        rec.step_timed(p.action, &p.decision.explanation, 0, StepTiming { ms: Some(ms), idle: false }).unwrap();
    }
    let footer = rec.finish().unwrap();
    s.end_trial(i, footer.outcome, T0).unwrap();
    footer
}

#[test]
fn the_report_of_a_hand_made_study_has_the_known_answers() {
    let dir = tempdir();
    let p =
        parse(&format!("{BASE}[[end_question]]\nid = \"fun\"\ntext = \"Fun?\"\nscale = [1, 5]\nanchors = [\"no\", \"yes\"]\n")).unwrap();
    let mut cs = std::collections::BTreeMap::new();
    for n in 1..=4u64 {
        let mut s = ParticipantSession::open(&dir, p.clone(), &format!("P{n}"), T0).unwrap();
        for i in 0..s.trials.len() {
            let footer = play_trial(&mut s, i, HumanKind::Greedy);
            let cond = s.trials[i].condition as i64;
            cs.entry(cond).or_insert_with(Vec::new).push(footer.c.unwrap());
            // Partner A (0) is rated 1 x (n mod 3 + 1), Partner B 2 x: A - B = -(n mod 3 + 1).
            for q in &p.questions {
                let v = if q.id == "fluent" { (cond + 1) * (n as i64 % 3 + 1) } else { 4 };
                s.answer(Some(i), &q.id, v, T0).unwrap();
            }
        }
        s.answer(None, "fun", n as i64, T0).unwrap();
    }
    let data = StudyData::read(&dir).unwrap();
    assert_eq!(data.rows.len(), 16);
    let mut csv = Vec::new();
    data.write_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 17);
    assert_eq!(
        lines[0],
        "study,version,cobot,participant,trial,position,condition,model,level,outcome,valid,T,T*,C,h_idle,r_idle,c_act,f_del,handover_ms,collision_rate,fluent,contributed,trust,understood,committed,smooth,fun"
    );
    assert!(lines.iter().all(|l| !l.split(',').any(str::is_empty)), "{csv}");
    assert!(lines[1].starts_with(&format!("t,1,{},P1,1,1,Partner A,goal,", cobot::VERSION)), "{}", lines[1]);
    assert!(data.problems.is_empty() && data.rows.iter().all(|r| r.valid), "{:?}", data.problems);
    assert!(cobot::VERSION.starts_with(env!("CARGO_PKG_VERSION")), "{}", cobot::VERSION);
    // The fluency columns are `cobot analyze`'s figures of the trial's episode.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot"))
        .args(["analyze", "--json"])
        .arg(dir.join("P1").join("trial-01.jsonl"))
        .output()
        .unwrap();
    let analyzed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (i, col) in cobot::study::report::FLUENCY_COLUMNS.iter().enumerate() {
        let want = analyzed[col].as_f64().unwrap_or_else(|| panic!("analyze gives {col}: {analyzed}"));
        assert!((data.rows[0].fluency[i].unwrap() - want).abs() < 1e-12, "{col}: {:?} vs {analyzed}", data.rows[0].fluency);
    }
    let summary = summarise(&data);
    let a = &summary.conditions[0];
    assert_eq!((a.condition.as_str(), a.n), ("Partner A", 8));
    let mean_c = cs[&0].iter().sum::<f64>() / 8.0;
    assert!((a.c.mean.unwrap() - mean_c).abs() < 1e-6);
    // fluent for A over P1..P4 (two trials each): 2, 3, 1, 2.
    let fluent = &a.questions[0];
    assert_eq!((fluent.id.as_str(), fluent.mean.mean, fluent.median), ("fluent", Some(2.0), Some(2.0)));
    let d = summary.paired.iter().find(|x| x.measure == "fluent").unwrap();
    assert_eq!((d.a.as_str(), d.b.as_str(), d.test.diff.n, d.test.diff.mean), ("Partner A", "Partner B", 4, Some(-2.0)));
    // Differences -2, -3, -1, -2: t = -2 / (0.8165 / 2) = -4.899 on 3 df, p = 0.0163.
    assert!((d.test.t.unwrap() + 4.899).abs() < 1e-3, "{d:?}");
    assert!((d.test.p.unwrap() - 0.0163).abs() < 5e-4, "{d:?}");
    // Every participant rated "smooth" 4 under both: no spread, no p.
    assert_eq!(summary.paired.iter().find(|x| x.measure == "smooth").unwrap().test.p, None);
    // Over the four participants' means at each position (two trials each).
    assert_eq!(summary.order.iter().map(|o| (o.position, o.c.n)).collect::<Vec<_>>(), [(1, 4), (2, 4)]);
    // One comparison per measure: Holm leaves its p as it is.
    assert_eq!(d.p_holm, d.test.p);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot"))
        .args(["study", "report"])
        .arg(&dir)
        .args(["--format", "md"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("| Partner A - Partner B | fluent | 4 | -2.000 |"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Makes the study of the report's benchmark: 100 participants x 9 trials
/// of the example protocol, played by the greedy human, answers 4. Run by
/// hand: `COBOT_STUDY_DIR=/tmp/s cargo test --release --test study -- --ignored`,
/// then time `cobot study report /tmp/s --csv /tmp/s.csv`.
#[test]
#[ignore]
fn make_the_report_benchmark_study() {
    let dir = std::path::PathBuf::from(std::env::var("COBOT_STUDY_DIR").expect("COBOT_STUDY_DIR"));
    let p = Protocol::load(Path::new("assets/study-example.toml")).unwrap();
    for n in 1..=100 {
        let mut s = ParticipantSession::open(&dir, p.clone(), &format!("P{n:03}"), T0).unwrap();
        s.practice_done(T0).unwrap();
        for i in 0..s.trials.len() {
            play_trial(&mut s, i, HumanKind::Greedy);
            for q in &p.questions {
                s.answer(Some(i), &q.id, 4, T0).unwrap();
            }
        }
        s.answer(None, "fun", 5, T0).unwrap();
        s.free_text("none", T0).unwrap();
        s.finish(T0).unwrap();
    }
}

fn mkfifo(path: &Path) {
    let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: mkfifo with a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
}

fn cobot(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).args(args).output().unwrap()
}

/// Protocols, answers files and profiles are read as levels and episodes
/// are: regular files only (a FIFO would block), within a size cap.
#[test]
fn protocols_answers_and_profiles_are_read_within_caps() {
    let dir = tempdir();
    let fifo = dir.join("fifo.toml");
    mkfifo(&fifo);
    let err = Protocol::load(&fifo).unwrap_err().to_string();
    assert!(err.ends_with("fifo.toml: is not a regular file (a FIFO, a socket or a device)"), "{err}");
    let big = dir.join("big.toml");
    std::fs::write(&big, format!("{BASE}#{}\n", "x".repeat(1 << 20))).unwrap();
    let err = Protocol::load(&big).unwrap_err().to_string();
    assert!(err.ends_with("big.toml: is larger than 1 MB, the limit for a protocol file"), "{err}");
    let err = Protocol::load(&dir.join("none.toml")).unwrap_err().to_string();
    assert!(err.contains("none.toml: cannot read:"), "{err}");
    let err = Protocol::load(&dir).unwrap_err().to_string();
    assert!(err.contains("is a directory"), "{err}");

    // A study directory whose protocol copy or answers file is a FIFO.
    let study = dir.join("study");
    std::fs::create_dir_all(study.join("P1")).unwrap();
    mkfifo(&study.join("protocol.toml"));
    let out = cobot(&["study", "report", study.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("protocol.toml: is not a regular file"), "{out:?}");
    std::fs::remove_file(study.join("protocol.toml")).unwrap();
    std::fs::write(study.join("protocol.toml"), BASE).unwrap();
    mkfifo(&study.join("P1").join(SESSION_FILE));
    let err = ParticipantSession::open(&study, parse(BASE).unwrap(), "P1", T0).err().unwrap().to_string();
    assert!(err.contains("is not a regular file"), "{err}");
    std::fs::remove_file(study.join("P1").join(SESSION_FILE)).unwrap();
    std::fs::remove_file(study.join("P1").join("lock")).unwrap();
    mkfifo(&study.join("P1").join("lock"));
    let err = ParticipantSession::open(&study, parse(BASE).unwrap(), "P1", T0).err().unwrap().to_string();
    assert!(err.contains("lock: is not a regular file"), "{err}");

    let profile = dir.join("me.toml");
    mkfifo(&profile);
    let human = format!("profile:{}", profile.display());
    let out = cobot(&["sim", "02-thesis-example", "--human", &human]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("me.toml: is not a regular file"), "{out:?}");
    std::fs::remove_file(&profile).unwrap();
    std::fs::write(&profile, format!("beta = 2\n#{}\n", "x".repeat(64 << 10))).unwrap();
    let out = cobot(&["sim", "02-thesis-example", "--human", &human]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is larger than 64 KB, the limit for a profile file"), "{out:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A fitted profile is a simulated human of `bench`: every model kept
/// plays with it, and its idle probability is the file's.
#[test]
fn bench_plays_a_fitted_profile() {
    let dir = tempdir();
    let mean_c = |idle: f64| {
        let file = dir.join(format!("idle-{idle}.toml"));
        std::fs::write(&file, format!("beta = 4\nswitch = 0.2\nidle = {idle}\n")).unwrap();
        let human = format!("profile:{}", file.display());
        let out = cobot(&["bench", "--levels", "levels", "--human", &human, "--models", "goal", "--format", "csv", "--threads", "1"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).unwrap();
        let rows: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
        assert!(!rows.is_empty() && rows.iter().all(|r| r[1] == "goal" && r[2] == "profile"), "{text}");
        rows.iter().find(|r| r[0] == "all").unwrap()[4].parse::<f64>().unwrap()
    };
    let (busy, idle) = (mean_c(0.0), mean_c(0.8));
    // A human who waits four steps in five leaves the work to the robot.
    assert!(idle < busy, "mean C with idle 0.8 ({idle}) is not below idle 0 ({busy})");
    let out = cobot(&["bench", "--levels", "levels", "--human", "profile:/nonexistent.toml"]);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A finished study of BASE (2 conditions x 2 levels) for P1 and P2,
/// played by the greedy human, every question answered 4.
fn finished_study() -> (std::path::PathBuf, Protocol) {
    let dir = tempdir();
    let p = parse(BASE).unwrap();
    for n in 1..=2 {
        let mut s = ParticipantSession::open(&dir, p.clone(), &format!("P{n}"), T0).unwrap();
        for i in 0..s.trials.len() {
            play_trial(&mut s, i, HumanKind::Greedy);
            for q in &p.questions {
                s.answer(Some(i), &q.id, 4, T0).unwrap();
            }
        }
        s.finish(T0).unwrap();
    }
    (dir, p)
}

/// Rewrites the last line (the footer) of an episode file by `edit`.
fn edit_footer(path: &Path, edit: impl Fn(&mut serde_json::Value)) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut footer: serde_json::Value = serde_json::from_str(lines.last().unwrap()).unwrap();
    assert_eq!(footer["kind"], "footer");
    edit(&mut footer);
    *lines.last_mut().unwrap() = footer.to_string();
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
    lines.len()
}

/// The report checks every trial as `replay --check` does: a footer whose
/// C or T* was edited makes the trial invalid, named with its file and
/// line, and it is in no figure (before, the report took the footer's word:
/// C = 5 was reported as is, a null C as 0).
#[test]
fn the_report_verifies_every_trial_like_replay_check() {
    let (dir, _) = finished_study();
    let clean = StudyData::read(&dir).unwrap();
    assert!(clean.problems.is_empty() && clean.rows.len() == 8 && clean.rows.iter().all(|r| r.valid), "{:?}", clean.problems);
    let file = dir.join("P1").join("trial-01.jsonl");
    let original = std::fs::read(&file).unwrap();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let forged: [(&str, Edit); 5] = [
        ("C=5.0000", Box::new(|f| f["C"] = serde_json::json!(5.0))),
        ("C=-3.0000", Box::new(|f| f["C"] = serde_json::json!(-3.0))),
        ("C=100000", Box::new(|f| f["C"] = serde_json::json!(1e308))),
        ("C=none", Box::new(|f| f["C"] = serde_json::Value::Null)),
        ("the level's joint optimum is", Box::new(|f| f["T*"] = serde_json::json!(f["T*"].as_u64().unwrap() + 1))),
    ];
    for (want, edit) in forged {
        std::fs::write(&file, &original).unwrap();
        let line = edit_footer(&file, edit);
        let data = StudyData::read(&dir).unwrap();
        let row = data.rows.iter().find(|r| r.participant == "P1" && r.trial == 1).unwrap();
        assert!(!row.valid && row.c.is_none(), "{want}: {row:?}");
        assert_eq!(data.problems.len(), 1, "{want}: {:?}", data.problems);
        let shown = data.problems[0].to_string();
        assert!(shown.starts_with(&format!("{}:{line}: ", file.display())) && shown.contains(want), "{want}: {shown}");
        let s = summarise(&data);
        assert_eq!((s.trials, s.invalid_trials), (7, 1));
        assert!(s.conditions.iter().all(|c| c.c.mean.is_some_and(|m| (0.0..=1.0).contains(&m))), "{:?}", s.conditions);
        // The binary lists it and still exits 0; --strict makes it status 2.
        let out = cobot(&["study", "report", dir.to_str().unwrap()]);
        let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
        assert!(out.status.success() && stdout.contains(&shown) && stderr.contains("1 trial(s) invalid"), "{stdout}{stderr}");
        assert_eq!(cobot(&["study", "report", dir.to_str().unwrap(), "--strict"]).status.code(), Some(2));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The model of a row is the episode's, and a protocol edited after the
/// trials (another model for a label) makes them invalid instead of
/// relabelling them.
#[test]
fn an_edited_protocol_does_not_relabel_its_trials() {
    let (dir, _) = finished_study();
    let ppath = dir.join("protocol.toml");
    std::fs::write(&ppath, BASE.replace("model = \"goal\"", "model = \"replan\"")).unwrap();
    let data = StudyData::read(&dir).unwrap();
    let a: Vec<&cobot::study::report::Row> = data.rows.iter().filter(|r| r.condition == "Partner A").collect();
    assert!(a.len() == 4 && a.iter().all(|r| !r.valid), "{a:?}");
    assert!(data.rows.iter().filter(|r| r.condition == "Partner B").all(|r| r.valid && r.model == "joint"));
    assert_eq!(data.problems.len(), 4, "{:?}", data.problems);
    assert!(
        data.problems.iter().all(|p| p.line == Some(1) && p.message.contains("protocol.toml gives Partner A the model replan")),
        "{:?}",
        data.problems
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Answers outside their scale, answered twice, of a question not asked,
/// and a `start` line of another participant are refused with the file and
/// line (before, all were taken as they stood, the last of two answers kept).
#[test]
fn bad_answers_and_a_foreign_start_are_flagged_with_their_line() {
    let (dir, p) = finished_study();
    let s1 = dir.join("P1").join(SESSION_FILE);
    let mut log = std::fs::read_to_string(&s1).unwrap();
    // Take away P1's answers of trial 1 to "fluent", "trust" and "smooth", then forge them.
    let forged = ["\"id\":\"fluent\"", "\"id\":\"trust\"", "\"id\":\"smooth\""];
    let keep: Vec<&str> = log.lines().filter(|l| !(l.contains("\"trial\":1,") && forged.iter().any(|f| l.contains(f)))).collect();
    log = keep.join("\n") + "\n";
    let base = log.lines().count();
    for (id, v) in [("fluent", 99), ("trust", 3), ("trust", 5), ("nope", 1)] {
        log.push_str(&format!("{{\"kind\":\"answer\",\"trial\":1,\"id\":\"{id}\",\"value\":{v},\"time\":\"{T0}\"}}\n"));
    }
    log.push_str(&format!("{{\"kind\":\"answer\",\"trial\":1,\"id\":\"smooth\",\"value\":-1000000,\"time\":\"{T0}\"}}\n"));
    std::fs::write(&s1, &log).unwrap();
    let s2 = dir.join("P2").join(SESSION_FILE);
    let other = std::fs::read_to_string(&s2).unwrap().replacen("\"participant\":\"P2\"", "\"participant\":\"P1\"", 1);
    std::fs::write(&s2, other).unwrap();

    let data = StudyData::read(&dir).unwrap();
    let shown: Vec<String> = data.problems.iter().map(|p| p.to_string()).collect();
    let at = |line: usize, what: &str| {
        let want = format!("{}:{line}: ", s1.display());
        assert!(shown.iter().any(|s| s.starts_with(&want) && s.contains(what)), "no {want}{what} in {shown:#?}");
    };
    at(base + 1, "answer 99 to \"fluent\" is outside its scale [1, 7]");
    at(base + 3, &format!("\"trust\" of trial 1 answered a second time (first on line {})", base + 2));
    at(base + 4, "an answer to \"nope\", which the protocol does not ask there");
    at(base + 5, "answer -1000000 to \"smooth\" is outside its scale [1, 7]");
    assert!(shown.iter().any(|s| s.starts_with(&format!("{}:1: ", s2.display())) && s.contains("for participant P1")), "{shown:#?}");
    let row = |pp: &str, t: u32| data.rows.iter().find(|r| r.participant == pp && r.trial == t).unwrap();
    assert_eq!((row("P1", 1).answers["fluent"], row("P1", 1).answers["trust"], row("P1", 1).answers["smooth"]), (None, None, None));
    assert_eq!((row("P1", 1).answers["understood"], row("P1", 2).answers["smooth"]), (Some(4), Some(4)));
    assert!(row("P1", 1).valid && data.rows.iter().filter(|r| r.participant == "P2").all(|r| !r.valid));
    assert_eq!(p.questions.len(), 6);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--csv` and `--means` never write inside the study directory (not even
/// through a link), and never over a file without `--force`, which then
/// replaces a link instead of writing through it. Before, `--csv
/// DIR/P1/session.jsonl` destroyed the answers with exit 0.
#[test]
fn the_report_never_overwrites_the_study_or_an_existing_file() {
    let (dir, _) = finished_study();
    let d = dir.to_str().unwrap();
    let session = dir.join("P1").join(SESSION_FILE);
    let before = std::fs::read(&session).unwrap();
    let protocol = std::fs::read(dir.join("protocol.toml")).unwrap();
    for (flag, target, force) in [
        ("--csv", session.clone(), false),
        ("--csv", session.clone(), true),
        ("--means", dir.join("protocol.toml"), true),
        ("--csv", dir.join("new.csv"), false),
    ] {
        let mut args = vec!["study", "report", d, flag, target.to_str().unwrap()];
        if force {
            args.push("--force");
        }
        let out = cobot(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("is inside the study directory"), "{err}");
    }
    assert!(!dir.join("new.csv").exists());
    let outside = tempdir();
    let csv = outside.join("trials.csv");
    std::fs::write(&csv, "precious").unwrap();
    let c = csv.to_str().unwrap();
    let out = cobot(&["study", "report", d, "--csv", c]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("exists: give --force to replace it"), "{out:?}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "precious");
    assert!(cobot(&["study", "report", d, "--csv", c, "--force"]).status.success());
    assert!(std::fs::read_to_string(&csv).unwrap().starts_with("study,version,"));
    // A link into the study is refused even with --force; a link elsewhere is replaced, its target kept.
    let link = outside.join("link.csv");
    std::os::unix::fs::symlink(&session, &link).unwrap();
    for force in [false, true] {
        let mut args = vec!["study", "report", d, "--csv", link.to_str().unwrap()];
        if force {
            args.push("--force");
        }
        let out = cobot(&args);
        assert_eq!(out.status.code(), Some(2), "{out:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("is inside the study directory"), "{out:?}");
    }
    let elsewhere = outside.join("elsewhere.txt");
    std::fs::write(&elsewhere, "keep me").unwrap();
    let link2 = outside.join("link2.csv");
    std::os::unix::fs::symlink(&elsewhere, &link2).unwrap();
    assert!(cobot(&["study", "report", d, "--means", link2.to_str().unwrap(), "--force"]).status.success());
    assert_eq!(std::fs::read_to_string(&elsewhere).unwrap(), "keep me");
    assert!(!std::fs::symlink_metadata(&link2).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(&link2).unwrap().starts_with("participant,condition,measure,mean,trials"));
    assert_eq!(std::fs::read(&session).unwrap(), before);
    assert_eq!(std::fs::read(dir.join("protocol.toml")).unwrap(), protocol);
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&outside).unwrap();
}

/// Protocols are refused as `sim` and `bench` refuse their input: a level
/// whose max_steps is below T*, rollouts 0 or absurd; and ids of a fixed
/// column, scales near i64::MAX (before: accepted, overflowing to 0).
#[test]
fn protocols_are_validated_like_levels_and_cli_parameters() {
    let dir = tempdir();
    let level = std::fs::read_to_string("levels/02-thesis-example.toml").unwrap().replace("max_steps = 100", "max_steps = 5");
    std::fs::write(dir.join("short.toml"), level).unwrap();
    let text = BASE.replace("levels = [\"02-thesis-example\", \"03-split-the-work\"]", "levels = [\"03-split-the-work\", \"short.toml\"]");
    let err = Protocol::parse(&text, "s.toml", &dir).unwrap_err().to_string();
    assert!(err.starts_with("s.toml:3:32: level \"short.toml\": max_steps = 5 is below the joint optimum T* ="), "{err}");
    let cases: &[(&str, &str, &str)] = &[
        ("model = \"joint\"", "model = \"mcts\"\nrollouts = 0", "s.toml:12:12: rollouts must be between 1 and 10000000, found 0"),
        (
            "model = \"joint\"",
            "model = \"mcts\"\nrollouts = 4294967295",
            "s.toml:12:12: rollouts must be between 1 and 10000000, found 4294967295",
        ),
    ];
    for (from, to, want) in cases {
        let err = parse(&BASE.replace(from, to)).unwrap_err();
        assert!(err.starts_with(want), "{err}\n  wanted {want}");
    }
    let question = |id: &str, scale: &str| {
        format!("{BASE}\n[[question]]\nid = \"{id}\"\ntext = \"Q?\"\nscale = {scale}\nanchors = [\"lo\", \"hi\"]\n")
    };
    for id in ["C", "participant", "t*", "T", "F_DEL", "handover_ms", "Valid"] {
        let err = parse(&question(id, "[1, 7]")).unwrap_err();
        assert!(err.contains("is the name of the report's column") || err.contains("must be letters"), "{id}: {err}");
    }
    for scale in ["[0, 9223372036854775807]", "[-9223372036854775808, 0]", "[9223372036854775806, 9223372036854775807]", "[1, 11]"] {
        let err = parse(&question("q", scale)).unwrap_err();
        assert!(err.contains("at most 10 points, from 0 up"), "{scale}: {err}");
    }
    assert!(parse(&question("q", "[0, 9]")).is_ok());
    let free = format!("{BASE}\n[free_text]\nid = \"C\"\ntext = \"Anything?\"\n");
    assert!(parse(&free).unwrap_err().contains("is the name of the report's column `C`"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A condition's partner may be an outside agent, `model = "exec:CMD"`
/// (assets/AGENTS.md): loading a protocol to run it checks that the
/// program exists, with the line and column; the report reads the study
/// anywhere (`parse` does not look for the program). `exec` without a
/// command, a bad command line and an outside practice partner are refused.
#[test]
fn an_outside_agent_condition_is_checked_when_the_protocol_loads() {
    let dir = tempdir();
    let with = |model: &str| BASE.replace("model = \"joint\"", &format!("model = {model}"));
    let good = with("'exec:python3 assets/example_agent.py --name x'");
    let p = parse(&good).unwrap();
    assert_eq!(p.conditions[1].model, cobot::ai::ModelKind::Exec);
    let agent = p.conditions[1].params.agent.as_deref().unwrap();
    assert_eq!(agent.command, ["python3", "assets/example_agent.py", "--name", "x"]);
    std::fs::write(dir.join("good.toml"), &good).unwrap();
    assert!(Protocol::load(&dir.join("good.toml")).is_ok());
    let missing = with("\"exec:./no-such-agent --fast\"");
    assert!(parse(&missing).is_ok(), "the report does not look for the program");
    std::fs::write(dir.join("missing.toml"), &missing).unwrap();
    let err = Protocol::load(&dir.join("missing.toml")).unwrap_err().to_string();
    assert!(err.contains("missing.toml:11:9: the outside agent's program \"./no-such-agent\" does not exist"), "{err}");
    let missing = with("\"exec:no-such-agent-on-path\"");
    std::fs::write(dir.join("missing2.toml"), &missing).unwrap();
    let err = Protocol::load(&dir.join("missing2.toml")).unwrap_err().to_string();
    assert!(err.contains(":11:9: the outside agent's program \"no-such-agent-on-path\" does not exist"), "{err}");
    for (model, want) in [
        ("\"exec\"", "s.toml:11:9: unknown model \"exec\""),
        ("\"exec:\"", "s.toml:11:9: exec: needs a command"),
        ("'exec:python3 \"unclosed'", "s.toml:11:9: cannot split the agent command"),
    ] {
        let err = parse(&with(model)).unwrap_err();
        assert!(err.starts_with(want), "{model}: {err}\n  wanted {want}");
    }
    let practice = format!("practice = [\"01-first-salad\"]\npractice_model = \"exec:python3 assets/example_agent.py\"\n{BASE}");
    assert!(parse(&practice).unwrap_err().contains("the practice partner is a built-in model"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Each level's hash is recorded at the first session; a level file edited
/// before a later participant is refused with a clear message (before, it
/// was played in its new form under the same name and pooled).
#[test]
fn a_level_edited_between_participants_is_refused() {
    let dir = tempdir();
    let src = dir.join("src");
    std::fs::create_dir_all(&src).unwrap();
    let level = std::fs::read_to_string("levels/02-thesis-example.toml").unwrap();
    std::fs::write(src.join("mine.toml"), &level).unwrap();
    let text = BASE.replace("\"02-thesis-example\"", "\"mine.toml\"");
    let study = dir.join("data");
    let p = Protocol::parse(&text, "s.toml", &src).unwrap();
    drop(ParticipantSession::open(&study, p, "P1", T0).unwrap());
    let hashes: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(study.join("level-hashes.json")).unwrap()).unwrap();
    assert!(hashes["mine.toml"].is_string() && hashes["03-split-the-work"].is_string(), "{hashes}");
    std::fs::write(src.join("mine.toml"), level.replace("max_steps = 100", "max_steps = 90")).unwrap();
    let p = Protocol::parse(&text, "s.toml", &src).unwrap();
    let err = ParticipantSession::open(&study, p, "P2", T0).err().unwrap().to_string();
    assert!(err.contains("level \"mine.toml\" has changed since this study's first session"), "{err}");
    assert!(!study.join("P2").exists() || !study.join("P2").join(SESSION_FILE).exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Participants starting at once in a new directory all start (before, 2
/// in 17 failed with `protocol.toml: File exists`).
#[test]
fn concurrent_first_starts_in_one_directory_are_safe() {
    let p = parse(BASE).unwrap();
    for round in 0..15 {
        let dir = tempdir();
        let barrier = Arc::new(std::sync::Barrier::new(6));
        let handles: Vec<_> = (1..=6)
            .map(|n| {
                let (dir, p, barrier) = (dir.clone(), p.clone(), barrier.clone());
                std::thread::spawn(move || {
                    barrier.wait();
                    ParticipantSession::open(&dir, p, &format!("P{n}"), T0).map(drop).map_err(|e| e.to_string())
                })
            })
            .collect();
        for h in handles {
            h.join().unwrap().unwrap_or_else(|e| panic!("round {round}: {e}"));
        }
        assert_eq!(std::fs::read_to_string(dir.join("protocol.toml")).unwrap(), BASE);
        let left: Vec<_> =
            std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().ends_with(".tmp")).collect();
        assert!(left.is_empty(), "temporary files left: {left:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// A synthetic within-subject study: 12 participants x 2 conditions x 2
/// levels, played by the fickle human (its seed is the trial's), rated with
/// a participant effect. The report's paired CIs match an independent
/// computation from the exported per-participant means
/// (`tests/paired_ci.py`, Python's standard library only), and the
/// per-condition CI of C over participants' means is printed beside the
/// one over trials it replaced.
#[test]
fn a_synthetic_12_participant_study_matches_an_independent_computation() {
    let dir = tempdir();
    let p = parse(BASE).unwrap();
    for n in 1..=12u64 {
        let mut s = ParticipantSession::open(&dir, p.clone(), &format!("P{n:02}"), T0).unwrap();
        for i in 0..s.trials.len() {
            play_trial(&mut s, i, HumanKind::Fickle);
            let cond = s.trials[i].condition as i64;
            for q in &p.questions {
                let v = (2 + (n as i64 * 7 + i as i64 * 3) % 4 + cond * (n as i64 % 3)).clamp(1, 7);
                s.answer(Some(i), &q.id, v, T0).unwrap();
            }
        }
    }
    let data = StudyData::read(&dir).unwrap();
    assert!(data.problems.is_empty() && data.rows.len() == 48, "{:?}", data.problems);
    let means = dir.with_extension("means.csv");
    let out = cobot(&["study", "report", dir.to_str().unwrap(), "--means", means.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let py = std::process::Command::new("python3").arg("tests/paired_ci.py").arg(&means).output().expect("python3 runs");
    assert!(py.status.success(), "{}", String::from_utf8_lossy(&py.stderr));
    let summary = summarise(&data);
    let independent: Vec<serde_json::Value> =
        String::from_utf8(py.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(independent.len(), summary.paired.len());
    for (want, got) in independent.iter().zip(&summary.paired) {
        assert_eq!(
            (want["a"].as_str(), want["b"].as_str(), want["measure"].as_str()),
            (Some(got.a.as_str()), Some(got.b.as_str()), Some(got.measure.as_str()))
        );
        assert_eq!(want["n"].as_u64(), Some(12));
        let d = &got.test.diff;
        for (w, g) in [("mean", d.mean), ("low", d.ci_low), ("high", d.ci_high)] {
            let w = want[w].as_f64().unwrap();
            assert!((w - g.unwrap()).abs() < 1e-6, "{}: {w} vs {g:?}", got.measure);
        }
    }
    for c in &summary.conditions {
        let trials: Vec<f64> = data.valid_rows().filter(|r| r.condition == c.condition).filter_map(|r| r.c).collect();
        let naive = cobot::stats::Estimate::of(&trials);
        let width = |e: &cobot::stats::Estimate| e.ci_high.unwrap() - e.ci_low.unwrap();
        eprintln!(
            "{}: C {:.4}, 95% CI width over 12 participants' means {:.4}, over 24 trials as if independent {:.4}",
            c.condition,
            c.c.mean.unwrap(),
            width(&c.c),
            width(&naive)
        );
        assert_eq!((c.participants, c.n, c.c.n), (12, 24, 12));
    }
    std::fs::remove_file(&means).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}
