//! Sentences read from the bench's own tables, so that they cannot disagree
//! with them: the reading under each `--compare` table of `RESULTS.md`, and
//! the README's "Results at a glance".

/// One Markdown table of a command's output, with the line above it.
pub struct Table<'a> {
    pub caption: &'a str,
    pub header: Vec<&'a str>,
    pub rows: Vec<Vec<&'a str>>,
}

impl Table<'_> {
    /// The cell of `column` in the first row that has each `(column, value)`
    /// of `keys`.
    pub fn cell(&self, keys: &[(&str, &str)], column: &str) -> Option<&str> {
        let at = |name: &str| self.header.iter().position(|h| *h == name);
        let keys: Vec<(usize, &str)> = keys.iter().map(|&(c, v)| Some((at(c)?, v))).collect::<Option<_>>()?;
        let row = self.rows.iter().find(|r| keys.iter().all(|&(i, v)| r.get(i) == Some(&v)))?;
        row.get(at(column)?).copied()
    }
}

fn cells(line: &str) -> Vec<&str> {
    line.trim().trim_matches('|').split('|').map(str::trim).collect()
}

/// Every Markdown table of `output`, in order.
pub fn tables(output: &str) -> Vec<Table<'_>> {
    let mut out: Vec<Table> = Vec::new();
    let (mut caption, mut in_table) = ("", false);
    for line in output.lines() {
        if !line.starts_with('|') {
            in_table = false;
            if !line.trim().is_empty() {
                caption = line.trim();
            }
            continue;
        }
        if !in_table {
            out.push(Table { caption, header: cells(line), rows: Vec::new() });
            in_table = true;
        } else if !line.chars().all(|c| matches!(c, '|' | '-' | ':' | ' ')) {
            out.last_mut().expect("a table was started").rows.push(cells(line));
        }
    }
    out
}

/// An interval as the bench prints it, `[-0.062, -0.031]`.
fn interval(cell: &str) -> Option<(f64, f64)> {
    let (lo, hi) = cell.trim_matches(|c| c == '[' || c == ']').split_once(',')?;
    Some((lo.trim().parse().ok()?, hi.trim().parse().ok()?))
}

/// The first `--compare` table of `output`: its models A and B (from the
/// column `A − B`), the table, and that column's name.
fn comparison<'a>(output: &'a str) -> Option<(String, String, Table<'a>, String)> {
    let table = tables(output).into_iter().find(|t| t.header.contains(&"95% CI") && t.header.contains(&"human"))?;
    let column = table.header.iter().find(|h| h.contains(" − "))?.to_string();
    let (a, b) = column.split_once(" − ")?;
    Some((a.to_string(), b.to_string(), table, column))
}

/// For a `--compare A,B` output: with which humans A is ahead (its interval
/// above 0), B is ahead (below 0), and neither clearly. `None` for any
/// other output.
pub fn comparison_reading(output: &str) -> Option<String> {
    let (a, b, table, _) = comparison(output)?;
    let (human, ci) = (table.header.iter().position(|h| *h == "human")?, table.header.iter().position(|h| *h == "95% CI")?);
    let (mut ahead, mut behind, mut level) = (Vec::new(), Vec::new(), Vec::new());
    for row in &table.rows {
        let (Some(name), Some((lo, hi))) = (row.get(human), row.get(ci).and_then(|c| interval(c))) else { continue };
        let list = if lo > 0.0 {
            &mut ahead
        } else if hi < 0.0 {
            &mut behind
        } else {
            &mut level
        };
        list.push(format!("`{name}`"));
    }
    let humans = |v: &[String]| if v.is_empty() { "no human".to_string() } else { format!("the humans {}", v.join(", ")) };
    Some(format!(
        "Read from the table: `{a}` is ahead of `{b}` (the 95% interval above 0) with {}; `{b}` is ahead (the interval \
         below 0) with {}; neither clearly (the interval holds 0) with {}.",
        humans(&ahead),
        humans(&behind),
        humans(&level)
    ))
}

/// `A − B = d [lo, hi]` with `human`, and which model that favours.
fn paired(output: &str, human: &str) -> Option<String> {
    let (a, b, table, column) = comparison(output)?;
    let (d, ci) = (table.cell(&[("human", human)], &column)?, table.cell(&[("human", human)], "95% CI")?);
    let (lo, hi) = interval(ci)?;
    let verdict = if hi < 0.0 {
        format!("`{b}` is ahead")
    } else if lo > 0.0 {
        format!("`{a}` is ahead")
    } else {
        "neither clearly".to_string()
    };
    Some(format!("with the `{human}` human, C of `{a}` − `{b}` = {d} {ci}: {verdict}"))
}

