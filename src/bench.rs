//! The benchmark of thesis chapter 6, pure: the problem set, the episodes
//! of each level, and the statistics. The binary times the decisions (the
//! core has no clock) and runs the levels in parallel; every figure other
//! than a time depends only on the levels and the seed.

use serde::Serialize;
use std::sync::Arc;

use crate::agent::exec::AgentFailure;
use crate::ai::{ModelKind, ModelParams};
use crate::generate::{SetStyle, problem_seed, set_level};
use crate::human::{HumanKind, HumanParams};
use crate::level::{Level, LevelError};
use crate::metrics::{Collisions, Measures, Trace};
use crate::sim::{Sim, StepError, Timer, untimed};
use crate::solver::Solver;
use crate::stats::{PairedTest, ci95, holm, mean, median, percentile};

/// An AI model playing with a simulated human.
pub type Pairing = (ModelKind, HumanKind);

/// The columns of the thesis's tables 6.1 and 6.2, and ours beside them.
/// The thesis's four columns come first (the index of [`thesis_figures`]);
/// our skipping variant of Simple Multi-Agent is last.
pub const THESIS_COLUMNS: [(ModelKind, HumanKind, &str); 6] = [
    (ModelKind::Static, HumanKind::None, "Single Agent"),
    (ModelKind::Static, HumanKind::Static, "Simple Multi-Agent"),
    (ModelKind::Replan, HumanKind::Greedy, "Replanning"),
    (ModelKind::Goal, HumanKind::Goal, "Goal-Predicting"),
    (ModelKind::Joint, HumanKind::Goal, "Best Shared-Reward"),
    (ModelKind::StaticSkip, HumanKind::StaticSkip, "Simple Multi-Agent (skip)"),
];

/// Table 6.1 of the thesis: C for n = 2..8 (Single, Simple Multi,
/// Replanning, Goal-Predicting).
pub const THESIS_C: [[f64; 4]; 7] = [
    [0.60, 0.67, 1.00, 1.00],
    [0.62, 0.68, 0.87, 1.00],
    [0.51, 0.53, 0.83, 0.83],
    [0.44, 0.48, 0.85, 1.00],
    [0.50, 0.53, 0.86, 0.97],
    [0.49, 0.62, 1.00, 1.00],
    [0.57, 0.70, 1.00, 1.00],
];

/// Table 6.2 of the thesis: t in seconds for n = 2..8, same columns.
pub const THESIS_T: [[f64; 4]; 7] = [
    [0.06, 0.06, 0.63, 0.07],
    [0.01, 0.01, 0.23, 0.13],
    [0.10, 0.10, 1.54, 0.40],
    [0.07, 0.07, 1.67, 0.60],
    [0.10, 0.11, 3.51, 1.33],
    [0.10, 0.11, 3.52, 1.34],
    [0.06, 0.08, 2.23, 1.07],
];

/// The thesis's C and t for a column and n, when it has them.
pub fn thesis_figures(column: usize, n: usize) -> Option<(f64, f64)> {
    let row = n.checked_sub(2).filter(|&r| r < 7)?;
    (column < 4).then(|| (THESIS_C[row][column], THESIS_T[row][column]))
}

/// The pairings of the default report.
pub fn thesis_pairings() -> Vec<Pairing> {
    THESIS_COLUMNS.iter().map(|&(a, h, _)| (a, h)).collect()
}

/// Every registered model with every registered human.
pub fn matrix_pairings() -> Vec<Pairing> {
    ModelKind::ALL.iter().flat_map(|&a| HumanKind::ALL.iter().map(move |&h| (a, h))).collect()
}

/// One level of the benchmark: its place in the problem set (what
/// `bench --shard` deals out and `--merge` orders by), its item count (the
/// table's row), the seed of its episodes, and the level.
#[derive(Clone, Debug)]
pub struct Problem {
    pub index: usize,
    pub n: usize,
    pub seed: u64,
    pub level: Level,
}

