//! `cobot analyze`: the fluency and prediction metrics of recorded episodes
//! (definitions in assets/METRICS.md), and with `--predictor` the
//! predictions other models would have made of the same human.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cobot::ai::ModelKind;
use cobot::episode::{Episode, load};
use cobot::metrics::Measures;

use super::{CliError, CliResult};

/// Fluency (Hoffman 2019, adapted) and prediction metrics of recorded
/// episodes: per episode, then per group (model × human), pooled over the
/// group's steps.
///
/// H-IDLE / R-IDLE: share of steps the human / robot is idle (neither its
/// cell nor what it holds changes); C-ACT: share both are active; F-DEL
/// (`f_del`, Hoffman's): the time one cook waits, from completing a
/// sub-goal to the other's next active step, as a share of the task time;
/// `handover_ms`: the mean of those waits in ms (both from played episodes
/// only: they need the steps' times); collision rate: share of steps with a move
/// toward a free cell that failed; action / goal accuracy of the robot's
/// recorded predictions; belief on actual: mean probability the robot's
/// belief gave the human's actual next sub-goal.
///
/// With `--predictor`, the prediction measures are those of the given
/// models re-run over each recorded history (a counterfactual: the robot's
/// recorded actions stay as played), to say which model predicts this
/// person best.
///
/// Example: cobot analyze ~/.local/share/cobot/episodes --predictor replan,goal,joint,bayes
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Episode files (`*.jsonl`) or directories of them.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// One JSON object per episode (an array for several), or per episode
    /// and predictor with `--predictor`.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// One CSV row per episode (and predictor).
    #[arg(long)]
    pub csv: bool,
    /// Re-run these AI models' predictions of the human over each recorded
    /// history (comma-separated), instead of reading the recorded ones:
    /// each model sees the recorded states and actions up to each step,
    /// with the episode's model parameters and seed and no clock (`mcts`
    /// without `--rollouts` in the episode runs its default number of
    /// simulations), so the figures are the same on every run.
    #[arg(long, value_delimiter = ',', value_name = "MODEL")]
    pub predictor: Vec<ModelKind>,
}

/// One episode's figures, with the keys of issue 11 (and `predictor`, the
/// model whose predictions they are, with `--predictor`).
#[derive(Serialize)]
struct Row {
    file: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    predictor: Option<&'static str>,
    steps: usize,
    h_idle: Option<f64>,
    r_idle: Option<f64>,
    c_act: Option<f64>,
    f_del: Option<f64>,
    handover_ms: Option<f64>,
    collision_rate: Option<f64>,
    action_accuracy: Option<f64>,
    goal_accuracy: Option<f64>,
    belief_on_actual: Option<f64>,
}

impl Row {
    fn new(file: String, predictor: Option<ModelKind>, m: &Measures) -> Row {
        Row {
            file,
            predictor: predictor.map(ModelKind::name),
            steps: m.steps,
            h_idle: m.h_idle.value(),
            r_idle: m.r_idle.value(),
            c_act: m.c_act.value(),
            f_del: m.f_del.value(),
            handover_ms: m.handover_ms.value(),
            collision_rate: m.collision_rate.value(),
            action_accuracy: m.action_accuracy.value(),
            goal_accuracy: m.goal_accuracy.value(),
            belief_on_actual: m.belief_on_actual.value(),
        }
    }

    fn fluency(&self) -> [Option<f64>; 6] {
        [self.h_idle, self.r_idle, self.c_act, self.f_del, self.handover_ms, self.collision_rate]
    }

    fn prediction(&self) -> [Option<f64>; 3] {
        [self.action_accuracy, self.goal_accuracy, self.belief_on_actual]
    }

    /// The cells of `COLUMNS` (all of them), or of `PREDICTION_COLUMNS`.
    fn cells(&self, all: bool) -> Vec<String> {
        let mut out = vec![self.steps.to_string()];
        if all {
            out.extend(self.fluency().map(show));
        }
        out.extend(self.prediction().map(show));
        out
    }
}

fn show(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:.3}"))
}

const COLUMNS: [&str; 10] = [
    "steps",
    "h_idle",
    "r_idle",
    "c_act",
    "f_del",
    "handover_ms",
    "collision_rate",
    "action_accuracy",
    "goal_accuracy",
    "belief_on_actual",
];
const PREDICTION_COLUMNS: [&str; 4] = ["steps", "action_accuracy", "goal_accuracy", "belief_on_actual"];

/// The episode files of the arguments: files as given, directories' `*.jsonl` sorted.
fn files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, CliError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut inner: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file() && f.extension().is_some_and(|e| e == "jsonl"))
                .collect();
            inner.sort();
            out.extend(inner);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// `paths` without a file named twice or reached again through a link
/// (the same canonical path): an episode counts once.
pub fn once(paths: Vec<PathBuf>) -> Vec<PathBuf> {
    let mut seen = std::collections::HashSet::new();
    paths.into_iter().filter(|p| seen.insert(std::fs::canonicalize(p).unwrap_or_else(|_| p.clone()))).collect()
}

fn load_all(paths: &[PathBuf]) -> Result<Vec<Episode>, CliError> {
    let files = once(files(paths)?);
    if files.is_empty() {
        return Err(CliError::Input("no episode files (*.jsonl) given".into()));
    }
    files.iter().map(|f: &PathBuf| load(Path::new(f)).map_err(|e| CliError::Input(e.to_string()))).collect()
}

/// One episode's measures, as recorded or by one predictor.
struct Analyzed {
    /// `model + human` of the episode's header.
    group: String,
    predictor: Option<ModelKind>,
    measures: Measures,
    row: Row,
}

