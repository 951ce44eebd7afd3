use cobot::generate::problem_set;
use cobot::solver::Solver;
use std::time::Instant;
fn main() {
    for n in 2..=8 {
        let set = problem_set(5, 5, n..=n, 50, 2023).unwrap();
        let mut times = vec![];
        let mut tot = 0;
        for (_, l) in &set {
            let t = Instant::now();
            let s = Solver::new(l);
            let p = s.joint_optimum();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            tot += p.cost();
        }
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!("n={n} median {:.3} ms max {:.3} ms meanT {:.1}", times[25], times[49], tot as f64 / 50.0);
    }
}