/// The thesis's problem set (6.1): `per_n` random `width`×`height` levels
/// for each item count; each level's episode seed is its generator seed.
pub fn problem_set(
    width: u8,
    height: u8,
    items: std::ops::RangeInclusive<usize>,
    per_n: usize,
    seed: u64,
) -> Result<Vec<Problem>, LevelError> {
    style_set(SetStyle::Open, Some((width, height)), items, per_n, seed)
}

/// A seeded set of kitchens of one style (`bench --style`): `per_n` levels
/// for each item count, level i of n items being
/// [`set_level`]`(style, size, n, i, seed)` and its episode seed that
/// level's seed. `open` is the thesis's set ([`problem_set`], `size`
/// default 5x5); the congested styles draw their size from each seed
/// unless `size` is given; `mixed` takes corridor, doorway and pantry in
/// turn.
pub fn style_set(
    style: SetStyle,
    size: Option<(u8, u8)>,
    items: std::ops::RangeInclusive<usize>,
    per_n: usize,
    seed: u64,
) -> Result<Vec<Problem>, LevelError> {
    let mut out = Vec::new();
    for n in items {
        for i in 0..per_n {
            let (level_seed, level) = set_level(style, size, n, i, seed)?;
            out.push(Problem { index: out.len(), n, seed: level_seed, level });
        }
    }
    Ok(out)
}

/// Given levels (e.g. the shipped ones): n is each level's item count.
pub fn problems_from_levels(levels: Vec<Level>, seed: u64) -> Vec<Problem> {
    levels
        .into_iter()
        .enumerate()
        .map(|(i, level)| Problem { index: i, n: level.n_items(), seed: problem_seed(seed, level.n_items(), i), level })
        .collect()
}

/// What one episode gave.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeFigures {
    pub ai: ModelKind,
    pub human: HumanKind,
    /// Which of the level's episodes of this pairing (0 unless the human is
    /// stochastic and several are played, [`episode_seed`]).
    pub episode: usize,
    pub steps: usize,
    pub success: bool,
    /// C = T*/T.
    pub c: f64,
    /// C_bsr = t_ideal/T, t_ideal the `joint` model's episode with the same
    /// human and seed (T* for the `none` human).
    pub c_bsr: f64,
    /// The model's decision times.
    pub decide_ns: Vec<u64>,
    /// How often the two got in each other's way.
    pub collisions: Collisions,
    /// Fluency and prediction ([`crate::metrics`]), as `cobot analyze`
    /// computes them from the recorded episode.
    pub measures: Measures,
}

/// Every episode of one level.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelFigures {
    pub n: usize,
    pub joint_optimum: u32,
    pub episodes: Vec<EpisodeFigures>,
}

/// The seed of a level's episode `k`: the level's own seed for the first
/// (so one episode per level is the benchmark as it always was), then a
/// seed drawn from it.
pub fn episode_seed(level_seed: u64, k: usize) -> u64 {
    if k == 0 { level_seed } else { problem_seed(level_seed, usize::MAX, k) }
}

/// How many episodes a pairing plays on each level: `per_level` with a
/// stochastic human, one with a deterministic one (its episodes would all
/// be the same).
pub fn episodes_of(human: HumanKind, per_level: usize) -> usize {
    if human.stochastic() { per_level.max(1) } else { 1 }
}

