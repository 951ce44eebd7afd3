//! `cobot env` (the world as an environment for a trainer) through the real
//! binary, and `assets/cobot_env.py`, its PettingZoo-shaped wrapper, from
//! Python.

use std::io::Write;
use std::process::{Command, Stdio};

mod common;
use common::{cobot, cobot_cmd, manifest_dir, stderr, stdout};

use serde_json::{Value, json};

/// The answers of `cobot env ARGS` to `requests`, one JSON value each.
fn answers(args: &[&str], requests: &[Value]) -> Vec<Value> {
    let mut child =
        cobot_cmd(&[&["env"], args].concat()).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("runs");
    let mut input = String::new();
    for r in requests {
        input.push_str(&r.to_string());
        input.push('\n');
    }
    child.stdin.take().expect("stdin").write_all(input.as_bytes()).expect("writes");
    let o = child.wait_with_output().expect("ends");
    assert!(o.status.success(), "cobot env {args:?}: {}", stderr(&o));
    let out = stdout(&o);
    let values: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).expect("each answer is one JSON line")).collect();
    assert_eq!(values.len(), requests.len(), "one answer per request: {out}");
    values
}

/// One optimal joint plan of a shipped level, from `cobot solve --json`.
fn optimal_plan(level: &str) -> Vec<(String, String)> {
    let o = cobot(&["solve", level, "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(&stdout(&o)).expect("json");
    let word = |a: &Value| a.as_str().expect("an action").to_lowercase();
    v["plan"].as_array().expect("a plan").iter().map(|s| (word(&s["robot"]), word(&s["human"]))).collect()
}

#[test]
fn the_optimal_plan_played_through_env_scores_one() {
    let plan = optimal_plan("02-thesis-example");
    let mut requests = vec![json!({"reset": {"level": "02-thesis-example", "seed": 5, "solve": true}})];
    requests.extend(plan.iter().map(|(r, h)| json!({"step": {"robot": r, "human": h}})));
    let a = answers(&[], &requests);
    let reset = &a[0];
    assert_eq!(reset["T*"], plan.len());
    assert_eq!(reset["seed"], 5);
    assert_eq!(reset["seats"], json!({"robot": "you", "human": "you"}));
    // The start observation is the protocol's step message, each seat its own side.
    let (r0, h0) = (&reset["observations"]["robot"], &reset["observations"]["human"]);
    assert_eq!(r0["type"], "step");
    assert_eq!(r0["t"], 0);
    assert_eq!(r0["me"], h0["partner"]);
    assert_eq!(r0["partner"], h0["me"]);
    assert_eq!(r0["last"], Value::Null);
    assert_eq!(r0["total"], 2);
    assert_eq!(reset["level"]["map"][4], "....G");
    let steps = &a[1..];
    for (i, s) in steps.iter().enumerate() {
        assert_eq!(s["t"], i + 1);
        assert_eq!(s["reward"], -1);
        assert_eq!(s["done"], i + 1 == plan.len(), "step {i}");
        assert_eq!(s["actions"]["robot"], plan[i].0);
        assert_eq!(s["observations"]["human"]["last"], json!({"me": plan[i].1, "partner": plan[i].0}));
    }
    let last = steps.last().expect("steps");
    assert_eq!(last["outcome"], "success");
    assert_eq!(last["C"], 1.0);
    assert_eq!(last["observations"]["robot"]["delivered"], 2);
    let events: Vec<&Value> = steps.iter().flat_map(|s| s["events"].as_array().expect("events")).collect();
    let kinds: Vec<&str> = events.iter().map(|e| e["event"].as_str().expect("kind")).collect();
    assert_eq!(kinds.iter().filter(|k| **k == "picked_up").count(), 2, "{events:?}");
    assert_eq!(kinds.iter().filter(|k| **k == "delivered").count(), 2, "{events:?}");
    assert!(!kinds.contains(&"failed_move"), "an optimal plan has no failed move: {events:?}");
}

#[test]
fn a_head_on_move_is_a_failed_move_event_and_a_wall_is_none() {
    // 01-first-salad: the robot at (0,2), the human at (4,2), same row.
    let mut requests = vec![json!({"reset": {"level": "01-first-salad"}})];
    requests.push(json!({"step": {"robot": "left", "human": "right"}})); // both into the wall
    requests.extend((0..2).map(|_| json!({"step": {"robot": "right", "human": "left"}})));
    requests.push(json!({"step": {"robot": "right", "human": "left"}})); // both into (2,2)
    let a = answers(&[], &requests);
    assert_eq!(a[1]["events"], json!([]), "a move into a wall is no failed move");
    assert_eq!(a[3]["observations"]["robot"]["me"], json!({"x": 1, "y": 2, "holding": null}), "{}", a[3]);
    assert_eq!(a[3]["observations"]["robot"]["partner"], json!({"x": 3, "y": 2, "holding": null}));
    assert_eq!(
        a[4]["events"],
        json!([{"event": "failed_move", "agent": "robot", "action": "right"}, {"event": "failed_move", "agent": "human", "action": "left"}])
    );
}

#[test]
fn bad_requests_are_answered_with_an_error_and_change_nothing() {
    let requests = [
        json!({"step": {"robot": "up", "human": "up"}}),
        json!({"reset": {"level": "no-such-level"}}),
        json!({"reset": {"level": {"gen": {"items": 3, "style": "tunnel"}}}}),
        json!({"reset": {"level": "01-first-salad", "colour": 1}}),
        json!({"reset": {"level": {"gen": {"items": 3, "style": "corridor", "seed": 9}}}}),
        json!({"step": {"robot": "Up", "human": "wait"}}),
        json!({"step": {"robot": "up"}}),
        json!({"step": {"robot": "wait", "human": "wait"}}),
    ];
    let a = answers(&[], &requests);
    let error = |i: usize| a[i]["error"].as_str().unwrap_or_else(|| panic!("answer {i} is an error: {}", a[i])).to_string();
    assert!(error(0).contains("no episode"), "{}", error(0));
    assert!(error(1).contains("no-such-level") && error(1).contains("cobot levels"), "{}", error(1));
    assert!(error(2).contains("unknown style \"tunnel\""), "{}", error(2));
    assert!(error(3).contains("colour"), "{}", error(3));
    assert_eq!(a[4]["level"]["name"], "Corridor 8x4 n=3 seed=9");
    assert!(error(5).contains("unknown action \"Up\""), "{}", error(5));
    assert!(error(6).contains("no action for the human"), "{}", error(6));
    // The refused steps played nothing: this is still t = 1.
    assert_eq!(a[7]["t"], 1);
}

#[test]
fn a_built_in_human_plays_its_seat_the_same_way_for_the_same_seed() {
    let requests: Vec<Value> = std::iter::once(json!({"reset": {"level": "03-split-the-work", "seed": 11}}))
        .chain((0..30).map(|_| json!({"step": {"robot": "wait"}})))
        .collect();
    let a = answers(&["--human", "boltzmann"], &requests);
    assert_eq!(a[0]["seats"], json!({"robot": "you", "human": "boltzmann"}));
    let humans = |a: &[Value]| a[1..].iter().map(|s| s["actions"]["human"].clone()).collect::<Vec<_>>();
    assert_eq!(humans(&a), humans(&answers(&["--human", "boltzmann"], &requests)), "same seed, same human");
    // Giving the built-in seat an action is refused, naming who plays it.
    let b = answers(&["--human", "goal"], &[json!({"reset": {"level": "01"}}), json!({"step": {"robot": "up", "human": "up"}})]);
    assert!(b[1]["error"].as_str().expect("an error").contains("played by cobot (goal)"), "{}", b[1]);
    // An outside program cannot be given a seat the trainer already holds.
    let o = cobot(&["env", "--human", "exec:python3 assets/example_agent.py"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("already yours"), "{}", stderr(&o));
}

#[test]
fn the_python_wrapper_drives_whole_episodes() {
    let script = r#"
import sys
sys.path.insert(0, "assets")
from cobot_env import CobotEnv, CobotEnvError

# Both seats random on a tiny level: every episode ends, by success or by max_steps.
with CobotEnv(level="01-first-salad", binary=sys.argv[1], solve=True) as env:
    assert env.possible_agents == ["robot", "human"]
    for seed in range(3):
        obs, infos = env.reset(seed=seed)
        assert env.agents == ["robot", "human"], env.agents
        assert obs["robot"]["me"] == obs["human"]["partner"]
        assert infos["robot"]["T*"] == 10
        ret, steps = 0, 0
        while env.agents:
            actions = {a: env.action_space(a).sample() for a in env.agents}
            obs, rewards, terms, truncs, infos = env.step(actions)
            ret += rewards["robot"]
            steps += 1
        assert terms["robot"] != truncs["robot"]
        assert ret == -steps == -infos["human"]["t"]
        assert truncs["robot"] == (steps == 100), (steps, truncs)
    try:
        env.step({"robot": "up", "human": "up"})
        raise SystemExit("a step after the end was accepted")
    except CobotEnvError as e:
        assert "over" in str(e), e

# A trainer's robot (integer actions) with cobot's greedy human: finishes.
with CobotEnv(level="02-thesis-example", binary=sys.argv[1], human="greedy") as env:
    obs, _ = env.reset(seed=1)
    assert env.agents == ["robot"]
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({"robot": 4})
    assert terms["robot"], "the greedy human delivers everything while the robot waits"
print("ok")
"#;
    let o = Command::new("python3")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_cobot"))
        .current_dir(manifest_dir())
        .output()
        .expect("python3 runs");
    assert!(o.status.success(), "{}\n{}", stdout(&o), stderr(&o));
    assert_eq!(stdout(&o).trim(), "ok");
}

#[test]
fn the_bench_prints_its_figures() {
    let o = cobot(&["env", "--bench", "2000", "--bench-level", "01-first-salad"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("steps/s wall clock") && out.contains("steps/s of processor time"), "{out}");
    let o = cobot(&["env", "--bench", "10", "--bench-level", "no-such"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
