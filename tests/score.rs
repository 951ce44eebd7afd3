//! C = T*/T is computed once (`session::collaboration_score`) and means the
//! same everywhere: an episode that delivered every item has one, an episode
//! out of steps or quit has none, in the session, the footer, the check of
//! the file and the game's end card and best score.

use std::sync::Arc;

use cobot::ai::{ModelKind, ModelParams};
use cobot::episode::{Footer, Header, HumanSpec, RecordingSession, check, load};
use cobot::human::{HumanKind, HumanParams};
use cobot::level::Level;
use cobot::session::{Outcome, Session, benchmark_score, collaboration_score};
use cobot::solver::{Par, Solver};
use cobot::world::{Action, JointAction};

mod common;
use common::scratch;

const START: &str = "2026-12-24T14:00:00Z";

/// A level whose T* is 6 with `max_steps` of 8.
fn short_level() -> Level {
    Level::from_map("short", "", 8, "Ra..G\n....H", Default::default()).unwrap()
}

fn header(level: &Level) -> Header {
    let human = HumanSpec::Simulated { model: HumanKind::Static, params: HumanParams::default() };
    Header::new(level, Some("short.toml".into()), ModelKind::Joint, ModelParams::default(), human, 1, START.into())
}

const WAIT: JointAction = JointAction { robot: Action::Wait, human: Action::Wait };

#[test]
fn the_rule_only_a_delivered_episode_has_a_c() {
    assert_eq!(collaboration_score(Outcome::Success, 12, 10), Some(10.0 / 12.0));
    assert_eq!(collaboration_score(Outcome::Success, 0, 0), Some(1.0));
    assert_eq!(collaboration_score(Outcome::OutOfSteps, 200, 10), None);
    assert_eq!(collaboration_score(Outcome::Quit, 3, 10), None);
    // The benchmark's means count a failure as T = max_steps.
    assert_eq!(benchmark_score(Outcome::OutOfSteps, 200, 10), 0.05);
    assert_eq!(benchmark_score(Outcome::Success, 12, 10), 10.0 / 12.0);
    for (outcome, t) in [(Outcome::Success, 12), (Outcome::OutOfSteps, 150), (Outcome::Quit, 3)] {
        let c = collaboration_score(outcome, t as usize, 10).map(|c| (c * 1e6).round() / 1e6);
        assert_eq!(Footer::new(outcome, t, 10).c, c, "{outcome}");
    }
}

#[test]
fn an_episode_out_of_steps_has_no_c_in_the_session_the_footer_or_the_check() {
    let level = short_level();
    let solver = Arc::new(Solver::new(&level));
    let t_star = solver.joint_optimum().cost();
    assert!(t_star <= level.max_steps, "the level can be won");
    let mut session = Session::new(solver.clone(), true);
    let dir = scratch("out-of-steps");
    let mut rec = RecordingSession::create_in(&dir, solver.clone(), header(&level)).unwrap();
    while session.outcome().is_none() {
        session.step(WAIT);
        rec.step(WAIT, &Default::default(), 1).unwrap();
    }
    assert_eq!(session.outcome(), Some(Outcome::OutOfSteps));
    assert_eq!(session.score(t_star), None);
    let path = rec.path().to_path_buf();
    let footer = rec.finish().unwrap();
    assert_eq!((footer.outcome, footer.c), (Outcome::OutOfSteps, None));
    let report = check(&load(&path).unwrap()).unwrap();
    assert_eq!((report.outcome, report.c), (Some(Outcome::OutOfSteps), None));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.trim_end().ends_with(&format!("\"T\":8,\"T*\":{t_star},\"C\":null}}")), "{text}");
}

