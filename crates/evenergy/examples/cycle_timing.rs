//! Minimum and median time of one UDDS run of each built-in vehicle named on the command
//! line (default `iwm-aev iwm-aev-4wd`), over 80 rounds of 200 runs: the minimum is the
//! figure that compares two builds on a shared machine whose speed drifts (BENCHMARKS.md).
//!
//! ```sh
//! env -u RUST_BACKTRACE cargo run --release -p evenergy --example cycle_timing -- iwm-aev
//! ```

use evenergy::cycle::Cycle;
use evenergy::sim::{simulate_cycle, CycleOptions, Drive};
use evenergy::vehicle::load_vehicle;
use std::hint::black_box;
use std::time::Instant;

const ROUNDS: usize = 80;
const RUNS: usize = 200;

fn main() {
    let Some(udds) = Cycle::builtin("udds") else {
        eprintln!("built-in udds does not load");
        std::process::exit(1);
    };
    let mut names: Vec<String> = std::env::args().skip(1).collect();
    if names.is_empty() {
        names = vec!["iwm-aev".into(), "iwm-aev-4wd".into()];
    }
    for name in names {
        let vehicle = match load_vehicle(&name) {
            Ok(v) => v,
            Err(e) => {
                eprintln!("{name}: {e}");
                std::process::exit(1);
            }
        };
        let drive = Drive::new(&vehicle);
        let mut per_run_us: Vec<f64> = (0..ROUNDS)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..RUNS {
                    black_box(simulate_cycle(
                        &drive,
                        black_box(&udds),
                        CycleOptions::default(),
                        None,
                    ));
                }
                start.elapsed().as_secs_f64() * 1e6 / RUNS as f64
            })
            .collect();
        per_run_us.sort_by(f64::total_cmp);
        println!(
            "{name}: min {:.2} us, median {:.2} us ({ROUNDS} rounds of {RUNS} UDDS runs)",
            per_run_us[0],
            per_run_us[ROUNDS / 2]
        );
    }
}
