//! `cobot study report`: a study directory read back into one tidy table
//! (one row per participant × trial) and a summary per condition, with
//! within-subject paired comparisons and an order-effect check.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

use super::design::{Trial, check_participant, schedule, trial_seed};
use super::participant::{LEVEL_HASHES, LogRecord, PROTOCOL_FILE, Progress, SESSION_FILE, hash_hex, read_records, recorded_level_hashes};
use super::protocol::{Design, Protocol};
use crate::episode::{self, CheckReport, Episode};
use crate::metrics::Measures;
use crate::solver::{Par, SolveLimits, Solver};
use crate::stats::{self, Estimate, PairedTest};

/// Something the report found wrong, and where: the file and, where it
/// applies, the line (1-based).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Problem {
    pub file: String,
    pub line: Option<usize>,
    pub message: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{l}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

fn problem(file: &Path, line: Option<usize>, message: impl Into<String>) -> Problem {
    Problem { file: file.display().to_string(), line, message: message.into() }
}

/// One trial of one participant: the tidy table's row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub study: String,
    pub version: String,
    /// The cobot that recorded the trial.
    pub cobot: String,
    pub participant: String,
    pub trial: u32,
    /// The place of the trial's condition in the participant's order.
    pub position: u32,
    pub condition: String,
    /// The model the episode was played with (its header), not what the
    /// protocol says now.
    pub model: String,
    pub level: String,
    pub outcome: String,
    /// Every claim of the trial checked (as `replay --check` does, and
    /// against the protocol and the level recorded at the first session).
    /// An invalid trial is in no figure; [`StudyData::problems`] says why.
    pub valid: bool,
    /// T, T\* and C recomputed from the replayed episode; `None` when invalid.
    #[serde(rename = "T")]
    pub t: Option<u32>,
    #[serde(rename = "T*")]
    pub t_star: Option<u32>,
    #[serde(rename = "C")]
    pub c: Option<f64>,
    /// Hoffman's objective fluency measures and the collision rate, as
    /// `cobot analyze` computes them ([`Measures::of_episode`]), in
    /// [`FLUENCY_COLUMNS`] order; `None` where undefined (e.g. no functional
    /// delay when no sub-goal was followed by the partner's activity).
    pub fluency: [Option<f64>; 6],
    /// Per-trial questions, then end-of-session questions, by id; `None`
    /// when not given, or refused (outside the scale, given twice).
    pub answers: BTreeMap<String, Option<i64>>,
    /// The free-text answer of the participant, if any.
    pub text: Option<String>,
}

/// The fixed columns of the tidy table, before the fluency columns.
pub const BASE_COLUMNS: [&str; 14] =
    ["study", "version", "cobot", "participant", "trial", "position", "condition", "model", "level", "outcome", "valid", "T", "T*", "C"];

/// The fluency columns of the tidy table (definitions in assets/METRICS.md).
pub const FLUENCY_COLUMNS: [&str; 6] = ["h_idle", "r_idle", "c_act", "f_del", "handover_ms", "collision_rate"];

/// Every column that is not a question's: no question id may take one.
pub fn fixed_columns() -> impl Iterator<Item = &'static str> {
    BASE_COLUMNS.into_iter().chain(FLUENCY_COLUMNS)
}

fn fluency(m: &Measures) -> [Option<f64>; 6] {
    [m.h_idle, m.r_idle, m.c_act, m.f_del, m.handover_ms, m.collision_rate].map(|r| r.value())
}

/// The model column of a trial: the header's model, and for an outside
/// agent the name it gave (`exec:example-agent 1.0`).
fn model_name(h: &crate::episode::Header) -> String {
    match h.model_params.agent.as_ref().and_then(|a| a.name.as_deref()) {
        Some(name) if h.model == crate::ai::ModelKind::Exec => format!("exec:{name}"),
        _ => h.model.name().into(),
    }
}