/// Plays every pairing on one level whose joint optimum is `joint_optimum`
/// (solved by the caller, within its budget), each [`episodes_of`] times
/// (`per_level` with a stochastic human), timing the model with `time`,
/// plus the untimed `joint` episodes that C_bsr needs and the pairings
/// lack. An outside agent's failure (`exec:` seats) ends the level.
pub fn run_level(
    problem: &Problem,
    joint_optimum: u32,
    pairings: &[Pairing],
    per_level: usize,
    (model_params, human_params): (&ModelParams, &HumanParams),
    time: Timer,
) -> Result<LevelFigures, AgentFailure> {
    let solver = Arc::new(Solver::new(&problem.level));
    let play = |ai, human, k, time: Timer| {
        let mut sim = Sim::build(solver.clone(), ai, human, model_params, human_params, episode_seed(problem.seed, k));
        sim.try_run(time).map_err(|e| match e {
            StepError::Agent(f) => f,
            StepError::Record(_) => unreachable!("a session without a file cannot fail to step"),
        })?;
        let summary = sim.summary(joint_optimum);
        Ok((summary.steps, summary.success, summary.score, sim.decide_ns().to_vec(), episode_measures(&sim)))
    };
    let runs: Vec<(Pairing, usize)> =
        pairings.iter().flat_map(|&(a, h)| (0..episodes_of(h, per_level)).map(move |k| ((a, h), k))).collect();
    let played: Vec<_> = runs.iter().map(|&((a, h), k)| play(a, h, k, &mut *time)).collect::<Result<_, AgentFailure>>()?;
    let ideal = |human: HumanKind, k: usize| -> Result<usize, AgentFailure> {
        if !human.present() {
            return Ok(joint_optimum as usize);
        }
        match runs.iter().position(|&r| r == ((ModelKind::Joint, human), k)) {
            Some(i) => Ok(played[i].0),
            None => Ok(play(ModelKind::Joint, human, k, &mut untimed)?.0),
        }
    };
    let mut episodes = Vec::with_capacity(runs.len());
    for (&((ai, human), episode), (steps, success, c, decide_ns, (collisions, measures))) in runs.iter().zip(&played) {
        episodes.push(EpisodeFigures {
            ai,
            human,
            episode,
            steps: *steps,
            success: *success,
            c: *c,
            c_bsr: if *steps == 0 { 1.0 } else { ideal(human, episode)? as f64 / *steps as f64 },
            decide_ns: decide_ns.clone(),
            collisions: *collisions,
            measures: *measures,
        });
    }
    Ok(LevelFigures { n: problem.n, joint_optimum, episodes })
}

/// The collision and the fluency measures of a played episode.
fn episode_measures(sim: &Sim) -> (Collisions, Measures) {
    let session = sim.session();
    let (level, states, actions) = (session.level(), session.states(), session.actions());
    let explanations: Vec<_> = sim.decisions().iter().map(|d| d.explanation.clone()).collect();
    let trace = Trace { level, states, actions, explanations: &explanations, ms: None, start_ms: 0 };
    (Collisions::of(level, states, actions), Measures::of(&trace))
}

/// Fluency and prediction columns of a row: each a share pooled over the
/// steps of the row's episodes (as `cobot analyze` pools a group), `None`
/// when nothing was counted (no human, no predictions, no belief).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Fluency {
    pub h_idle: Option<f64>,
    pub r_idle: Option<f64>,
    pub c_act: Option<f64>,
    pub action_accuracy: Option<f64>,
    pub goal_accuracy: Option<f64>,
    pub belief_on_actual: Option<f64>,
}

impl Fluency {
    pub fn of(episodes: &[&EpisodeFigures]) -> Fluency {
        let mut m = Measures::default();
        for e in episodes {
            m.pool(&e.measures);
        }
        Fluency {
            h_idle: m.h_idle.value(),
            r_idle: m.r_idle.value(),
            c_act: m.c_act.value(),
            action_accuracy: m.action_accuracy.value(),
            goal_accuracy: m.goal_accuracy.value(),
            belief_on_actual: m.belief_on_actual.value(),
        }
    }

    /// The values in the order of the CSV columns.
    pub fn values(&self) -> [Option<f64>; 6] {
        [self.h_idle, self.r_idle, self.c_act, self.action_accuracy, self.goal_accuracy, self.belief_on_actual]
    }

