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
        "study,version,cobot,participant,trial,position,condition,model,level,outcome,T,T*,C,h_idle,r_idle,c_act,f_del_ms,collision_rate,fluent,contributed,trust,understood,committed,smooth,fun"
    );
    assert!(lines.iter().all(|l| !l.split(',').any(str::is_empty)), "{csv}");
    assert!(lines[1].starts_with(&format!("t,1,{},P1,1,1,Partner A,goal,", cobot::VERSION)), "{}", lines[1]);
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
    assert_eq!((fluent.id.as_str(), fluent.mean, fluent.median), ("fluent", Some(2.0), Some(2.0)));
    let d = summary.paired.iter().find(|x| x.measure == "fluent").unwrap();
    assert_eq!((d.a.as_str(), d.b.as_str(), d.test.diff.n, d.test.diff.mean), ("Partner A", "Partner B", 4, Some(-2.0)));
    // Differences -2, -3, -1, -2: t = -2 / (0.8165 / 2) = -4.899 on 3 df, p = 0.0163.
    assert!((d.test.t.unwrap() + 4.899).abs() < 1e-3, "{d:?}");
    assert!((d.test.p.unwrap() - 0.0163).abs() < 5e-4, "{d:?}");
    // Every participant rated "smooth" 4 under both: no spread, no p.
    assert_eq!(summary.paired.iter().find(|x| x.measure == "smooth").unwrap().test.p, None);
    assert_eq!(summary.order.iter().map(|o| (o.position, o.c.n)).collect::<Vec<_>>(), [(1, 8), (2, 8)]);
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