/// A study directory, read and checked.
#[derive(Clone, Debug)]
pub struct StudyData {
    pub protocol: Protocol,
    /// Every finished trial, valid or not.
    pub rows: Vec<Row>,
    /// Participants found, with the number of valid trials they finished.
    pub participants: Vec<(String, usize)>,
    /// Everything found wrong, with its file and line.
    pub problems: Vec<Problem>,
}

fn outcome_word(o: crate::session::Outcome) -> String {
    serde_json::to_value(o).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
}

/// A participant's answers, checked: per (trial, id) the value, or `None`
/// when refused.
type Answers = BTreeMap<(Option<u32>, String), Option<i64>>;

/// What the reader of one study directory knows while it reads.
struct Reader<'a> {
    protocol: &'a Protocol,
    /// The level hashes recorded at the first session, if any.
    recorded: Option<BTreeMap<String, String>>,
    /// Par per level hash, solved once.
    pars: BTreeMap<u64, Par>,
    problems: Vec<Problem>,
}

impl StudyData {
    /// Reads a study directory: its protocol copy, every participant's
    /// answers file and the episode each finished trial names, checking
    /// every trial and answer; what is wrong goes to
    /// [`StudyData::problems`] and out of the figures.
    pub fn read(dir: &Path) -> Result<StudyData, String> {
        let ppath = dir.join(PROTOCOL_FILE);
        let text = super::protocol::read_protocol_text(&ppath)
            .map_err(|e| format!("{}: {e} (not a study directory made by `cobot study run`?)", ppath.display()))?;
        let protocol = Protocol::parse(&text, &ppath.display().to_string(), dir).map_err(|e| e.to_string())?;
        let recorded = recorded_level_hashes(dir).map_err(|e| e.to_string())?;
        let mut r = Reader { protocol: &protocol, recorded, pars: BTreeMap::new(), problems: Vec::new() };
        r.check_levels(dir);
        let mut ids: Vec<String> = std::fs::read_dir(dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?
            .filter_map(|e| e.ok())
            .filter(|e| e.path().join(SESSION_FILE).is_file())
            .filter_map(|e| e.file_name().to_str().map(String::from))
            .collect();
        ids.sort_by_key(|id| (super::design::participant_number(id), id.clone()));
        let mut rows = Vec::new();
        let mut participants = Vec::new();
        for id in ids {
            let before = rows.len();
            r.participant(dir, &id, &mut rows);
            participants.push((id, rows[before..].iter().filter(|r| r.valid).count()));
        }
        let problems = r.problems;
        Ok(StudyData { protocol, rows, participants, problems })
    }

    /// The valid rows: those every figure is computed from.
    pub fn valid_rows(&self) -> impl Iterator<Item = &Row> {
        self.rows.iter().filter(|r| r.valid)
    }

    /// The question ids in column order.
    pub fn question_ids(&self) -> Vec<String> {
        self.protocol.questions.iter().chain(&self.protocol.end_questions).map(|q| q.id.clone()).collect()
    }

    /// The tidy CSV.
    pub fn write_csv<W: std::io::Write>(&self, out: W) -> Result<(), String> {
        let mut w = csv::Writer::from_writer(out);
        let mut header: Vec<String> = fixed_columns().map(String::from).collect();
        header.extend(self.question_ids());
        if let Some(f) = &self.protocol.free_text {
            header.push(f.id.clone());
        }
        w.write_record(&header).map_err(|e| e.to_string())?;
        for r in &self.rows {
            let mut rec = vec![
                r.study.clone(),
                r.version.clone(),
                r.cobot.clone(),
                r.participant.clone(),
                r.trial.to_string(),
                r.position.to_string(),
                r.condition.clone(),
                r.model.clone(),
                r.level.clone(),
                r.outcome.clone(),
                r.valid.to_string(),
                r.t.map_or(String::new(), |t| t.to_string()),
                r.t_star.map_or(String::new(), |t| t.to_string()),
                r.c.map_or(String::new(), |c| format!("{c:.6}")),
            ];
            rec.extend(r.fluency.iter().map(|v| v.map_or(String::new(), |v| format!("{v:.6}"))));
            rec.extend(self.question_ids().iter().map(|id| r.answers.get(id).copied().flatten().map_or(String::new(), |v| v.to_string())));
            if self.protocol.free_text.is_some() {
                rec.push(r.text.clone().unwrap_or_default());
            }
            w.write_record(&rec).map_err(|e| e.to_string())?;
        }
        w.flush().map_err(|e| e.to_string())
    }
}

/// What is wrong with a finished trial's episode, if anything.
type Checked = Result<(Episode, CheckReport), Problem>;

impl Reader<'_> {
    /// The protocol's levels against those recorded at the first session.
    fn check_levels(&mut self, dir: &Path) {
        let Some(recorded) = &self.recorded else { return };
        for l in self.protocol.practice.iter().chain(&self.protocol.levels) {
            if recorded.get(&l.name).is_none_or(|h| *h != hash_hex(&l.level)) {
                self.problems.push(problem(
                    &dir.join(LEVEL_HASHES),
                    None,
                    format!("level \"{}\" is not the one recorded at the study's first session: it was edited since; trials are checked against the recorded one", l.name),
                ));
            }
        }
    }

