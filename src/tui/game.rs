//! One level being played by a person with an AI partner: the episode, the
//! robot's pending decision, the keys waiting for it, model switches.
//!
//! No terminal code here: the screens read a `Game`, the event loop feeds it.

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::{Duration, Instant};

use time::OffsetDateTime;

use crate::ai::{Decision, Explanation, ModelKind, ModelParams};
use crate::episode::{Header, HumanSpec, RecordingSession, StepTiming};
use crate::session::{Outcome, Session};
use crate::solver::{Par, Solver};
use crate::world::{Action, JointAction, JointState};

use super::par::ParCell;
use super::robot::{Answer, ModelFactory, Robot, Waker};

/// Realtime: how many keys wait for the coming ticks. Enough for a person
/// typing a run of moves ahead of the clock (about two seconds of fast
/// typing); past it a key is dropped and the screen says so.
pub const REALTIME_KEYS: usize = 16;

/// What the robot had in mind at one step of the episode.
#[derive(Clone, Debug, PartialEq)]
pub struct StepInfo {
    pub model: ModelKind,
    pub explanation: Explanation,
    pub decision_us: u64,
    /// In realtime, the tick passed without a key (recorded as `idle`).
    pub idle: bool,
}

/// The robot's state for the coming step.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotStatus {
    /// Its decision is being computed.
    Thinking,
    Ready {
        decision: Decision,
        decision_us: u64,
    },
    /// The model could not decide (e.g. it panicked); switch to another.
    Failed(String),
}

/// A line of the move log that is not a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Note {
    ModelSwitch {
        from: ModelKind,
        to: ModelKind,
    },
    /// The level started again: the attempt's number (2 for the first restart).
    Restart(u32),
}

/// How the game advances.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pace {
    /// Each human action key is one timestep.
    TurnBased,
    /// The world advances every period; the human's last key (or Wait) is its action.
    Realtime(Duration),
}

/// The episode being played: recorded to a file, or not (benchmarks, tests).
/// Every change of the episode goes through here.
enum Play {
    Plain(Session),
    /// With the moment the recording started (the steps' `ms` count from it).
    Recorded(RecordingSession, Instant),
    /// A recorded episode after its footer is written.
    Finished {
        session: Session,
        path: String,
    },
}

fn io_err(e: std::io::Error) -> String {
    e.to_string()
}

impl Play {
    fn recorded(solver: Arc<Solver>, to: &RecordTo, model: ModelKind, seed: u64) -> Result<Play, String> {
        let start_time = crate::episode::start_time(OffsetDateTime::now_utc());
        let mut header =
            Header::new(solver.level(), to.level_path.clone(), model, to.model_params.clone(), HumanSpec::Person, seed, start_time);
        header.seats = to.seats.clone().map(Box::new);
        RecordingSession::create_in(&to.dir, solver, header).map(|r| Play::Recorded(r, Instant::now())).map_err(io_err)
    }

    fn session(&self) -> &Session {
        match self {
            Play::Plain(s) | Play::Finished { session: s, .. } => s,
            Play::Recorded(r, _) => r,
        }
    }

    fn path(&self) -> Option<&str> {
        match self {
            Play::Plain(_) => None,
            Play::Recorded(r, _) => r.path().to_str(),
            Play::Finished { path, .. } => Some(path),
        }
    }

    /// Plays and records one step; a write error is returned after the step is played.
    fn step(&mut self, action: JointAction, info: &StepInfo) -> Result<(), String> {
        match self {
            Play::Plain(s) => {
                s.step(action);
                Ok(())
            }
            Play::Recorded(r, started) => {
                let timing = StepTiming { ms: Some(started.elapsed().as_millis() as u64), idle: info.idle };
                r.step_timed(action, &info.explanation, info.decision_us, timing).map(|_| ()).map_err(io_err)
            }
            Play::Finished { .. } => Ok(()),
        }
    }

    fn set_model(&mut self, to: ModelKind) -> Result<(), String> {
        match self {
            Play::Recorded(r, _) => r.set_model(to).map_err(io_err),
            Play::Plain(_) | Play::Finished { .. } => Ok(()),
        }
    }

    fn restart(&mut self) -> Result<(), String> {
        match self {
            Play::Plain(s) => {
                *s = Session::new(s.solver().clone(), true);
                Ok(())
            }
            Play::Recorded(r, _) => r.restart().map_err(io_err),
            Play::Finished { .. } => Ok(()),
        }
    }

