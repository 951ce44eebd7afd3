//! Who plays each seat, as the command line gives it: a built-in model or
//! simulated human by name, or `exec:CMD`, an outside program speaking the
//! agent protocol (`assets/AGENTS.md`); and the flags and signal handling
//! that go with outside agents.

use cobot::agent::exec::{AgentFailure, AgentSpec, DEFAULT_TIMEOUT_MS, FIRST_REPLY_MS};
use cobot::ai::{AiModel, ModelKind, ModelParams};
use cobot::episode::HumanSpec;
use cobot::human::{HumanParams, SimHuman};
use cobot::level::Level;

use super::CliError;

/// The prefix of an outside agent's seat.
pub const EXEC: &str = "exec:";

/// `--model`: a built-in model by name, or `exec:CMD`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelChoice {
    pub kind: ModelKind,
    pub agent: Option<AgentSpec>,
}

impl ModelChoice {
    pub fn builtin(kind: ModelKind) -> ModelChoice {
        ModelChoice { kind, agent: None }
    }

    /// Parses the flag's value.
    pub fn parse(s: &str) -> Result<ModelChoice, String> {
        if let Some(cmd) = s.strip_prefix(EXEC) {
            return Ok(ModelChoice { kind: ModelKind::Exec, agent: Some(AgentSpec::parse(cmd)?) });
        }
        <ModelKind as clap::ValueEnum>::from_str(s, false).map(ModelChoice::builtin).map_err(|_| {
            let names: Vec<&str> = ModelKind::ALL.iter().map(|m| m.name()).collect();
            format!("unknown model \"{s}\": one of {}, or exec:CMD (an outside agent, see AGENTS.md)", names.join(", "))
        })
    }
}

/// `--agent-timeout-ms`, for every command that takes `exec:` seats.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct AgentArgs {
    /// The time an outside agent (`exec:CMD`) has for each reply to `step`,
    /// in milliseconds; its first reply (to `start`) has 10000. Later, it
    /// fails the episode.
    #[arg(long, value_name = "MS", default_value_t = DEFAULT_TIMEOUT_MS, value_parser = clap::value_parser!(u64).range(1..=FIRST_REPLY_MS * 6))]
    pub agent_timeout_ms: u64,
}

impl Default for AgentArgs {
    fn default() -> Self {
        AgentArgs { agent_timeout_ms: DEFAULT_TIMEOUT_MS }
    }
}

impl AgentArgs {
    /// Puts the outside agents of the seats (if any) into the players'
    /// parameters, with the timeout.
    pub fn apply(&self, model: Option<&AgentSpec>, human: Option<&AgentSpec>, mp: &mut ModelParams, hp: &mut HumanParams) {
        let with_timeout = |a: &AgentSpec| AgentSpec { timeout_ms: self.agent_timeout_ms, ..a.clone() };
        mp.agent = model.map(with_timeout).map(Box::new);
        hp.agent = human.map(with_timeout);
    }

    /// [`AgentArgs::apply`] for a headless command, where a signal also
    /// stops the agents (the game has its own signal handling, which ends
    /// it in order, and the agents with it).
    pub fn apply_headless(&self, model: Option<&AgentSpec>, human: Option<&AgentSpec>, mp: &mut ModelParams, hp: &mut HumanParams) {
        self.apply(model, human, mp, hp);
        if mp.agent.is_some() || hp.agent.is_some() {
            stop_agents_on_signals();
        }
    }
}

/// A failed outside agent, as the commands report it: status 1.
pub fn agent_error(f: AgentFailure) -> CliError {
    CliError::Other(f.to_string())
}

/// Starts the outside agents among the players now (the others need no
/// start), so that the recording can name them; the human's after the
/// robot's.
pub fn start_agents(level: &Level, model: &mut dyn AiModel, human: Option<&mut Box<dyn SimHuman>>) -> Result<(), AgentFailure> {
    let present = human.is_some();
    if let Some(a) = model.exec() {
        a.start(level, present)?;
    }
    if let Some(a) = human.and_then(|h| h.exec()) {
        a.start(level, present)?;
    }
    Ok(())
}

/// The header's human: an outside agent (with the name it gave), or the
/// simulated one.
pub fn human_spec(human: Option<&mut Box<dyn SimHuman>>, kind: cobot::human::HumanKind, params: &HumanParams) -> HumanSpec {
    match human.and_then(|h| h.exec()) {
        Some(a) => HumanSpec::Agent(a.spec().clone()),
        None => HumanSpec::Simulated { model: kind, params: params.clone() },
    }
}

/// SIGINT, SIGTERM and SIGHUP end a headless command that has outside
/// agents after killing and reaping them (they run in process groups of
/// their own, which the terminal's Ctrl-C does not reach). Installed once.
pub fn stop_agents_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else { return };
        let _ = std::thread::Builder::new().name("cobot-agent-signals".into()).spawn(move || {
            if let Some(sig) = signals.forever().next() {
                cobot::agent::exec::kill_all();
                eprintln!("cobot: stopped by signal {sig}; the outside agents were stopped");
                std::process::exit(128 + sig);
            }
        });
    });
}
