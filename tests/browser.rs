//! `cobot serve` in a real browser: headless Chromium driven through
//! WebDriver (chromedriver) plays level 1 to its end in free play, and a
//! two-trial study with its questions, a reload in the middle, the
//! completion code and the redirect; two browsers share one kitchen
//! (`--pair`); the recorded files are checked.
//!
//! Skipped, with a notice, where `chromium` or `chromedriver` is missing
//! (`.ci/run` installs Debian's packages). `COBOT_SCREENSHOT=FILE` saves
//! the page at 1280x800 during the free-play game.
#![cfg(feature = "serve")]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cobot::serve::load::optimal_keys;
use cobot::world::Action;
use fantoccini::{Client, ClientBuilder};

mod common;
use common::{Killed, serve};

/// The browser and its driver, if both are installed.
fn chromium() -> Option<(PathBuf, PathBuf)> {
    let find = |names: &[&str]| {
        names.iter().flat_map(|n| ["/usr/bin", "/usr/local/bin", "/usr/lib/chromium"].map(|d| Path::new(d).join(n))).find(|p| p.is_file())
    };
    match (find(&["chromium", "chromium-browser"]), find(&["chromedriver"])) {
        (Some(b), Some(d)) => Some((b, d)),
        _ => {
            eprintln!("skipping the browser test: chromium and chromedriver are not installed (apt-get install chromium chromium-driver)");
            None
        }
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

async fn browser(driver: &Path, binary: &Path, profile: &Path) -> (Killed, Client) {
    let port = free_port();
    let child = Command::new(driver).arg(format!("--port={port}")).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let child = Killed(child);
    let args = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1280,800",
    ];
    let mut args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    args.push(format!("--user-data-dir={}", profile.display()));
    let mut caps = serde_json::Map::new();
    caps.insert("goog:chromeOptions".into(), serde_json::json!({ "binary": binary, "args": args }));
    let connector = hyper_util::client::legacy::connect::HttpConnector::new();
    let started = Instant::now();
    loop {
        match ClientBuilder::new(connector.clone()).capabilities(caps.clone()).connect(&format!("http://127.0.0.1:{port}")).await {
            Ok(c) => return (child, c),
            Err(e) if started.elapsed() < Duration::from_secs(20) => {
                let _ = e;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(e) => panic!("chromedriver: {e}"),
        }
    }
}

async fn screen(c: &Client) -> String {
    c.execute("return window.cobotScreen ? window.cobotScreen() : ''", vec![]).await.unwrap().as_str().unwrap_or_default().to_string()
}

/// Waits until the page shows `text`.
async fn wait_for(c: &Client, text: &str) -> String {
    let started = Instant::now();
    loop {
        let s = screen(c).await;
        if s.contains(text) {
            return s;
        }
        assert!(started.elapsed() < Duration::from_secs(30), "the page never showed {text:?}; it shows:\n{s}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Types keys into the terminal, as a person does.
async fn keys(c: &Client, keys: &str) {
    c.active_element().await.unwrap().send_keys(keys).await.unwrap();
}

const ENTER: &str = "\u{E007}";

fn webdriver_key(a: Action) -> &'static str {
    match a {
        Action::Up => "\u{E013}",
        Action::Down => "\u{E015}",
        Action::Left => "\u{E012}",
        Action::Right => "\u{E014}",
        Action::Wait => ".",
        Action::Interact => " ",
    }
}

/// The human's half of level `stem`'s joint optimum, as WebDriver keys.
fn plan_keys(stem: &str) -> Vec<&'static str> {
    let level = cobot::shipped::load(cobot::shipped::find(stem).unwrap()).unwrap();
    let by_name = |k: &str| {
        [Action::Up, Action::Down, Action::Left, Action::Right, Action::Wait, Action::Interact]
            .into_iter()
            .find(|&a| cobot::serve::load::key_of(a) == k)
            .unwrap()
    };
    optimal_keys(&level).iter().map(|k| webdriver_key(by_name(k))).collect()
}

/// Plays the plan one key at a time (each key is a step: the page waits
/// for nothing, as a quick typist does not).
async fn play(c: &Client, stem: &str) {
    for k in plan_keys(stem) {
        keys(c, k).await;
        tokio::time::sleep(Duration::from_millis(60)).await;
    }
}

fn episodes_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == "jsonl")).collect();
    v.sort();
    v
}