    /// The CSV cells (empty where not defined).
    pub fn to_csv(&self) -> String {
        self.values().map(|v| v.map_or_else(String::new, |v| format!("{v:.4}"))).join(",")
    }
}

/// One line of a report: a pairing over the levels with `n` items, or over
/// all levels (`n` = None). Field names are the CSV columns.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    #[serde(serialize_with = "serialize_n")]
    pub n: Option<usize>,
    pub ai: ModelKind,
    pub human: HumanKind,
    pub levels: usize,
    pub mean_c: f64,
    pub ci95_c: f64,
    pub mean_c_bsr: f64,
    pub success_rate: f64,
    pub mean_steps: f64,
    pub decision_p50_us: f64,
    pub decision_p99_us: f64,
    pub episode_ai_ms: f64,
    /// The mean share of steps in which a cook's move failed because of
    /// the partner ([`crate::metrics`]).
    pub collision_rate: f64,
    /// The mean number of standoffs (runs of 3+ collision steps) per episode.
    pub standoffs: f64,
    /// The median C_bsr: the mean is one livelocked yardstick away from
    /// meaning nothing (t_ideal = max_steps).
    pub median_c_bsr: f64,
    #[serde(flatten)]
    pub fluency: Fluency,
}

fn serialize_n<S: serde::Serializer>(n: &Option<usize>, s: S) -> Result<S::Ok, S::Error> {
    match n {
        Some(n) => s.serialize_u64(*n as u64),
        None => s.serialize_str("all"),
    }
}

impl Row {
    /// The CSV header, exactly as the issue specifies.
    pub const CSV_HEADER: &'static str = "n,ai,human,levels,mean_c,ci95_c,mean_c_bsr,success_rate,mean_steps,decision_p50_us,decision_p99_us,episode_ai_ms,collision_rate,standoffs,median_c_bsr,h_idle,r_idle,c_act,action_accuracy,goal_accuracy,belief_on_actual";

    /// The `n` column: the item count or `all`.
    pub fn n_label(&self) -> String {
        self.n.map_or_else(|| "all".to_string(), |n| n.to_string())
    }

    pub fn to_csv(&self) -> String {
        format!(
            "{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.2},{:.1},{:.1},{:.3},{:.4},{:.3},{:.4},{}",
            self.n_label(),
            self.ai.name(),
            self.human.name(),
            self.levels,
            self.mean_c,
            self.ci95_c,
            self.mean_c_bsr,
            self.success_rate,
            self.mean_steps,
            self.decision_p50_us,
            self.decision_p99_us,
            self.episode_ai_ms,
            self.collision_rate,
            self.standoffs,
            self.median_c_bsr,
            self.fluency.to_csv()
        )
    }

    /// The row of a pairing from its episodes, grouped by level: C and
    /// C_bsr are averaged over each level's episodes first, so that the
    /// mean, its interval and the median are over levels (the unit the
    /// problems were drawn as), the episodes nested in them.
    fn of(n: Option<usize>, (ai, human): Pairing, by_level: &[Vec<&EpisodeFigures>]) -> Row {
        let by_level: Vec<&Vec<&EpisodeFigures>> = by_level.iter().filter(|l| !l.is_empty()).collect();
        let level_mean = |f: fn(&EpisodeFigures) -> f64| -> Vec<f64> {
            by_level.iter().map(|l| mean(&l.iter().map(|e| f(e)).collect::<Vec<_>>())).collect()
        };
        let (cs, bsr) = (level_mean(|e| e.c), level_mean(|e| e.c_bsr));
        let episodes: Vec<&EpisodeFigures> = by_level.iter().flat_map(|l| l.iter().copied()).collect();
        let mut times: Vec<u64> = episodes.iter().flat_map(|e| e.decide_ns.iter().copied()).collect();
        times.sort_unstable();
        let k = episodes.len().max(1) as f64;
        Row {
            n,
            ai,
            human,
            levels: by_level.len(),
            mean_c: mean(&cs),
            ci95_c: ci95(&cs),
            mean_c_bsr: mean(&bsr),
            success_rate: episodes.iter().filter(|e| e.success).count() as f64 / k,
            mean_steps: episodes.iter().map(|e| e.steps as f64).sum::<f64>() / k,
            decision_p50_us: percentile(&times, 50.0) as f64 / 1e3,
            decision_p99_us: percentile(&times, 99.0) as f64 / 1e3,
            episode_ai_ms: episodes.iter().map(|e| e.decide_ns.iter().sum::<u64>() as f64).sum::<f64>() / k / 1e6,
            collision_rate: mean(&episodes.iter().map(|e| e.collisions.rate()).collect::<Vec<_>>()),
            standoffs: mean(&episodes.iter().map(|e| e.collisions.standoffs as f64).collect::<Vec<_>>()),
            median_c_bsr: median(&bsr).unwrap_or(0.0),
            fluency: Fluency::of(&episodes),
        }
    }
}

