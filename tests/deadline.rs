//! A decision every frame: `--deadline-ms` on the command line and in the
//! episode header, and the deadline kept on an injected clock.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use cobot::agent::Context;
use cobot::ai::deadline::{Clock, Fallback};
use cobot::ai::joint::JointFollower;
use cobot::ai::{Decision, ModelKind, ModelParams};
use cobot::episode::Episode;
use cobot::human::{HumanKind, HumanParams};
use cobot::sim::{Sim, Summary, untimed};
use cobot::solver::Solver;
use cobot::world::{Agent, JointState};
use serde_json::Value;

mod common;
use common::{cobot, scratch, stderr};

#[test]
fn a_deadline_that_is_not_a_positive_number_is_refused_with_status_2() {
    for bad in ["0", "nan", "-1", "-0.5", "inf", "abc", ""] {
        for command in [&["sim", "01-first-salad"][..], &["bench", "--per-n", "1"], &["play", "01-first-salad"]] {
            let mut args = command.to_vec();
            let flag = format!("--deadline-ms={bad}");
            args.push(&flag);
            let o = cobot(&args);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
            let first = stderr(&o).lines().next().unwrap_or_default().to_string();
            assert!(first.starts_with("error: invalid value") && first.contains("is not a deadline"), "{args:?}: {first}");
        }
    }
}

