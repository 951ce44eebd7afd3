//! The game's screens drawn into ratatui's TestBackend: insta snapshots of
//! each screen, colours checked cell by cell, the play loop's timing rules
//! and its recording.
//!
//! The AI partner here is a test model (the joint optimum from the start,
//! followed step by step, with a made-up belief), so the snapshots do not
//! change when the real models are tuned.
#![cfg(feature = "tui")]

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use cobot::agent::{Context, SubGoal};
use cobot::ai::{AiModel, Decision, Explanation, ModelKind};
use cobot::shipped;
use cobot::solver::{Plan, Solver};
use cobot::tui::game::RobotStatus;
use cobot::tui::replay::{ReplayAttempt, ReplayStep};
use cobot::tui::robot::ModelFactory;
use cobot::tui::{App, LevelEntry, Pace, PlayOptions, Replay, Settings, Theme};
use cobot::world::{Action, JointAction, JointState, step};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::style::Color;

mod common;
use common::scratch as temp_dir;

/// Follows the joint optimum planned at the start; explains with the plan's
/// human action, a belief leaning on the human's next item, and its target.
struct PlanFollower {
    kind: ModelKind,
    plan: Option<Plan>,
}

impl AiModel for PlanFollower {
    fn kind(&self) -> ModelKind {
        self.kind
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        let plan = self.plan.get_or_insert_with(|| ctx.solver.plan_from(&ctx.states[0]));
        let t = ctx.t();
        let ja = plan.steps.get(t).copied().unwrap_or(JointAction::new(Action::Wait, Action::Wait));
        let level = ctx.solver.level();
        let floor: Vec<u8> = (0..level.n_items() as u8).filter(|i| ctx.state().floor & (1 << i) != 0).collect();
        let mut belief: Vec<(SubGoal, f64)> = Vec::new();
        if let Some((&first, rest)) = floor.split_first() {
            let share = if rest.is_empty() { 0.0 } else { 0.3 / rest.len() as f64 };
            belief.push((SubGoal::Item(first), if rest.is_empty() { 1.0 } else { 0.7 }));
            belief.extend(rest.iter().map(|&i| (SubGoal::Item(i), share)));
        }
        let explanation = Explanation {
            predicted_action: Some(ja.human),
            predicted_goal: floor.first().map(|&i| SubGoal::Item(i)),
            target: floor.last().map(|&i| SubGoal::Item(i)).filter(|_| floor.len() > 1),
            belief,
            action_values: Vec::new(),
            ..Explanation::default()
        };
        Decision { action: ja.robot, explanation }
    }
}

/// Every registry model is the plan follower; `panicky` panics instead.
fn factory(panicky: Option<ModelKind>) -> ModelFactory {
    Arc::new(move |kind: ModelKind, _solver: Arc<Solver>, _seed: u64| -> Box<dyn AiModel> {
        if Some(kind) == panicky {
            panic!("this model is not built yet");
        }
        Box::new(PlanFollower { kind, plan: None })
    })
}

fn entry(stem: &str) -> LevelEntry {
    let s = shipped::find(stem).expect("a shipped level");
    LevelEntry::new(&shipped::load(s).expect("loads"), Some(format!("levels/{}", s.file)))
}

fn settings(theme: Theme, episodes: Option<PathBuf>) -> Settings {
    Settings { theme, pace: Pace::TurnBased, episodes, seed: 7 }
}

fn app_on(stems: &[&str], theme: Theme, episodes: Option<PathBuf>) -> App {
    App::new(stems.iter().map(|s| entry(s)).collect(), ModelKind::Joint, settings(theme, episodes), factory(None))
}

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn key_of(a: Action) -> KeyEvent {
    key(match a {
        Action::Up => KeyCode::Up,
        Action::Down => KeyCode::Down,
        Action::Left => KeyCode::Left,
        Action::Right => KeyCode::Right,
        Action::Wait => KeyCode::Char('.'),
        Action::Interact => KeyCode::Char(' '),
    })
}

/// Waits until the robot has decided the coming step (the snapshot must
/// not depend on the worker thread's timing).
fn settle(app: &mut App) {
    if let Some(g) = app.game_mut()
        && g.outcome().is_none()
    {
        assert!(g.wait_for_robot(Duration::from_secs(30)), "the robot decides");
    }
}

fn press(app: &mut App, k: KeyEvent) {
    app.handle_key(&k);
    settle(app);
}

fn draw(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    t
}

/// The screen as text, with the measured decision time blanked (it
/// changes from run to run).
fn screen(app: &App, w: u16, h: u16) -> String {
    let s = draw(app, w, h).backend().to_string();
    s.lines().map(scrub_time).collect::<Vec<_>>().join("\n")
}

fn scrub_time(line: &str) -> String {
    let Some(at) = line.find("decided in ") else { return line.to_string() };
    let start = at + "decided in ".len();
    let rest = &line[start..];
    let end = rest.find(" us").or_else(|| rest.find(" ms")).or_else(|| rest.find(" s")).map_or(0, |e| e + 3);
    let blank = "N us";
    let pad = end.saturating_sub(blank.len());
    format!("{}{blank}{}{}", &line[..start], " ".repeat(pad), &rest[end..])
}

fn plan_of(stem: &str) -> Plan {
    let s = shipped::find(stem).unwrap();
    Solver::new(&shipped::load(s).unwrap()).joint_optimum()
}

#[test]
fn start_screen() {
    let app = app_on(&["01-first-salad", "02-thesis-example", "03-split-the-work", "07-garden-salad"], Theme::default(), None);
    insta::assert_snapshot!(screen(&app, 80, 24));
}