    /// One participant's rows (valid or not), their problems noted.
    fn participant(&mut self, dir: &Path, id: &str, rows: &mut Vec<Row>) {
        let pdir = dir.join(id);
        let spath = pdir.join(SESSION_FILE);
        let n = match check_participant(id) {
            Ok(n) => n,
            Err(m) => return self.problems.push(problem(&pdir, None, format!("{m}: not read"))),
        };
        let records = match read_records(&spath) {
            Ok(r) => r,
            Err(e) => return self.problems.push(Problem { file: spath.display().to_string(), line: None, message: e.to_string() }),
        };
        // A session file that is not this participant's taints every trial of it.
        let foreign = self.foreign_start(&spath, id, &records);
        let answers = self.answers(&spath, n, &records);
        let progress = Progress::of(records.iter().map(|(_, r)| r));
        for t in schedule(self.protocol, n) {
            let Some((file, true)) = progress.episodes.get(&t.trial) else { continue };
            let condition = &self.protocol.conditions[t.condition];
            let path = pdir.join(file);
            let checked = match &foreign {
                Some(p) => Err(p.clone()),
                None => self.check_trial(&path, file, id, n, t),
            };
            let mut row = Row {
                study: self.protocol.name.clone(),
                version: self.protocol.version.clone(),
                cobot: String::new(),
                participant: id.into(),
                trial: t.trial,
                position: t.position,
                condition: condition.label.clone(),
                model: String::new(),
                level: self.protocol.levels[t.level].name.clone(),
                outcome: "invalid".into(),
                valid: false,
                t: None,
                t_star: None,
                c: None,
                fluency: [None; 6],
                answers: BTreeMap::new(),
                text: progress.text.clone(),
            };
            for (q, trial) in
                self.protocol.questions.iter().map(|q| (q, Some(t.trial))).chain(self.protocol.end_questions.iter().map(|q| (q, None)))
            {
                row.answers.insert(q.id.clone(), answers.get(&(trial, q.id.clone())).copied().flatten());
            }
            match checked {
                Ok((ep, report)) => {
                    row.cobot = ep.header.cobot.clone();
                    row.model = model_name(&ep.header);
                    row.outcome = report.outcome.map(outcome_word).unwrap_or_default();
                    row.valid = true;
                    (row.t, row.t_star, row.c) = (Some(report.t), Some(report.par.lower()), report.c);
                    row.fluency = fluency(&Measures::of_episode(&ep));
                }
                Err(p) => self.problems.push(p),
            }
            rows.push(row);
        }
    }

