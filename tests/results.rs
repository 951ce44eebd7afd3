//! `assets/RESULTS.md` says what the commands print today: `cobot results
//! --check` runs its deterministic tables again (seeded, no deadline, `mcts`
//! on fixed simulations) and fails, naming the command that regenerates the
//! file, when a figure differs. About a minute of processor time.

mod common;

#[test]
fn results_md_is_what_the_benchmark_prints() {
    let out = common::cobot(&["results", "--check"]);
    assert!(out.status.success(), "{}{}", common::stdout(&out), common::stderr(&out));
}
