//! The real `cobot sim` binary: the table, `--json`, and bad input.

use std::path::Path;

use cobot::world::JointState;
use cobot::{Level, Solver};
use serde_json::Value;

mod common;
use common::{cobot, stdout};

fn sim_json(args: &[&str]) -> Value {
    let o = cobot(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(stdout(&o).trim()).expect("one JSON object")
}

const EXAMPLE: &str = "levels/02-thesis-example.toml";

fn example() -> Level {
    Level::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join(EXAMPLE)).unwrap()
}

#[test]
fn static_without_a_human_takes_the_robot_solo_optimum() {
    let level = example();
    let solver = Solver::new(&level);
    let start = JointState::start(&level);
    let solo = solver.solo_cost(start.robot.as_ref().unwrap(), start.floor) as u64;
    let t_star = solver.joint_optimum().cost() as u64;
    let v = sim_json(&["sim", EXAMPLE, "--model", "static", "--human", "none", "--json"]);
    assert_eq!(v["steps"].as_u64(), Some(solo));
    assert_eq!(v["joint_optimum"].as_u64(), Some(t_star));
    assert_eq!(v["success"].as_bool(), Some(true));
    let score = v["score"].as_f64().unwrap();
    assert!((score - t_star as f64 / solo as f64).abs() < 1e-9, "{score}");
    assert_eq!(v["actions"].as_array().map(Vec::len), Some(solo as usize));
    // The human is off the grid: it never acts.
    assert!(v["actions"].as_array().unwrap().iter().all(|a| a["human"] == "Wait"));
}

#[test]
fn joint_with_joint_scores_one_and_explains_itself() {
    let v = sim_json(&["sim", EXAMPLE, "--model", "joint", "--human", "joint", "--json"]);
    assert_eq!(v["steps"], v["joint_optimum"]);
    assert_eq!(v["score"].as_f64(), Some(1.0));
    let decisions = v["decisions"].as_array().unwrap();
    assert_eq!(decisions.len() as u64, v["steps"].as_u64().unwrap());
    // The first decision predicts the human's action and names a target.
    assert!(decisions[0]["explanation"]["predicted_action"].is_string(), "{}", decisions[0]);
    assert!(decisions[0]["explanation"]["target"].is_object() || decisions[0]["explanation"]["target"].is_string());
}

#[test]
fn the_table_shows_every_step_and_the_score() {
    let o = cobot(&["sim", "02-thesis-example", "--model", "goal", "--human", "goal"]);
    assert!(o.status.success());
    let out = stdout(&o);
    let v = sim_json(&["sim", EXAMPLE, "--model", "goal", "--human", "goal", "--json"]);
    let steps = v["steps"].as_u64().unwrap();
    assert_eq!(out.lines().filter(|l| l.starts_with("T=")).count() as u64, steps, "{out}");
    let summary = format!("T = {steps}   T* = {}   C = {:.3}", v["joint_optimum"], v["score"].as_f64().unwrap());
    assert!(out.contains(&summary), "{out}");
    assert!(out.contains("robot picks up"), "{out}");
}

#[test]
fn the_same_seed_gives_the_same_episode() {
    let args = ["sim", EXAMPLE, "--model", "replan", "--human", "random", "--seed", "5", "--json"];
    let (a, b) = (sim_json(&args), sim_json(&args));
    assert_eq!(a["actions"], b["actions"]);
    assert_eq!(a["decisions"], b["decisions"]);
}

#[test]
fn bad_input_is_refused_with_status_2() {
    let o = cobot(&["sim", "no/such/level.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such/level.toml"));
    let o = cobot(&["sim", EXAMPLE, "--model", "telepathic"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("telepathic"));
}