/// The overall C of two columns of the thesis's table 6.1 (`which`: 0 under
/// `block`, 1 under `none`).
fn thesis_all(output: &str, which: usize, columns: [&str; 2]) -> Option<[String; 2]> {
    let t = tables(output).into_iter().filter(|t| t.caption.starts_with("Table 6.1")).nth(which)?;
    let c = |col: &str| t.cell(&[("n", "all")], col).and_then(|cell| cell.split(' ').next()).map(str::to_string);
    Some([c(columns[0])?, c(columns[1])?])
}

/// The README's "Results at a glance", from the sections' outputs by name.
/// `None` when a table it reads is not there (a section renamed).
pub fn glance(output: impl Fn(&str) -> Option<String>) -> Option<String> {
    let (thesis, block, none, matrix) = (output("thesis")?, output("compare-block")?, output("compare-none")?, output("matrix")?);
    let cols = ["Replanning", "Goal-Predicting"];
    let [rb, gb] = thesis_all(&thesis, 0, cols)?;
    let [rn, gn] = thesis_all(&thesis, 1, cols)?;
    let m = tables(&matrix).into_iter().find(|t| t.header.contains(&"ai") && t.header.contains(&"C"))?;
    let c = |ai: &str, human: &str| m.cell(&[("n", "all"), ("ai", ai), ("human", human)], "C").map(str::to_string);
    let lines = [
        format!(
            "- **The thesis's table 6.1, all 350 levels**: Replanning C = {rb} and Goal-Predicting {gb} under our \
             collision rule; {rn} and {gn} in the thesis's world (`collisions = \"none\"`). The thesis's own values \
             per n are beside ours in `RESULTS.md`. `cobot bench`"
        ),
        format!(
            "- **In the thesis's world**, paired by level, {}. `cobot bench --compare replan,goal --collisions none`",
            paired(&none, "goal")?
        ),
        format!("- **Under our collision rule**, {}. `cobot bench --compare replan,goal`", paired(&block, "greedy")?),
        format!(
            "- **With the ideal partner** (the `joint` human), mean C: `joint` {}, `bayes` {}, `goal` {}, `replan` {}. \
             `cobot bench --matrix --models static,replan,goal,joint,bayes --deadline-ms 60000`",
            c("joint", "joint")?,
            c("bayes", "joint")?,
            c("goal", "joint")?,
            c("replan", "joint")?
        ),
    ];
    Some(lines.join("\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const COMPARE: &str = "cobot bench --compare: 3 levels; 1.0 s\n\n\
        | human | levels | replan − goal | 95% CI           | p      |\n\
        |-------|--------|---------------|------------------|--------|\n\
        | none  | 3      | +0.006        | [+0.005, +0.008] | 0.01   |\n\
        | goal  | 3      | -0.046        | [-0.062, -0.031] | 0.01   |\n\
        | joint | 3      | +0.006        | [-0.004, +0.016] | 0.2436 |\n";

    #[test]
    fn a_comparison_is_read_from_its_own_table() {
        let reading = comparison_reading(COMPARE).expect("a comparison");
        assert!(reading.contains("`replan` is ahead of `goal` (the 95% interval above 0) with the humans `none`;"), "{reading}");
        assert!(reading.contains("`goal` is ahead (the interval below 0) with the humans `goal`;"), "{reading}");
        assert!(reading.contains("neither clearly (the interval holds 0) with the humans `joint`."), "{reading}");
        assert_eq!(
            paired(COMPARE, "goal").as_deref(),
            Some("with the `goal` human, C of `replan` − `goal` = -0.046 [-0.062, -0.031]: `goal` is ahead")
        );
        assert_eq!(comparison_reading("| n | C |\n|---|---|\n| all | 0.5 |\n"), None);
    }

    #[test]
    fn tables_are_found_with_their_captions() {
        let out = "summary\n\nTable 6.1: collaboration\n\n| n | Replanning |\n|---|---|\n| all | 0.89±0.01 1.00 (-) |\n\nTable 6.2: time\n\n| n | Replanning |\n|---|---|\n| all | 3 ms |\n";
        let t = tables(out);
        assert_eq!(t.len(), 2);
        assert_eq!(t[1].caption, "Table 6.2: time");
        let m = tables("| n | ai | human | C |\n|---|---|---|---|\n| all | static | joint | 0.457 |\n| all | joint | joint | 1.000 |\n");
        assert_eq!(m[0].cell(&[("n", "all"), ("ai", "joint"), ("human", "joint")], "C"), Some("1.000"));
        assert_eq!(thesis_all(out, 0, ["Replanning", "Replanning"]), Some(["0.89±0.01".to_string(), "0.89±0.01".to_string()]));
    }
}
