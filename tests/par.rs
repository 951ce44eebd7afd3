//! Par in the game: solved on a worker thread while the level is played,
//! kept in a disk cache keyed by the map and the collision rule, and never
//! trusted when an entry is corrupt, forged or unreadable.
#![cfg(feature = "tui")]

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, channel};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use cobot::ai::ModelKind;
use cobot::grid::Collisions;
use cobot::level::Level;
use cobot::shipped;
use cobot::solver::cache::{ParCache, key};
use cobot::solver::{Budget, Par, Solve, Solver};
use cobot::tui::par::{ParCell, ParSource, ParStatus, SolveFn};
use cobot::tui::robot::registry_factory;
use cobot::tui::{App, LevelEntry, Pace, Settings, Theme};
use cobot::world::{Action, JointAction};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

mod common;
use common::scratch as temp_dir;

fn level(stem: &str) -> Level {
    shipped::load(shipped::find(stem).expect("a shipped level")).expect("loads")
}

/// The exact solve, counting how often it runs.
fn counting(count: &Arc<AtomicUsize>) -> SolveFn {
    let count = count.clone();
    Arc::new(move |solver: &Solver, _stop: &dyn Fn() -> bool| {
        count.fetch_add(1, Ordering::SeqCst);
        solver.par_within(&Budget::unlimited(), &Budget::unlimited())
    })
}

/// An app on pending entries of `stems` whose pars the worker finds.
fn app_solving(stems: &[&str], solve: SolveFn, cache: Option<ParCache>) -> App {
    let entries = stems.iter().map(|s| LevelEntry::pending(&level(s), None)).collect();
    let settings = Settings { theme: Theme::default(), pace: Pace::TurnBased, episodes: None, seed: 1 };
    let mut app = App::new(entries, ModelKind::Static, settings, registry_factory());
    app.solve_pars(solve, cache);
    app
}

fn statuses(app: &App) -> Vec<ParStatus> {
    app.levels()
        .iter()
        .map(|e| {
            e.par.wait(false);
            e.par.status()
        })
        .collect()
}

fn exact(level: &Level) -> u32 {
    Solver::new(level).joint_optimum().cost()
}