#[test]
fn picker_moves_and_chooses_the_model() {
    let mut app = app_on(&["01-first-salad", "02-thesis-example"], Theme::default(), None);
    press(&mut app, key(KeyCode::Down));
    assert_eq!(app.selected(), 1);
    press(&mut app, key(KeyCode::Down));
    assert_eq!(app.selected(), 0, "the list wraps");
    press(&mut app, key(KeyCode::Char('2')));
    assert_eq!(app.model(), ModelKind::PARTNERS[1]);
    press(&mut app, key(KeyCode::Tab));
    assert_eq!(app.model(), ModelKind::PARTNERS[2]);
    press(&mut app, key(KeyCode::Enter));
    let g = app.game().expect("Enter starts the level");
    assert_eq!(g.model(), ModelKind::PARTNERS[2]);
    assert_eq!(g.solver().level().name, "First salad");
}

#[test]
fn play_screen_at_the_start() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    insta::assert_snapshot!(screen(&app, 80, 24));
}

#[test]
fn play_screen_after_some_steps() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    for ja in plan_of("02-thesis-example").steps.iter().take(4) {
        press(&mut app, key_of(ja.human));
    }
    assert_eq!(app.game().unwrap().session().t(), 4);
    insta::assert_snapshot!(screen(&app, 80, 24));
}

#[test]
fn play_screen_in_ascii_on_a_larger_terminal() {
    let mut app = app_on(&["07-garden-salad"], Theme { ascii: true, color: false }, None);
    app.start(0);
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('.')));
    let s = screen(&app, 100, 30);
    assert!(s.is_ascii(), "--ascii draws only ASCII:\n{s}");
    insta::assert_snapshot!(s);
}

#[test]
fn help_screen() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('?')));
    assert!(app.help_open());
    let s = screen(&app, 80, 24);
    assert!(s.contains("How to play") && s.contains("One cook per cell"), "{s}");
    insta::assert_snapshot!(s);
    press(&mut app, key(KeyCode::Right));
    let keys = screen(&app, 80, 24);
    assert!(keys.contains("Shift-Tab") && keys.contains("previous AI model"), "{keys}");
    insta::assert_snapshot!("help_keys", keys);
    press(&mut app, key(KeyCode::Right));
    let s = screen(&app, 100, 32);
    for kind in ModelKind::PARTNERS {
        assert!(s.contains(kind.behaviour()), "the help describes {} by what it does:\n{s}", kind.name());
        assert!(s.contains(kind.thesis_name()), "and names it as the thesis does: {}", kind.name());
    }
    // While the help is open, game keys do nothing; Esc closes it.
    press(&mut app, key(KeyCode::Up));
    assert_eq!(app.game().unwrap().session().t(), 0);
    press(&mut app, key(KeyCode::Esc));
    assert!(!app.help_open());
    assert!(!app.should_quit());
}

#[test]
fn end_screen_after_an_optimal_episode() {
    let dir = temp_dir("end");
    let mut app = app_on(&["02-thesis-example"], Theme::default(), Some(dir.clone()));
    app.start(0);
    settle(&mut app);
    let plan = plan_of("02-thesis-example");
    for ja in &plan.steps {
        press(&mut app, key_of(ja.human));
    }
    let g = app.game().unwrap();
    assert_eq!(g.outcome(), Some(cobot::session::Outcome::Success));
    assert_eq!(g.session().t() as u32, plan.cost());
    let file = g.recorded().expect("the episode is recorded").to_string();
    assert!(file.starts_with(dir.to_str().unwrap()), "{file}");
    let s = screen(&app, 80, 24);
    assert!(s.contains("C = T*/T = 1.00"), "{s}");
    assert!(s.contains("new best!"), "the first success on a level is a new best:\n{s}");
    assert!(s.contains("02-thesis-example-"), "the end screen names the file:\n{s}");
    // The file's name carries the start time: blank it for the snapshot.
    let name = PathBuf::from(&file).file_name().unwrap().to_string_lossy().into_owned();
    let shown = s.replace(dir.to_str().unwrap(), "<episodes>").replace(&name, "02-thesis-example-<time>.jsonl");
    // The directory's length (TMPDIR) moves the panel's right border: pad
    // the line that names it to a fixed width.
    let shown: String = shown
        .lines()
        .map(|l| match l.find("<episodes>") {
            Some(i) => {
                let (head, tail) = l.split_at(i + "<episodes>".len());
                format!("{head} {}", tail.trim_start())
            }
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    insta::assert_snapshot!(shown);
    assert_eq!(app.levels()[0].best_c, Some(1.0), "the picker's best C follows");

    // The recorded file loads back with every step.
    let ep = cobot::episode::load(std::path::Path::new(&file)).expect("loads");
    assert!(ep.is_complete());
    assert_eq!(ep.last().steps.len(), plan.steps.len());
    assert_eq!(ep.footer.as_ref().and_then(|f| f.c), Some(1.0));
    assert_eq!(ep.header.human, cobot::episode::HumanSpec::Person);

    // r on the end screen is a new episode in a new file.
    press(&mut app, key(KeyCode::Char('r')));
    assert_eq!(app.game().unwrap().session().t(), 0);
    press(&mut app, key(KeyCode::Char('q')));
    assert!(app.should_quit());
    let files = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(files, 1, "a retry left before its first step leaves no file");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn too_small_terminal_says_what_it_needs() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    let s = screen(&app, 30, 10);
    assert!(s.contains("Terminal too small"), "{s}");
    insta::assert_snapshot!(s);
    // And at 80x24 the whole screen fits.
    assert!(!screen(&app, 80, 24).contains("too small"));
}

#[test]
fn the_robot_decides_from_the_state_before_the_key() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    let before = *app.game().unwrap().state();
    let decided = match app.game().unwrap().status() {
        RobotStatus::Ready { decision, .. } => decision.action,
        s => panic!("not ready: {s:?}"),
    };
    // Whatever the human does, the robot plays what it had decided.
    press(&mut app, key(KeyCode::Char('.')));
    let g = app.game().unwrap();
    assert_eq!(g.session().actions()[0], JointAction::new(decided, Action::Wait));
    let level = g.solver().level();
    assert_eq!(*g.state(), step(level, &before, JointAction::new(decided, Action::Wait)));
}

#[test]
fn keys_typed_while_the_robot_thinks_are_each_one_step() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start(0);
    // No settling: the keys may arrive before the first decision.
    for _ in 0..3 {
        app.handle_key(&key(KeyCode::Char('.')));
    }
    for _ in 0..100 {
        settle(&mut app);
        if app.game().unwrap().session().t() == 3 {
            break;
        }
    }
    let g = app.game().unwrap();
    assert_eq!(g.session().t(), 3);
    assert_eq!(g.queued(), 0);
    assert!(g.session().actions().iter().all(|ja| ja.human == Action::Wait));
}

