//! `study run`'s screens drawn into ratatui's TestBackend: blinding, the
//! questionnaire, and the whole session driven by keys.
#![cfg(feature = "tui")]

use std::path::Path;
use std::time::Duration;

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

use cobot::ai::ModelKind;
use cobot::study::report::StudyData;
use cobot::study::{ParticipantSession, Protocol};
use cobot::tui::study::StudyScreen;
use cobot::tui::{App, Pace, Settings, Theme};

const PROTOCOL: &str = r#"name = "Blind"
version = "1"
instructions = "Play with your partner."
levels = ["01-first-salad"]

[[condition]]
label = "Partner A"
model = "bayes"

[[condition]]
label = "Partner B"
model = "mcts"
rollouts = 50

[[question]]
id = "smooth"
text = "How smooth was cooperation with your partner?"
scale = [1, 7]
anchors = ["not smooth at all", "very smooth"]
"#;

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("cobot-study-tui-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn app(dir: &Path, participant: &str) -> App {
    app_of(PROTOCOL, dir, participant)
}

fn app_of(protocol: &str, dir: &Path, participant: &str) -> App {
    let p = Protocol::parse(protocol, "blind.toml", Path::new(".")).unwrap();
    let session = ParticipantSession::open(dir, p, participant, "2026-12-13T10:00:00Z").unwrap();
    let settings = Settings { theme: Theme::from_env(true), pace: Pace::TurnBased, episodes: None, seed: 0 };
    App::with_screen(
        Vec::new(),
        ModelKind::Joint,
        settings,
        cobot::tui::robot::registry_factory(),
        Box::new(StudyScreen::new(session, None)),
    )
}

fn key(app: &mut App, code: KeyCode) {
    app.handle_key(&KeyEvent::new(code, KeyModifiers::NONE));
    if let Some(g) = app.game_mut()
        && g.outcome().is_none()
    {
        assert!(g.wait_for_robot(Duration::from_secs(30)));
    }
}

