//! Outside agents (`exec:` seats, agent protocol v1, `assets/AGENTS.md`)
//! through the real binary: the example agent plays every shipped level in
//! either seat, and every way an agent can fail ends the episode at once
//! with a message, status 1, no process left behind and a valid incomplete
//! episode.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

mod common;
use common::{cobot, cobot_cmd, scratch, stderr, stdout};

const EXAMPLE: &str = "python3 assets/example_agent.py";

/// The processes still running whose command line holds `token`.
fn running_with(token: &str) -> Vec<String> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").expect("/proc").flatten() {
        if !entry.file_name().to_string_lossy().bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        if let Ok(cmd) = std::fs::read(entry.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            if cmd.contains(token) {
                out.push(format!("{}: {cmd}", entry.file_name().to_string_lossy()));
            }
        }
    }
    out
}

fn check(file: &Path) -> String {
    let o = cobot(&["replay", &file.to_string_lossy(), "--check"]);
    assert!(o.status.success(), "replay --check {}: {}", file.display(), stderr(&o));
    stdout(&o)
}

/// `sim LEVEL` with the example agent in `seat` and, in the other, the
/// `joint` human or the `bayes` model, recorded into `file`.
fn example_sim(level: &str, seat: &str, file: &Path) -> Output {
    let agent = format!("exec:{EXAMPLE}");
    let record = format!("--record={}", file.display());
    let args: Vec<&str> = match seat {
        "robot" => vec!["sim", level, "--model", &agent, "--human", "joint", &record],
        _ => vec!["sim", level, "--model", "bayes", "--human", &agent, &record],
    };
    cobot(&args)
}

/// Where the example agent cannot finish, and why: in the narrow corridor
/// every built-in robot stands idle at the corridor's end after its last
/// delivery, between the human and the only goal, for good.
const PARTNER_BLOCKS: &[(&str, &str)] = &[("06-narrow-corridor", "human")];