#[test]
fn model_hotkeys_switch_from_the_next_step_and_are_recorded() {
    let dir = temp_dir("switch");
    let mut app = app_on(&["02-thesis-example"], Theme::default(), Some(dir.clone()));
    app.start(0);
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('.')));
    press(&mut app, key(KeyCode::Char('3')));
    assert_eq!(app.game().unwrap().model(), ModelKind::PARTNERS[2]);
    let s = screen(&app, 80, 24);
    assert!(s.contains(&format!("AI 3 {}", ModelKind::PARTNERS[2].name())), "the panel shows the new model:\n{s}");
    press(&mut app, key(KeyCode::Char('.')));
    let g = app.game().unwrap();
    assert_eq!(g.steps()[0].model, ModelKind::Joint);
    assert_eq!(g.steps()[1].model, ModelKind::PARTNERS[2]);
    let file = g.recorded().unwrap().to_string();
    press(&mut app, key(KeyCode::Char('q')));
    assert!(app.should_quit());
    let ep = cobot::episode::load(std::path::Path::new(&file)).unwrap();
    assert_eq!(ep.outcome(), Some(cobot::session::Outcome::Quit));
    assert_eq!(ep.models(), vec![ModelKind::Joint, ModelKind::PARTNERS[2]]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn restart_goes_back_to_the_start_in_the_same_file() {
    let dir = temp_dir("restart");
    let mut app = app_on(&["02-thesis-example"], Theme::default(), Some(dir.clone()));
    app.start(0);
    settle(&mut app);
    press(&mut app, key(KeyCode::Up));
    press(&mut app, key(KeyCode::Char('r')));
    let g = app.game().unwrap();
    assert_eq!(g.session().t(), 0);
    assert_eq!(*g.state(), JointState::start(g.solver().level()));
    let file = g.recorded().unwrap().to_string();
    app.game_mut().unwrap().quit();
    let ep = cobot::episode::load(std::path::Path::new(&file)).unwrap();
    assert_eq!(ep.attempts.len(), 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_panicking_model_is_shown_not_fatal() {
    let mut app =
        App::new(vec![entry("02-thesis-example")], ModelKind::Static, settings(Theme::default(), None), factory(Some(ModelKind::Static)));
    app.start(0);
    settle(&mut app);
    assert!(matches!(app.game().unwrap().status(), RobotStatus::Failed(_)));
    let s = screen(&app, 80, 24);
    assert!(s.contains("The model failed"), "{s}");
    press(&mut app, key(KeyCode::Char('.')));
    assert_eq!(app.game().unwrap().session().t(), 0, "no step without a robot decision");
    press(&mut app, key(KeyCode::Char('4')));
    press(&mut app, key(KeyCode::Char('.')));
    assert_eq!(app.game().unwrap().session().t(), 1, "another model takes over");
}

/// A realtime game (a step every 100 ms) on a level, started.
fn realtime_app(stem: &str, episodes: Option<PathBuf>) -> App {
    let pace = Pace::Realtime(Duration::from_millis(100));
    let mut app = App::new(vec![entry(stem)], ModelKind::Joint, Settings { pace, ..settings(Theme::default(), episodes) }, factory(None));
    app.start(0);
    settle(&mut app);
    app
}

/// The realtime countdown: three ticks of a second before the clock runs.
fn count_down(app: &mut App) {
    for left in (1..=3).rev() {
        assert_eq!(app.tick_period(), Some(Duration::from_secs(1)), "the countdown ticks each second");
        let s = screen(app, 100, 32);
        assert!(s.contains("get ready") && s.lines().any(|l| l.split_whitespace().any(|w| w == left.to_string())), "{s}");
        app.tick();
    }
}

#[test]
fn realtime_counts_down_then_plays_a_queue_of_keys_one_per_tick() {
    let mut app = realtime_app("02-thesis-example", None);
    assert!(screen(&app, 100, 32).contains("get ready"), "{}", screen(&app, 100, 32));
    // Keys typed during the countdown are kept.
    press(&mut app, key(KeyCode::Down));
    press(&mut app, key(KeyCode::Right));
    count_down(&mut app);
    assert_eq!(app.tick_period(), Some(Duration::from_millis(100)));
    assert_eq!(app.game().unwrap().session().t(), 0, "keys alone do not step in realtime");
    assert!(screen(&app, 100, 32).contains("next: 2 keys ↓ →"), "{}", screen(&app, 100, 32));
    app.tick();
    settle(&mut app);
    app.tick();
    settle(&mut app);
    app.tick();
    let g = app.game().unwrap();
    assert_eq!(g.session().t(), 3);
    let human: Vec<Action> = g.session().actions().iter().map(|ja| ja.human).collect();
    assert_eq!(human, vec![Action::Down, Action::Right, Action::Wait], "two quick keys are two steps; then no key: Wait");
}

/// Fast typing ahead of the clock keeps every key, in order (it once kept
/// three and let a fourth overwrite the last); past the queue's end a key
/// is dropped, never one already kept, and the screen says so.
#[test]
fn realtime_keeps_every_key_in_order_and_says_when_one_is_dropped() {
    use cobot::tui::game::REALTIME_KEYS;
    let mut app = realtime_app("07-garden-salad", None);
    for k in [KeyCode::Left, KeyCode::Left, KeyCode::Left, KeyCode::Left, KeyCode::Up] {
        press(&mut app, key(k));
    }
    let queued: Vec<Action> = app.game().unwrap().queued_keys().collect();
    assert_eq!(queued, vec![Action::Left, Action::Left, Action::Left, Action::Left, Action::Up]);
    assert!(screen(&app, 100, 32).contains("next: 5 keys ← ← ← ← ↑"), "{}", screen(&app, 100, 32));
    for _ in queued.len()..REALTIME_KEYS {
        press(&mut app, key(KeyCode::Char('.')));
    }
    press(&mut app, key(KeyCode::Down));
    let g = app.game().unwrap();
    assert_eq!(g.queued(), REALTIME_KEYS);
    assert_eq!(g.queued_keys().take(5).collect::<Vec<_>>(), queued, "the first keys are kept");
    assert_eq!(g.queued_keys().last(), Some(Action::Wait), "the key past the end is dropped, not put in the last's place");
    let s = screen(&app, 100, 32);
    assert!(s.contains("(full: 1 dropped)"), "the screen says a key was dropped:\n{s}");
}

#[test]
fn p_pauses_the_clock_and_the_keys_then_counts_down_again() {
    let dir = temp_dir("pause");
    let mut app = realtime_app("02-thesis-example", Some(dir.clone()));
    count_down(&mut app);
    press(&mut app, key(KeyCode::Right));
    app.tick();
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('p')));
    assert_eq!(app.tick_period(), None, "paused: no clock");
    assert!(screen(&app, 100, 32).contains("Paused"));
    press(&mut app, key(KeyCode::Left));
    assert_eq!(app.game().unwrap().queued_keys().count(), 0, "keys are not taken while paused");
    press(&mut app, key(KeyCode::Char('p')));
    count_down(&mut app);
    app.tick();
    assert_eq!(app.game().unwrap().session().t(), 2);
    let file = app.game().unwrap().recorded().unwrap().to_string();
    press(&mut app, key(KeyCode::Char('q')));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("\"pause\"") && text.contains("\"resume\""), "the pause is recorded:\n{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_help_pauses_a_realtime_game_and_closing_it_counts_down_again() {
    let dir = temp_dir("help-pause");
    let mut app = realtime_app("02-thesis-example", Some(dir.clone()));
    count_down(&mut app);
    app.tick();
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('?')));
    assert_eq!(app.tick_period(), None, "the help stops the clock");
    press(&mut app, key(KeyCode::Esc));
    assert!(!app.help_open());
    count_down(&mut app);
    app.tick();
    assert_eq!(app.game().unwrap().session().t(), 2, "the clock runs again after the countdown");
    let file = app.game().unwrap().recorded().unwrap().to_string();
    press(&mut app, key(KeyCode::Char('q')));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("\"pause\"") && text.contains("\"resume\""), "the help's pause is recorded:\n{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn colours_and_no_color() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    let t = draw(&app, 80, 24);
    let buf = t.backend().buffer();
    let cells: Vec<_> = buf.content().iter().collect();
    let robot = cells.iter().find(|c| c.symbol() == "R" && c.bg == Color::Cyan);
    let human = cells.iter().find(|c| c.symbol() == "H" && c.bg == Color::Yellow);
    assert!(robot.is_some_and(|c| c.fg == Color::Black), "the robot stands on a cyan square");
    assert!(human.is_some_and(|c| c.fg == Color::Black), "the person stands on a yellow square");
    assert!(cells.iter().any(|c| c.symbol() == "G" && c.bg == Color::Green), "a goal cell is green");
    assert!(cells.iter().any(|c| c.bg == Color::Indexed(236)), "the floor is painted");

    let mut plain = app_on(&["02-thesis-example"], Theme { ascii: false, color: false }, None);
    plain.start(0);
    settle(&mut plain);
    let t = draw(&plain, 80, 24);
    assert!(t.backend().buffer().content().iter().all(|c| c.fg == Color::Reset && c.bg == Color::Reset), "NO_COLOR: no colour at all");
}