#[test]
fn a_second_load_takes_par_from_the_cache_without_solving() {
    let dir = temp_dir("second-load");
    let count = Arc::new(AtomicUsize::new(0));
    let stems = ["01-first-salad", "02-thesis-example"];
    let first = statuses(&app_solving(&stems, counting(&count), Some(ParCache::new(&dir))));
    let want: Vec<ParStatus> = stems.iter().map(|s| ParStatus::Ready(Par::Exact(exact(&level(s))), ParSource::Solved)).collect();
    assert_eq!(first, want);
    assert_eq!(count.load(Ordering::SeqCst), 2);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2, "one entry per level");

    let second = statuses(&app_solving(&stems, counting(&count), Some(ParCache::new(&dir))));
    let want: Vec<ParStatus> = stems.iter().map(|s| ParStatus::Ready(Par::Exact(exact(&level(s))), ParSource::Cache)).collect();
    assert_eq!(second, want);
    assert_eq!(count.load(Ordering::SeqCst), 2, "the second load ran no solve");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_collision_rule_is_part_of_the_key() {
    let dir = temp_dir("rules");
    let cache = ParCache::new(&dir);
    // A one-cell corridor: under `none` the cooks pass through each other.
    let block = level("06-narrow-corridor");
    let none = block.clone().with_collisions(Collisions::None, "06").unwrap();
    assert_eq!(block.source, none.source, "the override keeps the file's text (and its level_hash)");
    assert_ne!(key(&block), key(&none));
    for l in [&block, &none] {
        let solver = Solver::new(l);
        assert!(cache.store(&solver, &solver.par_within(&Budget::unlimited(), &Budget::unlimited())).unwrap());
    }
    for l in [&block, &none] {
        let got = cache.load(&Solver::new(l)).expect("a valid entry").par;
        assert_eq!(got, Par::Exact(exact(l)), "{}", l.collisions);
    }
    assert_ne!(exact(&block), exact(&none), "the two rules differ on this level, so a shared entry would be wrong");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The entry's text after its checksum line, and a file with a correct
/// checksum for `body` (what a forger who knows the format could write).
fn body_of(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap().split_once('\n').unwrap().1.to_string()
}

fn write_checked(path: &Path, body: &str) {
    std::fs::write(path, format!("{:016x}\n{body}", cobot::level::level_hash(body))).unwrap();
}

#[test]
fn corrupt_truncated_forged_or_unreadable_entries_are_ignored_and_solved_again() {
    let dir = temp_dir("corrupt");
    let cache = ParCache::new(&dir);
    let l = level("07-garden-salad");
    let solver = Solver::new(&l);
    let solve = solver.par_within(&Budget::unlimited(), &Budget::unlimited());
    let t_star = solve.par.exact().unwrap();
    assert!(cache.store(&solver, &solve).unwrap());
    let path = cache.path(&l);
    let good = std::fs::read_to_string(&path).unwrap();
    assert!(cache.load(&solver).is_some());

    let entry: serde_json::Value = serde_json::from_str(&body_of(&path)).unwrap();
    let steps = entry["plan"]["steps"].as_array().unwrap().clone();
    let wait = serde_json::to_value(JointAction::new(Action::Wait, Action::Wait)).unwrap();
    let forged = |par: u32, steps: Vec<serde_json::Value>| {
        let mut e = entry.clone();
        e["par"] = par.into();
        e["plan"]["steps"] = steps.into();
        e.to_string()
    };
    type Spoil<'a> = Box<dyn Fn() + 'a>;
    let bad: Vec<(&str, Spoil)> = vec![
        ("truncated", Box::new(|| std::fs::write(&path, &good[..good.len() / 2]).unwrap())),
        ("empty", Box::new(|| std::fs::write(&path, "").unwrap())),
        ("a digit changed", Box::new(|| std::fs::write(&path, good.replacen(&format!("\"par\":{t_star}"), "\"par\":3", 1)).unwrap())),
        ("one step longer", Box::new(|| write_checked(&path, &forged(t_star + 1, [steps.clone(), vec![wait.clone()]].concat())))),
        ("one step shorter", Box::new(|| write_checked(&path, &forged(t_star - 1, steps[..steps.len() - 1].to_vec())))),
        ("a lie about par", Box::new(|| write_checked(&path, &forged(t_star - 1, steps.clone())))),
        ("another map", Box::new(|| write_checked(&path, &body_of(&path).replace("G", ".")))),
        ("not JSON", Box::new(|| write_checked(&path, "{ no"))),
        (
            "a directory",
            Box::new(|| {
                std::fs::remove_file(&path).unwrap();
                std::fs::create_dir(&path).unwrap();
            }),
        ),
    ];
    for (what, spoil) in &bad {
        spoil();
        assert!(cache.load(&solver).is_none(), "{what}: the entry must be ignored");
        let _ = std::fs::remove_dir(&path);
        std::fs::write(&path, &good).unwrap();
    }

    // The worker solves such a level again and writes a valid entry over it.
    std::fs::write(&path, &good[..good.len() - 3]).unwrap();
    let count = Arc::new(AtomicUsize::new(0));
    let got = statuses(&app_solving(&["07-garden-salad"], counting(&count), Some(ParCache::new(&dir))));
    assert_eq!(got, [ParStatus::Ready(Par::Exact(t_star), ParSource::Solved)]);
    assert_eq!(count.load(Ordering::SeqCst), 1);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), good, "rewritten whole");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bounds_are_not_cached() {
    let dir = temp_dir("bounds");
    let cache = ParCache::new(&dir);
    let solver = Solver::new(&level("13-banquet"));
    let solve = solver.par_within(&Budget::states(50), &Budget::unlimited());
    assert!(matches!(solve.par, Par::Bounds { .. }), "{:?}", solve.par);
    assert!(!cache.store(&solver, &solve).unwrap());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unwritable_cache_never_stops_the_par() {
    let dir = temp_dir("unwritable");
    // A file where the directory should be: no user, root included, can
    // make the cache there.
    let not_a_dir = dir.join("cache");
    std::fs::write(&not_a_dir, "").unwrap();
    let count = Arc::new(AtomicUsize::new(0));
    let l = level("01-first-salad");
    let got = statuses(&app_solving(&["01-first-salad"], counting(&count), Some(ParCache::new(not_a_dir.join("cobot")))));
    assert_eq!(got, [ParStatus::Ready(Par::Exact(exact(&l)), ParSource::Solved)]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A solve that waits for a go before it runs.
fn held(go: Receiver<()>) -> SolveFn {
    let go = Mutex::new(go);
    Arc::new(move |solver: &Solver, _stop: &dyn Fn() -> bool| -> Solve {
        let _ = go.lock().unwrap().recv_timeout(Duration::from_secs(30));
        solver.par_within(&Budget::unlimited(), &Budget::unlimited())
    })
}

fn screen(app: &App) -> String {
    let mut t = Terminal::new(TestBackend::new(100, 30)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    let buf = t.backend().buffer();
    (0..buf.area.height).map(|y| (0..buf.area.width).map(|x| buf[(x, y)].symbol()).collect::<String>() + "\n").collect()
}

#[test]
fn the_level_is_drawn_and_played_while_par_is_pending() {
    let (go, gate) = channel();
    let mut app = app_solving(&["02-thesis-example"], held(gate), None);
    app.start(0);
    let s = screen(&app);
    assert!(s.contains("best possible …"), "par pending:\n{s}");
    app.game_mut().unwrap().wait_for_robot(Duration::from_secs(30));
    app.handle_key(&KeyEvent::new(KeyCode::Char('.'), KeyModifiers::NONE));
    assert_eq!(app.game().unwrap().session().t(), 1, "a key plays while par is pending");
    go.send(()).unwrap();
    let par = app.levels()[0].par.wait(false);
    let s = screen(&app);
    assert!(s.contains(&format!("best possible {par}")), "par in:\n{s}");
}

/// Past the budget the end card names the bound it scores against: the
/// proved lower bound L (C ≥ L/T) and the best plan found.
#[test]
fn the_end_card_scores_bounds_against_the_lower_bound() {
    let l = level("01-first-salad");
    let mut entry = LevelEntry::pending(&l, None);
    entry.par = ParCell::ready(Par::Bounds { lower: 8, upper: Some(12) }, ParSource::Solved);
    let settings = Settings { theme: Theme::default(), pace: Pace::TurnBased, episodes: None, seed: 1 };
    // A deadline no machine misses: the joint robot follows the plan the human plays.
    let params = cobot::ai::ModelParams { deadline_ms: 60_000.0, ..cobot::ai::ModelParams::default() };
    let mut app = App::new(vec![entry], ModelKind::Joint, settings, registry_factory()).with_model_params(params);
    app.start(0);
    let plan = Solver::new(&l).joint_optimum();
    for human in plan.actions(cobot::world::Agent::Human) {
        app.game_mut().unwrap().wait_for_robot(Duration::from_secs(30));
        app.handle_key(&cobot::tui::bench::key_of(human));
    }
    let t = app.game().unwrap().session().t();
    assert_eq!(app.game().unwrap().outcome(), Some(cobot::session::Outcome::Success));
    let s = screen(&app);
    let c = format!("{:.2}", 8.0 / t as f64);
    for want in [
        format!("team score C ≥ {c}"),
        format!("par T* ≥ 8 ≤ 12   C = T*/T ≥ {c}"),
        "its lower bound 8".into(),
        "the best plan found takes 12 steps".into(),
        format!("(U/T = {:.2})", 12.0 / t as f64),
    ] {
        assert!(s.contains(&want), "{want:?} in\n{s}");
    }
}