/// Every episode with every predictor (`None`: the recorded predictions).
fn analyze(episodes: &[Episode], predictors: &[Option<ModelKind>]) -> Vec<Analyzed> {
    let mut out = Vec::new();
    for ep in episodes {
        let group = format!("{} + {}", ep.header.model.name(), ep.header.human.name());
        for &predictor in predictors {
            let measures = match predictor {
                None => Measures::of_episode(ep),
                Some(model) => Measures::of_episode_predicted_by(ep, model),
            };
            let row = Row::new(ep.file.clone(), predictor, &measures);
            out.push(Analyzed { group: group.clone(), predictor, measures, row });
        }
    }
    out
}

pub fn run(args: Args) -> CliResult {
    let episodes = load_all(&args.paths)?;
    let mut predictors: Vec<Option<ModelKind>> = Vec::new();
    for p in args.predictor.iter().map(|&p| Some(p)) {
        if !predictors.contains(&p) {
            predictors.push(p);
        }
    }
    let counterfactual = !predictors.is_empty();
    if !counterfactual {
        predictors.push(None);
    }
    let analyzed = analyze(&episodes, &predictors);
    if args.json {
        let rows: Vec<&Row> = analyzed.iter().map(|a| &a.row).collect();
        let out = if rows.len() == 1 { serde_json::to_string(rows[0]) } else { serde_json::to_string(&rows) };
        println!("{}", out.expect("serializes"));
        return Ok(());
    }
    if args.csv {
        return print_csv(&analyzed, counterfactual);
    }
    print_tables(&analyzed, counterfactual);
    Ok(())
}

fn print_csv(analyzed: &[Analyzed], counterfactual: bool) -> CliResult {
    let mut w = csv::Writer::from_writer(std::io::stdout().lock());
    let predictor_column: &[&str] = if counterfactual { &["predictor"] } else { &[] };
    let header: Vec<&str> = ["file", "group"].iter().chain(predictor_column).chain(&COLUMNS).copied().collect();
    let write_err = |e: csv::Error| CliError::Other(format!("cannot write the CSV: {e}"));
    w.write_record(&header).map_err(write_err)?;
    for a in analyzed {
        let mut record = vec![a.row.file.clone(), a.group.clone()];
        record.extend(a.row.predictor.filter(|_| counterfactual).map(String::from));
        record.extend(a.row.cells(true));
        w.write_record(&record).map_err(write_err)?;
    }
    w.flush().map_err(|e| CliError::Other(format!("cannot write the CSV: {e}")))
}

/// The per-episode table, then the per-group one (pooled), then with
/// predictors which one predicts each group best.
fn print_tables(analyzed: &[Analyzed], counterfactual: bool) {
    let columns: &[&str] = if counterfactual { &PREDICTION_COLUMNS } else { &COLUMNS };
    let with_predictor = |first: &str| -> Vec<String> {
        let lead = if counterfactual { vec![first, "predictor"] } else { vec![first] };
        lead.into_iter().chain(columns.iter().copied()).map(String::from).collect()
    };
    let lead = |name: &str, predictor: Option<ModelKind>| -> Vec<String> {
        std::iter::once(name.to_string()).chain(predictor.map(|p| p.name().to_string())).collect()
    };
    let cells: Vec<Vec<String>> =
        analyzed.iter().map(|a| lead(&a.row.file, a.predictor).into_iter().chain(a.row.cells(!counterfactual)).collect()).collect();
    print!("{}", super::text::render(&with_predictor("episode"), &cells, false));
    println!();
    // Groups by name, each group's predictors in the order given.
    let mut groups: BTreeMap<&String, Vec<(Option<ModelKind>, Measures)>> = BTreeMap::new();
    for a in analyzed {
        let group = groups.entry(&a.group).or_default();
        match group.iter_mut().find(|(p, _)| *p == a.predictor) {
            Some((_, m)) => m.pool(&a.measures),
            None => group.push((a.predictor, a.measures)),
        }
    }
    let pooled: Vec<(&String, Option<ModelKind>, Row)> =
        groups.iter().flat_map(|(g, ps)| ps.iter().map(|(p, m)| (*g, *p, Row::new((*g).clone(), *p, m)))).collect();
    let cells: Vec<Vec<String>> =
        pooled.iter().map(|(g, p, r)| lead(g, *p).into_iter().chain(r.cells(!counterfactual)).collect()).collect();
    print!("{}", super::text::render(&with_predictor("model + human"), &cells, false));
    if counterfactual {
        println!();
        for line in best_predictors(&pooled) {
            println!("{line}");
        }
    }
}

/// Per group, the predictor with the highest action accuracy, goal
/// accuracy and belief on actual (ties named together; `-` where no
/// predictor defines the measure). `pooled` has each group's rows together.
fn best_predictors(pooled: &[(&String, Option<ModelKind>, Row)]) -> Vec<String> {
    let names = ["action accuracy", "goal accuracy", "belief on actual"];
    pooled
        .chunk_by(|a, b| a.0 == b.0)
        .map(|rows| {
            let best: Vec<String> = (0..3)
                .map(|i| {
                    let value = |r: &Row| r.prediction()[i];
                    let top = rows.iter().filter_map(|(_, _, r)| value(r)).fold(f64::NEG_INFINITY, f64::max);
                    let who: Vec<&str> = rows
                        .iter()
                        .filter(|(_, _, r)| value(r).is_some_and(|x| x >= top - 1e-9))
                        .map(|(_, p, _)| p.map_or("recorded", ModelKind::name))
                        .collect();
                    if who.is_empty() { format!("{}: -", names[i]) } else { format!("{}: {} ({top:.3})", names[i], who.join(" = ")) }
                })
                .collect();
            format!("best predictor of {}: {}", rows[0].0, best.join("; "))
        })
        .collect()
}