    /// Ends a recording in which no step was played, leaving no file: a
    /// level skipped with n/N or left at once holds nothing to replay.
    fn discard(&mut self) {
        let mut session = self.session().clone();
        session.quit();
        if let Play::Recorded(r, _) = std::mem::replace(self, Play::Plain(session)) {
            let path = r.path().to_path_buf();
            drop(r);
            if let Err(e) = std::fs::remove_file(&path) {
                tracing::warn!("removing the empty episode {}: {e}", path.display());
            }
        }
    }

    /// Ends the episode (as quit when it is not over) and writes its footer;
    /// returns the file it is in.
    /// The footer's T* waits for par, never long ([`ParCell::for_footer`]:
    /// the level being played is solved first, within its budget; a game
    /// left early stops the solve at the bounds it has). Bounds are marked as such (`T*_bounds`) and C is
    /// scored against the lower one: a C never above the true one.
    fn finish(&mut self, par: &ParCell) -> Result<Option<String>, String> {
        let mut session = self.session().clone();
        session.quit();
        match std::mem::replace(self, Play::Plain(session.clone())) {
            Play::Plain(_) => Ok(None),
            Play::Recorded(r, _) => {
                let path = r.path().display().to_string();
                let left_early = session.outcome() == Some(Outcome::Quit);
                let par = par.for_footer(session.solver(), left_early);
                *self = Play::Finished { session, path: path.clone() };
                r.finish_with(par).map(|_| Some(path)).map_err(io_err)
            }
            Play::Finished { session, path } => {
                *self = Play::Finished { session, path: path.clone() };
                Ok(Some(path))
            }
        }
    }
}

/// How a game records its episodes.
#[derive(Clone, Debug)]
pub struct RecordTo {
    /// The episodes directory.
    pub dir: std::path::PathBuf,
    /// The level file, as the header names it.
    pub level_path: Option<String>,
    /// The models' parameters, as the header records them.
    pub model_params: ModelParams,
    /// Two people playing (model `person`): who sat where.
    pub seats: Option<crate::episode::Seats>,
}

pub struct Game {
    solver: Arc<Solver>,
    /// Par, perhaps still being solved on the par thread.
    par: ParCell,
    play: Play,
    model: ModelKind,
    seed: u64,
    robot: Robot,
    /// The id of the decision asked for the current state.
    waiting: u64,
    status: RobotStatus,
    /// Turn-based: the keys typed while the robot thinks. Realtime: the
    /// keys for the coming ticks, one each, at most [`REALTIME_KEYS`].
    queued: VecDeque<Action>,
    /// Realtime: keys dropped because the queue was full, since it last had room.
    dropped: u32,
    pace: Pace,
    steps: Vec<StepInfo>,
    recorded: Option<String>,
    record_error: Option<String>,
    finished: bool,
    /// Restarts so far (the attempt's number is one more).
    restarts: u32,
    /// Model switches and restarts of the current attempt, at the steps taken before them.
    notes: Vec<(usize, Note)>,
    /// A step was played in some attempt.
    stepped: bool,
    /// The game made its episode file (not a study's trial): with no step it is removed at the end.
    discard_empty: bool,
    /// The outside agent's name as recorded (`agent_started`), once.
    agent_named: Option<String>,
}

