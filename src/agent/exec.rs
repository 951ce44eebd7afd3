//! `exec:` seats: an outside program that plays a seat over the agent
//! protocol ([`super::protocol`], `assets/AGENTS.md`) on its stdin and stdout.
//!
//! This is the one part of the core that does I/O and waits on time, and
//! it is kept here, away from the rules, the solver and the models: the
//! program may be written by anyone, so every way it can misbehave is
//! bounded. Its stdout is read by a thread, a line at most
//! [`MAX_REPLY_BYTES`], into a bounded channel; its stdin is written by
//! another, so an agent that never reads cannot block cobot; its stderr is
//! drained to the log (`tracing`, target `cobot::agent`) and its last lines
//! kept for the failure message. Every reply has a deadline. The process
//! runs in its own process group, is killed with it and reaped on every
//! path (the end, a failure, a drop, [`kill_all`] on a signal), and on
//! Linux dies with cobot even when cobot is killed outright.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TryRecvError, TrySendError, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::Context;
use super::protocol::{self, End, Observation, Start};
use crate::level::Level;
use crate::session::Outcome;
use crate::world::{Action, Agent};

/// The default time an agent has for each reply to `step`, in milliseconds.
pub const DEFAULT_TIMEOUT_MS: u64 = 2000;
/// The time an agent has for its first reply (to `start`): programs that
/// load a model or an interpreter take longer to begin.
pub const FIRST_REPLY_MS: u64 = 10_000;
/// The time an agent has to exit after `end` before it is killed.
pub const EXIT_GRACE_MS: u64 = 1000;
/// The longest reply line read; a longer one is a failure.
pub const MAX_REPLY_BYTES: usize = 64 * 1024;
/// The messages that may wait unread in the agent's stdin before it counts
/// as not reading (each is a line of some hundred bytes).
const MAX_UNREAD: usize = 256;
/// Lines of stderr kept for the failure message.
const STDERR_TAIL: usize = 10;
/// Lines of stderr written to the log per agent (a flood is cut).
const STDERR_LOGGED: usize = 10_000;
/// The longest stderr line kept, in bytes; longer lines are cut.
const STDERR_LINE: usize = 1000;

/// The agent of an `exec:` seat: its command line and how long it has for
/// each reply; its name once it said it. Episode headers record it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct AgentSpec {
    /// The program and its arguments (the command given, split like a shell
    /// command line, without a shell).
    pub command: Vec<String>,
    /// The time for each reply to `step`, in milliseconds.
    #[serde(default = "default_timeout")]
    pub timeout_ms: u64,
    /// The name the agent gave in its reply to `start`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

fn default_timeout() -> u64 {
    DEFAULT_TIMEOUT_MS
}

impl AgentSpec {
    /// The agent of `exec:CMD`'s CMD, split as a shell would split it
    /// (quotes, backslashes; no variables, globs or pipes).
    pub fn parse(command: &str) -> Result<AgentSpec, String> {
        let words = shlex::split(command).ok_or_else(|| format!("cannot split the agent command {command:?}: an unclosed quote?"))?;
        if words.is_empty() {
            return Err("exec: needs a command, e.g. exec:\"python3 assets/example_agent.py\"".into());
        }
        Ok(AgentSpec { command: words, timeout_ms: DEFAULT_TIMEOUT_MS, name: None })
    }

    /// The command as one line, quoted where a word needs it.
    pub fn command_line(&self) -> String {
        shlex::try_join(self.command.iter().map(String::as_str)).unwrap_or_else(|_| self.command.join(" "))
    }

    /// How messages name the agent: `"its name" (its command)`, or the
    /// command alone before it said its name.
    pub fn describe(&self) -> String {
        match &self.name {
            Some(n) => format!("{n:?} ({})", self.command_line()),
            None => format!("`{}`", self.command_line()),
        }
    }
}

/// Why an outside agent's episode stopped: which agent, when, what was
/// wrong, and the last lines it wrote on its stderr.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AgentFailure {
    pub seat: Agent,
    /// [`AgentSpec::describe`].
    pub agent: String,
    /// The step it was asked for; `None` for the start.
    pub t: Option<usize>,
    pub what: String,
    pub stderr: Vec<String>,
}

