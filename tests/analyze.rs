//! `cobot analyze --predictor`: other models' predictions over a recorded
//! history, on a hand-made episode whose best predictions are known.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use cobot::ai::{Explanation, ModelKind, ModelParams};
use cobot::episode::{Header, HumanSpec, RecordingSession, StepTiming};
use cobot::level::Level;
use cobot::solver::Solver;
use cobot::world::Action::{Interact, Right, Wait};
use cobot::world::{Action, JointAction};
use serde_json::Value;

mod common;
use common::{cobot, scratch, stdout};

/// A corridor along the top row: the person has one optimal way, to the
/// broccoli and on to the goal.
const LEVEL: &str = "name = \"corridor\"\nmap = \"\"\"\nHb..G\n.###.\nR....\n\"\"\"\n";

/// A person who walks that way but waits once on the broccoli, while the
/// `goal` robot, far away, waits; recorded as a played episode whose robot
/// predicted `Wait` every step.
fn hand_made_episode(dir: &Path) -> PathBuf {
    let level = Level::parse(LEVEL, "corridor").unwrap();
    let solver = Arc::new(Solver::new(&level));
    let header = Header::new(&level, None, ModelKind::Goal, ModelParams::default(), HumanSpec::Person, 5, "2026-12-14T02:00:00Z".into());
    let mut rec = RecordingSession::create(&dir.join("person.jsonl"), solver, header).unwrap();
    let recorded = Explanation { predicted_action: Some(Action::Wait), ..Explanation::default() };
    for (t, human) in [Right, Wait, Interact, Right, Right, Right, Interact].into_iter().enumerate() {
        let timing = StepTiming { ms: Some(500 * (t as u64 + 1)), idle: false };
        rec.step_timed(JointAction::new(Wait, human), &recorded, 10, timing).unwrap();
    }
    let path = rec.path().to_path_buf();
    rec.finish().unwrap();
    path
}

fn json(args: &[&str]) -> Value {
    let out = cobot(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_str(&stdout(&out)).unwrap()
}

#[test]
fn predictors_re_run_over_a_hand_made_episode() {
    let dir = scratch("predictors");
    let file = hand_made_episode(&dir);
    let file = file.to_str().unwrap();
    // As recorded: Wait predicted every step, right once in 7.
    let recorded = json(&["analyze", file, "--json"]);
    assert_eq!(recorded["action_accuracy"].as_f64(), Some(1.0 / 7.0));
    let rows = json(&["analyze", file, "--json", "--predictor", "replan,joint,static,bayes"]);
    let rows = rows.as_array().expect("one object per episode and predictor");
    let row = |p: &str| rows.iter().find(|r| r["predictor"] == p).unwrap_or_else(|| panic!("{p}"));
    // replan and bayes expect the one optimal way: all but the Wait.
    for p in ["replan", "bayes"] {
        assert_eq!(row(p)["action_accuracy"].as_f64(), Some(6.0 / 7.0), "{p}");
        assert_eq!(row(p)["goal_accuracy"].as_f64(), Some(1.0), "{p}");
    }
    // joint predicts nothing in the step after the Wait (it takes the item over).
    assert_eq!(row("joint")["action_accuracy"].as_f64(), Some(5.0 / 6.0));
    assert!(row("joint")["belief_on_actual"].is_null() && row("replan")["belief_on_actual"].is_null(), "no belief");
    assert_eq!(row("bayes")["belief_on_actual"].as_f64(), Some(1.0));
    assert!(row("static")["action_accuracy"].is_null() && row("static")["goal_accuracy"].is_null(), "a plan predicts nothing");
    // The fluency figures are the recorded ones, whoever predicts.
    for key in ["steps", "h_idle", "r_idle", "c_act", "f_del", "handover_ms", "collision_rate"] {
        assert_eq!(row("replan")[key], recorded[key], "{key}");
    }
    assert!(recorded["handover_ms"].is_null(), "the robot never moves: no hand-over to time");
    assert_eq!(recorded["f_del"].as_f64(), Some(0.0), "timed steps and no hand-over: nobody waits, F-DEL 0");
}

#[test]
fn predictors_in_the_table_and_the_csv_and_bad_names() {
    let dir = scratch("predictor_table");
    let file = hand_made_episode(&dir);
    let file = file.to_str().unwrap();
    let out = stdout(&cobot(&["analyze", file, "--predictor", "replan,static,replan"]));
    assert!(out.contains("goal + person  replan"), "the group table names the predictor:\n{out}");
    assert!(
        out.contains(
            "best predictor of goal + person: action accuracy: replan (0.857); goal accuracy: replan (1.000); belief on actual: -"
        ),
        "{out}"
    );
    assert_eq!(out.matches(&format!("{file}  replan")).count(), 1, "a predictor given twice is run once:\n{out}");
    let csv = stdout(&cobot(&["analyze", file, "--csv", "--predictor", "bayes"]));
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "file,group,predictor,steps,h_idle,r_idle,c_act,f_del,handover_ms,collision_rate,action_accuracy,goal_accuracy,belief_on_actual"
        )
    );
    assert!(lines.next().unwrap().starts_with(&format!("{file},goal + person,bayes,7,")), "{csv}");
    let bad = cobot(&["analyze", file, "--predictor", "oracle"]);
    assert_eq!(bad.status.code(), Some(2));
}
