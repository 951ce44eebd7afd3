//! The words and numbers the commands print alike.

/// C = T*/T as the listings print it, `-` when there is none.
pub fn show_c(c: Option<f64>) -> String {
    c.map_or("-".into(), |c| format!("{c:.3}"))
}

/// Aligned columns (`md` false) or a Markdown table.
pub fn render(header: &[String], rows: &[Vec<String>], md: bool) -> String {
    let mut width: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for r in rows {
        for (w, c) in width.iter_mut().zip(r) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| -> String {
        let padded: Vec<String> = cells.iter().zip(&width).map(|(c, w)| format!("{c:<w$}")).collect();
        if md { format!("| {} |", padded.join(" | ")) } else { padded.join("  ").trim_end().to_string() }
    };
    let mut out = line(header) + "\n";
    if md {
        out += &format!("|{}|\n", width.iter().map(|w| "-".repeat(w + 2)).collect::<Vec<_>>().join("|"));
    } else {
        out += &"-".repeat(width.iter().sum::<usize>() + 2 * (width.len() - 1));
        out += "\n";
    }
    for r in rows {
        out += &line(r);
        out += "\n";
    }
    out
}