#[test]
fn the_example_agent_plays_every_shipped_level_in_either_seat_and_its_episodes_check() {
    let dir = scratch("example");
    let jobs: Vec<(&str, &str)> = cobot::shipped::LEVELS.iter().flat_map(|l| [(l.stem(), "robot"), (l.stem(), "human")]).collect();
    let results: Vec<(String, Output, PathBuf)> = std::thread::scope(|s| {
        let chunks: Vec<_> = jobs.chunks(jobs.len().div_ceil(4)).collect();
        let handles: Vec<_> = chunks
            .into_iter()
            .map(|chunk| {
                let dir = &dir;
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&(level, seat)| {
                            let file = dir.join(format!("{level}-{seat}.jsonl"));
                            (format!("{level} as {seat}"), example_sim(level, seat, &file), file)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    for (what, o, file) in &results {
        assert!(o.status.success(), "{what}: {}", stderr(o));
        let report = check(file);
        let blocked = PARTNER_BLOCKS.iter().any(|&(l, s)| what == &format!("{l} as {s}"));
        if !blocked {
            assert!(stdout(o).contains("success"), "{what}: the example agent should finish the level:\n{}", stdout(o));
            assert!(report.contains("outcome success"), "{what}: {report}");
        }
        assert!(report.contains("outside agent \"example-agent 1.0\" (python3 assets/example_agent.py)"), "{what}: {report}");
    }
}

#[test]
fn bench_plays_the_example_agent_in_either_seat() {
    let dir = scratch("bench");
    std::fs::copy(common::manifest_dir().join("levels/03-split-the-work.toml"), dir.join("03.toml")).unwrap();
    let levels = dir.to_string_lossy().to_string();
    let agent = format!("exec:{EXAMPLE}");
    for seat in [["--model", &agent, "--humans", "goal,greedy"], ["--human", &agent, "--models", "goal,replan"]] {
        let mut args = vec!["bench", "--levels", &levels, "--format", "csv"];
        args.extend(seat);
        let o = cobot(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let out = stdout(&o);
        let rows: Vec<&str> = out.lines().filter(|l| l.starts_with("all,")).collect();
        assert_eq!(rows.len(), 2, "{out}");
        assert!(rows.iter().all(|r| r.contains(",exec,")), "{out}");
        // Every episode finished: a success rate of 1.
        assert!(rows.iter().all(|r| r.split(',').nth(7) == Some("1.0000")), "{out}");
    }
}

/// What a misbehaving agent must lead to: status 1 within the bound, the
/// message, no process left, and an incomplete episode that says why.
struct Expect<'a> {
    kind: &'a str,
    /// What the message says was wrong.
    what: &'a str,
    /// A line of the agent's stderr the message quotes.
    stderr_line: &'a str,
    /// The step it failed at (`None`: the start).
    t: Option<usize>,
    /// Whether it may fail a few steps later than `t` (an agent that writes
    /// replies unasked is caught when one is there to see).
    or_later: bool,
}

fn misbehaving(seat: &str, e: &Expect) {
    let dir = scratch(&format!("{}-{seat}", e.kind));
    let file = dir.join("ep.jsonl");
    let token = format!("token-{}-{seat}-{}", e.kind, std::process::id());
    let agent = format!("exec:python3 tests/agents/misbehave.py {} 2 {token}", e.kind);
    let record = format!("--record={}", file.display());
    let (model, human) = if seat == "robot" { (agent.as_str(), "goal") } else { ("goal", agent.as_str()) };
    let started = Instant::now();
    let o = cobot(&["sim", "07-garden-salad", "--model", model, "--human", human, "--agent-timeout-ms", "2000", &record]);
    let took = started.elapsed();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{}: {err}", e.kind);
    // The start has 10 s, every step 2 s: well within a minute however loaded the machine.
    assert!(took < Duration::from_secs(60), "{}: took {took:?}", e.kind);
    let (t, what) = match (e.t, e.or_later) {
        (Some(_), true) => {
            (format!("at step t={}", err.split("at step t=").nth(1).and_then(|r| r.split(':').next()).unwrap_or("?")), e.what)
        }
        (Some(t), false) => (format!("at step t={t}"), e.what),
        (None, _) => ("at the start".to_string(), e.what),
    };
    if e.or_later {
        let at: usize = t.trim_start_matches("at step t=").parse().expect("a step");
        assert!(at >= e.t.unwrap(), "{}: {err}", e.kind);
    }
    let at = t;
    let name = if e.t.is_some() { format!("\"misbehave-{}\"", e.kind) } else { "`python3 tests/agents/misbehave.py".into() };
    assert!(err.contains(&format!("the {seat} agent {name}")), "{}: {err}", e.kind);
    assert!(err.contains(&format!("failed {at}: {what}")), "{}: {err}", e.kind);
    assert!(err.contains(e.stderr_line), "{}: {err}", e.kind);
    assert!(running_with(&token).is_empty(), "{}: left running: {:?}", e.kind, running_with(&token));
    let report = check(&file);
    let t: usize = at.strip_prefix("at step t=").map_or(0, |t| t.parse().unwrap());
    assert!(report.contains(&format!("incomplete (stopped at t={t}: the {seat} agent")), "{}: {report}", e.kind);
    assert!(report.contains(e.what), "{}: {report}", e.kind);
    assert!(report.contains(&format!("T = {t} so far")), "{}: {report}", e.kind);
}

const FAILURES: &[Expect] = &[
    Expect { kind: "slow", what: "no reply within 2000 ms", stderr_line: "misbehave slow: now at t=2", t: Some(2), or_later: false },
    Expect {
        kind: "crash",
        what: "it exited (exit status 1) before replying",
        stderr_line: "RuntimeError: the agent crashed on purpose",
        t: Some(2),
        or_later: false,
    },
    Expect {
        kind: "exit",
        what: "it exited (exit status 3) before replying",
        stderr_line: "misbehave exit: now at t=2",
        t: Some(2),
        or_later: false,
    },
    Expect { kind: "json", what: "the reply is not JSON", stderr_line: "misbehave json: now at t=2", t: Some(2), or_later: false },
    Expect { kind: "unknown", what: "unknown action \"jump\"", stderr_line: "misbehave unknown: now at t=2", t: Some(2), or_later: false },
    Expect {
        kind: "missing",
        what: "the reply has no \"action\"",
        stderr_line: "misbehave missing: now at t=2",
        t: Some(2),
        or_later: false,
    },
    Expect {
        kind: "flood",
        what: "it wrote a line longer than 64 KiB",
        stderr_line: "misbehave flood: now at t=2",
        t: Some(2),
        or_later: false,
    },
    Expect {
        kind: "deaf",
        what: "it wrote a line nobody asked for before step t=",
        stderr_line: "misbehave deaf: now at t=2",
        t: Some(3),
        or_later: true,
    },
];

#[test]
fn every_failure_of_a_robot_agent_stops_the_episode_cleanly() {
    for e in FAILURES {
        misbehaving("robot", e);
    }
}

#[test]
fn every_failure_of_a_human_agent_stops_the_episode_cleanly() {
    for e in FAILURES {
        misbehaving("human", e);
    }
}

#[test]
fn an_agent_that_never_answers_start_or_never_reads_fails_at_its_deadline() {
    // `start` has its own, longer deadline (10 s): one run of it.
    misbehaving(
        "human",
        &Expect {
            kind: "start",
            what: "no reply to start within 10000 ms",
            stderr_line: "misbehave start: started",
            t: None,
            or_later: false,
        },
    );
    let dir = scratch("deaf-sh");
    let file = dir.join("ep.jsonl");
    let record = format!("--record={}", file.display());
    let o = cobot(&["sim", "01", "--human", "exec:sh tests/agents/deaf.sh", "--agent-timeout-ms", "300", &record]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the human agent \"deaf\" (sh tests/agents/deaf.sh) failed at step t=0: no reply within 300 ms"),
        "{}",
        stderr(&o)
    );
    assert!(running_with("tests/agents/deaf.sh").is_empty());
    assert!(check(&file).contains("incomplete (stopped at t=0"));
}

#[test]
fn a_program_that_cannot_start_is_named() {
    let o = cobot(&["sim", "01", "--human", "exec:no-such-agent-program --x"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(
            "the human agent `no-such-agent-program --x` failed at the start: cannot start \"no-such-agent-program\": no such program"
        ),
        "{}",
        stderr(&o)
    );
    let o = cobot(&["sim", "01", "--human", "exec:'unclosed"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn an_interrupted_cobot_leaves_no_agent_behind() {
    let dir = scratch("interrupted");
    let token = format!("token-interrupt-{}", std::process::id());
    let agent = format!("exec:python3 tests/agents/misbehave.py slow 1 {token}");
    let record = format!("--record={}", dir.join("ep.jsonl").display());
    let mut child = cobot_cmd(&["sim", "07", "--human", &agent, "--agent-timeout-ms", "60000", &record])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Until the agent has played step 0 and sleeps at step 1.
    let file = dir.join("ep.jsonl");
    let played = || std::fs::read_to_string(&file).is_ok_and(|s| s.lines().count() >= 2);
    let until = Instant::now() + Duration::from_secs(30);
    while !played() && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(played() && !running_with(&token).is_empty(), "the agent plays");
    // SAFETY: a signal to the child this test started.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGTERM);
    }
    let status = child.wait().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert!(status.code() == Some(128 + libc::SIGTERM) || status.signal().is_some(), "{status:?}");
    assert!(running_with(&token).is_empty(), "left running: {:?}", running_with(&token));
    let report = check(&dir.join("ep.jsonl"));
    assert!(report.contains("incomplete"), "{report}");
}

/// The game (`cobot play --model exec:CMD`) starts the robot's agent after
/// the episode's header is written: the name it gives is recorded as an
/// `agent_started` event, and the agent is told the end when the player
/// leaves.
#[test]
fn the_game_records_the_robot_agents_name_and_tells_it_the_end() {
    use cobot::ai::{ModelKind, ModelParams};
    use cobot::tui::game::{Game, RecordTo};
    use cobot::tui::robot::registry_factory_with;
    use cobot::world::Action;

    let dir = scratch("game-exec");
    let ended = dir.join("ended.txt");
    let agent = dir.join("ender.py");
    std::fs::write(
        &agent,
        format!(
            "import json, sys\nfor line in sys.stdin:\n    m = json.loads(line)\n    if m['type'] == 'start':\n        print(json.dumps({{'name': 'ender 1'}}), flush=True)\n    elif m['type'] == 'step':\n        print(json.dumps({{'action': 'wait'}}), flush=True)\n    else:\n        open({:?}, 'w').write(m['outcome'] + ' ' + str(m['T']))\n        break\n",
            ended.display().to_string()
        ),
    )
    .expect("writes the agent");
    let spec = cobot::agent::exec::AgentSpec::parse(&format!("python3 {}", agent.display())).expect("a command");
    let params = ModelParams { agent: Some(Box::new(spec)), ..ModelParams::default() };
    let level = cobot::shipped::load(cobot::shipped::find("01-first-salad").expect("shipped")).expect("loads");
    let solver = std::sync::Arc::new(cobot::Solver::new(&level));
    let record = RecordTo { dir: dir.join("episodes"), level_path: None, model_params: params.clone(), seats: None };
    let factory = registry_factory_with(params);
    let mut game = Game::new(solver, 10u32, ModelKind::Exec, factory, 3, cobot::tui::Pace::TurnBased, Some(&record), None).expect("a game");
    for _ in 0..2 {
        assert!(game.wait_for_robot(Duration::from_secs(15)), "the agent answers");
        game.human_key(Action::Wait);
    }
    assert!(game.wait_for_robot(Duration::from_secs(15)));
    game.quit();
    let file = game.recorded().expect("the episode is recorded").to_string();
    drop(game);
    let deadline = Instant::now() + Duration::from_secs(10);
    while !ended.exists() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(std::fs::read_to_string(&ended).expect("the agent was told the end"), "quit 2");
    let text = std::fs::read_to_string(&file).expect("the episode");
    assert!(text.contains(r#""event":"agent_started","t":0,"seat":"robot","name":"ender 1""#), "{text}");
    let replayed = check(Path::new(&file));
    assert!(replayed.contains("model outside agent \"ender 1\" (python3"), "{replayed}");
    let out = scratch("game-exec-export");
    let o = cobot(&["export", &dir.join("episodes").to_string_lossy(), "--out", &out.to_string_lossy()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("episodes.csv")).expect("episodes.csv");
    assert!(csv.lines().nth(1).expect("a row").contains("ender 1"), "{csv}");
}