/// The rows of a report: for each n present (ascending) every pairing, then
/// every pairing over all levels.
pub fn aggregate(levels: &[LevelFigures], pairings: &[Pairing]) -> Vec<Row> {
    let mut ns: Vec<usize> = levels.iter().map(|l| l.n).collect();
    ns.sort_unstable();
    ns.dedup();
    let pick = |n: Option<usize>, p: Pairing| -> Vec<Vec<&EpisodeFigures>> {
        levels.iter().filter(|l| n.is_none_or(|n| l.n == n)).map(|l| l.episodes.iter().filter(|e| (e.ai, e.human) == p).collect()).collect()
    };
    let mut rows = Vec::new();
    for n in ns.into_iter().map(Some).chain([None]) {
        for &p in pairings {
            rows.push(Row::of(n, p, &pick(n, p)));
        }
    }
    rows
}

/// Two AI models with one simulated human, paired by level (each level's
/// C the mean over its episodes): the mean difference of C (`a` − `b`) with its 95% interval and a paired t-test,
/// its p adjusted for the family of comparisons (one per human,
/// Holm–Bonferroni), and on how many levels `a` did better, as well or
/// worse.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    pub a: ModelKind,
    pub b: ModelKind,
    pub human: HumanKind,
    pub mean_c_a: f64,
    pub mean_c_b: f64,
    pub test: PairedTest,
    /// The test's p adjusted by Holm–Bonferroni over every human compared.
    pub p_holm: Option<f64>,
    pub wins: usize,
    pub ties: usize,
    pub losses: usize,
}

/// The paired comparison of `a` and `b` with every human both played with
/// on every level (in the order of `humans`), the humans one family of
/// comparisons for Holm–Bonferroni.
pub fn compare(levels: &[LevelFigures], a: ModelKind, b: ModelKind, humans: &[HumanKind]) -> Vec<Comparison> {
    let mut family = paired_by_level(levels, a, b, humans);
    let adjusted = holm(&family.iter().map(|c| c.test.p).collect::<Vec<_>>());
    for (c, p) in family.iter_mut().zip(adjusted) {
        c.p_holm = p;
    }
    family
}