fn test_replay(note: Option<String>) -> Replay {
    test_replay_giving_way(note, None)
}

/// [`test_replay`] with every decision giving way for `why`.
fn test_replay_giving_way(note: Option<String>, why: Option<&str>) -> Replay {
    let s = shipped::find("02-thesis-example").unwrap();
    let level = shipped::load(s).unwrap();
    let plan = Solver::new(&level).joint_optimum();
    let mut states = vec![JointState::start(&level)];
    let mut steps = Vec::new();
    for (t, ja) in plan.steps.iter().enumerate() {
        let model = if t < 3 { ModelKind::Goal } else { ModelKind::Joint };
        let explanation = Explanation {
            predicted_action: Some(ja.human),
            belief: vec![(SubGoal::Item(0), 0.75), (SubGoal::Item(1), 0.25)],
            giving_way: why.map(str::to_string),
            ..Explanation::default()
        };
        steps.push(ReplayStep { action: *ja, model, explanation, decision_us: 40 + t as u64 });
        states.push(step(&level, states.last().unwrap(), *ja));
    }
    let attempt = ReplayAttempt { states, steps, switches: vec![(3, ModelKind::Goal, ModelKind::Joint)] };
    Replay::new(
        level,
        "episode.jsonl".into(),
        ModelKind::Goal,
        vec![attempt],
        Some(plan.cost().into()),
        Some(cobot::session::Outcome::Success),
        note,
    )
}

