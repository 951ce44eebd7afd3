//! `cobot serve` (feature `serve`): the game and studies in a web browser.
//!
//! The page (`assets/web/`) is a terminal emulator, xterm.js. Each WebSocket
//! connection is one session: an [`App`] on a thread of its own, driven by
//! [`crate::tui::drive`] into a [`RemoteBackend`] whose frames (ANSI) go to
//! the page, with the page's keys and size as its events. The screens are
//! those of the terminal; what a session plays is the server's [`Mode`].
//!
//! A server is a set of limits ([`Limits`]): sessions, connections per
//! address, message size and rate, idle time. A session that misbehaves is
//! closed alone, and one that panics ends alone (its thread catches it).

pub mod free;
pub mod keys;
pub mod load;
pub mod pair;
pub mod study;
pub mod token;

use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{ConnectInfo, Query, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use ratatui::Terminal;
use tokio::sync::{mpsc, watch};
use tokio::time::Instant;

use crate::tui::remote::{RemoteBackend, RemoteSize};
use crate::tui::{App, Events, Wake, drive};

/// The caps of a server.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Sessions at once; a connection past it is refused (503).
    pub sessions: usize,
    /// Connections at once from one address.
    pub per_address: usize,
    /// The largest message a page may send, in bytes.
    pub message_bytes: usize,
    /// Messages a second a page may send on average (a burst of twice as
    /// many is let through); past it they are dropped, and a page that keeps
    /// on is disconnected.
    pub messages_per_second: u32,
    /// A session whose page sends nothing this long is closed (its episode
    /// recorded as quit).
    pub idle: Duration,
    /// Take the client's address from the last `X-Forwarded-For` entry (set
    /// by a reverse proxy), not the socket's.
    pub behind_proxy: bool,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            sessions: 64,
            per_address: 8,
            message_bytes: 1024,
            messages_per_second: 40,
            idle: Duration::from_secs(15 * 60),
            behind_proxy: false,
        }
    }
}

/// What the server says to a page besides frames.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(tag = "t", rename_all = "lowercase")]
pub enum Control {
    /// The participant this browser is (kept for a reload or a new tab).
    Participant { id: String },
    /// Go there (a study's completion link).
    Redirect { url: String },
    /// The session is over: show this, do not reconnect.
    End { text: String },
}

/// A visitor let in: at most one session lives under a `key` (a
/// participant); a new one first ends the old one.
#[derive(Clone, Debug, Default)]
pub struct Admission {
    pub key: Option<String>,
    /// Sent before the first frame.
    pub hello: Vec<Control>,
    /// Nothing to play: these are sent and the connection closed.
    pub done: Option<Vec<Control>>,
}

/// What the sessions of a server play.
pub trait Mode: Send + Sync + 'static {
    /// Checks a visit's query (validation, token) before a session starts;
    /// an error is shown to the page as it is.
    fn admit(&self, query: &HashMap<String, String>) -> Result<Admission, String>;
    /// Builds the app of an admitted visit, on the session's own thread.
    fn open(&self, admission: &Admission) -> Result<App, String>;
    /// What to tell the page after the app has ended.
    fn ended(&self, admission: &Admission) -> Vec<Control>;
}

/// A free slot of a session, given back on drop.
struct Slot {
    server: Arc<Server>,
    address: IpAddr,
}

impl Drop for Slot {
    fn drop(&mut self) {
        self.server.sessions.fetch_sub(1, Ordering::SeqCst);
        let mut per = self.server.per_address.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(n) = per.get_mut(&self.address) {
            *n -= 1;
            if *n == 0 {
                per.remove(&self.address);
            }
        }
    }
}

/// A live session under a key: how to stop it and see it end.
struct Live {
    id: u64,
    stop: std::sync::mpsc::Sender<Wake>,
    done: watch::Receiver<bool>,
    /// Set when another connection of the same key takes over: its page is
    /// told, and does not reconnect.
    superseded: Arc<AtomicBool>,
}

pub struct Server {
    mode: Arc<dyn Mode>,
    limits: Limits,
    sessions: AtomicUsize,
    per_address: Mutex<HashMap<IpAddr, usize>>,
    live: Mutex<HashMap<String, Live>>,
    next_id: AtomicU64,
}

impl Server {
    pub fn new(mode: Arc<dyn Mode>, limits: Limits) -> Arc<Server> {
        Arc::new(Server {
            mode,
            limits,
            sessions: AtomicUsize::new(0),
            per_address: Mutex::default(),
            live: Mutex::default(),
            next_id: AtomicU64::new(0),
        })
    }