/// The file of an episode out of steps on `short_level`, its footer's C
/// replaced by `c`.
fn out_of_steps_file(name: &str, c: &str) -> std::path::PathBuf {
    let level = short_level();
    let solver = Arc::new(Solver::new(&level));
    let dir = scratch(name);
    let mut rec = RecordingSession::create_in(&dir, solver, header(&level)).unwrap();
    for _ in 0..level.max_steps {
        rec.step(WAIT, &Default::default(), 1).unwrap();
    }
    let path = rec.path().to_path_buf();
    rec.finish().unwrap();
    let text = std::fs::read_to_string(&path).unwrap().replace("\"C\":null", &format!("\"C\":{c}"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn files_written_before_the_rule_still_check_and_list_no_c() {
    // T*/max_steps = 6/8, as footers were written before.
    let report = check(&load(&out_of_steps_file("legacy", "0.75")).unwrap()).unwrap();
    assert_eq!(report.c, None);
    let wrong = check(&load(&out_of_steps_file("legacy-wrong", "0.9")).unwrap()).unwrap_err().to_string();
    assert!(wrong.contains("the footer says C=0.900000 but T*/T gives none"), "{wrong}");
}

#[test]
fn a_c_that_rounds_to_the_same_six_decimals_is_the_same_c() {
    let level = Level::from_map("one", "", 10, "Ra.G\n...H", Default::default()).unwrap();
    let solver = Arc::new(Solver::new(&level));
    let plan = solver.plan_from(&cobot::JointState::start(&level));
    let dir = scratch("six-decimals");
    let mut rec = RecordingSession::create_in(&dir, solver.clone(), header(&level)).unwrap();
    for &ja in &plan.steps {
        rec.step(ja, &Default::default(), 1).unwrap();
    }
    let path = rec.path().to_path_buf();
    assert_eq!(rec.finish().unwrap().c, Some(1.0));
    let text = std::fs::read_to_string(&path).unwrap();
    for (c, ok) in [("1.0000004", true), ("0.9999996", true), ("0.999999", false)] {
        std::fs::write(&path, text.replace("\"C\":1.0", &format!("\"C\":{c}"))).unwrap();
        let checked = check(&load(&path).unwrap());
        assert_eq!(checked.is_ok(), ok, "C = {c}: {checked:?}");
        if let Err(e) = checked {
            // The refusal shows both figures as the footer holds them.
            assert!(e.to_string().contains("C=0.999999 but T*/T gives 1.000000"), "{e}");
        }
    }
    assert_eq!(Par::Exact(plan.cost()).lower(), solver.joint_optimum().cost());
}

#[cfg(feature = "tui")]
mod game {
    use std::sync::Arc;
    use std::time::Duration;

    use cobot::agent::Context;
    use cobot::ai::{AiModel, Decision, ModelKind};
    use cobot::session::Outcome;
    use cobot::solver::Solver;
    use cobot::tui::robot::ModelFactory;
    use cobot::tui::{App, LevelEntry, Pace, Settings, Theme};
    use cobot::world::Action;
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;
    use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

    /// A partner that never moves.
    struct Idle;
    impl AiModel for Idle {
        fn kind(&self) -> ModelKind {
            ModelKind::Static
        }
        fn decide(&mut self, _ctx: &Context) -> Decision {
            Decision { action: Action::Wait, explanation: Default::default() }
        }
    }

    #[test]
    fn the_end_card_the_footer_and_the_best_score_agree_on_an_episode_out_of_steps() {
        let dir = super::scratch("game");
        let factory: ModelFactory = Arc::new(|_: ModelKind, _: Arc<Solver>, _: u64| -> Box<dyn AiModel> { Box::new(Idle) });
        let entry = LevelEntry::new(&super::short_level(), Some("short.toml".into()));
        let settings = Settings { theme: Theme::default(), pace: Pace::TurnBased, episodes: Some(dir.clone()), seed: 1 };
        let mut app = App::new(vec![entry], ModelKind::Static, settings, factory);
        app.start(0);
        for _ in 0..8 {
            if let Some(g) = app.game_mut()
                && g.outcome().is_none()
            {
                assert!(g.wait_for_robot(Duration::from_secs(30)));
            }
            app.handle_key(&KeyEvent::new(KeyCode::Char('.'), KeyModifiers::NONE));
        }
        let g = app.game().unwrap();
        assert_eq!(g.outcome(), Some(Outcome::OutOfSteps));
        let file = g.recorded().expect("recorded").to_string();
        let mut t = Terminal::new(TestBackend::new(120, 40)).unwrap();
        t.draw(|f| f.render_widget(&app, f.area())).unwrap();
        let screen = t.backend().to_string();
        assert!(screen.contains("C = T*/T = - (not finished)"), "{screen}");
        assert_eq!(app.levels()[0].best_c, None, "an episode out of steps is no best score");
        let ep = cobot::episode::load(std::path::Path::new(&file)).unwrap();
        assert_eq!(ep.footer.as_ref().map(|f| (f.outcome, f.c)), Some((Outcome::OutOfSteps, None)));
    }
}