/// Each human's comparison alone (no adjustment yet).
fn paired_by_level(levels: &[LevelFigures], a: ModelKind, b: ModelKind, humans: &[HumanKind]) -> Vec<Comparison> {
    let c_of = |l: &LevelFigures, ai: ModelKind, h: HumanKind| {
        let cs: Vec<f64> = l.episodes.iter().filter(|e| (e.ai, e.human) == (ai, h)).map(|e| e.c).collect();
        (!cs.is_empty()).then(|| mean(&cs))
    };
    humans
        .iter()
        .filter_map(|&human| {
            let pairs: Vec<(f64, f64)> = levels.iter().map(|l| c_of(l, a, human).zip(c_of(l, b, human))).collect::<Option<_>>()?;
            let (ca, cb): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
            let diffs: Vec<f64> = pairs.iter().map(|(x, y)| x - y).collect();
            // C is a ratio of step counts: a difference below this is a tie.
            let tie = |d: &f64| d.abs() < 1e-9;
            Some(Comparison {
                a,
                b,
                human,
                mean_c_a: mean(&ca),
                mean_c_b: mean(&cb),
                test: PairedTest::of(&diffs),
                p_holm: None,
                wins: diffs.iter().filter(|d| !tie(d) && **d > 0.0).count(),
                ties: diffs.iter().filter(|d| tie(d)).count(),
                losses: diffs.iter().filter(|d| !tie(d) && **d < 0.0).count(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thesis_values_in_place() {
        assert_eq!(thesis_figures(2, 3), Some((0.87, 0.23)));
        assert_eq!(thesis_figures(0, 8), Some((0.57, 0.06)));
        assert_eq!(thesis_figures(4, 3), None);
        assert_eq!(thesis_figures(0, 9), None);
    }

    #[test]
    fn paired_comparison_by_level() {
        let ep = |ai, c| EpisodeFigures {
            ai,
            human: HumanKind::Greedy,
            episode: 0,
            steps: 10,
            success: true,
            c,
            c_bsr: 1.0,
            decide_ns: Vec::new(),
            collisions: Collisions::default(),
            measures: Measures::default(),
        };
        let level =
            |a: f64, b: f64| LevelFigures { n: 2, joint_optimum: 5, episodes: vec![ep(ModelKind::Replan, a), ep(ModelKind::Goal, b)] };
        let levels = [level(0.9, 0.8), level(0.5, 0.5), level(0.7, 0.8), level(1.0, 0.6)];
        let c = compare(&levels, ModelKind::Replan, ModelKind::Goal, &[HumanKind::Greedy, HumanKind::Random]);
        assert_eq!(c.len(), 1, "no random human was played");
        let c = &c[0];
        assert_eq!((c.wins, c.ties, c.losses), (2, 1, 1));
        assert!((c.test.diff.mean.unwrap() - 0.1).abs() < 1e-12);
        assert!((c.mean_c_a - 0.775).abs() < 1e-12 && (c.mean_c_b - 0.675).abs() < 1e-12);
        assert!(c.test.diff.ci_low.unwrap() < 0.1 && c.test.diff.ci_high.unwrap() > 0.1);
    }

    #[test]
    fn the_open_style_set_is_the_thesis_set() {
        let thesis = problem_set(5, 5, 2..=4, 3, 7).unwrap();
        let open = style_set(SetStyle::Open, None, 2..=4, 3, 7).unwrap();
        assert_eq!(thesis.len(), open.len());
        for (a, b) in thesis.iter().zip(&open) {
            assert_eq!((a.n, a.seed, a.level.to_toml()), (b.n, b.seed, b.level.to_toml()));
        }
    }

    #[test]
    fn a_mixed_set_takes_the_congested_styles_in_turn_and_is_seeded() {
        let set = style_set(SetStyle::Mixed, None, 2..=3, 3, 11).unwrap();
        assert_eq!(set.len(), 6);
        let again = style_set(SetStyle::Mixed, None, 2..=3, 3, 11).unwrap();
        for (i, (p, q)) in set.iter().zip(&again).enumerate() {
            assert_eq!(p.level.to_toml(), q.level.to_toml());
            let style = crate::generate::mixed_style(i % 3);
            assert!(p.level.name.to_lowercase().starts_with(style.name()), "{} is not {style}", p.level.name);
            assert_eq!(p.level.n_items(), p.n);
        }
    }

    #[test]
    fn matrix_covers_the_registries() {
        let m = matrix_pairings();
        assert_eq!(m.len(), ModelKind::ALL.len() * HumanKind::ALL.len());
        for &a in ModelKind::ALL {
            for &h in HumanKind::ALL {
                assert!(m.contains(&(a, h)));
            }
        }
    }
}