fn screen(app: &App) -> String {
    let mut t = Terminal::new(TestBackend::new(80, 24)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    t.backend().to_string()
}

#[test]
fn the_study_play_screen_names_no_model() {
    let d = dir("blind");
    let mut app = app(&d, "P1");
    key(&mut app, KeyCode::Enter);
    assert!(screen(&app).contains("Your partner in this kitchen: Partner A."));
    key(&mut app, KeyCode::Enter);
    // A study has no help screen, so the first hint does not offer one.
    let first = screen(&app);
    assert!(first.contains("Space picks up and delivers") && !first.contains("? explains"), "{first}");
    for code in [KeyCode::Up, KeyCode::Char('5'), KeyCode::Tab] {
        key(&mut app, code);
    }
    let s = screen(&app);
    assert!(s.contains("Partner A"), "{s}");
    // Nor a score: par and the steps over it would lead the answers.
    for word in ["bayes", "Bayes", "mcts", "Monte", "belief", "thinks", "predict", "model", "best possible", "| +"] {
        assert!(!s.contains(word), "the study's play screen shows \"{word}\":\n{s}");
    }
    // The model keys did nothing: the partner is still the condition's.
    assert_eq!(app.game().unwrap().model(), ModelKind::Bayes);
    insta::assert_snapshot!(s);
    drop(app);
    std::fs::remove_dir_all(&d).unwrap();
}

/// A protocol that asks for the score (`show_score = true`) gets par and
/// the steps over it, blinded still.
#[test]
fn a_study_shows_the_score_only_when_its_protocol_asks() {
    let d = dir("score");
    let mut app = app_of(&format!("show_score = true\n{PROTOCOL}"), &d, "P1");
    key(&mut app, KeyCode::Enter);
    key(&mut app, KeyCode::Enter);
    for _ in 0..12 {
        key(&mut app, KeyCode::Char('.'));
    }
    let s = screen(&app);
    assert!(s.contains("best possible 10") && s.contains("| +"), "{s}");
    assert!(s.contains("Partner A") && !s.contains("bayes"), "{s}");
    drop(app);
    std::fs::remove_dir_all(&d).unwrap();
}

/// Plays first-salad's human part (the human fetches the tomato; the robot
/// the lettuce) to the card that says how the kitchen ended, and goes on.
fn play_first_salad(app: &mut App) {
    for code in [
        KeyCode::Up,
        KeyCode::Left,
        KeyCode::Char(' '),
        KeyCode::Down,
        KeyCode::Down,
        KeyCode::Down,
        KeyCode::Left,
        KeyCode::Char(' '),
        KeyCode::Right,
    ] {
        key(app, code);
    }
    for _ in 0..60 {
        if app.game().is_none() {
            break;
        }
        key(app, KeyCode::Char('.'));
    }
    let s = screen(app);
    assert!(s.contains("Kitchen done") && s.contains("Every vegetable delivered, in "), "{s}");
    // Keys still typed for the kitchen do not skip the card; Enter goes on.
    for code in [KeyCode::Char(' '), KeyCode::Char('.'), KeyCode::Left, KeyCode::Char('3')] {
        key(app, code);
    }
    assert!(screen(app).contains("Kitchen done"));
    key(app, KeyCode::Enter);
}

#[test]
fn a_session_asks_every_question_and_resumes_after_a_crash() {
    let d = dir("session");
    let mut a = app(&d, "P2");
    key(&mut a, KeyCode::Enter);
    key(&mut a, KeyCode::Enter);
    play_first_salad(&mut a);
    let s = screen(&a);
    assert!(
        s.contains("How smooth was cooperation with your partner?") && s.contains("Trial 1 of 2") && s.contains("question 1 of 1"),
        "{s}"
    );
    assert!(s.contains("digits/arrows choose") && !s.contains("arrows choose | arrows"), "{s}");
    // Enter without a choice does not go on; an out-of-scale digit chooses nothing.
    key(&mut a, KeyCode::Enter);
    key(&mut a, KeyCode::Char('9'));
    key(&mut a, KeyCode::Enter);
    assert!(screen(&a).contains("How smooth"));
    key(&mut a, KeyCode::Char('6'));
    key(&mut a, KeyCode::Left);
    assert!(screen(&a).contains("[5]"));
    key(&mut a, KeyCode::Enter);
    let s = screen(&a);
    assert!(s.contains("Trial 2 of 2") && s.contains("Partner"), "{s}");
    key(&mut a, KeyCode::Enter);
    // Stopped in the middle of trial 2 (the episode is closed as quit; a
    // kill -9, which leaves no footer, is the tmux test's).
    drop(a);
    let p = Protocol::parse(PROTOCOL, "blind.toml", Path::new(".")).unwrap();
    let s = ParticipantSession::open(&d, p, "P2", "2026-12-13T10:05:00Z").unwrap();
    assert!(s.resume_note().contains("trial 2 of 2"), "{}", s.resume_note());
    let mut a = App::with_screen(
        Vec::new(),
        ModelKind::Joint,
        Settings { theme: Theme::from_env(true), pace: Pace::TurnBased, episodes: None, seed: 0 },
        cobot::tui::robot::registry_factory(),
        Box::new(StudyScreen::new(s, Some("resuming".into()))),
    );
    key(&mut a, KeyCode::Enter);
    assert!(screen(&a).contains("Trial 2 of 2"));
    key(&mut a, KeyCode::Enter);
    play_first_salad(&mut a);
    key(&mut a, KeyCode::Char('3'));
    key(&mut a, KeyCode::Enter);
    assert!(screen(&a).contains("Thank you"), "{}", screen(&a));
    key(&mut a, KeyCode::Enter);
    assert!(a.should_quit());
    drop(a);
    let data = StudyData::read(&d).unwrap();
    let rows: Vec<(u32, &str, Option<i64>)> = data.rows.iter().map(|r| (r.trial, r.outcome.as_str(), r.answers["smooth"])).collect();
    assert_eq!(rows, [(1, "success", Some(5)), (2, "success", Some(3))]);
    // The torn episode of trial 2 is kept beside the replayed one.
    assert!(d.join("P2").join("trial-02.jsonl").is_file() && d.join("P2").join("trial-02-2.jsonl").is_file());
    std::fs::remove_dir_all(&d).unwrap();
}

/// An outside agent as a condition's partner (`model = "exec:CMD"`,
/// assets/example_agent.py): it plays the trial in the robot's seat, the
/// screen names it only by its label, the episode header records the name
/// it gave, and the report takes the trial as valid, with that name in its
/// model column.
#[test]
fn an_outside_agent_partners_a_trial_and_its_name_is_in_the_header() {
    let protocol = r#"name = "Outside"
version = "1"
levels = ["01-first-salad"]

[[condition]]
label = "Partner A"
model = "exec:python3 assets/example_agent.py --name study-partner"

[[question]]
id = "smooth"
text = "How smooth was cooperation with your partner?"
scale = [1, 7]
anchors = ["not smooth at all", "very smooth"]
"#;
    let d = dir("exec");
    let mut app = app_of(protocol, &d, "P1");
    key(&mut app, KeyCode::Enter);
    assert!(screen(&app).contains("Your partner in this kitchen: Partner A."));
    key(&mut app, KeyCode::Enter);
    assert!(app.game().is_some(), "the trial started:\n{}", screen(&app));
    assert_eq!(app.game().unwrap().model(), ModelKind::Exec);
    for _ in 0..120 {
        if app.game().is_none() {
            break;
        }
        let s = screen(&app);
        for word in ["exec", "python", "study-partner", "example"] {
            assert!(!s.contains(word), "the study's play screen shows \"{word}\":\n{s}");
        }
        key(&mut app, KeyCode::Char('.'));
    }
    let s = screen(&app);
    assert!(s.contains("Kitchen done") || s.contains("Out of steps"), "{s}");
    key(&mut app, KeyCode::Enter);
    key(&mut app, KeyCode::Char('4'));
    key(&mut app, KeyCode::Enter);
    assert!(screen(&app).contains("Thank you"), "{}", screen(&app));
    drop(app);
    let text = std::fs::read_to_string(d.join("P1").join("trial-01.jsonl")).unwrap();
    let header: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert_eq!(header["model"], "exec", "{header}");
    assert_eq!(header["model_params"]["agent"]["name"], "study-partner", "{header}");
    assert_eq!(header["model_params"]["agent"]["command"][0], "python3", "{header}");
    let data = StudyData::read(&d).unwrap();
    assert!(data.problems.is_empty(), "{:?}", data.problems);
    let rows: Vec<(bool, &str, Option<i64>)> = data.rows.iter().map(|r| (r.valid, r.model.as_str(), r.answers["smooth"])).collect();
    assert_eq!(rows, [(true, "exec:study-partner", Some(4))]);
    std::fs::remove_dir_all(&d).unwrap();
}
