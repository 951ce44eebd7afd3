//! Study protocol files (TOML, documented in `assets/STUDY.md`): what a
//! participant plays, with which partners, in which design, and what they
//! are asked. Errors name the file, line and column, as level files do.

use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::Path;
use toml::Spanned;

use crate::agent::exec::AgentSpec;
use crate::ai::bayes::Prior;
use crate::ai::mcts::Leaf;
use crate::ai::{ModelKind, ModelParams};
use crate::level::{Level, LevelError, line_col};
use crate::shipped;
use crate::solver::{Par, SolveLimits, Solver};

/// A protocol file that cannot be used: the same shape (file:line:col and
/// why) as a bad level file.
pub type ProtocolError = LevelError;

/// Where a study directory keeps copies of its level files (shipped levels
/// need none).
pub const COPIED_LEVELS: &str = "levels";

/// The largest protocol file read (as for a level file).
pub const MAX_PROTOCOL_BYTES: u64 = 1 << 20;

/// The most points a scale may have (each answer is one digit key).
pub const MAX_SCALE_POINTS: i64 = 10;

/// Within subjects (every participant meets every condition) or between
/// (each participant meets one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Design {
    #[default]
    Within,
    Between,
}

/// A level of the protocol: how the file names it, and the level.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyLevel {
    /// The shipped name (`03-split-the-work`) or the file name of a level
    /// file: what episodes record, never a path of this machine.
    pub name: String,
    pub level: Level,
    /// The level's par within the default solve limits (no clock), as
    /// `replay --check` computes it: T\*, or its bounds.
    pub par: Par,
}

/// A partner as the study names it.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// What the participant sees, e.g. "Partner A".
    pub label: String,
    /// The model; [`ModelKind::Exec`] for an outside agent (`exec:CMD`),
    /// whose command is `params.agent`.
    pub model: ModelKind,
    /// The model's parameters, the decision deadline (`deadline_ms`) among
    /// them, and an outside agent's command (`agent`).
    pub params: ModelParams,
    /// The world advances every this many milliseconds; turn-based without.
    pub realtime_ms: Option<u64>,
}

/// A rating question: an integer from `min` to `max`.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Question {
    pub id: String,
    pub text: String,
    pub min: i64,
    pub max: i64,
    /// What `min` and `max` mean, e.g. "strongly disagree", "strongly agree".
    pub anchors: (String, String),
}

impl Question {
    fn agree(id: &str, text: &str) -> Question {
        Question { id: id.into(), text: text.into(), min: 1, max: 7, anchors: ("strongly disagree".into(), "strongly agree".into()) }
    }

    /// The scale's points.
    pub fn points(&self) -> std::ops::RangeInclusive<i64> {
        self.min..=self.max
    }
}

/// The one free-text question at the end of the session.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FreeText {
    pub id: String,
    pub text: String,
}

/// A validated study protocol.
#[derive(Clone, Debug, PartialEq)]
pub struct Protocol {
    pub name: String,
    pub version: String,
    /// The text of the start screen.
    pub instructions: String,
    /// Played first with [`Protocol::practice_model`], not analysed.
    pub practice: Vec<StudyLevel>,
    pub practice_model: ModelKind,
    pub levels: Vec<StudyLevel>,
    pub conditions: Vec<Condition>,
    pub design: Design,
    /// Asked after every trial.
    pub questions: Vec<Question>,
    /// Asked once, after the last trial.
    pub end_questions: Vec<Question>,
    pub free_text: Option<FreeText>,
    /// The panel shows par and the steps over it during a trial (`show_score
    /// = true`); by default nothing tells the participant how well they do.
    pub show_score: bool,
    /// The code shown at the end of a session (`completion_code`), e.g. the
    /// one a recruiting platform such as Prolific gives; letters, digits,
    /// '_' and '-'.
    pub completion_code: Option<String>,
    /// Where `cobot serve` sends the participant's browser after the last
    /// page (`completion_url`, http or https), e.g. Prolific's completion link.
    pub completion_url: Option<String>,
    /// Every trial's seed derives from it, the participant and the trial.
    pub seed: u64,
    /// The file's text, whole (a study directory keeps a copy).
    pub source: String,
}