fn assert_checked_success(file: &Path) {
    let ep = cobot::episode::load(file).unwrap_or_else(|e| panic!("{e}"));
    assert!(ep.is_complete(), "{} is complete", file.display());
    let r = cobot::episode::check(&ep).unwrap_or_else(|e| panic!("replay --check: {e}"));
    assert_eq!(r.outcome, Some(cobot::session::Outcome::Success), "{}", file.display());
    let out = common::cobot(&["replay", "--check", file.to_str().unwrap()]);
    assert!(out.status.success(), "replay --check {}: {}", file.display(), common::stderr(&out));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn free_play_level_one_to_its_end_in_chromium() {
    let Some((binary, driver)) = chromium() else { return };
    let dir = common::scratch("browser-free");
    let episodes = dir.join("episodes");
    let (_server, url) = serve(&["--bind", "127.0.0.1:0", "--episodes", episodes.to_str().unwrap(), "--seed", "5"], &dir.join("log"));
    let (_driver, c) = browser(&driver, &binary, &dir.join("profile")).await;
    c.goto(&url).await.unwrap();
    wait_for(&c, "Welcome to cobot").await;
    keys(&c, ENTER).await;
    wait_for(&c, "First salad").await;
    keys(&c, ENTER).await;
    wait_for(&c, "tutorial").await;
    let plan = plan_keys("01-first-salad");
    for (i, k) in plan.iter().enumerate() {
        keys(&c, k).await;
        tokio::time::sleep(Duration::from_millis(60)).await;
        if i == 3
            && let Some(path) = std::env::var_os("COBOT_SCREENSHOT")
        {
            tokio::time::sleep(Duration::from_millis(300)).await;
            std::fs::write(path, c.screenshot().await.unwrap()).unwrap();
        }
    }
    wait_for(&c, "Level complete").await;
    // Leaving the page ends the session: the episode is already whole.
    c.goto("about:blank").await.unwrap();
    let files = episodes_in(&episodes);
    assert_eq!(files.len(), 1, "one episode: {files:?}");
    assert_checked_success(&files[0]);
    c.close().await.unwrap();
}

fn write_study(dir: &Path, completion: &str) -> PathBuf {
    let protocol = format!(
        r#"name = "Browser study"
version = "1"
instructions = "Welcome to the browser study."
levels = ["01-first-salad"]
design = "within"
seed = 11
completion_code = "C0DE42"
completion_url = "{completion}"

[[condition]]
label = "Partner A"
model = "joint"

[[condition]]
label = "Partner B"
model = "joint"

[[question]]
id = "fluent"
text = "The robot and I worked fluently together."
scale = [1, 7]
anchors = ["strongly disagree", "strongly agree"]

[[end_question]]
id = "overall"
text = "Overall, how much did you enjoy the kitchens?"
scale = [1, 5]
anchors = ["not at all", "very much"]

[free_text]
id = "comments"
text = "Anything else to tell us?"
"#
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, protocol).unwrap();
    path
}

/// One trial from its intro page to the rating: play, the end card, the question.
async fn trial(c: &Client, n: usize, rating: &str) {
    wait_for(c, &format!("Trial {n} of 2")).await;
    keys(c, ENTER).await;
    play(c, "01-first-salad").await;
    wait_for(c, "Kitchen done").await;
    keys(c, ENTER).await;
    wait_for(c, "worked fluently").await;
    keys(c, rating).await;
    keys(c, ENTER).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_two_trial_study_with_prolific_parameters_in_chromium() {
    let Some((binary, driver)) = chromium() else { return };
    let dir = common::scratch("browser-study");
    let port = free_port();
    let done_url = format!("http://127.0.0.1:{port}/assets/xterm.css?cc=C0DE42");
    let protocol = write_study(&dir, &done_url);
    let data = dir.join("data");
    let bind = format!("127.0.0.1:{port}");
    let (_server, url) =
        serve(&["--bind", &bind, "--study", protocol.to_str().unwrap(), "--dir", data.to_str().unwrap()], &dir.join("log"));
    let (_driver, c) = browser(&driver, &binary, &dir.join("profile")).await;
    c.goto(&format!("{url}?PROLIFIC_PID=5f3c9a1b2e4d6f7a8b9c0d1e&STUDY_ID=st1&SESSION_ID=se1")).await.unwrap();
    wait_for(&c, "Welcome to the browser study").await;
    keys(&c, ENTER).await;
    trial(&c, 1, "6").await;
    // The tab is reloaded between the trials: the session resumes at trial 2.
    c.refresh().await.unwrap();
    let s = wait_for(&c, "resuming at trial 2 of 2").await;
    assert!(s.contains("Welcome to the browser study"), "{s}");
    keys(&c, ENTER).await;
    trial(&c, 2, "3").await;
    wait_for(&c, "enjoy the kitchens").await;
    keys(&c, "4").await;
    keys(&c, ENTER).await;
    wait_for(&c, "Anything else").await;
    keys(&c, "all good").await;
    keys(&c, ENTER).await;
    let s = wait_for(&c, "Your completion code").await;
    assert!(s.contains("C0DE42"), "{s}");
    keys(&c, ENTER).await;
    // Sent to the protocol's completion link.
    let started = Instant::now();
    while !c.current_url().await.unwrap().as_str().contains("cc=C0DE42") {
        assert!(started.elapsed() < Duration::from_secs(20), "no redirect: at {}", c.current_url().await.unwrap());
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    c.close().await.unwrap();

    // The Prolific id was given the first web participant, and kept.
    let book = std::fs::read_to_string(data.join("web-participants.csv")).unwrap();
    assert!(book.lines().any(|l| l.starts_with("5f3c9a1b2e4d6f7a8b9c0d1e,W001,st1,se1,")), "{book}");
    let pdir = data.join("W001");
    let progress = cobot::study::Progress::read(&pdir.join(cobot::study::participant::SESSION_FILE)).unwrap();
    assert!(progress.finished, "the session is complete");
    let trials: Vec<PathBuf> =
        episodes_in(&pdir).into_iter().filter(|p| p.file_name().unwrap().to_str().unwrap().starts_with("trial-")).collect();
    assert_eq!(trials.len(), 2, "{trials:?}");
    for t in &trials {
        assert_checked_success(t);
    }
    let report = common::cobot(&["study", "report", data.to_str().unwrap()]);
    assert!(report.status.success(), "{}", common::stderr(&report));
}

/// `cobot serve --pair`: two browsers, one as each cook, play level 1 to
/// its end at the joint optimum, each typing its own half; the one episode
/// has both seats and passes `replay --check`. `COBOT_SCREENSHOT_PAIR=DIR`
/// saves both pages during the game.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_browsers_share_one_kitchen_in_chromium() {
    let Some((binary, driver)) = chromium() else { return };
    let dir = common::scratch("browser-pair");
    let episodes = dir.join("episodes");
    let (_server, url) =
        serve(&["--bind", "127.0.0.1:0", "--pair", "--episodes", episodes.to_str().unwrap(), "--seed", "5"], &dir.join("log"));
    let (_d1, host) = browser(&driver, &binary, &dir.join("profile-1")).await;
    let (_d2, guest) = browser(&driver, &binary, &dir.join("profile-2")).await;
    host.goto(&url).await.unwrap();
    let s = wait_for(&host, "?room=").await;
    let code: String = s[s.find("Room ").unwrap() + 5..].chars().take(6).collect();
    guest.goto(&format!("{url}?room={code}")).await.unwrap();
    wait_for(&guest, "You are the cook H").await;
    let level = cobot::shipped::load(cobot::shipped::find("01-first-salad").unwrap()).unwrap();
    let plan = cobot::Solver::new(&level).joint_optimum();
    for (i, ja) in plan.steps.iter().enumerate() {
        keys(&guest, webdriver_key(ja.robot)).await;
        keys(&host, webdriver_key(ja.human)).await;
        wait_for(&guest, &format!("step {}", i + 1)).await;
        if i == 2
            && let Some(shots) = std::env::var_os("COBOT_SCREENSHOT_PAIR")
        {
            let shots = PathBuf::from(shots);
            std::fs::write(shots.join("host.png"), host.screenshot().await.unwrap()).unwrap();
            std::fs::write(shots.join("guest.png"), guest.screenshot().await.unwrap()).unwrap();
        }
    }
    wait_for(&host, "Kitchen done").await;
    wait_for(&guest, "Kitchen done").await;
    host.goto("about:blank").await.unwrap();
    guest.goto("about:blank").await.unwrap();
    let files = episodes_in(&episodes);
    assert_eq!(files.len(), 1, "one episode: {files:?}");
    assert_checked_success(&files[0]);
    let ep = cobot::episode::load(&files[0]).unwrap();
    assert_eq!(ep.header.model, cobot::ai::ModelKind::Person);
    let seats = ep.header.seats.expect("both people are in the header");
    assert_eq!((seats.human, seats.robot), (format!("room {code}, cook 1"), format!("room {code}, cook 2")));
    host.close().await.unwrap();
    guest.close().await.unwrap();
}