impl AgentFailure {
    /// The failure in one line, without the stderr (what an episode file
    /// records as the reason it stopped).
    pub fn summary(&self) -> String {
        let at = self.t.map_or("at the start".to_string(), |t| format!("at step t={t}"));
        format!("the {} agent {} failed {at}: {}", self.seat, self.agent, self.what)
    }
}

impl std::fmt::Display for AgentFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.summary())?;
        if self.stderr.is_empty() {
            write!(f, " (nothing on its stderr)")
        } else {
            write!(f, "; the last lines of its stderr:")?;
            for l in &self.stderr {
                write!(f, "\n  | {l}")?;
            }
            Ok(())
        }
    }
}

impl std::error::Error for AgentFailure {}

/// What the reader thread saw on the agent's stdout.
enum Reply {
    Line(String),
    TooLong,
    NotText,
    /// The agent closed its stdout (it exited, most likely).
    Closed,
    Error(String),
}

/// The pids of the agents running now, for [`kill_all`].
static LIVE: Mutex<Vec<i32>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<i32>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Kills every running agent and its process group and reaps it: for the
/// binary's signal handler, before it exits.
pub fn kill_all() {
    let mut pids = live();
    for &pid in pids.iter() {
        // SAFETY: plain system calls on pids this process spawned and has
        // not reaped (they are removed from LIVE before `Child::wait`).
        unsafe {
            libc::kill(-pid, libc::SIGKILL);
            libc::waitpid(pid, std::ptr::null_mut(), 0);
        }
    }
    pids.clear();
}

/// A running agent process and the threads around it.
struct Process {
    child: Child,
    pid: i32,
    /// To the writer thread; dropped to close the agent's stdin.
    to_agent: Option<SyncSender<String>>,
    from_agent: Receiver<Reply>,
    stderr: Arc<Mutex<VecDeque<String>>>,
    /// Closed when the stderr thread has read to the end.
    stderr_done: Receiver<()>,
}

impl Process {
    fn spawn(spec: &AgentSpec, label: String) -> std::io::Result<Process> {
        let mut cmd = Command::new(&spec.command[0]);
        cmd.args(&spec.command[1..])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            // Python agents would otherwise hold their replies in a buffer.
            .env("PYTHONUNBUFFERED", "1");
        #[cfg(unix)]
        {
            use std::os::unix::process::CommandExt;
            // Its own group, so that whatever it starts is killed with it.
            cmd.process_group(0);
            #[cfg(target_os = "linux")]
            // SAFETY: prctl is async-signal-safe; it only sets this child's
            // parent-death signal, so the agent dies when cobot does.
            unsafe {
                cmd.pre_exec(|| {
                    libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
                    Ok(())
                });
            }
        }
        let mut pids = live();
        let mut child = cmd.spawn()?;
        let pid = child.id() as i32;
        pids.push(pid);
        drop(pids);
        let stdin = child.stdin.take().expect("stdin is piped");
        let stdout = child.stdout.take().expect("stdout is piped");
        let stderr = child.stderr.take().expect("stderr is piped");
        let (to_agent, writer_rx) = sync_channel::<String>(MAX_UNREAD);
        let (reader_tx, from_agent) = sync_channel::<Reply>(16);
        let tail = Arc::new(Mutex::new(VecDeque::new()));
        let spawn = |name: &str, f: Box<dyn FnOnce() + Send>| std::thread::Builder::new().name(name.into()).spawn(f).map(drop);
        spawn("cobot-agent-in", Box::new(move || write_lines(stdin, writer_rx)))?;
        spawn("cobot-agent-out", Box::new(move || read_replies(stdout, reader_tx)))?;
        let kept = tail.clone();
        let (done_tx, stderr_done) = sync_channel::<()>(0);
        spawn(
            "cobot-agent-err",
            Box::new(move || {
                drain_stderr(stderr, kept, label);
                drop(done_tx);
            }),
        )?;
        Ok(Process { child, pid, to_agent: Some(to_agent), from_agent, stderr: tail, stderr_done })
    }