    /// Sessions open now.
    pub fn sessions(&self) -> usize {
        self.sessions.load(Ordering::SeqCst)
    }

    fn take_slot(self: &Arc<Self>, address: IpAddr) -> Result<Slot, &'static str> {
        let mut per = self.per_address.lock().unwrap_or_else(|e| e.into_inner());
        let n = per.entry(address).or_insert(0);
        if *n >= self.limits.per_address {
            return Err("too many connections from this address");
        }
        if self.sessions.fetch_add(1, Ordering::SeqCst) >= self.limits.sessions {
            self.sessions.fetch_sub(1, Ordering::SeqCst);
            return Err("the server is full; try again in a few minutes");
        }
        *n += 1;
        Ok(Slot { server: self.clone(), address })
    }

    /// The routes: the page, its assets and the WebSocket.
    pub fn router(self: &Arc<Self>) -> axum::Router {
        axum::Router::new().route("/", get(page)).route("/assets/{name}", get(asset)).route("/ws", get(upgrade)).with_state(self.clone())
    }
}

/// Serves `server` on `listener` until Ctrl-C or SIGTERM; then every
/// session is stopped (its episode footer written) before it returns.
pub async fn run(server: Arc<Server>, listener: tokio::net::TcpListener) -> std::io::Result<()> {
    let app = server.router().into_make_service_with_connect_info::<SocketAddr>();
    axum::serve(listener, app).with_graceful_shutdown(shutdown_signal(server.clone())).await
}

async fn shutdown_signal(server: Arc<Server>) {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! { () = ctrl_c => {}, () = term => {} }
    tracing::info!("stopping: every session is closed");
    let live: Vec<Live> = server.live.lock().unwrap_or_else(|e| e.into_inner()).drain().map(|(_, l)| l).collect();
    for mut l in live {
        let _ = l.stop.send(Wake::Stop);
        let _ = tokio::time::timeout(Duration::from_secs(5), l.done.wait_for(|d| *d)).await;
    }
}

/// Headers of every answer: nothing from elsewhere runs in the page, it is
/// framed nowhere, and the participant's id in the address is sent nowhere.
fn secure(mut r: Response) -> Response {
    let h = r.headers_mut();
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static("default-src 'self'; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'"),
    );
    h.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    h.insert(header::REFERRER_POLICY, HeaderValue::from_static("no-referrer"));
    h.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

async fn page() -> Response {
    secure(([(header::CONTENT_TYPE, "text/html; charset=utf-8")], include_str!("../../assets/web/index.html")).into_response())
}

/// The page's files, built into the binary: a name from the client picks
/// one of these, never a file.
async fn asset(axum::extract::Path(name): axum::extract::Path<String>) -> Response {
    let (kind, body): (&str, &'static [u8]) = match name.as_str() {
        "xterm.js" => ("text/javascript", include_bytes!("../../assets/web/xterm.js")),
        "addon-fit.js" => ("text/javascript", include_bytes!("../../assets/web/addon-fit.js")),
        "cobot.js" => ("text/javascript", include_bytes!("../../assets/web/cobot.js")),
        "xterm.css" => ("text/css", include_bytes!("../../assets/web/xterm.css")),
        _ => return secure((StatusCode::NOT_FOUND, "not found").into_response()),
    };
    secure(([(header::CONTENT_TYPE, kind)], body).into_response())
}

fn client_address(limits: &Limits, socket: SocketAddr, headers: &HeaderMap) -> IpAddr {
    if limits.behind_proxy
        && let Some(ip) = headers
            .get_all("x-forwarded-for")
            .iter()
            .filter_map(|v| v.to_str().ok())
            .flat_map(|v| v.split(','))
            .filter_map(|s| s.trim().parse::<IpAddr>().ok())
            .next_back()
    {
        return ip;
    }
    socket.ip()
}

async fn upgrade(
    State(server): State<Arc<Server>>,
    ConnectInfo(socket): ConnectInfo<SocketAddr>,
    Query(query): Query<HashMap<String, String>>,
    headers: HeaderMap,
    ws: WebSocketUpgrade,
) -> Response {
    let address = client_address(&server.limits, socket, &headers);
    let slot = match server.take_slot(address) {
        Ok(s) => s,
        Err(why) => {
            tracing::warn!(%address, why, "connection refused");
            return secure((StatusCode::SERVICE_UNAVAILABLE, why).into_response());
        }
    };
    let bytes = server.limits.message_bytes;
    ws.max_message_size(bytes).max_frame_size(bytes).on_upgrade(move |socket| session(server, slot, query, socket))
}