#[test]
fn the_episode_header_records_the_deadline() {
    let dir = scratch("header");
    let file = dir.join("e.jsonl");
    let o = cobot(&["sim", "01-first-salad", "--model", "joint", "--deadline-ms", "7.5", "--record", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&file).unwrap();
    let header: Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(header["model_params"]["deadline_ms"].as_f64(), Some(7.5), "{header}");
    let o = cobot(&["replay", file.to_str().unwrap(), "--check"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn episodes_written_before_the_deadline_load_with_the_default() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sample-03-split-the-work.jsonl");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(!text.lines().next().unwrap().contains("deadline_ms"), "the sample predates the deadline");
    let episode: Episode = cobot::episode::load(&path).unwrap();
    assert_eq!(episode.header.model_params.deadline_ms, cobot::ai::deadline::DEFAULT_DEADLINE_MS);
}

/// A clock on which every reading advances the time by `step` µs: it
/// counts work, not time, so a test on it never depends on the machine.
fn ticking(step: u64) -> Clock {
    let now = Arc::new(AtomicU64::new(0));
    Clock::new(move || now.fetch_add(step, Ordering::Relaxed))
}

fn solver(level: &str) -> Arc<Solver> {
    Arc::new(Solver::new(&cobot::shipped::load(cobot::shipped::find(level).unwrap()).unwrap()))
}

/// `model` with the greedy human on `level`, the robot on `clock` (if any).
fn play(model: ModelKind, solver: &Arc<Solver>, clock: Option<Clock>) -> (Vec<Decision>, Summary) {
    let params = ModelParams { clock, ..ModelParams::default() };
    let mut sim = Sim::build(solver.clone(), model, HumanKind::Greedy, &params, &HumanParams::default(), 3);
    sim.run(&mut untimed);
    (sim.decisions().to_vec(), sim.summary(solver.joint_optimum().cost()))
}

fn play_joint(solver: &Arc<Solver>, clock: Option<Clock>) -> (Vec<Decision>, Summary) {
    play(ModelKind::Joint, solver, clock)
}

#[test]
fn a_clock_that_never_runs_out_changes_no_decision_of_bayes() {
    for level in ["06-narrow-corridor", "12-big-kitchen", "13-banquet"] {
        let s = solver(level);
        let (without, _) = play(ModelKind::Bayes, &s, None);
        let (with, _) = play(ModelKind::Bayes, &s, Some(ticking(0)));
        assert_eq!(with, without, "{level}");
        assert!(with.iter().all(|d| d.explanation.fallback.is_none()), "{level}");
    }
}

#[test]
fn past_the_deadline_bayes_weighs_only_the_likeliest_goals_and_says_so() {
    // Every reading jumps a second: each decision weighs one hypothesis,
    // the likeliest; at the start of 13-banquet there are thirteen.
    let s = solver("13-banquet");
    let (decisions, summary) = play(ModelKind::Bayes, &s, Some(ticking(1_000_000)));
    assert_eq!(decisions[0].explanation.fallback, Some(Fallback::Likeliest), "{:?}", decisions[0]);
    assert!(decisions.iter().all(|d| matches!(d.explanation.fallback, None | Some(Fallback::Likeliest))));
    assert!(summary.success, "{summary:?}");
}

#[test]
fn a_clock_that_never_runs_out_changes_no_decision_of_joint() {
    for level in ["06-narrow-corridor", "12-big-kitchen", "16-two-doors"] {
        let s = solver(level);
        let (without, _) = play_joint(&s, None);
        let (with, _) = play_joint(&s, Some(ticking(0)));
        assert_eq!(with, without, "{level}");
        assert!(with.iter().all(|d| d.explanation.fallback.is_none()), "{level}");
    }
}

#[test]
fn past_the_deadline_joint_falls_back_and_says_so() {
    // Every reading jumps a second: no search finishes, so every new plan
    // is a step toward the robot's own next item; the team still finishes.
    let s = solver("07-garden-salad");
    let (decisions, summary) = play_joint(&s, Some(ticking(1_000_000)));
    assert_eq!(decisions[0].explanation.fallback, Some(Fallback::Solo), "{:?}", decisions[0]);
    assert!(decisions.iter().all(|d| d.explanation.fallback != Some(Fallback::Bounded)));
    assert!(summary.success, "{summary:?}");
}

#[test]
fn a_replan_too_long_for_the_deadline_gives_way_to_a_bounded_plan() {
    // One microsecond a reading, a deadline of 400: the exact search from
    // 13-banquet's start (5169 states expanded, the clock read every 16
    // taken from the queue) runs out of its 200 readings; the weighted one
    // (about 80 expanded) fits in the 120 left to it.
    let s = solver("13-banquet");
    let mut joint = JointFollower::new(Agent::Robot).with_deadline(ticking(1), 0.4);
    let states = [JointState::start(s.level())];
    let ctx = Context { solver: &s, states: &states, actions: &[] };
    let d = joint.decide(&ctx);
    assert_eq!(d.explanation.fallback, Some(Fallback::Bounded), "{d:?}");
    let params = ModelParams { clock: Some(ticking(1)), deadline_ms: 0.4, ..ModelParams::default() };
    let mut sim = Sim::build(s.clone(), ModelKind::Joint, HumanKind::Joint, &params, &HumanParams::default(), 3);
    sim.run(&mut untimed);
    assert_eq!(sim.decisions()[0], d);
    assert!(sim.summary(s.joint_optimum().cost()).success);
}

#[test]
fn the_episode_file_marks_the_fallback() {
    let dir = scratch("fallback");
    // A deadline of a microsecond leaves no search any time at all, and
    // `bayes` time for its likeliest hypothesis only.
    for (model, fallback) in [("joint", "solo"), ("bayes", "likeliest")] {
        let file = dir.join(format!("{model}.jsonl"));
        let o = cobot(&["sim", "07-garden-salad", "--model", model, "--deadline-ms", "0.001", "--record", file.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&file).unwrap();
        let first_step: Value = serde_json::from_str(text.lines().nth(1).unwrap()).unwrap();
        assert_eq!(first_step["explanation"]["fallback"].as_str(), Some(fallback), "{first_step}");
        let o = cobot(&["replay", file.to_str().unwrap(), "--check"]);
        assert!(o.status.success(), "{model}: {}", stderr(&o));
    }
}

#[test]
fn decisions_can_be_timed_and_held_to_the_deadline_by_the_processor_clock() {
    for command in [
        &["sim", "01-first-salad", "--model", "mcts", "--budget-ms", "1"][..],
        &["bench", "--per-n", "1", "--items", "2..2", "--models", "joint,mcts", "--humans", "greedy", "--budget-ms", "1"],
    ] {
        let mut args = command.to_vec();
        args.extend(["--clock", "cpu"]);
        let o = cobot(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let out = common::stdout(&o);
        assert!(out.contains("(decisions on the processor clock)"), "{args:?}: {out}");
    }
    let o = cobot(&["sim", "01-first-salad", "--clock", "sundial"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).lines().next().unwrap_or_default().contains("invalid value 'sundial'"), "{}", stderr(&o));
}

#[test]
fn bench_times_gives_each_models_decision_times_per_level_and_over_all() {
    let o = cobot(&[
        "bench",
        "--per-n",
        "1",
        "--items",
        "2..3",
        "--models",
        "joint,mcts",
        "--humans",
        "greedy",
        "--budget-ms",
        "1",
        "--times",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = common::stdout(&o);
    let mut lines = out.lines();
    assert_eq!(
        lines.next(),
        Some(
            "level,ai,decisions,p50_us,p99_us,max_us,past_deadline,past_budget_1ms,cpu_p50_us,cpu_p99_us,cpu_max_us,cpu_past_deadline,cpu_past_budget_1ms"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.rsplitn(12, ',').collect::<Vec<_>>().into_iter().rev().collect()).collect();
    // Two levels, then all, each with joint and mcts in turn.
    assert_eq!(rows.len(), 6, "{out}");
    let decisions = |r: &Vec<&str>| r[1].parse::<usize>().unwrap();
    for (i, ai) in ["joint", "mcts"].into_iter().enumerate() {
        let [a, b, all] = [&rows[i], &rows[2 + i], &rows[4 + i]];
        assert!(a[0].ends_with(&format!(",{ai}")) && all[0] == format!("\"all\",{ai}"), "{out}");
        assert_eq!(decisions(a) + decisions(b), decisions(all), "{out}");
        assert_eq!(all[6] == "-", ai == "joint", "only mcts has a budget: {out}");
        assert_eq!(all[11] == "-", ai == "joint", "only mcts has a budget, on the processor too: {out}");
        // The processor times are figures too.
        assert!(all[10].parse::<f64>().is_ok(), "{out}");
    }
}

/// The time each decision of `model` takes by `clock`, its own clock too,
/// with the greedy human on `level`, in microseconds.
fn durations_on(model: ModelKind, level: &str, params: ModelParams, clock: Clock) -> Vec<u64> {
    let s = solver(level);
    let params = ModelParams { clock: Some(clock.clone()), ..params };
    let mut sim = Sim::build(s, model, HumanKind::Greedy, &params, &HumanParams::default(), 3);
    sim.run(&mut |decide: &mut dyn FnMut()| {
        let t0 = clock.micros();
        decide();
        (clock.micros() - t0) * 1000
    });
    sim.decide_ns().iter().map(|ns| ns / 1000).collect()
}

#[test]
fn every_decision_ends_by_its_deadline_on_the_injected_clock() {
    // A reading of 20 µs lets most searches end, one of 500 µs stops most.
    // The fifth of the deadline that joint and bayes leave after their
    // searches covers the readings that stop them; past the deadline a
    // decision reads the clock no more than twice (the check that stops it
    // and the timer's own). Before, an answer to a stall started its six
    // searches whatever the time: 11 ms for a deadline of 4 on 06.
    for (step, deadline_ms) in [(20, 16.0), (100, 16.0), (500, 16.0), (20, 4.0), (100, 4.0)] {
        for level in ["06-narrow-corridor", "13-banquet", "16-two-doors"] {
            for model in [ModelKind::Joint, ModelKind::Bayes] {
                let params = ModelParams { deadline_ms, ..ModelParams::default() };
                let times = durations_on(model, level, params, ticking(step));
                let limit = (deadline_ms * 1000.0) as u64 + 2 * step;
                let over: Vec<_> = times.iter().enumerate().filter(|&(_, &t)| t > limit).collect();
                assert!(over.is_empty(), "{model:?} {level} step {step} deadline {deadline_ms}: {over:?} past {limit} µs");
            }
        }
    }
}

#[test]
fn every_mcts_decision_ends_by_its_budget_on_the_injected_clock() {
    // The budget counts inside the deadline: the search stops at the
    // smaller, before a simulation that would end past it at the mean pace
    // (one reading each here) plus what the explanation took the decision
    // before (none before the first); then it reads the clock at the end
    // of the search and of the explanation, and the timer once: four
    // readings at most.
    for step in [20, 500] {
        for level in ["06-narrow-corridor", "13-banquet"] {
            for (budget_ms, deadline_ms) in [(10.0, 16.0), (10.0, 4.0)] {
                let params = ModelParams { budget_ms, deadline_ms, ..ModelParams::default() };
                let times = durations_on(ModelKind::Mcts, level, params, ticking(step));
                let limit = (f64::min(budget_ms, deadline_ms) * 1000.0) as u64 + 4 * step;
                let over: Vec<_> = times.iter().enumerate().filter(|&(_, &t)| t > limit).collect();
                assert!(over.is_empty(), "{level} step {step} budget {budget_ms} deadline {deadline_ms}: {over:?} past {limit} µs");
            }
        }
    }
}

#[test]
fn past_the_deadline_joint_starts_no_more_searches() {
    // Every reading is a second, so every search stops at its first look
    // at the clock. A decision past its deadline then tries one exact
    // search and one bounded one, whatever it answers: ten readings at
    // most with the timer's. Before, an answer to a stall on 06 started a
    // search for each of its six actions (20 readings).
    for level in ["06-narrow-corridor", "13-banquet"] {
        let times = durations_on(ModelKind::Joint, level, ModelParams::default(), ticking(1_000_000));
        let readings: Vec<u64> = times.iter().map(|t| t / 1_000_000).collect();
        assert!(readings.iter().all(|&r| r <= 10), "{level}: {readings:?}");
    }
}
