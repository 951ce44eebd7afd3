//! The load benchmark of `cobot serve --bench-clients N`: N WebSocket
//! clients at once, each playing one level from the picker to its end at a
//! fixed rate of keys, as a browser would send them. It measures the time
//! from each key to the next frame; the caller checks the episodes.

use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use tokio::time::Instant;
use tokio_tungstenite::tungstenite::Message;

use crate::level::Level;
use crate::solver::Solver;
use crate::world::Action;

/// The browser's name of the key of an action (`assets/web/cobot.js` sends these).
pub fn key_of(a: Action) -> &'static str {
    match a {
        Action::Up => "ArrowUp",
        Action::Down => "ArrowDown",
        Action::Left => "ArrowLeft",
        Action::Right => "ArrowRight",
        Action::Wait => ".",
        Action::Interact => " ",
    }
}

/// The human's half of the joint optimum of `level`, as keys.
pub fn optimal_keys(level: &Level) -> Vec<&'static str> {
    Solver::new(level).joint_optimum().steps.iter().map(|ja| key_of(ja.human)).collect()
}

/// What one client saw.
#[derive(Debug, Default)]
pub struct ClientRun {
    /// From each game key sent to the next frame.
    pub latencies: Vec<Duration>,
    pub frames: usize,
}

fn key_message(key: &str) -> Message {
    Message::Text(serde_json::json!({"t": "key", "key": key}).to_string().into())
}

type Socket = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// The next frame, skipping the server's other messages.
async fn next_frame(ws: &mut Socket, run: &mut ClientRun, wait: Duration) -> Result<(), String> {
    let until = Instant::now() + wait;
    loop {
        match tokio::time::timeout_at(until, ws.next()).await {
            Err(_) => return Err(format!("no frame within {} ms", wait.as_millis())),
            Ok(None) => return Err("the server closed the connection".into()),
            Ok(Some(Err(e))) => return Err(e.to_string()),
            Ok(Some(Ok(Message::Binary(_)))) => {
                run.frames += 1;
                return Ok(());
            }
            Ok(Some(Ok(Message::Text(t)))) if t.contains("\"end\"") => return Err(format!("the server ended the session: {t}")),
            Ok(Some(Ok(_))) => {}
        }
    }
}

/// Frames already sent, taken without waiting (so the next key's frame is its own).
async fn drain(ws: &mut Socket, run: &mut ClientRun) {
    while let Ok(Some(Ok(m))) = tokio::time::timeout(Duration::from_millis(0), ws.next()).await {
        if matches!(m, Message::Binary(_)) {
            run.frames += 1;
        }
    }
}

/// One client: opens `url`, closes the welcome card, starts the picker's
/// first level with Enter, sends `keys` one every `period`, and leaves.
pub async fn play(url: String, keys: Vec<&'static str>, period: Duration) -> Result<ClientRun, String> {
    let (mut ws, _) = tokio_tungstenite::connect_async(url.as_str()).await.map_err(|e| e.to_string())?;
    let mut run = ClientRun::default();
    let wait = Duration::from_secs(20);
    ws.send(Message::Text(r#"{"t":"size","cols":120,"rows":40}"#.into())).await.map_err(|e| e.to_string())?;
    next_frame(&mut ws, &mut run, wait).await?;
    for setup in ["Enter", "Enter"] {
        ws.send(key_message(setup)).await.map_err(|e| e.to_string())?;
        next_frame(&mut ws, &mut run, wait).await?;
    }
    let mut next = Instant::now();
    for k in keys {
        tokio::time::sleep_until(next).await;
        next += period;
        drain(&mut ws, &mut run).await;
        let sent = Instant::now();
        ws.send(key_message(k)).await.map_err(|e| e.to_string())?;
        next_frame(&mut ws, &mut run, wait).await?;
        run.latencies.push(sent.elapsed());
    }
    // The end screen shows once the robot's last step is in; then leave.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let _ = ws.close(None).await;
    Ok(run)
}

/// The percentile `p` (0 to 100) of sorted `xs`, nearest rank.
pub fn percentile(xs: &[Duration], p: f64) -> Duration {
    if xs.is_empty() {
        return Duration::ZERO;
    }
    let rank = ((p / 100.0) * xs.len() as f64).ceil() as usize;
    xs[rank.clamp(1, xs.len()) - 1]
}

/// This process's resident memory, in kB (Linux; `None` elsewhere).
pub fn resident_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status.lines().find_map(|l| l.strip_prefix("VmRSS:")).and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}