    /// A `start` line of another participant, study or version: the
    /// problem every trial of this session then has.
    fn foreign_start(&mut self, spath: &Path, id: &str, records: &[(usize, LogRecord)]) -> Option<Problem> {
        let p = self.protocol;
        records.iter().find_map(|(line, r)| match r {
            LogRecord::Start { participant, study, version, .. } if participant != id || *study != p.name || *version != p.version => {
                Some(problem(
                    spath,
                    Some(*line),
                    format!(
                        "the session was started for participant {participant} of \"{study}\" version {version}, not for {id} of \"{}\" version {}: none of its trials is used",
                        p.name, p.version
                    ),
                ))
            }
            _ => None,
        })
    }

    /// The answers of a session, each checked against its question: one
    /// outside the scale, of an unknown question or trial, or given twice
    /// is refused (noted, and left out).
    fn answers(&mut self, spath: &Path, n: u64, records: &[(usize, LogRecord)]) -> Answers {
        let p = self.protocol;
        let trials: Vec<u32> = schedule(p, n).iter().map(|t| t.trial).collect();
        let mut out: Answers = BTreeMap::new();
        let mut first_line: BTreeMap<(Option<u32>, String), usize> = BTreeMap::new();
        for (line, r) in records {
            let LogRecord::Answer { trial, id, value, .. } = r else { continue };
            let at = |m: String| problem(spath, Some(*line), m);
            let asked = if trial.is_some() { &p.questions } else { &p.end_questions };
            let Some(q) = asked.iter().find(|q| q.id == *id) else {
                self.problems.push(at(format!("an answer to \"{id}\", which the protocol does not ask there: left out")));
                continue;
            };
            if let Some(t) = trial.filter(|t| !trials.contains(t)) {
                self.problems.push(at(format!("an answer for trial {t}, which this participant does not have: left out")));
                continue;
            }
            let key = (*trial, id.clone());
            if let Some(first) = first_line.get(&key) {
                let which = trial.map_or("the end of the session".to_string(), |t| format!("trial {t}"));
                self.problems
                    .push(at(format!("\"{id}\" of {which} answered a second time (first on line {first}): neither answer is used")));
                out.insert(key, None);
                continue;
            }
            first_line.insert(key.clone(), *line);
            if !q.points().contains(value) {
                self.problems.push(at(format!("answer {value} to \"{id}\" is outside its scale [{}, {}]: left out", q.min, q.max)));
                out.insert(key, None);
                continue;
            }
            out.insert(key, Some(*value));
        }
        out
    }