    /// Kills the agent's group at once, and then its last lines of stderr
    /// (all of them: once the group is dead the pipe ends, for which the
    /// stderr thread is given a second).
    fn kill_for_tail(mut self) -> Vec<String> {
        let done = std::mem::replace(&mut self.stderr_done, sync_channel(0).1);
        let tail = self.stderr.clone();
        self.stop(Duration::ZERO);
        let _ = done.recv_timeout(Duration::from_secs(1));
        tail.lock().unwrap_or_else(|e| e.into_inner()).iter().cloned().collect()
    }

    /// The agent's exit status if it has exited (within `wait`).
    fn exited(&mut self, wait: Duration) -> Option<std::process::ExitStatus> {
        let until = Instant::now() + wait;
        loop {
            match self.child.try_wait() {
                Ok(Some(s)) => return Some(s),
                Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(5)),
                _ => return None,
            }
        }
    }

    /// Closes its stdin, gives it `grace` to exit, then kills its group;
    /// reaps it in every case.
    fn stop(mut self, grace: Duration) {
        self.to_agent = None;
        if self.exited(grace).is_none() {
            // SAFETY: the group this process spawned, not yet reaped.
            unsafe {
                libc::kill(-self.pid, libc::SIGKILL);
            }
        }
        // Also the group's other processes, if the agent left any.
        // SAFETY: as above; a group that is gone makes this a no-op.
        unsafe {
            libc::kill(-self.pid, libc::SIGKILL);
        }
        live().retain(|&p| p != self.pid);
        let _ = self.child.wait();
    }
}

/// The writer thread: each message to the agent's stdin, until the channel
/// closes (then its stdin is closed) or the agent stops reading for good.
fn write_lines(mut stdin: std::process::ChildStdin, rx: Receiver<String>) {
    // A write to an agent that has exited fails with EPIPE here instead of
    // raising SIGPIPE, which would end cobot (main sets it to the default).
    #[cfg(unix)]
    // SAFETY: changes this thread's signal mask only.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGPIPE);
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
    }
    for line in rx {
        if stdin.write_all(line.as_bytes()).and_then(|()| stdin.flush()).is_err() {
            return;
        }
    }
}

/// The reader thread: the agent's stdout, a line at a time, each at most
/// [`MAX_REPLY_BYTES`]; stops at the first line too long or not text.
fn read_replies(stdout: std::process::ChildStdout, tx: SyncSender<Reply>) {
    let mut reader = BufReader::new(stdout);
    let mut buf = Vec::new();
    loop {
        buf.clear();
        let reply = match (&mut reader).take(MAX_REPLY_BYTES as u64 + 1).read_until(b'\n', &mut buf) {
            Ok(0) => Reply::Closed,
            Ok(_) if buf.last() != Some(&b'\n') && buf.len() > MAX_REPLY_BYTES => Reply::TooLong,
            Ok(_) => {
                while matches!(buf.last(), Some(b'\n' | b'\r')) {
                    buf.pop();
                }
                match String::from_utf8(std::mem::take(&mut buf)) {
                    Ok(s) => Reply::Line(s),
                    Err(_) => Reply::NotText,
                }
            }
            Err(e) => Reply::Error(e.to_string()),
        };
        let last = !matches!(reply, Reply::Line(_));
        if tx.send(reply).is_err() || last {
            return;
        }
    }
}

/// The stderr thread: every line to the log (up to [`STDERR_LOGGED`]), the
/// last [`STDERR_TAIL`] kept.
fn drain_stderr(stderr: std::process::ChildStderr, tail: Arc<Mutex<VecDeque<String>>>, label: String) {
    let mut reader = BufReader::new(stderr);
    let mut buf = Vec::new();
    let mut logged = 0usize;
    loop {
        buf.clear();
        match (&mut reader).take(STDERR_LINE as u64).read_until(b'\n', &mut buf) {
            Ok(0) | Err(_) => return,
            Ok(_) => {}
        }
        let line = String::from_utf8_lossy(&buf).trim_end().to_string();
        if logged < STDERR_LOGGED {
            tracing::info!(target: "cobot::agent", agent = %label, "{line}");
        } else if logged == STDERR_LOGGED {
            tracing::warn!(target: "cobot::agent", agent = %label, "more on stderr, no longer logged");
        }
        logged += 1;
        let mut t = tail.lock().unwrap_or_else(|e| e.into_inner());
        if t.len() == STDERR_TAIL {
            t.pop_front();
        }
        t.push_back(crate::printable::printable(&line).into_owned());
    }
}