impl Game {
    /// A new game at the level's start; `par` is its T* (or its bounds),
    /// known or still being solved. With `record`, the episode is written
    /// to a new file there as it is played.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        solver: Arc<Solver>,
        par: impl Into<ParCell>,
        model: ModelKind,
        factory: ModelFactory,
        seed: u64,
        pace: Pace,
        record: Option<&RecordTo>,
        waker: Option<Waker>,
    ) -> Result<Game, String> {
        let play = match record {
            None => Play::Plain(Session::new(solver.clone(), true)),
            Some(r) => Play::recorded(solver.clone(), r, model, seed)?,
        };
        let mut game = Game::from_play(solver, par.into(), play, model, factory, seed, pace, waker);
        game.discard_empty = true;
        Ok(game)
    }

    /// A game recorded into an episode the caller has begun (a study's
    /// trial, whose header it wrote); the model and seed are the header's.
    pub fn with_recording(
        recording: RecordingSession,
        seed: u64,
        par: impl Into<ParCell>,
        factory: ModelFactory,
        pace: Pace,
        waker: Option<Waker>,
    ) -> Game {
        let solver = recording.solver().clone();
        let model = recording.model();
        Game::from_play(solver, par.into(), Play::Recorded(recording, Instant::now()), model, factory, seed, pace, waker)
    }

    #[allow(clippy::too_many_arguments)]
    fn from_play(
        solver: Arc<Solver>,
        par: ParCell,
        play: Play,
        model: ModelKind,
        factory: ModelFactory,
        seed: u64,
        pace: Pace,
        waker: Option<Waker>,
    ) -> Game {
        let mut robot = Robot::spawn(solver.clone(), factory, waker);
        robot.use_model(model, seed);
        let waiting = robot.decide(play.session().states(), play.session().actions());
        Game {
            solver,
            par,
            play,
            model,
            seed,
            robot,
            waiting,
            status: RobotStatus::Thinking,
            queued: VecDeque::new(),
            dropped: 0,
            pace,
            steps: Vec::new(),
            recorded: None,
            record_error: None,
            finished: false,
            restarts: 0,
            notes: Vec::new(),
            stepped: false,
            discard_empty: false,
            agent_named: None,
        }
    }

    pub fn solver(&self) -> &Arc<Solver> {
        &self.solver
    }
    pub fn session(&self) -> &Session {
        self.play.session()
    }
    pub fn state(&self) -> &JointState {
        self.session().state()
    }
    /// Par, once the par thread has found it.
    pub fn par(&self) -> Option<Par> {
        self.par.get()
    }
    pub fn model(&self) -> ModelKind {
        self.model
    }
    pub fn pace(&self) -> Pace {
        self.pace
    }
    pub fn status(&self) -> &RobotStatus {
        &self.status
    }
    /// What the robot had in mind at each step taken.
    pub fn steps(&self) -> &[StepInfo] {
        &self.steps
    }
    pub fn outcome(&self) -> Option<Outcome> {
        self.session().outcome()
    }
    /// Human actions typed while the robot was still thinking.
    pub fn queued(&self) -> usize {
        self.queued.len()
    }
    /// The human's actions for the coming steps, in order (realtime: one per tick).
    pub fn queued_keys(&self) -> impl Iterator<Item = Action> + '_ {
        self.queued.iter().copied()
    }
    /// Realtime: the keys dropped because the queue was full (shown until it has room again).
    pub fn dropped_keys(&self) -> u32 {
        self.dropped
    }
    /// The file the episode is recorded to.
    pub fn recorded(&self) -> Option<&str> {
        self.recorded.as_deref().or_else(|| self.play.path())
    }
    /// The first error writing the episode, if any.
    pub fn record_error(&self) -> Option<&str> {
        self.record_error.as_deref()
    }
    /// Model switches and restarts of the current attempt, at the steps taken before them.
    pub fn notes(&self) -> &[(usize, Note)] {
        &self.notes
    }
    /// The robot's decided action for the coming step, once it is decided.
    pub fn robot_next(&self) -> Option<Action> {
        match &self.status {
            RobotStatus::Ready { decision, .. } if self.outcome().is_none() => Some(decision.action),
            _ => None,
        }
    }

    fn note_error(&mut self, r: Result<(), String>) {
        if let Err(e) = r {
            tracing::error!("recording: {e}");
            self.record_error.get_or_insert(e);
        }
    }

    /// The explanation to show now: the coming step's when it is decided,
    /// otherwise the last step's.
    pub fn explanation(&self) -> Option<(ModelKind, &Explanation, Option<u64>)> {
        match &self.status {
            RobotStatus::Ready { decision, decision_us } if self.outcome().is_none() => {
                Some((self.model, &decision.explanation, Some(*decision_us)))
            }
            _ => self.steps.last().map(|s| (s.model, &s.explanation, Some(s.decision_us))),
        }
    }

    /// Takes the robot's answers that arrived; plays the steps they unblock.
    /// Returns whether anything changed.
    pub fn poll(&mut self) -> bool {
        let mut changed = false;
        while let Some(answer) = self.robot.try_answer() {
            changed |= self.accept(answer);
        }
        changed
    }

    /// Waits (up to `timeout`) until the robot has decided the coming step.
    pub fn wait_for_robot(&mut self, timeout: Duration) -> bool {
        let deadline = std::time::Instant::now() + timeout;
        while self.status == RobotStatus::Thinking {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.robot.wait_answer(left) {
                Some(a) => {
                    self.accept(a);
                }
                None => return false,
            }
        }
        true
    }

    fn accept(&mut self, answer: Answer) -> bool {
        if answer.id != self.waiting || answer.kind != self.model {
            return false;
        }
        if let (Some(name), Play::Recorded(r, _)) = (&answer.agent_name, &mut self.play)
            && self.agent_named.as_ref() != Some(name)
        {
            let written = r.agent_started(crate::world::Agent::Robot, name);
            self.note_error(written.map_err(io_err));
            self.agent_named = Some(name.clone());
        }
        self.status = match answer.result {
            Ok(decision) => RobotStatus::Ready { decision, decision_us: answer.micros },
            Err(e) => RobotStatus::Failed(e),
        };
        if self.pace == Pace::TurnBased {
            self.advance();
        }
        true
    }

    /// The human pressed an action key.
    pub fn human_key(&mut self, action: Action) {
        // Without a working model there is no step to play: the key is dropped, not kept for later.
        if self.outcome().is_some() || matches!(self.status, RobotStatus::Failed(_)) {
            return;
        }
        match self.pace {
            Pace::TurnBased => {
                self.queued.push_back(action);
                self.advance();
            }
            // A key a tick: quick keys are kept for the next ticks, in order. A
            // key past the queue's end is dropped (never one already kept),
            // and counted so the screen says so.
            Pace::Realtime(_) if self.queued.len() >= REALTIME_KEYS => self.dropped += 1,
            Pace::Realtime(_) => {
                self.dropped = 0;
                self.queued.push_back(action);
            }
        }
    }

    /// A realtime tick: the world advances if the robot has decided.
    /// Returns whether a step was played.
    pub fn tick(&mut self) -> bool {
        if self.outcome().is_some() || !matches!(self.status, RobotStatus::Ready { .. }) {
            return false;
        }
        // No key in this tick: the human waits, and the file says it was no choice.
        let (human, idle) = self.queued.pop_front().map_or((Action::Wait, true), |a| (a, false));
        self.play_step(human, idle);
        true
    }

    /// Plays the queued keys the robot's decision is ready for.
    fn advance(&mut self) {
        while self.outcome().is_none() && matches!(self.status, RobotStatus::Ready { .. }) {
            let Some(human) = self.queued.pop_front() else { break };
            self.play_step(human, false);
        }
    }

    /// The one place a step is played: the robot's decision for the state
    /// before the key, the key as the human's action.
    fn play_step(&mut self, human: Action, idle: bool) {
        let RobotStatus::Ready { decision, decision_us } = std::mem::replace(&mut self.status, RobotStatus::Thinking) else {
            return;
        };
        let info = StepInfo { model: self.model, explanation: decision.explanation, decision_us, idle };
        let r = self.play.step(JointAction::new(decision.action, human), &info);
        self.note_error(r);
        self.steps.push(info);
        self.stepped = true;
        match self.outcome() {
            None => self.ask(),
            Some(_) => self.finish(),
        }
    }

    fn ask(&mut self) {
        self.status = RobotStatus::Thinking;
        let session = self.play.session();
        self.waiting = self.robot.decide(session.states(), session.actions());
    }

    fn finish(&mut self) {
        self.queued.clear();
        if self.finished {
            return;
        }
        self.finished = true;
        let session = self.play.session();
        self.robot.end(session.outcome().unwrap_or(crate::session::Outcome::Quit), session.t());
        if self.discard_empty && !self.stepped {
            self.play.discard();
            return;
        }
        match self.play.finish(&self.par) {
            Ok(path) => self.recorded = path,
            Err(e) => self.note_error(Err(e)),
        }
    }

    /// The player paused (or went on): recorded, so the steps' times can be read.
    pub fn set_paused(&mut self, paused: bool) {
        if let Play::Recorded(r, _) = &mut self.play {
            let res = if paused { r.pause() } else { r.resume() };
            self.note_error(res.map_err(io_err));
        }
    }

    /// Switches the AI model; it decides from the coming step on.
    pub fn set_model(&mut self, kind: ModelKind) {
        if kind == self.model || self.outcome().is_some() {
            return;
        }
        let r = self.play.set_model(kind);
        self.note_error(r);
        tracing::info!(t = self.session().t(), from = self.model.name(), to = kind.name(), "model change");
        self.notes.push((self.session().t(), Note::ModelSwitch { from: self.model, to: kind }));
        self.model = kind;
        self.robot.use_model(kind, self.seed);
        self.ask();
    }

    /// Starts the level again, in the same episode file while it is open.
    pub fn restart(&mut self) {
        if self.finished {
            return;
        }
        let r = self.play.restart();
        self.note_error(r);
        self.restarts += 1;
        self.notes = vec![(0, Note::Restart(self.restarts + 1))];
        self.steps.clear();
        self.queued.clear();
        self.dropped = 0;
        // A fresh model: one with memory must not carry the old attempt over.
        self.robot.use_model(self.model, self.seed);
        self.ask();
    }

    /// The player leaves: an unfinished episode is recorded as quit.
    pub fn quit(&mut self) {
        self.finish();
    }
}

impl Drop for Game {
    fn drop(&mut self) {
        self.finish();
    }
}
