//! The words and numbers the commands print alike.

/// C = T*/T as the listings print it, `-` when there is none.
pub fn show_c(c: Option<f64>) -> String {
    c.map_or("-".into(), |c| format!("{c:.3}"))
}