/// An outside program in one seat of one episode. It starts on
/// [`ExecAgent::start`] (or on its first step), is asked for an action each
/// step, is told the end, and is stopped and reaped when dropped. After a
/// failure it is gone and every further request fails the same way.
pub struct ExecAgent {
    spec: AgentSpec,
    seat: Agent,
    seed: u64,
    process: Option<Process>,
    failed: Option<AgentFailure>,
    started: bool,
    /// The step it is to be asked next.
    next_t: usize,
}

impl ExecAgent {
    /// The agent of `spec` for `seat`; `seed` goes into its `start` message.
    pub fn new(spec: AgentSpec, seat: Agent, seed: u64) -> ExecAgent {
        ExecAgent { spec, seat, seed, process: None, failed: None, started: false, next_t: 0 }
    }

    /// The agent as the header records it (with its name once started).
    pub fn spec(&self) -> &AgentSpec {
        &self.spec
    }

    pub fn seat(&self) -> Agent {
        self.seat
    }

    /// The process id while the program runs.
    pub fn pid(&self) -> Option<u32> {
        self.process.as_ref().map(|p| p.pid as u32)
    }

    /// Starts the program and sends `start`; returns the name it replied
    /// with. Does nothing the second time.
    pub fn start(&mut self, level: &Level, human_present: bool) -> Result<&str, AgentFailure> {
        if let Some(f) = &self.failed {
            return Err(f.clone());
        }
        if !self.started {
            self.started = true;
            let process = Process::spawn(&self.spec, self.spec.command_line()).map_err(|e| {
                let what = match e.kind() {
                    std::io::ErrorKind::NotFound => format!("cannot start {:?}: no such program (not on PATH?)", self.spec.command[0]),
                    _ => format!("cannot start {:?}: {e}", self.spec.command[0]),
                };
                self.fail(None, what)
            })?;
            self.process = Some(process);
            self.send(None, protocol::line(&Start::new(self.seat, self.seed, level, human_present)))?;
            let line = self.receive(None, FIRST_REPLY_MS)?;
            let name = protocol::parse_name(&line).map_err(|what| self.fail(None, what))?;
            self.spec.name = Some(crate::printable::printable(&name).into_owned());
        }
        Ok(self.spec.name.as_deref().unwrap_or_default())
    }

    /// The agent's action for the coming step of the episode `ctx`.
    pub fn act(&mut self, ctx: &Context) -> Result<Action, AgentFailure> {
        let level = ctx.solver.level();
        let t = ctx.t();
        if t < self.next_t && self.failed.is_none() {
            // The episode started again (the game's restart): one process
            // plays one episode.
            self.end(Outcome::Quit, self.next_t);
            self.started = false;
        }
        self.start(level, ctx.states[0].human.is_some())?;
        self.next_t = t + 1;
        let obs = Observation::of(level, self.seat, t, ctx.state(), ctx.actions.last().copied());
        self.unasked(t)?;
        self.send(Some(t), protocol::line(&obs))?;
        let line = self.receive(Some(t), self.spec.timeout_ms)?;
        protocol::parse_action_reply(&line).map_err(|what| self.fail(Some(t), what))
    }

    /// Tells the agent how the episode ended and stops it (at most
    /// [`EXIT_GRACE_MS`] later). An agent that already failed or was never
    /// started is told nothing.
    pub fn end(&mut self, outcome: Outcome, t: usize) {
        if let Some(p) = self.process.take() {
            if let Some(tx) = &p.to_agent {
                let _ = tx.try_send(protocol::line(&End::new(outcome, t)));
            }
            p.stop(Duration::from_millis(EXIT_GRACE_MS));
        }
    }

