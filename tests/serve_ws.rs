//! `cobot serve` at the WebSocket, without a browser: the limits (message
//! size and rate, connections per address, sessions) refuse or drop the
//! client that passes them and leave the others playing; and a study
//! server killed with `kill -9` mid-trial and started again resumes the
//! participant where they stopped, with nothing recorded lost.
#![cfg(feature = "serve")]

use std::num::NonZeroU16;
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use cobot::ai::{ModelKind, ModelParams};
use cobot::serve::free::FreePlay;
use cobot::serve::load::key_of;
use cobot::serve::pair::PairPlay;
use cobot::serve::{Limits, Server};
use cobot::shipped;
use cobot::tui::{LevelEntry, Pace, Settings, Theme};
use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::{self, Message};

mod common;
use common::Killed;

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

const SIZE: (u16, u16) = (100, 32);

/// A client and what its page would show.
struct Page {
    ws: Socket,
    screen: vt100::Parser,
    /// The server's last control message (`end`, `participant`…).
    controls: Vec<String>,
    closed: bool,
}

impl Page {
    async fn open(url: &str) -> Result<Page, tungstenite::Error> {
        let (mut ws, _) = tokio_tungstenite::connect_async(url).await?;
        let size = format!(r#"{{"t":"size","cols":{},"rows":{}}}"#, SIZE.0, SIZE.1);
        ws.send(Message::Text(size.into())).await?;
        let nz = |n: u16| NonZeroU16::new(n).unwrap();
        Ok(Page { ws, screen: vt100::Parser::new(nz(SIZE.1), nz(SIZE.0), 0), controls: Vec::new(), closed: false })
    }

    async fn key(&mut self, key: &str) {
        let m = serde_json::json!({"t": "key", "key": key}).to_string();
        self.ws.send(Message::Text(m.into())).await.expect("the key is sent");
    }

    /// Takes what the server sent within `wait`; false once the connection is closed.
    async fn take(&mut self, wait: Duration) -> bool {
        let until = tokio::time::Instant::now() + wait;
        while !self.closed {
            match tokio::time::timeout_at(until, self.ws.next()).await {
                Err(_) => break,
                Ok(Some(Ok(Message::Binary(b)))) => self.screen.process(&b),
                Ok(Some(Ok(Message::Text(t)))) => self.controls.push(t.to_string()),
                Ok(Some(Ok(Message::Close(_))) | Some(Err(_)) | None) => self.closed = true,
                Ok(Some(Ok(_))) => {}
            }
        }
        !self.closed
    }

    fn text(&self) -> String {
        self.screen.screen().contents()
    }

    /// Waits until the page shows `text`.
    async fn wait_for(&mut self, text: &str) {
        let started = Instant::now();
        while !self.text().contains(text) {
            assert!(self.take(Duration::from_millis(100)).await || self.text().contains(text), "closed before {text:?}: {}", self.text());
            assert!(started.elapsed() < Duration::from_secs(30), "the page never showed {text:?}; it shows:\n{}", self.text());
        }
    }

    /// Waits until the server closes the connection; the control messages it sent.
    async fn wait_closed(&mut self) -> String {
        let started = Instant::now();
        while self.take(Duration::from_millis(100)).await {
            assert!(started.elapsed() < Duration::from_secs(20), "the connection stays open: {:?}", self.controls);
        }
        self.controls.join("\n")
    }
}

fn first_level() -> Vec<LevelEntry> {
    let s = shipped::find("01-first-salad").unwrap();
    vec![LevelEntry::new(&shipped::load(s).unwrap(), Some(format!("levels/{}", s.file)))]
}

/// A free-play server on the loopback in this process, with `limits`.
async fn free_server(limits: Limits) -> String {
    let settings = Settings { theme: Theme::from_env(false), pace: Pace::TurnBased, episodes: None, seed: 1 };
    let free = FreePlay::new(first_level(), ModelKind::Joint, settings, ModelParams::default());
    listen(Arc::new(free), limits).await
}

async fn listen(mode: Arc<dyn cobot::serve::Mode>, limits: Limits) -> String {
    let server = Server::new(mode, limits);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("ws://{}/ws", listener.local_addr().unwrap());
    let app = server.router().into_make_service_with_connect_info::<std::net::SocketAddr>();
    tokio::spawn(async move { axum::serve(listener, app).await });
    url
}

/// Opens a page once a place is free again: a closed connection gives its
/// place back when its session has ended, a moment after.
async fn open_when_free(url: &str) -> Page {
    let started = Instant::now();
    loop {
        match Page::open(url).await {
            Ok(p) => return p,
            Err(_) if started.elapsed() < Duration::from_secs(10) => tokio::time::sleep(Duration::from_millis(50)).await,
            Err(e) => panic!("the place is never given back: {e}"),
        }
    }
}

fn refused_with(r: Result<Page, tungstenite::Error>, status: u16) {
    match r {
        Err(tungstenite::Error::Http(resp)) => assert_eq!(resp.status().as_u16(), status),
        Err(e) => panic!("refused otherwise: {e}"),
        Ok(_) => panic!("let in past the limit"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn each_limit_drops_the_client_past_it_and_no_other() {
    let limits = Limits { sessions: 3, per_address: 2, ..Limits::default() };
    let url = free_server(limits).await;
    let mut calm = Page::open(&url).await.unwrap();
    calm.wait_for("Welcome to cobot").await;

    // A second connection from the address is let in, a third refused.
    let mut loud = Page::open(&url).await.unwrap();
    loud.wait_for("Welcome to cobot").await;
    refused_with(Page::open(&url).await, 503);

    // A message past 1 KiB closes its connection, and frees its place.
    let big = format!(r#"{{"t":"key","key":"{}"}}"#, "x".repeat(2000));
    loud.ws.send(Message::Text(big.into())).await.unwrap();
    loud.wait_closed().await;
    let mut loud = open_when_free(&url).await;
    loud.wait_for("Welcome to cobot").await;

    // A flood past the rate (and garbage, and binary) is dropped, then disconnected with a word.
    for i in 0..400 {
        let m = match i % 3 {
            0 => Message::Text(r#"{"t":"key","key":"."}"#.into()),
            1 => Message::Text("garbage".into()),
            _ => Message::Binary(vec![0u8; 16].into()),
        };
        if loud.ws.send(m).await.is_err() {
            break;
        }
    }
    let said = loud.wait_closed().await;
    assert!(said.contains("too many messages"), "{said}");

    // The calm page plays on: its keys still move it.
    calm.key("Enter").await;
    calm.wait_for("First salad").await;
    calm.key("Enter").await;
    calm.wait_for("tutorial").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sessions_past_the_cap_are_refused_until_one_ends() {
    let limits = Limits { sessions: 2, per_address: 8, ..Limits::default() };
    let url = free_server(limits).await;
    let mut a = Page::open(&url).await.unwrap();
    let mut b = Page::open(&url).await.unwrap();
    a.wait_for("Welcome to cobot").await;
    b.wait_for("Welcome to cobot").await;
    refused_with(Page::open(&url).await, 503);
    // A client that goes away mid-game gives its place back.
    drop(b);
    let mut c = open_when_free(&url).await;
    c.wait_for("Welcome to cobot").await;
    a.key("Enter").await;
    a.wait_for("First salad").await;
}

/// Starts `cobot serve ARGS`; returns it once it listens, with its WebSocket address.
fn serve(args: &[&str], log: &Path) -> (Killed, String) {
    let (child, url) = common::serve(args, log);
    (child, format!("{}ws", url.replacen("http://", "ws://", 1)))
}

const STUDY: &str = r#"name = "Kill study"
version = "1"
instructions = "Welcome to the kill study."
levels = ["01-first-salad"]
seed = 4

[[condition]]
label = "Partner A"
model = "joint"

[[question]]
id = "fluent"
text = "The robot and I worked fluently together."
scale = [1, 7]
anchors = ["strongly disagree", "strongly agree"]
"#;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_study_server_killed_mid_trial_resumes_and_loses_nothing() {
    let dir = common::scratch("kill-9");
    let protocol = dir.join("study.toml");
    std::fs::write(&protocol, STUDY).unwrap();
    let data = dir.join("data");
    let args = ["--bind", "127.0.0.1:0", "--study", protocol.to_str().unwrap(), "--dir", data.to_str().unwrap()];
    let plan = cobot::serve::load::optimal_keys(&shipped::load(shipped::find("01-first-salad").unwrap()).unwrap());

    let (mut server, url) = serve(&args, &dir.join("log"));
    let mut page = Page::open(&format!("{url}?participant=P01")).await.unwrap();
    page.wait_for("Welcome to the kill study").await;
    page.key("Enter").await;
    page.wait_for("Trial 1 of 1").await;
    page.key("Enter").await;
    page.wait_for("Partner A").await;
    // Three steps, each on the disk before the next is played.
    for k in &plan[..3] {
        page.key(k).await;
    }
    let trial = data.join("P01").join("trial-01.jsonl");
    let started = Instant::now();
    while cobot::episode::load(&trial).map_or(0, |e| e.last().t()) < 3 {
        assert!(started.elapsed() < Duration::from_secs(20), "the three steps never reached the file");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    // kill -9: no footer, no goodbye.
    server.0.kill().unwrap();
    server.0.wait().unwrap();
    page.wait_closed().await;
    let torn = cobot::episode::load(&trial).expect("the torn trial loads");
    assert!(!torn.is_complete(), "no footer after kill -9");
    assert_eq!(torn.last().t(), 3, "every step played is in the file");

    // Started again: the same link resumes at the trial, played again in a new file.
    let (_server, url) = serve(&args, &dir.join("log"));
    let mut page = Page::open(&format!("{url}?participant=P01")).await.unwrap();
    page.wait_for("resuming at trial 1 of 1").await;
    page.key("Enter").await;
    page.wait_for("Trial 1 of 1").await;
    page.key("Enter").await;
    page.wait_for("Partner A").await;
    for k in &plan {
        page.key(k).await;
    }
    page.wait_for("Kitchen done").await;
    page.key("Enter").await;
    page.wait_for("worked fluently").await;
    page.key("5").await;
    page.key("Enter").await;
    page.wait_for("complete").await;

    let again = cobot::episode::load(&data.join("P01").join("trial-01-2.jsonl")).expect("the trial played again");
    assert!(again.is_complete());
    assert_eq!(again.outcome(), Some(cobot::session::Outcome::Success));
    cobot::episode::check(&again).expect("replay --check");
    // The torn file is kept as it was, and marked torn.
    assert_eq!(cobot::episode::load(&trial).unwrap().last().t(), 3);
    let log = std::fs::read_to_string(data.join("P01").join("session.jsonl")).unwrap();
    assert!(log.contains("\"torn\""), "{log}");
    // The report has the one trial, from the file played again, valid and scored.
    let report = common::cobot(&["study", "report", data.to_str().unwrap(), "--csv", "-"]);
    assert!(report.status.success(), "{}", common::stderr(&report));
    let mut rows = csv::Reader::from_reader(report.stdout.as_slice());
    let head = rows.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = rows.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 1, "{}", common::stdout(&report));
    let cell = |name: &str| rows[0].get(head.iter().position(|h| h == name).unwrap()).unwrap().to_string();
    assert_eq!((cell("participant"), cell("valid"), cell("outcome")), ("P01".into(), "true".into(), "success".into()));
    assert_eq!(cell("T"), again.last().t().to_string());
}

/// A `--pair` server recording into `episodes`; the first cook's page and
/// the second's, joined by the room code the first is shown.
async fn pair(episodes: &Path) -> (Page, Page) {
    let settings = Settings { theme: Theme::from_env(false), pace: Pace::TurnBased, episodes: Some(episodes.to_path_buf()), seed: 8 };
    let url = listen(Arc::new(PairPlay::new(first_level(), settings, ModelParams::default())), Limits::default()).await;
    let mut host = Page::open(&url).await.unwrap();
    host.wait_for("?room=").await;
    let text = host.text();
    let at = text.find("Room ").expect("the room's code is shown") + 5;
    let code: String = text[at..].chars().take(6).collect();
    assert!(cobot::serve::pair::check_code(&code).is_some(), "{code:?} in {text}");
    // A wrong code is refused with a word; the right one joins.
    let mut lost = Page::open(&format!("{url}?room=ZZZZZZ")).await.unwrap();
    assert!(lost.wait_closed().await.contains("no room ZZZZZZ"));
    let mut guest = Page::open(&format!("{url}?room={}", code.to_lowercase())).await.unwrap();
    guest.wait_for("You are the cook H").await;
    // A third is refused: the room has its two cooks.
    let mut third = Page::open(&format!("{url}?room={code}")).await.unwrap();
    assert!(third.wait_closed().await.contains("two cooks"));
    host.wait_for("your partner").await;
    (host, guest)
}

fn joint_plan() -> Vec<(&'static str, &'static str)> {
    let level = shipped::load(shipped::find("01-first-salad").unwrap()).unwrap();
    let plan = cobot::Solver::new(&level).joint_optimum();
    plan.steps.iter().map(|ja| (key_of(ja.human), key_of(ja.robot))).collect()
}

fn only_episode(dir: &Path) -> cobot::episode::Episode {
    let files: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(files.len(), 1, "{files:?}");
    cobot::episode::load(&files[0]).unwrap_or_else(|e| panic!("{e}"))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_people_play_one_kitchen_and_its_episode_replays() {
    let dir = common::scratch("pair");
    let (mut host, mut guest) = pair(&dir).await;
    let plan = joint_plan();
    for (i, (h, r)) in plan.iter().enumerate() {
        // In either order: the step waits for both.
        if i % 2 == 0 {
            guest.key(r).await;
            guest.wait_for("waiting for your partner").await;
            host.key(h).await;
        } else {
            host.key(h).await;
            guest.key(r).await;
        }
        guest.wait_for(&format!("step {}", i + 1)).await;
    }
    host.wait_for("Kitchen done").await;
    guest.wait_for("Kitchen done").await;
    drop((host, guest));
    let started = Instant::now();
    let ep = loop {
        let ep = only_episode(&dir);
        if ep.is_complete() || started.elapsed() > Duration::from_secs(10) {
            break ep;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert!(ep.is_complete());
    assert_eq!(ep.header.model, ModelKind::Person);
    assert_eq!(ep.header.human, cobot::episode::HumanSpec::Person);
    let seats = ep.header.seats.clone().expect("both people are in the header");
    assert!(seats.human.ends_with("cook 1") && seats.robot.ends_with("cook 2"), "{seats:?}");
    let r = cobot::episode::check(&ep).expect("replay --check");
    assert_eq!((r.outcome, r.t as usize, r.c), (Some(cobot::session::Outcome::Success), plan.len(), Some(1.0)));
    let files: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    let out = common::cobot(&["replay", "--check", files[0].to_str().unwrap()]);
    assert!(out.status.success(), "{}", common::stderr(&out));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn when_one_person_leaves_the_other_is_told_and_the_episode_is_kept() {
    let dir = common::scratch("pair-left");
    let (mut host, mut guest) = pair(&dir).await;
    let plan = joint_plan();
    for (i, (h, r)) in plan[..2].iter().enumerate() {
        host.key(h).await;
        guest.key(r).await;
        guest.wait_for(&format!("step {}", i + 1)).await;
    }
    // The second cook closes the page mid-kitchen.
    let _ = guest.ws.close(None).await;
    drop(guest);
    host.wait_for("Your partner left").await;
    let ep = only_episode(&dir);
    assert!(ep.is_complete(), "closed with its footer at once");
    let r = cobot::episode::check(&ep).expect("replay --check");
    assert_eq!((r.outcome, r.t), (Some(cobot::session::Outcome::Quit), 2));
}