/// The default questions after each trial: items of Hoffman's fluency
/// scales (Hoffman 2019, "Evaluating Fluency in Human-Robot Collaboration")
/// as 7-point agree statements, and Overcooked-AI's (Carroll et al. 2019)
/// "How smooth was cooperation with your partner?".
pub fn default_questions() -> Vec<Question> {
    vec![
        Question::agree("fluent", "The robot and I worked fluently together."),
        Question::agree("contributed", "The robot contributed to the fluency of the team."),
        Question::agree("trust", "I trusted the robot to do the right thing at the right time."),
        Question::agree("understood", "The robot perceived accurately what my goals were."),
        Question::agree("committed", "The robot was committed to the success of the team."),
        Question {
            id: "smooth".into(),
            text: "How smooth was cooperation with your partner?".into(),
            min: 1,
            max: 7,
            anchors: ("not smooth at all".into(), "very smooth".into()),
        },
    ]
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProtocol {
    name: Spanned<String>,
    version: Spanned<String>,
    #[serde(default)]
    instructions: String,
    #[serde(default)]
    practice: Option<Spanned<Vec<Spanned<String>>>>,
    practice_model: Option<Spanned<String>>,
    levels: Spanned<Vec<Spanned<String>>>,
    #[serde(default)]
    design: Design,
    #[serde(default)]
    seed: u64,
    condition: Option<Spanned<Vec<Spanned<RawCondition>>>>,
    question: Option<Spanned<Vec<Spanned<RawQuestion>>>>,
    #[serde(default)]
    end_question: Vec<Spanned<RawQuestion>>,
    free_text: Option<RawFreeText>,
    #[serde(default)]
    show_score: bool,
    completion_code: Option<Spanned<String>>,
    completion_url: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCondition {
    label: Spanned<String>,
    model: Spanned<String>,
    beta: Option<f64>,
    switch: Option<f64>,
    prior: Option<Prior>,
    budget_ms: Option<f64>,
    rollouts: Option<Spanned<u32>>,
    leaf: Option<Leaf>,
    deadline_ms: Option<Spanned<u64>>,
    realtime_ms: Option<Spanned<u64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawQuestion {
    id: Spanned<String>,
    text: String,
    scale: Spanned<(i64, i64)>,
    anchors: (String, String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFreeText {
    id: String,
    text: String,
}

/// An address a browser may be sent to: http(s), printable ASCII, nothing
/// that could leave a quoted attribute or a JSON string.
fn valid_url(u: &str) -> bool {
    (u.starts_with("https://") || u.starts_with("http://"))
        && u.len() <= 2000
        && u.chars().all(|c| c.is_ascii_graphic() && !matches!(c, '"' | '\\' | '<' | '>' | '\'' | '`'))
}

/// Where errors point: the file's name and text.
struct Src<'a> {
    file: &'a str,
    text: &'a str,
}

impl Src<'_> {
    fn at(&self, span: std::ops::Range<usize>, message: impl Into<String>) -> ProtocolError {
        let (line, col) = line_col(self.text, span.start);
        LevelError { file: self.file.into(), line: Some(line), col: Some(col), message: message.into() }
    }
    fn nowhere(&self, message: impl Into<String>) -> ProtocolError {
        LevelError { file: self.file.into(), line: None, col: None, message: message.into() }
    }
}

impl Protocol {
    /// Reads and validates a protocol file (a regular file of at most
    /// [`MAX_PROTOCOL_BYTES`]) to run it: level files it names are read
    /// relative to its directory, and the program of every outside agent
    /// (`exec:CMD`) must exist (on `PATH`, or as a path from the current
    /// directory, where `study run` starts it).
    pub fn load(path: &Path) -> Result<Protocol, ProtocolError> {
        let file = path.display().to_string();
        let text =
            read_protocol_text(path).map_err(|e| LevelError { file: file.clone(), line: None, col: None, message: e.to_string() })?;
        Protocol::parse_with(&text, &file, path.parent().unwrap_or(Path::new(".")), true)
    }

    /// Parses and validates protocol text; `file` names it in errors and
    /// `base` is where relative level paths start. Outside agents' programs
    /// are not looked for (the report reads a study on any machine).
    pub fn parse(text: &str, file: &str, base: &Path) -> Result<Protocol, ProtocolError> {
        Protocol::parse_with(text, file, base, false)
    }

    fn parse_with(text: &str, file: &str, base: &Path, programs: bool) -> Result<Protocol, ProtocolError> {
        let src = Src { file, text };
        let raw: RawProtocol = toml::from_str(text).map_err(|e| {
            let message = e.message().trim().to_string();
            if let Some(key) = message.strip_prefix("missing field ") {
                return src.nowhere(format!(
                    "missing key {key} (a protocol needs `name`, `version`, `levels` and a [[condition]], see assets/STUDY.md)"
                ));
            }
            match e.span() {
                Some(span) => src.at(span, message),
                None => src.nowhere(message),
            }
        })?;
        for (key, value) in [("name", &raw.name), ("version", &raw.version)] {
            if value.get_ref().trim().is_empty() {
                return Err(src.at(value.span(), format!("`{key}` is empty")));
            }
        }
        let levels = study_levels(&src, &raw.levels, base, "levels")?;
        let practice = match &raw.practice {
            Some(p) if p.get_ref().is_empty() => Vec::new(),
            Some(p) => study_levels(&src, p, base, "practice")?,
            None => Vec::new(),
        };
        let practice_model = match &raw.practice_model {
            Some(m) => model_kind(&src, m)?,
            None => ModelKind::Joint,
        };
        let conditions = conditions(&src, raw.condition.as_ref(), programs)?;
        let questions = match &raw.question {
            None => default_questions(),
            Some(q) if q.get_ref().is_empty() => {
                return Err(src.at(q.span(), "the list of questions is empty (leave `question` out for the default questions)"));
            }
            Some(q) => parse_questions(&src, q.get_ref(), &BTreeSet::new())?,
        };
        let taken: BTreeSet<String> = questions.iter().map(|q| q.id.clone()).collect();
        let end_questions = parse_questions(&src, &raw.end_question, &taken)?;
        let free_text = raw.free_text.map(|f| FreeText { id: f.id.trim().to_string(), text: f.text });
        if let Some(f) = &free_text {
            check_id(&f.id).map_err(|m| src.nowhere(format!("[free_text]: {m}")))?;
            if taken.contains(&f.id) || end_questions.iter().any(|q| q.id == f.id) {
                return Err(src.nowhere(format!("the free-text question's id \"{}\" is already taken", f.id)));
            }
        }
        let completion_code = match raw.completion_code {
            Some(c)
                if !(1..=64).contains(&c.get_ref().len())
                    || !c.get_ref().chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-') =>
            {
                return Err(src.at(c.span(), "completion_code must be 1 to 64 letters, digits, '_' or '-'"));
            }
            c => c.map(Spanned::into_inner),
        };
        let completion_url = match raw.completion_url {
            Some(u) if !valid_url(u.get_ref()) => {
                return Err(src.at(u.span(), "completion_url must be an http:// or https:// address without spaces or quotes"));
            }
            u => u.map(Spanned::into_inner),
        };
        Ok(Protocol {
            name: raw.name.into_inner(),
            version: raw.version.into_inner(),
            instructions: raw.instructions,
            practice,
            practice_model,
            levels,
            conditions,
            design: raw.design,
            questions,
            end_questions,
            free_text,
            show_score: raw.show_score,
            completion_code,
            completion_url,
            seed: raw.seed,
            source: text.to_string(),
        })
    }

    /// The condition of a label.
    pub fn condition(&self, label: &str) -> Option<&Condition> {
        self.conditions.iter().find(|c| c.label == label)
    }
}

/// A protocol file's text, within the caps; a missing file keeps its error kind.
pub fn read_protocol_text(path: &Path) -> std::io::Result<String> {
    crate::files::read_text_capped(path, MAX_PROTOCOL_BYTES, "a protocol file").map_err(|e| match e.kind() {
        std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => e,
        kind => std::io::Error::new(kind, format!("cannot read: {e}")),
    })
}

/// The practice partner: a built-in model (the practice is not analysed,
/// and an outside agent there would be one more program to fail).
fn model_kind(src: &Src, name: &Spanned<String>) -> Result<ModelKind, ProtocolError> {
    match condition_model(name.get_ref(), false) {
        Ok((kind, None)) => Ok(kind),
        Ok((_, Some(_))) => Err(src.at(name.span(), "the practice partner is a built-in model, not an outside agent")),
        Err(m) => Err(src.at(name.span(), m)),
    }
}

fn study_levels(src: &Src, list: &Spanned<Vec<Spanned<String>>>, base: &Path, key: &str) -> Result<Vec<StudyLevel>, ProtocolError> {
    if list.get_ref().is_empty() {
        return Err(src.at(list.span(), format!("`{key}` is empty: give at least one level")));
    }
    let mut out: Vec<StudyLevel> = Vec::new();
    for entry in list.get_ref() {
        let name = entry.get_ref();
        let (study_name, level) = if let Some(s) = shipped::find(name) {
            (s.stem().to_string(), shipped::load(s)?)
        } else {
            let mut path = base.join(name);
            if !path.is_file()
                && let Some(copy) = Path::new(name).file_name().map(|f| base.join(COPIED_LEVELS).join(f))
                && copy.is_file()
            {
                // The copy a study directory keeps beside its protocol.
                path = copy;
            }
            if !path.is_file() {
                return Err(src.at(
                    entry.span(),
                    format!("\"{name}\" is neither a shipped level nor a level file (paths start at the protocol's directory)"),
                ));
            }
            // Only the file name is recorded: a path would tell where this machine keeps it.
            let file_name = path.file_name().map_or_else(|| name.clone(), |f| f.to_string_lossy().into_owned());
            (file_name, Level::load(&path)?)
        };
        let par = SolveLimits::default().solve_without_clock(&Solver::new(&level)).par;
        // As `sim` and `bench` refuse it: every trial would fail and score 0.
        let short = match par {
            Par::Exact(t) => level.too_few_steps(t),
            Par::Bounds { lower, .. } => level.too_few_steps(lower),
        };
        if let Some(why) = short {
            return Err(src.at(entry.span(), format!("level \"{name}\": {why}")));
        }
        let level = StudyLevel { name: study_name, level, par };
        if out.iter().any(|l| l.name == level.name) {
            return Err(src.at(entry.span(), format!("level \"{name}\" is listed twice")));
        }
        out.push(level);
    }
    Ok(out)
}

/// What a condition's `model` names: a built-in model, or `exec:CMD`, an
/// outside agent speaking the agent protocol (assets/AGENTS.md) in the
/// robot's seat. Every kind of partner a protocol may give is parsed here.
/// With `programs`, the agent's program must exist.
pub fn condition_model(name: &str, programs: bool) -> Result<(ModelKind, Option<AgentSpec>), String> {
    if let Some(command) = name.strip_prefix("exec:") {
        let spec = AgentSpec::parse(command)?;
        if programs && !program_exists(&spec.command[0]) {
            return Err(format!(
                "the outside agent's program {:?} does not exist (not on PATH, nor a file from the current directory)",
                spec.command[0]
            ));
        }
        return Ok((ModelKind::Exec, Some(spec)));
    }
    match <ModelKind as clap::ValueEnum>::from_str(name, false) {
        // `exec` alone names no program.
        Ok(ModelKind::Exec) | Err(_) => {
            let known: Vec<&str> = ModelKind::ALL.iter().filter(|m| **m != ModelKind::Exec).map(|m| m.name()).collect();
            Err(format!("unknown model \"{name}\" (one of {}, or exec:CMD, an outside agent)", known.join(", ")))
        }
        Ok(kind) => Ok((kind, None)),
    }
}

/// Whether `program` can be started: a path (with a `/`) to a file, or a
/// file of that name in a directory of `PATH`.
fn program_exists(program: &str) -> bool {
    if program.contains('/') {
        return Path::new(program).is_file();
    }
    std::env::var_os("PATH").is_some_and(|path| std::env::split_paths(&path).any(|d| d.join(program).is_file()))
}

fn conditions(src: &Src, raw: Option<&Spanned<Vec<Spanned<RawCondition>>>>, programs: bool) -> Result<Vec<Condition>, ProtocolError> {
    let Some(raw) = raw else {
        return Err(src.nowhere("no [[condition]]: a study needs at least one partner"));
    };
    if raw.get_ref().is_empty() {
        return Err(src.at(raw.span(), "the list of conditions is empty"));
    }
    let mut out: Vec<Condition> = Vec::new();
    for c in raw.get_ref() {
        let c = c.get_ref();
        let label = c.label.get_ref().trim();
        if label.is_empty() {
            return Err(src.at(c.label.span(), "a condition's label is empty"));
        }
        if out.iter().any(|o| o.label == label) {
            return Err(src.at(c.label.span(), format!("duplicate condition label \"{label}\"")));
        }
        let (model, agent) = condition_model(c.model.get_ref(), programs).map_err(|m| src.at(c.model.span(), m))?;
        let mut params = ModelParams { agent: agent.map(Box::new), ..ModelParams::default() };
        params.beta = c.beta.unwrap_or(params.beta);
        params.switch = c.switch.unwrap_or(params.switch);
        params.prior = c.prior.unwrap_or(params.prior);
        params.budget_ms = c.budget_ms.unwrap_or(params.budget_ms);
        if let Some(r) = &c.rollouts
            && !(1..=crate::ai::MAX_ROLLOUTS).contains(r.get_ref())
        {
            return Err(src.at(r.span(), format!("rollouts must be between 1 and {}, found {}", crate::ai::MAX_ROLLOUTS, r.get_ref())));
        }
        params.rollouts = c.rollouts.as_ref().map(|r| *r.get_ref()).or(params.rollouts);
        params.leaf = c.leaf.unwrap_or(params.leaf);
        let valid = params.beta >= 0.0
            && params.beta.is_finite()
            && (0.0..=1.0).contains(&params.switch)
            && params.budget_ms > 0.0
            && params.budget_ms.is_finite();
        if !valid {
            return Err(src.at(c.model.span(), format!("condition \"{label}\": beta must be >= 0, switch a probability, budget_ms > 0")));
        }
        for (key, v) in [("deadline_ms", &c.deadline_ms), ("realtime_ms", &c.realtime_ms)] {
            if let Some(v) = v
                && !(1..=60_000).contains(v.get_ref())
            {
                return Err(src.at(v.span(), format!("{key} must be between 1 and 60000, found {}", v.get_ref())));
            }
        }
        if let Some(ms) = &c.deadline_ms {
            params.deadline_ms = *ms.get_ref() as f64;
        }
        out.push(Condition { label: label.to_string(), model, params, realtime_ms: c.realtime_ms.as_ref().map(|v| *v.get_ref()) });
    }
    Ok(out)
}

/// Why a question or free-text id is refused, if it is: it names a column
/// of the tidy table, so letters, digits, `_` or `-`, and not a fixed column.
fn check_id(id: &str) -> Result<(), String> {
    let valid = !id.is_empty() && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if !valid {
        return Err(format!("question id \"{id}\" must be letters, digits, '_' or '-' (it names a column)"));
    }
    // Compared without case, as spreadsheets do.
    if let Some(c) = super::report::fixed_columns().find(|c| c.eq_ignore_ascii_case(id)) {
        return Err(format!("question id \"{id}\" is the name of the report's column `{c}`: choose another"));
    }
    Ok(())
}

fn parse_questions(src: &Src, raw: &[Spanned<RawQuestion>], taken: &BTreeSet<String>) -> Result<Vec<Question>, ProtocolError> {
    let mut out: Vec<Question> = Vec::new();
    for q in raw {
        let q = q.get_ref();
        let id = q.id.get_ref().trim();
        check_id(id).map_err(|m| src.at(q.id.span(), m))?;
        if taken.contains(id) || out.iter().any(|o| o.id == id) {
            return Err(src.at(q.id.span(), format!("duplicate question id \"{id}\"")));
        }
        let (min, max) = *q.scale.get_ref();
        if min >= max {
            return Err(src.at(q.scale.span(), format!("scale [{min}, {max}]: the minimum must be below the maximum")));
        }
        // A point is a digit key: 0 to 9 (so no sum below can overflow, even at i64::MAX).
        if min < 0 || max >= MAX_SCALE_POINTS {
            return Err(
                src.at(q.scale.span(), format!("scale [{min}, {max}]: at most {MAX_SCALE_POINTS} points, from 0 up (one digit key each)"))
            );
        }
        if q.text.trim().is_empty() {
            return Err(src.at(q.id.span(), format!("question \"{id}\" has no text")));
        }
        out.push(Question { id: id.into(), text: q.text.clone(), min, max, anchors: q.anchors.clone() });
    }
    Ok(out)
}
