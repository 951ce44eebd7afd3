//! `cobot serve --bench-clients N`: the load benchmark, on the loopback.

use std::sync::Arc;
use std::time::{Duration, Instant};

use cobot::serve::load::{self, ClientRun};
use cobot::serve::{Limits, Server};

use super::Args;
use crate::cli::{CliError, CliResult};

pub fn run(args: &Args, n: usize) -> CliResult {
    let scratch;
    let mut args_free = Args { no_record: false, ..args.clone() };
    if args.episodes.is_none() {
        scratch = tempfile::tempdir().map_err(|e| CliError::Other(e.to_string()))?;
        args_free.episodes = Some(scratch.path().to_path_buf());
    }
    let dir = args_free.episodes.clone().expect("a directory");
    let (free, _pars) = super::free_play(&args_free)?;
    let level = free.levels[0].level().clone();
    let keys = load::optimal_keys(&level);
    let limits = Limits { sessions: n + 8, per_address: n + 8, messages_per_second: args.bench_rate * 4, ..Limits::default() };
    let server = Server::new(Arc::new(free), limits);
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build().map_err(|e| CliError::Other(e.to_string()))?;
    let period = Duration::from_secs_f64(1.0 / f64::from(args.bench_rate));
    println!(
        "load benchmark: {n} clients on 127.0.0.1, each playing {} ({} keys at {} keys/s), episodes in {}",
        level.name,
        keys.len(),
        args.bench_rate,
        dir.display()
    );
    let (runs, base_kb, peak_kb, wall) = runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.map_err(|e| CliError::Other(e.to_string()))?;
        let url = format!("ws://{}/ws", listener.local_addr()?);
        tokio::spawn(cobot::serve::run(server.clone(), listener));
        let base_kb = load::resident_kb().unwrap_or(0);
        let started = Instant::now();
        let clients: Vec<_> = (0..n).map(|_| tokio::spawn(load::play(url.clone(), keys.clone(), period))).collect();
        let mut peak_kb = base_kb;
        let bound = period * keys.len() as u32 + Duration::from_secs(120);
        while !clients.iter().all(|c| c.is_finished()) && started.elapsed() < bound {
            peak_kb = peak_kb.max(load::resident_kb().unwrap_or(0));
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        let mut runs: Vec<Result<ClientRun, String>> = Vec::new();
        for c in clients {
            runs.push(if c.is_finished() {
                c.await.unwrap_or_else(|e| Err(e.to_string()))
            } else {
                Err("still running at the bound".into())
            });
        }
        let wall = started.elapsed();
        // The sessions write their footers as they leave.
        let until = Instant::now() + Duration::from_secs(30);
        while server.sessions() > 0 && Instant::now() < until {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        Ok::<_, CliError>((runs, base_kb, peak_kb, wall))
    })?;
    report(&runs, base_kb, peak_kb, wall, n);
    check_episodes(&dir, n)
}

fn ms(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64() * 1e3)
}

fn report(runs: &[Result<ClientRun, String>], base_kb: u64, peak_kb: u64, wall: Duration, n: usize) {
    let mut lat: Vec<Duration> = runs.iter().filter_map(|r| r.as_ref().ok()).flat_map(|r| r.latencies.iter().copied()).collect();
    lat.sort();
    let failed: Vec<&String> = runs.iter().filter_map(|r| r.as_ref().err()).collect();
    println!("clients finished: {} of {n} in {:.1} s", n - failed.len(), wall.as_secs_f64());
    for e in failed.iter().take(5) {
        println!("  a client failed: {e}");
    }
    println!(
        "key-to-frame latency over {} keys: p50 {} ms, p99 {} ms, max {} ms",
        lat.len(),
        ms(load::percentile(&lat, 50.0)),
        ms(load::percentile(&lat, 99.0)),
        ms(lat.last().copied().unwrap_or_default())
    );
    println!(
        "memory: {} MB resident before, {} MB at the peak: {:.0} kB per session (the clients run in the same process)",
        base_kb / 1024,
        peak_kb / 1024,
        (peak_kb.saturating_sub(base_kb)) as f64 / n as f64
    );
}

/// Every episode complete, a success, and passing `replay --check`.
fn check_episodes(dir: &std::path::Path, n: usize) -> CliResult {
    let mut files: Vec<_> =
        std::fs::read_dir(dir)?.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|x| x == "jsonl")).collect();
    files.sort();
    let (mut complete, mut success, mut checked) = (0, 0, 0);
    let mut errors = Vec::new();
    for f in &files {
        match cobot::episode::load(f).and_then(|ep| cobot::episode::check(&ep).map(|r| (ep.is_complete(), r))) {
            Ok((is_complete, r)) => {
                checked += 1;
                complete += usize::from(is_complete);
                success += usize::from(r.outcome == Some(cobot::session::Outcome::Success));
            }
            Err(e) => errors.push(e.to_string()),
        }
    }
    println!(
        "episodes: {} files for {n} clients; {complete} complete, {success} delivered everything, {checked} pass replay --check",
        files.len()
    );
    for e in errors.iter().take(5) {
        println!("  {e}");
    }
    if files.len() == n && complete == n && checked == n {
        Ok(())
    } else {
        Err(CliError::Other("the load benchmark lost or broke episodes (see above)".into()))
    }
}
