//! `cobot study report`: a study directory read back into one tidy table
//! (one row per participant × trial) and a summary per condition, with
//! within-subject paired comparisons and an order-effect check.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

use super::design::{check_participant, schedule};
use super::participant::{PROTOCOL_FILE, Progress, SESSION_FILE};
use super::protocol::{Design, Protocol};
use crate::episode;
use crate::metrics::Measures;
use crate::stats::{self, Estimate, PairedTest};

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
    pub model: String,
    pub level: String,
    pub outcome: String,
    #[serde(rename = "T")]
    pub t: u32,
    #[serde(rename = "T*")]
    pub t_star: u32,
    #[serde(rename = "C")]
    pub c: f64,
    /// Hoffman's objective fluency measures and the collision rate, as
    /// `cobot analyze` computes them ([`Measures::of_episode`]), in
    /// [`FLUENCY_COLUMNS`] order; `None` where undefined (e.g. no functional
    /// delay when no sub-goal was followed by the partner's activity).
    pub fluency: [Option<f64>; 5],
    /// Per-trial questions, then end-of-session questions, by id.
    pub answers: BTreeMap<String, Option<i64>>,
    /// The free-text answer of the participant, if any.
    pub text: Option<String>,
}

/// The fluency columns of the tidy table (definitions in assets/METRICS.md).
pub const FLUENCY_COLUMNS: [&str; 5] = ["h_idle", "r_idle", "c_act", "f_del_ms", "collision_rate"];

fn fluency(m: &Measures) -> [Option<f64>; 5] {
    [m.h_idle, m.r_idle, m.c_act, m.f_del_ms, m.collision_rate].map(|r| r.value())
}

/// A study directory, read.
#[derive(Clone, Debug)]
pub struct StudyData {
    pub protocol: Protocol,
    pub rows: Vec<Row>,
    /// Participants found, with the number of trials they finished.
    pub participants: Vec<(String, usize)>,
}

fn outcome_word(o: crate::session::Outcome) -> String {
    serde_json::to_value(o).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
}

impl StudyData {
    /// Reads a study directory: its protocol copy, every participant's
    /// answers file and the episode each finished trial names.
    pub fn read(dir: &Path) -> Result<StudyData, String> {
        let ppath = dir.join(PROTOCOL_FILE);
        let text = super::protocol::read_protocol_text(&ppath)
            .map_err(|e| format!("{}: {e} (not a study directory made by `cobot study run`?)", ppath.display()))?;
        let protocol = Protocol::parse(&text, &ppath.display().to_string(), dir).map_err(|e| e.to_string())?;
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
            let n = check_participant(&id)?;
            let pdir = dir.join(&id);
            let progress = Progress::read(&pdir.join(SESSION_FILE)).map_err(|e| e.to_string())?;
            let before = rows.len();
            for t in schedule(&protocol, n) {
                let Some((file, true)) = progress.episodes.get(&t.trial) else { continue };
                let path = pdir.join(file);
                let ep = episode::load(&path).map_err(|e| e.to_string())?;
                let condition = &protocol.conditions[t.condition];
                let tag = ep.header.study.as_ref();
                if tag.is_none_or(|s| s.participant != id || s.trial != Some(t.trial) || s.condition != condition.label) {
                    return Err(format!(
                        "{}: the episode is not trial {} of participant {id} with {}",
                        path.display(),
                        t.trial,
                        condition.label
                    ));
                }
                let footer = ep.footer.as_ref().ok_or_else(|| format!("{}: the episode has no footer", path.display()))?;
                let mut answers = BTreeMap::new();
                for (q, trial) in
                    protocol.questions.iter().map(|q| (q, Some(t.trial))).chain(protocol.end_questions.iter().map(|q| (q, None)))
                {
                    answers.insert(q.id.clone(), progress.answers.get(&trial).and_then(|a| a.get(&q.id)).copied());
                }
                rows.push(Row {
                    study: protocol.name.clone(),
                    version: protocol.version.clone(),
                    cobot: ep.header.cobot.clone(),
                    participant: id.clone(),
                    trial: t.trial,
                    position: t.position,
                    condition: condition.label.clone(),
                    model: ep.header.model.name().into(),
                    level: protocol.levels[t.level].name.clone(),
                    outcome: outcome_word(footer.outcome),
                    t: footer.t,
                    t_star: footer.t_star,
                    c: footer.c.unwrap_or(0.0),
                    fluency: fluency(&Measures::of_episode(&ep)),
                    answers,
                    text: progress.text.clone(),
                });
            }
            participants.push((id, rows.len() - before));
        }
        Ok(StudyData { protocol, rows, participants })
    }

    /// The question ids in column order.
    pub fn question_ids(&self) -> Vec<String> {
        self.protocol.questions.iter().chain(&self.protocol.end_questions).map(|q| q.id.clone()).collect()
    }

    /// The tidy CSV.
    pub fn write_csv<W: std::io::Write>(&self, out: W) -> Result<(), String> {
        let mut w = csv::Writer::from_writer(out);
        let mut header: Vec<String> =
            ["study", "version", "cobot", "participant", "trial", "position", "condition", "model", "level", "outcome", "T", "T*", "C"]
                .map(String::from)
                .to_vec();
        header.extend(FLUENCY_COLUMNS.map(String::from));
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
                r.t.to_string(),
                r.t_star.to_string(),
                format!("{:.6}", r.c),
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

/// One condition's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionSummary {
    pub condition: String,
    pub model: String,
    /// Trials.
    pub n: usize,
    pub c: Estimate,
    /// Per question id: mean and median of the answers.
    pub questions: Vec<QuestionSummary>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuestionSummary {
    pub id: String,
    pub n: usize,
    pub mean: Option<f64>,
    pub median: Option<f64>,
}

/// A within-subject comparison of two conditions on one measure: each
/// participant's mean under `a` minus their mean under `b`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Paired {
    pub a: String,
    pub b: String,
    /// `C` or a question id.
    pub measure: String,
    pub test: PairedTest,
}