    /// Every claim of a finished trial's episode, checked: the file it is,
    /// the trial it says it is, the level by its hash, the model and seed
    /// the protocol gives, and T\*, C as `replay --check` recomputes them.
    fn check_trial(&mut self, path: &Path, file: &str, id: &str, n: u64, t: Trial) -> Checked {
        let p = self.protocol;
        let condition = &p.conditions[t.condition];
        let level = &p.levels[t.level];
        if Path::new(file).file_name().is_none_or(|f| f != std::ffi::OsStr::new(file)) {
            return Err(problem(
                path,
                None,
                format!("the answers file names the episode \"{file}\", which is not a file of the participant's directory"),
            ));
        }
        let ep = episode::load(path).map_err(|e| Problem { file: path.display().to_string(), line: e.line, message: e.message })?;
        let head = |m: String| problem(path, Some(1), m);
        let tag = ep.header.study.as_deref();
        if tag.is_none_or(|s| s.participant != id || s.trial != Some(t.trial) || s.condition != condition.label) {
            return Err(head(format!("the episode is not trial {} of participant {id} with {}", t.trial, condition.label)));
        }
        let want = self.recorded.as_ref().and_then(|r| r.get(&level.name).cloned()).unwrap_or_else(|| hash_hex(&level.level));
        let played = format!("{:016x}", ep.header.level_hash);
        if ep.header.level_path.as_deref() != Some(level.name.as_str()) || played != want {
            return Err(head(format!(
                "the episode was played on level {:?} (hash {played}), not on the study's \"{}\" (hash {want})",
                ep.header.level_path.as_deref().unwrap_or("?"),
                level.name
            )));
        }
        // An outside agent's header also holds the name it gave at its
        // start, which the protocol cannot know.
        let mut played_params = ep.header.model_params.clone();
        if let Some(a) = played_params.agent.as_mut() {
            a.name = None;
        }
        let same_params = serde_json::to_value(&played_params).ok() == serde_json::to_value(&condition.params).ok();
        if ep.header.model != condition.model || !same_params {
            return Err(head(format!(
                "protocol.toml gives {} the model {} with other parameters than the episode's {} (the protocol was edited after the trial?)",
                condition.label,
                condition.model.name(),
                ep.header.model.name()
            )));
        }
        if ep.header.seed != trial_seed(p.seed, n, t.trial) {
            return Err(head(format!("the episode's seed {} is not the trial's seed of the protocol", ep.header.seed)));
        }
        if !ep.is_complete() || ep.outcome().is_none_or(|o| o == crate::session::Outcome::Quit) {
            return Err(problem(path, ep.footer_line, "the answers file says the trial ended, but the episode did not finish"));
        }
        let par = if ep.header.level_hash == crate::level::level_hash(&level.level.source) {
            level.par
        } else {
            *self
                .pars
                .entry(ep.header.level_hash)
                .or_insert_with(|| SolveLimits::default().solve_without_clock(&Solver::new(&ep.level)).par)
        };
        let report =
            episode::check_against(&ep, par).map_err(|e| Problem { file: path.display().to_string(), line: e.line, message: e.message })?;
        Ok((ep, report))
    }
}

/// One condition's figures, from the valid trials.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionSummary {
    pub condition: String,
    /// The model(s) its valid episodes were played with (their headers).
    pub model: String,
    /// Valid trials.
    pub n: usize,
    /// Participants with a valid trial under it.
    pub participants: usize,
    /// C: the mean of the participants' means, with a 95% CI over
    /// participants (Student's t): a participant's trials are not
    /// independent of each other.
    pub c: Estimate,
    /// Per question id, the same estimate of the answers, and their median.
    pub questions: Vec<QuestionSummary>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuestionSummary {
    pub id: String,
    /// Answers.
    pub n: usize,
    /// The mean of the participants' mean answers, with its 95% CI.
    pub mean: Estimate,
    /// The median of all the answers.
    pub median: Option<f64>,
}

/// A within-subject comparison of two conditions on one measure: each
/// participant's mean under `a` minus their mean under `b`, tested across
/// participants.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Paired {
    pub a: String,
    pub b: String,
    /// `C` or a question id.
    pub measure: String,
    pub test: PairedTest,
    /// `test.p` adjusted by Holm–Bonferroni over the family of this
    /// measure's comparisons (every pair of conditions).
    pub p_holm: Option<f64>,
}

/// Mean C at one place of the order of conditions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderRow {
    pub position: u32,
    /// Over the participants' means at this position.
    pub c: Estimate,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub study: String,
    pub version: String,
    pub design: Design,
    pub participants: usize,
    /// Valid trials.
    pub trials: usize,
    /// Trials left out because they are invalid.
    pub invalid_trials: usize,
    pub conditions: Vec<ConditionSummary>,
    /// Within designs only.
    pub paired: Vec<Paired>,
    /// The test behind every p-value of `paired`.
    pub paired_test: &'static str,
    /// How `paired`'s p-values are corrected.
    pub correction: &'static str,
    pub order: Vec<OrderRow>,
    /// Why no linear mixed model is fitted.
    pub mixed_model: &'static str,
    pub problems: Vec<Problem>,
}