/// What a session's thread sends the connection.
enum Out {
    Frame(Vec<u8>),
    Control(Control),
}

async fn send_control(socket: &mut WebSocket, c: &Control) -> bool {
    let text = serde_json::to_string(c).unwrap_or_default();
    socket.send(Message::Text(text.into())).await.is_ok()
}

/// A token bucket: `rate` a second, bursts of `2 * rate`.
struct Bucket {
    rate: f64,
    tokens: f64,
    at: Instant,
}

impl Bucket {
    fn new(rate: u32) -> Bucket {
        Bucket { rate: rate as f64, tokens: 2.0 * rate as f64, at: Instant::now() }
    }
    fn take(&mut self) -> bool {
        let now = Instant::now();
        self.tokens = (self.tokens + now.duration_since(self.at).as_secs_f64() * self.rate).min(2.0 * self.rate);
        self.at = now;
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// Messages past the rate (or unreadable) that a page may send before it is
/// disconnected.
const STRIKES: u32 = 200;

async fn session(server: Arc<Server>, slot: Slot, query: HashMap<String, String>, mut socket: WebSocket) {
    let Some(admission) = admit(&server, &query, &mut socket).await else { return };
    let size = first_size(&mut socket).await;
    let events = Events::default();
    let input = events.sender();
    let (out_tx, mut out_rx) = mpsc::channel::<Out>(64);
    let (done_tx, done_rx) = watch::channel(false);
    let id = server.next_id.fetch_add(1, Ordering::SeqCst);
    let superseded = Arc::new(AtomicBool::new(false));
    // Every session is listed (a participant's under their id), so that a
    // shutdown can leave each one and wait for its files to be closed.
    let live_key = admission.key.clone().unwrap_or_else(|| format!("\0session-{id}"));
    let live = Live { id, stop: input.clone(), done: done_rx, superseded: superseded.clone() };
    server.live.lock().unwrap_or_else(|e| e.into_inner()).insert(live_key.clone(), live);
    let run = AppRun { mode: server.mode.clone(), admission, size: size.clone(), events, out: out_tx, done: done_tx };
    if let Err(e) = std::thread::Builder::new().name("cobot-web".into()).spawn(move || run.run()) {
        tracing::error!("cannot start a session: {e}");
        send_control(&mut socket, &Control::End { text: "The server cannot start a session now.".into() }).await;
        return;
    }
    pump(&server.limits, &mut socket, &mut out_rx, &input, &size).await;
    if superseded.load(Ordering::SeqCst) {
        let text = "This session goes on in another window or tab.".to_string();
        send_control(&mut socket, &Control::End { text }).await;
    }
    let _ = socket.send(Message::Close(None)).await;
    // The page is gone or misbehaved: the session leaves as on q.
    let _ = input.send(Wake::Stop);
    {
        let mut live = server.live.lock().unwrap_or_else(|e| e.into_inner());
        if live.get(&live_key).is_some_and(|l| l.id == id) {
            live.remove(&live_key);
        }
    }
    drop(slot);
}

/// Lets a visit in: its admission, once the participant's previous
/// session (a reload, another tab) has ended and the hello is sent; `None`
/// when the page was told why not, or that there is nothing to play.
async fn admit(server: &Arc<Server>, query: &HashMap<String, String>, socket: &mut WebSocket) -> Option<Admission> {
    let admission = match server.mode.admit(query) {
        Ok(a) => a,
        Err(text) => {
            send_control(socket, &Control::End { text }).await;
            return None;
        }
    };
    if let Some(done) = &admission.done {
        for c in done {
            send_control(socket, c).await;
        }
        return None;
    }
    // One session per participant: a reload or a second tab takes over.
    if let Some(key) = &admission.key {
        let old = server.live.lock().unwrap_or_else(|e| e.into_inner()).remove(key);
        if let Some(mut old) = old {
            old.superseded.store(true, Ordering::SeqCst);
            let _ = old.stop.send(Wake::Stop);
            let _ = tokio::time::timeout(Duration::from_secs(10), old.done.wait_for(|d| *d)).await;
        }
    }
    for c in &admission.hello {
        if !send_control(socket, c).await {
            return None;
        }
    }
    Some(admission)
}

/// The page's size comes first; a page that does not say is drawn at 80x24.
async fn first_size(socket: &mut WebSocket) -> RemoteSize {
    let size = RemoteSize::new(80, 24);
    if let Ok(Some(Ok(Message::Text(t)))) = tokio::time::timeout(Duration::from_secs(5), socket.recv()).await
        && let Ok(keys::Incoming::Size { cols, rows }) = keys::parse(&t)
    {
        size.set(cols.clamp(1, keys::MAX_SIZE.0), rows.clamp(1, keys::MAX_SIZE.1));
    }
    size
}

/// A session's app, to run on its own thread.
struct AppRun {
    mode: Arc<dyn Mode>,
    admission: Admission,
    size: RemoteSize,
    events: Events,
    out: mpsc::Sender<Out>,
    done: watch::Sender<bool>,
}

impl AppRun {
    /// Runs the app until it ends or is stopped, then tells the page how it
    /// ended; a panic ends this session alone.
    fn run(self) {
        let AppRun { mode, admission, size, events, out, done } = self;
        let controls = out.clone();
        let run = catch_unwind(AssertUnwindSafe(|| -> Result<Vec<Control>, String> {
            let mut app = mode.open(&admission)?;
            let backend = RemoteBackend::new(size, move |bytes| out.blocking_send(Out::Frame(bytes)).map_err(std::io::Error::other));
            let mut terminal = Terminal::new(backend).map_err(|e| e.to_string())?;
            let _ = terminal.hide_cursor();
            let r = drive(&mut terminal, &mut app, events);
            // The app's screens are left (episodes closed) before the page is told.
            drop(app);
            if let Err(e) = r {
                tracing::info!("a session's page is gone: {e}");
            }
            Ok(mode.ended(&admission))
        }));
        let last = match run {
            Ok(Ok(c)) => c,
            Ok(Err(text)) => vec![Control::End { text }],
            Err(_) => {
                tracing::error!("a session panicked; it is closed alone");
                vec![Control::End { text: "The session stopped because of an error on the server.".into() }]
            }
        };
        for c in last {
            let _ = controls.blocking_send(Out::Control(c));
        }
        let _ = done.send(true);
    }
}

/// Moves frames to the page and the page's keys and size to the session,
/// until either side is done.
async fn pump(
    limits: &Limits,
    socket: &mut WebSocket,
    out: &mut mpsc::Receiver<Out>,
    input: &std::sync::mpsc::Sender<Wake>,
    size: &RemoteSize,
) {
    let mut bucket = Bucket::new(limits.messages_per_second);
    let mut strikes = 0u32;
    let mut last_heard = Instant::now();
    loop {
        tokio::select! {
            o = out.recv() => match o {
                Some(Out::Frame(bytes)) => {
                    if socket.send(Message::Binary(bytes.into())).await.is_err() {
                        return;
                    }
                }
                Some(Out::Control(c)) => {
                    if !send_control(socket, &c).await {
                        return;
                    }
                }
                None => return,
            },
            () = tokio::time::sleep_until(last_heard + limits.idle) => {
                send_control(socket, &Control::End { text: "The session was closed after a long time without a key.".into() }).await;
                return;
            }
            m = socket.recv() => {
                let text = match m {
                    Some(Ok(Message::Text(t))) => t,
                    Some(Ok(Message::Binary(_))) => { strikes += 1; continue }
                    Some(Ok(Message::Ping(_) | Message::Pong(_))) => continue,
                    Some(Ok(Message::Close(_)) | Err(_)) | None => return,
                };
                last_heard = Instant::now();
                if !bucket.take() {
                    strikes += 1;
                } else {
                    match keys::parse(&text) {
                        Ok(keys::Incoming::Key { key, ctrl, alt, shift }) => {
                            if let Some(k) = keys::key_event(&key, ctrl, alt, shift) {
                                let _ = input.send(Wake::Key(k));
                            }
                        }
                        Ok(keys::Incoming::Size { cols, rows }) => {
                            size.set(cols.clamp(1, keys::MAX_SIZE.0), rows.clamp(1, keys::MAX_SIZE.1));
                            let _ = input.send(Wake::Redraw);
                        }
                        Err(_) => strikes += 1,
                    }
                }
                if strikes > STRIKES {
                    send_control(socket, &Control::End { text: "The session was closed: too many messages.".into() }).await;
                    return;
                }
            }
        }
    }
}
