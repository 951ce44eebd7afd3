//! `cobot bench`'s readings beyond the thesis's tables: the fluency and
//! prediction columns (`src/metrics.rs`, `assets/METRICS.md`) and the paired
//! comparison of two models (`--compare A,B`).

use cobot::bench::{Comparison, Row};

use super::text::render;

/// A share as a percentage, `-` where not defined.
fn pct(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{:.1}%", 100.0 * v))
}

/// The fluency and prediction figures of every pairing over all levels.
pub fn fluency_table(rows: &[Row], md: bool) -> String {
    let header: Vec<String> =
        ["ai", "human", "H-IDLE", "R-IDLE", "C-ACT", "collide", "action acc", "goal acc", "belief on actual"].map(String::from).to_vec();
    let cells: Vec<Vec<String>> = rows
        .iter()
        .filter(|r| r.n.is_none())
        .map(|r| {
            let f = &r.fluency;
            vec![
                r.ai.name().into(),
                r.human.name().into(),
                pct(f.h_idle),
                pct(f.r_idle),
                pct(f.c_act),
                pct(Some(r.collision_rate)),
                pct(f.action_accuracy),
                pct(f.goal_accuracy),
                f.belief_on_actual.map_or_else(|| "-".to_string(), |v| format!("{v:.3}")),
            ]
        })
        .collect();
    let mut out = "Fluency and prediction, all levels (H-IDLE/R-IDLE: steps the human/robot is idle; C-ACT: both active; \
                   collide: steps with a failed move; acc: the robot's predictions of the human, assets/METRICS.md)\n\n"
        .to_string();
    out += &render(&header, &cells, md);
    out
}

fn signed(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |v| format!("{v:+.3}"))
}

fn p_cell(p: Option<f64>) -> String {
    p.map_or_else(|| "-".to_string(), |p| if p < 1e-4 { "<0.0001".to_string() } else { format!("{p:.4}") })
}

/// The paired comparisons as a table.
pub fn comparison_table(cs: &[Comparison], md: bool) -> String {
    let Some(first) = cs.first() else { return "no human played with both models\n".to_string() };
    let (a, b) = (first.a.name(), first.b.name());
    let header: Vec<String> =
        ["human", "levels", &format!("C {a}"), &format!("C {b}"), &format!("{a} − {b}"), "95% CI", "p", "p (Holm)", "better/same/worse"]
            .map(String::from)
            .to_vec();
    let cells: Vec<Vec<String>> = cs
        .iter()
        .map(|c| {
            let d = &c.test.diff;
            vec![
                c.human.name().into(),
                d.n.to_string(),
                format!("{:.3}", c.mean_c_a),
                format!("{:.3}", c.mean_c_b),
                signed(d.mean),
                format!("[{}, {}]", signed(d.ci_low), signed(d.ci_high)),
                p_cell(c.test.p),
                p_cell(c.p_holm),
                format!("{}/{}/{}", c.wins, c.ties, c.losses),
            ]
        })
        .collect();
    let mut out = format!(
        "Paired by level: C = T*/T of {a} minus that of {b} with the same human on the same level \
         (mean, 95% CI of Student's t and {}); p (Holm): adjusted by Holm–Bonferroni over the {} \
         comparisons of this table, significant at 5% only where below 0.05\n\n",
        cobot::stats::PairedTest::NAME,
        cs.iter().filter(|c| c.test.p.is_some()).count()
    );
    out += &render(&header, &cells, md);
    out
}

/// The paired comparisons as CSV.
pub fn comparison_csv(cs: &[Comparison]) -> String {
    let f = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.4}"));
    let mut out = "a,b,human,levels,mean_c_a,mean_c_b,diff,ci95_low,ci95_high,t,p,p_holm,better,same,worse\n".to_string();
    for c in cs {
        let d = &c.test.diff;
        out += &format!(
            "{},{},{},{},{:.4},{:.4},{},{},{},{},{},{},{},{},{}\n",
            c.a.name(),
            c.b.name(),
            c.human.name(),
            d.n,
            c.mean_c_a,
            c.mean_c_b,
            f(d.mean),
            f(d.ci_low),
            f(d.ci_high),
            f(c.test.t),
            f(c.test.p),
            f(c.p_holm),
            c.wins,
            c.ties,
            c.losses
        );
    }
    out
}