/// Why the report fits no linear mixed model.
pub const MIXED_MODEL: &str = "no linear mixed model (C ~ condition + (1|participant) + (1|level)) is fitted: cobot has no REML fitter for crossed random effects, and a hand-written one unchecked against lme4 is no figure to publish; the participant-level paired tests above are the inference. To fit it, export the tidy table (--csv) and run lme4 in R: lmer(C ~ condition + (1 | participant) + (1 | level), data = read.csv(FILE))";

/// The family of [`Paired::p_holm`].
pub const CORRECTION: &str = "Holm–Bonferroni over each measure's comparisons (every pair of conditions)";

/// A measure of a row: C, or a question's answer.
fn value(r: &Row, measure: &str) -> Option<f64> {
    if measure == "C" { r.c } else { r.answers.get(measure).copied().flatten().map(|v| v as f64) }
}

/// Each participant's mean of `measure` over the valid rows `keep` keeps.
fn participant_means(data: &StudyData, measure: &str, keep: impl Fn(&Row) -> bool) -> BTreeMap<String, f64> {
    let mut acc: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in data.valid_rows().filter(|r| keep(r)) {
        if let Some(v) = value(r, measure) {
            acc.entry(r.participant.clone()).or_default().push(v);
        }
    }
    acc.into_iter().map(|(p, xs)| (p, stats::mean(&xs))).collect()
}

/// Each participant's mean of `measure` under each condition (labels in
/// protocol order): what the participant-level analysis starts from.
pub fn per_participant(data: &StudyData, measure: &str) -> Vec<(String, BTreeMap<String, f64>)> {
    data.protocol.conditions.iter().map(|c| (c.label.clone(), participant_means(data, measure, |r| r.condition == c.label))).collect()
}

/// The measures of the participant-level analysis: C, then each per-trial question.
pub fn measures(p: &Protocol) -> Vec<String> {
    std::iter::once("C".to_string()).chain(p.questions.iter().map(|q| q.id.clone())).collect()
}

fn values(m: &BTreeMap<String, f64>) -> Vec<f64> {
    m.values().copied().collect()
}

fn condition_summary(data: &StudyData, c: &super::protocol::Condition) -> ConditionSummary {
    let rows: Vec<&Row> = data.valid_rows().filter(|r| r.condition == c.label).collect();
    let mut models: Vec<&str> = rows.iter().map(|r| r.model.as_str()).collect();
    models.sort_unstable();
    models.dedup();
    let of = |m: &str| participant_means(data, m, |r| r.condition == c.label);
    let questions = data
        .question_ids()
        .into_iter()
        .map(|id| {
            let xs: Vec<f64> = rows.iter().filter_map(|r| value(r, &id)).collect();
            QuestionSummary { n: xs.len(), mean: Estimate::of(&values(&of(&id))), median: stats::median(&xs), id }
        })
        .collect();
    let c_means = of("C");
    ConditionSummary {
        condition: c.label.clone(),
        model: if models.is_empty() { c.model.name().to_string() } else { models.join("/") },
        n: rows.len(),
        participants: c_means.len(),
        c: Estimate::of(&values(&c_means)),
        questions,
    }
}

/// Every pair of conditions on every measure, paired by participant, with
/// Holm's adjustment within each measure.
fn paired(data: &StudyData) -> Vec<Paired> {
    let mut out = Vec::new();
    for m in measures(&data.protocol) {
        let means = per_participant(data, &m);
        let mut family = Vec::new();
        for (i, (a, xa)) in means.iter().enumerate() {
            for (b, xb) in &means[i + 1..] {
                let diffs: Vec<f64> = xa.iter().filter_map(|(id, va)| xb.get(id).map(|vb| va - vb)).collect();
                family.push(Paired { a: a.clone(), b: b.clone(), measure: m.clone(), test: PairedTest::of(&diffs), p_holm: None });
            }
        }
        let adjusted = stats::holm(&family.iter().map(|p| p.test.p).collect::<Vec<_>>());
        for (p, h) in family.iter_mut().zip(adjusted) {
            p.p_holm = h;
        }
        out.extend(family);
    }
    out
}