/// Mean C at one place of the order of conditions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderRow {
    pub position: u32,
    pub c: Estimate,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub study: String,
    pub version: String,
    pub design: Design,
    pub participants: usize,
    pub trials: usize,
    pub conditions: Vec<ConditionSummary>,
    /// Within designs only.
    pub paired: Vec<Paired>,
    /// The test behind every p-value of `paired`.
    pub paired_test: &'static str,
    pub order: Vec<OrderRow>,
}

/// Each participant's mean of `measure` per condition.
fn per_participant(data: &StudyData, label: &str, measure: &str) -> BTreeMap<String, f64> {
    let mut acc: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in data.rows.iter().filter(|r| r.condition == label) {
        let v = if measure == "C" { Some(r.c) } else { r.answers.get(measure).copied().flatten().map(|v| v as f64) };
        if let Some(v) = v {
            acc.entry(r.participant.clone()).or_default().push(v);
        }
    }
    acc.into_iter().map(|(p, xs)| (p, stats::mean(&xs))).collect()
}

/// The summary of a study's rows.
pub fn summarise(data: &StudyData) -> Summary {
    let p = &data.protocol;
    let conditions = p
        .conditions
        .iter()
        .map(|c| {
            let rows: Vec<&Row> = data.rows.iter().filter(|r| r.condition == c.label).collect();
            let cs: Vec<f64> = rows.iter().map(|r| r.c).collect();
            let questions = data
                .question_ids()
                .into_iter()
                .map(|id| {
                    let xs: Vec<f64> = rows.iter().filter_map(|r| r.answers.get(&id).copied().flatten()).map(|v| v as f64).collect();
                    QuestionSummary { n: xs.len(), mean: (!xs.is_empty()).then(|| stats::mean(&xs)), median: stats::median(&xs), id }
                })
                .collect();
            ConditionSummary { condition: c.label.clone(), model: c.model.name().into(), n: rows.len(), c: Estimate::of(&cs), questions }
        })
        .collect();
    let mut paired = Vec::new();
    if p.design == Design::Within {
        let measures: Vec<String> = std::iter::once("C".to_string()).chain(p.questions.iter().map(|q| q.id.clone())).collect();
        for (i, a) in p.conditions.iter().enumerate() {
            for b in &p.conditions[i + 1..] {
                for m in &measures {
                    let xa = per_participant(data, &a.label, m);
                    let xb = per_participant(data, &b.label, m);
                    let diffs: Vec<f64> = xa.iter().filter_map(|(id, va)| xb.get(id).map(|vb| va - vb)).collect();
                    paired.push(Paired { a: a.label.clone(), b: b.label.clone(), measure: m.clone(), test: PairedTest::of(&diffs) });
                }
            }
        }
    }
    let mut by_position: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
    for r in &data.rows {
        by_position.entry(r.position).or_default().push(r.c);
    }
    let order = by_position.into_iter().map(|(position, cs)| OrderRow { position, c: Estimate::of(&cs) }).collect();
    Summary {
        study: p.name.clone(),
        version: p.version.clone(),
        design: p.design,
        participants: data.participants.len(),
        trials: data.rows.len(),
        conditions,
        paired,
        paired_test: PairedTest::NAME,
        order,
    }
}
