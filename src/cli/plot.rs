//! `cobot bench --plot`: mean C per AI model for each simulated human, as
//! text bars in the terminal (no terminal library needed, so it also reads
//! well in a file or a README code block).

use cobot::bench::Row;
use cobot::human::HumanKind;

/// Characters of the longest bar (C = 1).
pub const BAR_WIDTH: usize = 40;

/// Eighths of a block, for bars finer than one character.
const EIGHTHS: [char; 8] = [' ', '▏', '▎', '▍', '▌', '▋', '▊', '▉'];

/// One bar of `width` characters at most for a value in [0, 1].
pub fn bar(value: f64, width: usize) -> String {
    let eighths = (value.clamp(0.0, 1.0) * (width * 8) as f64).round() as usize;
    let mut s = "█".repeat(eighths / 8);
    if !eighths.is_multiple_of(8) {
        s.push(EIGHTHS[eighths % 8]);
    }
    let len = s.chars().count();
    s.push_str(&" ".repeat(width.saturating_sub(len)));
    s
}

/// The plot of the overall rows (`n` = all) of a report: one block per
/// human, one bar per AI model, with mean C, its 95% interval and the
/// success rate. Rows for one n only are ignored.
pub fn plot(rows: &[Row]) -> String {
    let overall: Vec<&Row> = rows.iter().filter(|r| r.n.is_none()).collect();
    let mut humans: Vec<HumanKind> = overall.iter().map(|r| r.human).collect();
    humans.sort();
    humans.dedup();
    let name_width = overall.iter().map(|r| r.ai.name().len()).max().unwrap_or(0);
    let mut out = String::from("mean C = T*/T per AI model, for each simulated human (▏= 0.025; ± is the 95% interval)\n");
    for human in humans {
        out.push_str(&format!("\nhuman: {}\n", human.name()));
        for r in overall.iter().filter(|r| r.human == human) {
            out.push_str(&format!(
                "  {:<name_width$} │{}│ {:.3} ± {:.3}{}\n",
                r.ai.name(),
                bar(r.mean_c, BAR_WIDTH),
                r.mean_c,
                r.ci95_c,
                if r.success_rate < 1.0 { format!("  ({:.1}% finished)", r.success_rate * 100.0) } else { String::new() },
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use cobot::ai::ModelKind;

    fn row(n: Option<usize>, ai: ModelKind, human: HumanKind, c: f64) -> Row {
        Row {
            n,
            ai,
            human,
            levels: 10,
            mean_c: c,
            ci95_c: 0.01,
            mean_c_bsr: c,
            success_rate: 1.0,
            mean_steps: 12.0,
            decision_p50_us: 1.0,
            decision_p99_us: 2.0,
            episode_ai_ms: 0.1,
            collision_rate: 0.0,
            standoffs: 0.0,
            median_c_bsr: c,
            fluency: Default::default(),
        }
    }

    #[test]
    fn bars_scale_with_the_value() {
        assert_eq!(bar(1.0, 4), "████");
        assert_eq!(bar(0.0, 4), "    ");
        assert_eq!(bar(0.5, 4), "██  ");
        assert_eq!(bar(1.0 / 32.0, 4), "▏   ");
        assert_eq!(bar(2.0, 4), "████");
        assert!((0..=100).all(|i| bar(i as f64 / 100.0, 10).chars().count() == 10));
    }

    #[test]
    fn one_block_per_human_and_one_bar_per_model() {
        let rows = vec![
            row(None, ModelKind::Goal, HumanKind::Fickle, 0.8),
            row(None, ModelKind::Bayes, HumanKind::Fickle, 0.9),
            row(Some(3), ModelKind::Bayes, HumanKind::Fickle, 0.1),
            row(None, ModelKind::Bayes, HumanKind::Joint, 1.0),
        ];
        let p = plot(&rows);
        assert_eq!(p.matches("human: ").count(), 2);
        assert!(p.contains("human: joint"));
        assert_eq!(p.matches("bayes").count(), 2, "{p}");
        assert!(p.contains(&format!("│{}│ 1.000", "█".repeat(BAR_WIDTH))));
        // The per-n row (C = 0.1) is not drawn.
        assert!(!p.contains("0.100"));
    }
}