#[test]
fn replay_screen() {
    let mut app = App::replay(test_replay(None), Theme::default());
    for _ in 0..4 {
        app.handle_key(&key(KeyCode::Right));
    }
    assert_eq!(app.replay_screen().unwrap().frame(), (0, 4));
    insta::assert_snapshot!(screen(&app, 80, 26));
}

#[test]
fn the_panel_says_when_the_robot_gives_way_and_why() {
    let why = "standoff with the partner at (1,2): waiting at (0,2) off its path";
    let mut app = App::replay(test_replay_giving_way(None, Some(why)), Theme::default());
    app.handle_key(&key(KeyCode::Right));
    let s = screen(&app, 120, 40);
    assert!(s.contains("giving way: standoff with the partner at (1,2)"), "{s}");
}

#[test]
fn replay_keys_step_play_and_quit() {
    let mut app =
        App::replay(test_replay(Some("incomplete file (no footer): replayed up to its last whole step, 10".into())), Theme::default());
    let r = |app: &App| app.replay_screen().unwrap().frame().1;
    app.handle_key(&key(KeyCode::End));
    assert_eq!(r(&app), 10);
    app.handle_key(&key(KeyCode::Char('l')));
    assert_eq!(r(&app), 10, "no step past the end");
    app.handle_key(&key(KeyCode::Char('g')));
    assert_eq!(r(&app), 0);
    app.handle_key(&key(KeyCode::Left));
    assert_eq!(r(&app), 0);
    let speed = app.replay_screen().unwrap().speed();
    app.handle_key(&key(KeyCode::Char('+')));
    assert!(app.replay_screen().unwrap().speed() > speed);
    app.handle_key(&key(KeyCode::Char(' ')));
    assert!(app.replay_screen().unwrap().is_playing());
    assert!(app.tick_period().is_some());
    app.tick();
    app.tick();
    assert_eq!(r(&app), 2);
    app.handle_key(&key(KeyCode::Char(' ')));
    assert!(app.tick_period().is_none(), "paused");
    let s = screen(&app, 80, 26);
    assert!(s.contains("incomplete file"), "{s}");
    app.handle_key(&key(KeyCode::Char('q')));
    assert!(app.should_quit());
}

#[test]
fn replay_of_a_recorded_file() {
    let dir = temp_dir("replay");
    let mut app = app_on(&["02-thesis-example"], Theme::default(), Some(dir.clone()));
    app.start(0);
    settle(&mut app);
    for ja in plan_of("02-thesis-example").steps.iter().take(3) {
        press(&mut app, key_of(ja.human));
    }
    let file = app.game().unwrap().recorded().unwrap().to_string();
    let played: Vec<JointAction> = app.game().unwrap().session().actions().to_vec();
    app.game_mut().unwrap().quit();
    let ep = cobot::episode::load(std::path::Path::new(&file)).unwrap();
    let mut replay = App::replay(Replay::from_episode(&ep, cobot::solver::SolveLimits::default()), Theme::default());
    replay.handle_key(&key(KeyCode::End));
    assert_eq!(replay.replay_screen().unwrap().frame(), (0, played.len()));
    let s = screen(&replay, 80, 26);
    assert!(s.contains(&format!("step {}/{}", played.len(), played.len())), "{s}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn next_and_previous_level_keys() {
    let mut app = app_on(&["01-first-salad", "02-thesis-example"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('n')));
    assert_eq!(app.game().unwrap().solver().level().name, "The thesis's example");
    press(&mut app, key(KeyCode::Char('N')));
    assert_eq!(app.game().unwrap().solver().level().name, "First salad");
}

#[test]
fn play_refuses_a_bad_level_before_taking_the_terminal() {
    let dir = temp_dir("badlevel");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"bad\"\nmap = \"\"\"\nR.x!\n\"\"\"\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).arg("play").arg(&bad).arg("--no-record").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:3"), "the error names the file and line: {err}");
    assert!(out.stdout.is_empty(), "nothing was drawn");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).args(["play", "no-such-level", "--no-record"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no-such-level"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_render_benchmark_reports_every_model() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot"))
        .args(["play", "01-first-salad", "--bench-render", "--bench-keys", "15"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("render med ms") && text.contains("key->frame med"), "{text}");
    for kind in ModelKind::PARTNERS {
        let row = text.lines().find(|l| l.starts_with(kind.name())).unwrap_or_else(|| panic!("a row for {}: {text}", kind.name()));
        assert!(row.split_whitespace().nth(1) == Some("15"), "15 keys measured for {}: {row}", kind.name());
    }
}

#[test]
fn a_blinded_game_hides_the_model_and_its_keys() {
    let mut app = app_on(&["02-thesis-example"], Theme::default(), None);
    app.start_with(0, PlayOptions { blind: Some("Partner A".into()), ..PlayOptions::default() });
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('.')));
    let s = screen(&app, 80, 24);
    assert!(s.contains("Partner A"), "{s}");
    for kind in ModelKind::PARTNERS {
        assert!(!s.contains(kind.thesis_name()), "the model's name is hidden:\n{s}");
    }
    assert!(!s.contains("belief") && !s.contains("you next") && !s.contains("model"), "no belief, prediction or model key:\n{s}");
    press(&mut app, key(KeyCode::Char('3')));
    press(&mut app, key(KeyCode::Tab));
    assert_eq!(app.game().unwrap().model(), ModelKind::Joint, "model keys are not bound");
    press(&mut app, key(KeyCode::Char('?')));
    let help = screen(&app, 80, 24);
    assert!(!help.contains("AI model"), "the help lists no model key:\n{help}");
}