/// The summary of a study's valid rows.
pub fn summarise(data: &StudyData) -> Summary {
    let p = &data.protocol;
    let conditions = p.conditions.iter().map(|c| condition_summary(data, c)).collect();
    let paired = if p.design == Design::Within { paired(data) } else { Vec::new() };
    let mut positions: Vec<u32> = data.valid_rows().map(|r| r.position).collect();
    positions.sort_unstable();
    positions.dedup();
    let order = positions
        .into_iter()
        .map(|position| OrderRow { position, c: Estimate::of(&values(&participant_means(data, "C", |r| r.position == position))) })
        .collect();
    Summary {
        study: p.name.clone(),
        version: p.version.clone(),
        design: p.design,
        participants: data.participants.len(),
        trials: data.valid_rows().count(),
        invalid_trials: data.rows.len() - data.valid_rows().count(),
        conditions,
        paired,
        paired_test: PairedTest::NAME,
        correction: CORRECTION,
        order,
        mixed_model: MIXED_MODEL,
        problems: data.problems.clone(),
    }
}

/// Writes a file of the report to `path`: never inside the study directory
/// `study` (nor through a link into it), never over an existing file unless
/// `force`, and then by replacing it whole (a link is replaced, never
/// written through). A reader never sees half a file.
pub fn write_outside(study: &Path, path: &Path, force: bool, bytes: &[u8]) -> Result<(), String> {
    let show = path.display();
    let Some(name) = path.file_name() else { return Err(format!("{show}: not a file name")) };
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let dir = std::fs::canonicalize(parent).map_err(|e| format!("{show}: its directory {}: {e}", parent.display()))?;
    let study = std::fs::canonicalize(study).map_err(|e| format!("{}: {e}", study.display()))?;
    let inside = |p: &Path| p.starts_with(&study);
    let refuse_inside =
        || format!("{show} is inside the study directory {}: the report writes nothing there (its files are the study)", study.display());
    if inside(&dir) {
        return Err(refuse_inside());
    }
    let target = dir.join(name);
    if let Ok(meta) = std::fs::symlink_metadata(&target) {
        if std::fs::canonicalize(&target).is_ok_and(|t| inside(&t)) {
            return Err(refuse_inside());
        }
        if meta.is_dir() {
            return Err(format!("{show} is a directory"));
        }
        if !force {
            return Err(format!("{show} exists: give --force to replace it"));
        }
    }
    if !force {
        return match super::participant::create_once(&target, bytes) {
            Ok(true) => Ok(()),
            Ok(false) => Err(format!("{show} exists: give --force to replace it")),
            Err(e) => Err(format!("{show}: {e}")),
        };
    }
    let tmp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    let written = (|| {
        use std::io::Write;
        let mut f = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, &target)
    })();
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{show}: {e}")
    })
}

/// The participant-level table: one row per participant, condition and
/// measure (C, then each per-trial question) with the participant's mean
/// and the number of valid trials it is over. The paired tests are computed
/// from these means.
pub fn write_means<W: std::io::Write>(data: &StudyData, out: W) -> Result<(), String> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(["participant", "condition", "measure", "mean", "trials"]).map_err(|e| e.to_string())?;
    for m in measures(&data.protocol) {
        for c in &data.protocol.conditions {
            for (id, _) in &data.participants {
                let xs: Vec<f64> =
                    data.valid_rows().filter(|r| r.participant == *id && r.condition == c.label).filter_map(|r| value(r, &m)).collect();
                if xs.is_empty() {
                    continue;
                }
                let mean = format!("{:.12}", stats::mean(&xs));
                w.write_record([id.as_str(), c.label.as_str(), m.as_str(), mean.as_str(), xs.len().to_string().as_str()])
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    w.flush().map_err(|e| e.to_string())
}