    /// A line the agent wrote that nobody asked for (a second reply): the
    /// protocol is one reply per message, so the next would be misread.
    fn unasked(&mut self, t: usize) -> Result<(), AgentFailure> {
        let p = self.process.as_mut().expect("a started agent that has not failed has its process");
        match p.from_agent.try_recv() {
            Ok(Reply::Line(l)) => {
                Err(self.fail(Some(t), format!("it wrote a line nobody asked for before step t={t}: {}", protocol::quote(&l))))
            }
            Ok(other) => Err(self.failed_reply(Some(t), other)),
            Err(TryRecvError::Empty) => Ok(()),
            Err(TryRecvError::Disconnected) => Err(self.failed_reply(Some(t), Reply::Closed)),
        }
    }

    fn send(&mut self, t: Option<usize>, line: String) -> Result<(), AgentFailure> {
        let p = self.process.as_mut().expect("a started agent that has not failed has its process");
        let tx = p.to_agent.as_ref().expect("stdin is open while the agent plays");
        match tx.try_send(line) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => Err(self.fail(t, format!("it does not read its stdin ({MAX_UNREAD} messages unread)"))),
            Err(TrySendError::Disconnected(_)) => Err(self.failed_reply(t, Reply::Closed)),
        }
    }

    fn receive(&mut self, t: Option<usize>, timeout_ms: u64) -> Result<String, AgentFailure> {
        let p = self.process.as_mut().expect("a started agent that has not failed has its process");
        match p.from_agent.recv_timeout(Duration::from_millis(timeout_ms)) {
            Ok(Reply::Line(l)) => Ok(l),
            Ok(other) => Err(self.failed_reply(t, other)),
            Err(RecvTimeoutError::Timeout) => {
                let what = match t {
                    None => format!("no reply to start within {timeout_ms} ms"),
                    Some(_) => format!("no reply within {timeout_ms} ms (--agent-timeout-ms)"),
                };
                Err(self.fail(t, what))
            }
            Err(RecvTimeoutError::Disconnected) => Err(self.failed_reply(t, Reply::Closed)),
        }
    }

    /// The failure of a reply that is no line.
    fn failed_reply(&mut self, t: Option<usize>, reply: Reply) -> AgentFailure {
        let what = match reply {
            Reply::Line(l) => format!("unexpected line {}", protocol::quote(&l)),
            Reply::TooLong => format!("it wrote a line longer than {} KiB", MAX_REPLY_BYTES / 1024),
            Reply::NotText => "it wrote a line that is not UTF-8 text".into(),
            Reply::Error(e) => format!("its stdout cannot be read: {e}"),
            Reply::Closed => {
                let status = self.process.as_mut().and_then(|p| p.exited(Duration::from_millis(500)));
                match status {
                    Some(s) => format!("it exited ({}) before replying", describe_status(s)),
                    None => "it closed its stdout before replying".into(),
                }
            }
        };
        self.fail(t, what)
    }

    /// Stops the process at once and keeps the failure.
    fn fail(&mut self, t: Option<usize>, what: String) -> AgentFailure {
        let stderr = self.process.take().map_or_else(Vec::new, Process::kill_for_tail);
        let f = AgentFailure { seat: self.seat, agent: self.spec.describe(), t, what, stderr };
        tracing::warn!(target: "cobot::agent", "{f}");
        self.failed = Some(f.clone());
        f
    }
}

fn describe_status(s: std::process::ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = s.signal() {
            return format!("killed by signal {sig}");
        }
    }
    match s.code() {
        Some(c) => format!("exit status {c}"),
        None => s.to_string(),
    }
}

impl Drop for ExecAgent {
    /// An agent dropped before its end (cobot stops early): its stdin is
    /// closed, it has [`EXIT_GRACE_MS`] to exit, then it is killed; reaped
    /// either way.
    fn drop(&mut self) {
        if let Some(p) = self.process.take() {
            p.stop(Duration::from_millis(EXIT_GRACE_MS));
        }
    }
}