#[test]
fn a_played_episode_records_each_steps_time_and_realtime_ticks_without_a_key_as_idle() {
    let dir = temp_dir("timing");
    let mut app = realtime_app("02-thesis-example", Some(dir.clone()));
    for _ in 0..3 {
        app.tick();
    }
    press(&mut app, key(KeyCode::Right));
    app.tick();
    settle(&mut app);
    app.tick();
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('.')));
    app.tick();
    let file = app.game().unwrap().recorded().unwrap().to_string();
    press(&mut app, key(KeyCode::Char('q')));
    let ep = cobot::episode::load(std::path::Path::new(&file)).unwrap();
    let steps = &ep.attempts[0].steps;
    assert_eq!(steps.len(), 3);
    assert_eq!(steps.iter().map(|s| s.idle).collect::<Vec<_>>(), vec![false, true, false], "only the tick without a key is idle");
    assert_eq!(steps[1].human, Action::Wait, "an idle tick still plays Wait");
    assert_eq!(steps[2].human, Action::Wait, "a chosen Wait is not idle");
    let ms: Vec<u64> = steps.iter().map(|s| s.ms.expect("every played step has its time")).collect();
    assert!(ms.windows(2).all(|w| w[0] <= w[1]), "times only grow: {ms:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// At T=0 the `bayes` panel says which item the robot goes for, and the
/// robot's first step goes toward it (02, 03 and 04, where it once named
/// one item and walked to another).
#[test]
fn at_the_start_the_bayes_panel_names_the_item_the_robot_walks_to() {
    use cobot::tui::robot::registry_factory;
    for stem in ["02-thesis-example", "03-split-the-work", "04-human-corner"] {
        let mut app = App::new(vec![entry(stem)], ModelKind::Bayes, settings(Theme::default(), None), registry_factory());
        app.start(0);
        settle(&mut app);
        let g = app.game().unwrap();
        let level = g.solver().level();
        let (_, e, _) = g.explanation().expect("the first decision is explained");
        let Some(SubGoal::Item(i)) = e.target else { panic!("{stem}: the robot names an item at T=0, got {:?}", e.target) };
        let robot = g.state().robot.unwrap().pos;
        let item = level.items[i as usize].pos;
        let dist = level.distances(item, None);
        let action = g.robot_next().expect("decided");
        let next = step(level, g.state(), JointAction::new(action, Action::Wait)).robot.unwrap().pos;
        let (d0, d1) = (dist[level.index(robot)], dist[level.index(next)]);
        assert!(
            d1 < d0 || (robot == item && action == Action::Interact),
            "{stem}: the robot names the {} but plays {action:?} ({d0} -> {d1} steps from it)",
            level.item_name(i)
        );
        let s = screen(&app, 120, 40).replace('\n', " ");
        let said = format!("fetch the {}", level.item_name(i));
        assert!(
            s.split_whitespace().collect::<Vec<_>>().join(" ").contains(&said),
            "{stem}: the panel says {said:?}:\n{}",
            screen(&app, 120, 40)
        );
    }
}

/// Every key the footer of a screen shows does something: pressing it on
/// a fresh screen changes what is drawn, or leaves the screen.
#[test]
fn every_key_the_footer_shows_does_something() {
    use cobot::tui::screens::end::EndInput;
    use cobot::tui::screens::picker::PickerInput;
    use cobot::tui::screens::play::PlayInput;
    use cobot::tui::screens::replay::ReplayInput;
    let fresh_play = || {
        let mut app = app_on(&["01-first-salad", "02-thesis-example"], Theme::default(), None);
        app.start(0);
        settle(&mut app);
        app
    };
    let changes = |mut app: App, k: KeyCode, what: &str| {
        let before = screen(&app, 100, 32);
        press(&mut app, key(k));
        assert!(app.should_quit() || screen(&app, 100, 32) != before, "{what}: {k:?} does nothing:\n{before}");
    };
    // Each hint once, by its first key (as the footer shows it).
    fn shown<I>(rows: Vec<&'static cobot::tui::keys::Binding<I>>) -> Vec<&'static cobot::tui::keys::Binding<I>> {
        let mut seen = Vec::new();
        rows.into_iter()
            .filter(|b| {
                b.hint.is_some_and(|h| {
                    !seen.contains(&h) && {
                        seen.push(h);
                        true
                    }
                })
            })
            .collect()
    }
    for b in shown(PlayInput::bindings().collect()) {
        changes(fresh_play(), b.keys[0], "play");
    }
    for b in shown(PickerInput::bindings().iter().collect()) {
        let app = app_on(&["01-first-salad", "02-thesis-example"], Theme::default(), None);
        changes(app, b.keys[0], "picker");
    }
    let ended = || {
        let mut app = app_on(&["01-first-salad", "02-thesis-example"], Theme::default(), None);
        app.start(0);
        settle(&mut app);
        for ja in plan_of("01-first-salad").steps {
            press(&mut app, key_of(ja.human));
        }
        assert!(screen(&app, 100, 32).contains("Level complete"));
        app
    };
    for b in shown(EndInput::bindings().iter().collect()) {
        changes(ended(), b.keys[0], "end");
    }
    for b in shown(ReplayInput::bindings().iter().collect()) {
        let mut app = App::replay(test_replay(None), Theme::default());
        // From the middle, so that back and forward both move.
        for _ in 0..3 {
            app.handle_key(&key(KeyCode::Right));
        }
        changes(app, b.keys[0], "replay");
    }
}

/// Plays a fixed script (then waits), naming the item at (1,1) as its
/// target and guessing the person goes for the other: the snapshots at
/// three sizes show a robot standing on an item and a bump.
struct Scripted {
    kind: ModelKind,
    script: Vec<Action>,
}

impl AiModel for Scripted {
    fn kind(&self) -> ModelKind {
        self.kind
    }
    fn decide(&mut self, ctx: &Context) -> Decision {
        let level = ctx.solver.level();
        let target = level.item_at(cobot::world::Pos::new(1, 1)).expect("01 has an item at (1,1)");
        let other = (0..level.n_items() as u8).find(|&i| i != target).unwrap();
        let explanation = Explanation {
            predicted_goal: Some(SubGoal::Item(other)),
            target: Some(SubGoal::Item(target)),
            belief: vec![(SubGoal::Item(other), 0.6), (SubGoal::Item(target), 0.4)],
            ..Explanation::default()
        };
        Decision { action: self.script.get(ctx.t()).copied().unwrap_or(Action::Wait), explanation }
    }
}

fn scripted(script: Vec<Action>) -> ModelFactory {
    Arc::new(move |kind: ModelKind, _solver: Arc<Solver>, _seed: u64| -> Box<dyn AiModel> {
        Box::new(Scripted { kind, script: script.clone() })
    })
}

const SIZES: [(u16, u16); 3] = [(80, 24), (100, 32), (120, 40)];

/// The play screen of 01 after the robot has stepped onto the lettuce and
/// the person has bumped into it.
fn play_on_an_item_after_a_bump() -> App {
    let mut app = App::new(
        vec![entry("01-first-salad")],
        ModelKind::Goal,
        settings(Theme::default(), None),
        scripted(vec![Action::Up, Action::Right]),
    );
    app.start(0);
    settle(&mut app);
    for k in [KeyCode::Left, KeyCode::Left, KeyCode::Left, KeyCode::Up] {
        press(&mut app, key(k));
    }
    app
}

#[test]
fn play_screens_at_three_sizes_with_a_cook_on_an_item_and_a_bump() {
    let app = play_on_an_item_after_a_bump();
    let g = app.game().unwrap();
    assert_eq!(g.state().robot.unwrap().pos, cobot::world::Pos::new(1, 1), "the robot stands on the lettuce");
    for (w, h) in SIZES {
        let s = screen(&app, w, h);
        assert!(s.contains("The robot is in the way: you stay"), "{w}x{h}: the bump is said:\n{s}");
        assert!(s.contains("Rl") || s.contains("lR"), "{w}x{h}: the lettuce shows under the robot:\n{s}");
        assert!(s.contains("Tutorial 1/4"), "{w}x{h}: 01 is the tutorial:\n{s}");
        insta::assert_snapshot!(format!("play_{w}x{h}"), s);
    }
}

#[test]
fn end_help_and_replay_screens_at_three_sizes() {
    let mut app = app_on(&["01-first-salad"], Theme::default(), None);
    app.start(0);
    settle(&mut app);
    for ja in plan_of("01-first-salad").steps {
        press(&mut app, key_of(ja.human));
    }
    let mut help = play_on_an_item_after_a_bump();
    press(&mut help, key(KeyCode::Char('?')));
    let mut replay = App::replay(test_replay(None), Theme::default());
    for _ in 0..5 {
        replay.handle_key(&key(KeyCode::Right));
    }
    for (w, h) in SIZES {
        let end = screen(&app, w, h);
        assert!(end.contains("Level complete") && !end.contains("new best"), "{w}x{h}: nothing recorded, no claim:\n{end}");
        insta::assert_snapshot!(format!("end_{w}x{h}"), end);
        let s = screen(&help, w, h);
        assert!(s.contains("One cook per cell") && !s.contains("too small"), "{w}x{h}:\n{s}");
        insta::assert_snapshot!(format!("help_{w}x{h}"), s);
        let s = screen(&replay, w, h);
        assert!(s.contains(" 5/10") && !s.contains("too small"), "{w}x{h}:\n{s}");
        insta::assert_snapshot!(format!("replay_{w}x{h}"), s);
    }
}

#[test]
fn replay_n_and_p_jump_between_events() {
    let mut app = App::replay(test_replay(None), Theme::default());
    let mut seen = vec![app.replay_screen().unwrap().frame().1];
    loop {
        app.handle_key(&key(KeyCode::Char('n')));
        let t = app.replay_screen().unwrap().frame().1;
        if t == *seen.last().unwrap() {
            break;
        }
        seen.push(t);
    }
    assert!(seen.windows(2).all(|w| w[0] < w[1]), "n only goes forward: {seen:?}");
    assert!(seen.contains(&3), "the model switch at step 3 is an event: {seen:?}");
    let total = plan_of("02-thesis-example").steps.len();
    assert!(seen.len() > 2 && seen.len() < total + 1, "n skips the steps where nothing happened: {seen:?}");
    app.handle_key(&key(KeyCode::Char('p')));
    assert_eq!(app.replay_screen().unwrap().frame().1, seen[seen.len() - 2], "p goes back one event");
}

#[test]
fn a_level_left_before_any_step_leaves_no_episode_file() {
    let dir = temp_dir("skip");
    let mut app = app_on(&["01-first-salad", "02-thesis-example", "03-split-the-work"], Theme::default(), Some(dir.clone()));
    app.start(0);
    settle(&mut app);
    press(&mut app, key(KeyCode::Char('n')));
    press(&mut app, key(KeyCode::Char('n')));
    press(&mut app, key(KeyCode::Right));
    press(&mut app, key(KeyCode::Char('q')));
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).collect();
    assert_eq!(files.len(), 1, "only the level with a step is recorded: {files:?}");
    assert!(files[0].to_string_lossy().starts_with("03-split-the-work-"), "{files:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The README's claim: every shipped level's play screen, and its replay,
/// opens at 80x24 with the whole board, the status line and the footer.
#[test]
fn every_shipped_level_and_its_replay_open_at_80x24() {
    for s in shipped::LEVELS {
        let mut app = app_on(&[s.stem()], Theme::default(), None);
        app.start(0);
        settle(&mut app);
        let level = app.game().unwrap().solver().level().clone();
        let play = screen(&app, 80, 24);
        assert!(!play.contains("too small") && play.contains("kitchen") && play.contains("? help"), "{}:\n{play}", s.stem());
        let goals = play.matches('G').count();
        assert!(goals >= level.goals.len(), "{}: every goal is drawn:\n{play}", s.stem());
        let attempt = ReplayAttempt { states: vec![JointState::start(&level)], steps: Vec::new(), switches: Vec::new() };
        let replay = App::replay(Replay::new(level, "e.jsonl".into(), ModelKind::Joint, vec![attempt], None, None, None), Theme::default());
        let shown = screen(&replay, 80, 24);
        assert!(!shown.contains("too small") && shown.contains("q quit"), "{}:\n{shown}", s.stem());
    }
}

#[test]
fn the_picker_warns_once_of_a_level_that_cannot_be_won() {
    let text = shipped::find("02-thesis-example").unwrap().text.replace("max_steps = 100", "max_steps = 5");
    let level = cobot::level::Level::parse(&text, "short.toml").unwrap();
    let app = App::new(vec![LevelEntry::new(&level, None)], ModelKind::Joint, settings(Theme::default(), None), factory(None));
    let s = screen(&app, 80, 24);
    assert_eq!(s.matches("warning: max_steps = 5 is below").count(), 1, "{s}");
    assert!(s.contains("!10"), "the par column marks it:\n{s}");
}

#[test]
fn the_replay_of_a_simulated_human_speaks_of_the_human_not_you() {
    // Before, the status line said "You moved" of a simulated human.
    let mut app = App::replay(test_replay(None).with_human("simulated human (greedy)"), Theme::default());
    app.handle_key(&key(KeyCode::Right));
    let s = screen(&app, 120, 40);
    assert!(s.contains("The human moved") || s.contains("The human picked up"), "{s}");
    assert!(!s.contains("You moved") && !s.contains("You picked"), "{s}");
    let mut person = App::replay(test_replay(None), Theme::default());
    person.handle_key(&key(KeyCode::Right));
    let s = screen(&person, 120, 40);
    assert!(s.contains("You moved") || s.contains("You picked up"), "{s}");
}

/// A game whose par no worker ever fills in (or whose solve does not stop)
/// still ends at once and writes a valid footer with the level's lower
/// bound: the end of a game, from `quit` or from `Drop` (a signal's way
/// out), once waited for par with no timeout and froze the screen forever.
#[test]
fn the_end_of_a_game_never_waits_forever_for_par() {
    use cobot::tui::game::{Game, RecordTo};
    use cobot::tui::par::ParCell;
    let dir = temp_dir("par-never");
    for (name, play_out) in [("left", false), ("done", true)] {
        let episodes = dir.join(name);
        let e = entry("01-first-salad");
        let (tx, rx) = std::sync::mpsc::channel();
        let to = episodes.clone();
        std::thread::spawn(move || {
            let record = RecordTo { dir: to, level_path: e.path.clone(), model_params: Default::default(), seats: None };
            let mut g =
                Game::new(e.solver.clone(), ParCell::pending(), ModelKind::Joint, factory(None), 1, Pace::TurnBased, Some(&record), None)
                    .unwrap();
            let human: Vec<Action> =
                if play_out { plan_of("01-first-salad").steps.iter().map(|ja| ja.human).collect() } else { vec![Action::Right] };
            for a in human {
                assert!(g.wait_for_robot(Duration::from_secs(30)), "the robot decides");
                g.human_key(a);
            }
            assert_eq!(g.outcome().is_some(), play_out);
            drop(g);
            let _ = tx.send(());
        });
        assert!(rx.recv_timeout(Duration::from_secs(60)).is_ok(), "{name}: the game's end waited forever for a par no one solves");
        let file = std::fs::read_dir(&episodes).unwrap().next().unwrap().unwrap().path();
        let text = std::fs::read_to_string(&file).unwrap();
        let footer = text.lines().last().unwrap();
        assert!(footer.contains("\"kind\":\"footer\"") && footer.contains("\"T*_bounds\""), "{name}: a footer with bounds: {footer}");
        let check = std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).arg("replay").arg(&file).arg("--check").output().unwrap();
        assert!(check.status.success(), "{name}: replay --check: {}", String::from_utf8_lossy(&check.stderr));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `cobot play --help` lists the play screen's keys from its key table:
/// it once said "1-9 choose the AI model" and "n / p next / previous level"
/// (p pauses; 7-9 do nothing).
#[test]
fn play_help_names_the_keys_of_the_key_table() {
    use cobot::tui::screens::play::PlayInput;
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cobot")).args(["play", "--help"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout).split_whitespace().collect::<Vec<_>>().join(" ");
    for b in PlayInput::bindings().filter(|b| !matches!(b.input, PlayInput::Model(_))) {
        let row = format!("{} {}", b.label(), b.help);
        assert!(text.contains(&row), "play --help lists {row:?}:\n{text}");
    }
    assert!(text.contains("1-6 choose the AI model") && !text.contains("1-9") && !text.contains("n / p"), "{text}");
}
