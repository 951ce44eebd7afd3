//! The real `cobot` binary: `solve`, `levels`, `gen`, bad input and `--help`.

use std::process::Output;

use cobot::world::{JointAction, JointState, step};
use cobot::{Level, Solver};
use serde_json::Value;

mod common;
use common::{cobot, cobot_in, manifest_dir, scratch as temp_dir, stderr, stdout};

fn load(path: &str) -> Level {
    Level::load(&manifest_dir().join(path)).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_no_panic(o: &Output) {
    let err = stderr(o);
    assert!(!err.contains("panicked"), "the binary panicked:\n{err}");
}

// ---- solve -------------------------------------------------------------------

#[test]
fn solve_prints_the_optima_and_a_timestep_table() {
    let o = cobot(&["solve", "levels/02-thesis-example.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let level = load("levels/02-thesis-example.toml");
    let solver = Solver::new(&level);
    let t_star = solver.joint_optimum().cost();
    let start = JointState::start(&level);
    let (robot, human) =
        (solver.solo_cost(start.robot.as_ref().unwrap(), start.floor), solver.solo_cost(start.human.as_ref().unwrap(), start.floor));
    assert!(out.contains(&format!("joint optimum T* = {t_star}")), "{out}");
    assert!(out.contains(&format!("solo optima: robot {robot}, human {human}")), "{out}");
    assert_eq!(robot, 20, "figure 5.6");
    // One row per timestep, T=0 to T=T*-1, like figure 5.6.
    let rows: Vec<&str> = out.lines().filter(|l| l.starts_with("T=")).collect();
    assert_eq!(rows.len(), t_star as usize, "{out}");
    for (t, row) in rows.iter().enumerate() {
        assert!(row.starts_with(&format!("T={t} ")), "{row}");
    }
    assert_eq!(out.matches("picks up").count(), level.n_items(), "{out}");
    assert_eq!(out.matches("delivers").count(), level.n_items(), "{out}");
    assert!(out.contains("picks up broccoli (2,1)") && out.contains("picks up carrot (0,3)"), "{out}");
}

#[test]
fn solve_json_has_the_documented_keys_and_the_plan_replays() {
    let o = cobot(&["solve", "levels/05-kitchen-counter.toml", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_str(stdout(&o).trim()).expect("one JSON object");
    let t_star = v["joint_optimum"].as_u64().expect("joint_optimum") as u32;
    assert!(v["solo_optimum"]["robot"].as_u64().is_some() && v["solo_optimum"]["human"].as_u64().is_some(), "{v}");
    assert!(v["solve_ms"].as_f64().is_some_and(|ms| ms >= 0.0), "{v}");
    let plan = v["plan"].as_array().expect("plan");
    assert_eq!(plan.len() as u32, t_star);
    let names = ["Up", "Down", "Left", "Right", "Wait", "Interact"];
    for step_json in plan {
        for agent in ["robot", "human"] {
            let a = step_json[agent].as_str().unwrap_or_else(|| panic!("{step_json}"));
            assert!(names.contains(&a), "action name {a}");
        }
    }
    let level = load("levels/05-kitchen-counter.toml");
    assert_eq!(t_star, Solver::new(&level).joint_optimum().cost());
    let actions: Vec<JointAction> = serde_json::from_value(v["plan"].clone()).expect("plan of joint actions");
    let end = actions.iter().fold(JointState::start(&level), |s, a| step(&level, &s, *a));
    assert!(end.is_done(&level), "the plan delivers everything in T* = {t_star} steps");
}

#[test]
fn solve_takes_a_shipped_level_by_name_from_any_directory() {
    let elsewhere = temp_dir("elsewhere");
    for name in ["01-first-salad", "01-first-salad.toml", "levels/01-first-salad", "1", "first-salad"] {
        let o = cobot_in(&elsewhere, &["solve", name, "--json"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let v: Value = serde_json::from_str(stdout(&o).trim()).expect("JSON");
        assert_eq!(v["level"], "First salad");
    }
    let o = cobot_in(&elsewhere, &["solve", "99-no-such-level"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o).trim(),
        "cobot: 99-no-such-level: no such level file, nor a shipped level of that name; `cobot levels` lists the shipped ones"
    );
    let o = cobot_in(&elsewhere, &["solve", "two"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("did you mean 08-two-goals or 15-two-ends or 16-two-doors?"), "{}", stderr(&o));
    std::fs::remove_dir_all(elsewhere).ok();
}

#[test]
fn a_bad_level_exits_with_status_2_and_the_place_of_the_error() {
    let o = cobot(&["solve", "tests/fixtures/mixed-levels/02-stray-character.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert_no_panic(&o);
    assert_eq!(
        stderr(&o).trim(),
        "cobot: tests/fixtures/mixed-levels/02-stray-character.toml:6:3: unknown map character '?' (expected . # G R H or a-z)"
    );
    assert!(stdout(&o).is_empty());
    let o = cobot(&["solve", "tests/fixtures/a-directory.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o).trim(), "cobot: tests/fixtures/a-directory.toml: is a directory, not a level file");
}

// ---- levels ------------------------------------------------------------------

#[test]
fn levels_lists_every_shipped_level() {
    let o = cobot(&["levels"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert_eq!(rows.len(), cobot::shipped::LEVELS.len(), "{out}");
    for (row, shipped) in rows.iter().zip(cobot::shipped::LEVELS) {
        let level = cobot::shipped::load(shipped).unwrap();
        let t_star = Solver::new(&level).joint_optimum().cost();
        let cols: Vec<&str> = row.split_whitespace().collect();
        assert_eq!(cols[0], shipped.file, "{row}");
        assert!(row.contains(&level.name), "{row}");
        let tail = &cols[cols.len() - 3..];
        assert_eq!(tail, [format!("{}x{}", level.width, level.height), level.n_items().to_string(), t_star.to_string()], "{row}");
    }
}

#[test]
fn levels_flags_a_bad_file_and_lists_the_good_ones() {
    let o = cobot(&["levels", "tests/fixtures/mixed-levels"]);
    assert_eq!(o.status.code(), Some(2));
    assert_no_panic(&o);
    let out = stdout(&o);
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert_eq!(rows.len(), 3, "{out}");
    assert!(rows[0].starts_with("01-good.toml") && rows[0].contains("Good") && !rows[0].contains("INVALID"), "{out}");
    assert!(
        rows[1].starts_with("02-stray-character.toml")
            && rows[1].ends_with(
                "INVALID: tests/fixtures/mixed-levels/02-stray-character.toml:6:3: unknown map character '?' (expected . # G R H or a-z)"
            ),
        "{out}"
    );
    assert!(rows[2].starts_with("03-also-good.toml") && !rows[2].contains("INVALID"), "{out}");
    assert_eq!(stderr(&o).trim(), "cobot: 1 of 3 level files are invalid");
}

#[test]
fn levels_of_a_missing_directory_is_an_input_error() {
    let o = cobot(&["levels", "tests/fixtures/no-such-dir"]);
    assert_eq!(o.status.code(), Some(2));
    assert_no_panic(&o);
    assert!(stderr(&o).starts_with("cobot: tests/fixtures/no-such-dir: "), "{}", stderr(&o));
}

// ---- gen ---------------------------------------------------------------------

#[test]
fn gen_is_deterministic_and_writes_a_valid_level() {
    let args = ["gen", "--items", "6", "--size", "5x5", "--seed", "7"];
    let (a, b) = (cobot(&args), cobot(&args));
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(a.stdout, b.stdout, "the same seed gives the same bytes");
    let level = Level::parse(&stdout(&a), "gen.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((level.width, level.height, level.n_items()), (5, 5, 6));
    let other = cobot(&["gen", "--items", "6", "--size", "5x5", "--seed", "8"]);
    assert_ne!(a.stdout, other.stdout, "another seed gives another level");
    let walled = cobot(&["gen", "--items", "3", "--size", "7x6", "--walls", "5", "--seed", "1"]);
    let level = Level::parse(&stdout(&walled), "gen.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((level.width, level.height, level.n_items(), level.wall_count()), (7, 6, 3, 5));
}

#[test]
fn gen_out_writes_a_file_and_never_overwrites() {
    let dir = temp_dir("gen");
    let path = dir.join("kitchen.toml");
    let p = path.to_str().unwrap();
    let o = cobot(&["gen", "--items", "4", "--seed", "3", "--out", p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let written = std::fs::read_to_string(&path).expect("written");
    assert_eq!(written.as_bytes(), cobot(&["gen", "--items", "4", "--seed", "3"]).stdout, "--out writes what stdout shows");
    let again = cobot(&["gen", "--items", "2", "--seed", "9", "--out", p]);
    assert_eq!(again.status.code(), Some(2));
    assert_no_panic(&again);
    assert!(stderr(&again).contains(p), "{}", stderr(&again));
    assert_eq!(std::fs::read_to_string(&path).unwrap(), written, "the first file is untouched");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn gen_refuses_impossible_requests() {
    for args in [
        &["gen", "--items", "0"][..],
        &["gen", "--items", "30"],
        &["gen", "--items", "5", "--size", "2x2"],
        &["gen", "--items", "2", "--size", "5"],
    ] {
        let o = cobot(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert_no_panic(&o);
        assert!(!stderr(&o).trim().is_empty());
    }
}

// ---- help ----------------------------------------------------------------------

#[test]
fn help_of_every_core_command_shows_an_example() {
    for cmd in ["solve", "levels", "gen"] {
        let o = cobot(&[cmd, "--help"]);
        assert!(o.status.success());
        let out = stdout(&o);
        assert!(out.contains("Example"), "{cmd} --help:\n{out}");
        assert!(out.contains(&format!("cobot {cmd}")), "{cmd} --help shows the command:\n{out}");
    }
}

#[test]
fn a_negative_number_after_a_space_gets_the_flags_own_message() {
    // clap took `-inf` for a flag `-i` ("unexpected argument '-i'"), while
    // `--beta=-inf` got the proper message.
    for (flag, value, says) in [
        ("--beta", "-inf", "β must be a finite number"),
        ("--deadline-ms", "-5", "is not a deadline"),
        ("--budget-ms", "-3", "--budget-ms must be a positive number"),
        ("--switch", "-1", "--switch must be a probability"),
        ("--model-beta", "-2", "β must be a finite number"),
        ("--solve-timeout", "-1", "is not a positive number of seconds"),
    ] {
        let o = cobot(&["sim", "01-first-salad", "--model", "mcts", flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{flag} {value}: {}", stderr(&o));
        assert_no_panic(&o);
    }
}