impl crate::ai::AiModel for ExecAgent {
    fn kind(&self) -> crate::ai::ModelKind {
        crate::ai::ModelKind::Exec
    }
    /// Without a way to fail, a failed agent waits; [`Self::try_decide`]
    /// is what the episodes use.
    fn decide(&mut self, ctx: &Context) -> crate::ai::Decision {
        let action = self.act(ctx).unwrap_or(Action::Wait);
        crate::ai::Decision { action, explanation: Default::default() }
    }
    fn try_decide(&mut self, ctx: &Context) -> Result<crate::ai::Decision, AgentFailure> {
        Ok(crate::ai::Decision { action: self.act(ctx)?, explanation: Default::default() })
    }
    fn exec(&mut self) -> Option<&mut ExecAgent> {
        Some(self)
    }
}

impl crate::human::SimHuman for ExecAgent {
    fn kind(&self) -> crate::human::HumanKind {
        crate::human::HumanKind::Exec
    }
    fn act(&mut self, ctx: &Context) -> Action {
        ExecAgent::act(self, ctx).unwrap_or(Action::Wait)
    }
    fn try_act(&mut self, ctx: &Context) -> Result<Action, AgentFailure> {
        ExecAgent::act(self, ctx)
    }
    fn exec(&mut self) -> Option<&mut ExecAgent> {
        Some(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_split_like_a_shell_without_one() {
        let s = AgentSpec::parse("python3 'my agent.py' --depth 3").unwrap();
        assert_eq!(s.command, ["python3", "my agent.py", "--depth", "3"]);
        assert_eq!(s.command_line(), "python3 'my agent.py' --depth 3");
        assert!(AgentSpec::parse("  ").is_err());
        assert!(AgentSpec::parse("python3 'open").is_err());
        assert_eq!(AgentSpec::parse("a | b").unwrap().command, ["a", "|", "b"]);
    }

    fn sh(script: &str, timeout_ms: u64) -> ExecAgent {
        let command = ["sh", "-c", script].map(String::from).to_vec();
        ExecAgent::new(AgentSpec { command, timeout_ms, name: None }, Agent::Human, 0)
    }

    /// Neither running nor a zombie: reaped.
    fn gone(pid: u32) -> bool {
        !std::path::Path::new(&format!("/proc/{pid}")).exists()
    }

    #[test]
    fn a_late_agent_fails_at_its_deadline_and_is_reaped_with_its_children() {
        let level = Level::parse("name = \"t\"\nmap = \"RbGH\"\n", "t").unwrap();
        let session = crate::session::Session::new(std::sync::Arc::new(crate::solver::Solver::new(&level)), true);
        let mut a = sh("echo '{\"name\":\"late\"}'; echo on stderr >&2; sleep 30; true", 200);
        assert_eq!(a.start(&level, true), Ok("late"));
        let pid = a.pid().unwrap();
        let started = Instant::now();
        let f = a.act(&session.context()).unwrap_err();
        assert!(started.elapsed() < Duration::from_secs(5));
        assert_eq!((f.t, f.what.as_str()), (Some(0), "no reply within 200 ms (--agent-timeout-ms)"));
        assert_eq!(f.stderr, ["on stderr"]);
        assert!(gone(pid), "the agent is reaped");
        // It stays failed.
        assert_eq!(a.act(&session.context()).unwrap_err(), f);
    }

    #[test]
    fn an_agent_is_told_the_end_and_reaped_and_a_dropped_one_too() {
        let level = Level::parse("name = \"t\"\nmap = \"RbGH\"\n", "t").unwrap();
        let mut a = sh("echo '{\"name\":\"x\"}'; cat > /dev/null", 1000);
        a.start(&level, true).unwrap();
        let pid = a.pid().unwrap();
        a.end(Outcome::Success, 3);
        assert!(gone(pid));
        let mut b = sh("echo '{\"name\":\"x\"}'; trap '' TERM; sleep 30", 1000);
        b.start(&level, true).unwrap();
        let pid = b.pid().unwrap();
        drop(b);
        assert!(gone(pid));
    }
}
