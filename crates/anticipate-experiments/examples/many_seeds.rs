//! `many` at its defaults on the comparison's tasks, over any range of seeds: the held-out
//! check of docs/comparison.md (seeds 11–50 were run once, after the typical reward's rule
//! was chosen on seeds 1–10).
//!
//!     cargo run --release -p anticipate-experiments --example many_seeds -- 11 40 corridor-7
//!
//! Arguments: the first seed, how many seeds, and optionally a task name (`robot`,
//! `corridor-4`, `corridor-7`, `arena`, `robot+N`, `arena+N`); every task up to D = 4 if
//! none. Per task: the seeds anticipated at the end (every bump within the tolerance, no
//! spurious read-out), the largest final error and the spurious read-outs summed.

use anticipate::ManyParams;
use anticipate_experiments::compare::{run_one, tasks, Setting};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: many_seeds FIRST_SEED SEEDS [TASK]";
    let first: u64 = args.first().ok_or(usage)?.parse()?;
    let seeds: u64 = args.get(1).ok_or(usage)?.parse()?;
    let only = args.get(2);
    let setting = Setting::Many(ManyParams::new());
    for task in tasks(4) {
        let name = task.to_string();
        if only.is_some_and(|t| *t != name) {
            continue;
        }
        let (mut clean, mut worst, mut spurious) = (0, 0.0_f64, 0);
        for seed in first..first + seeds {
            let m = run_one(&task, &setting, seed, 4000)?
                .result
                .map_err(|e| format!("{name}: {e:?}"))?;
            if m.error <= task.tolerance() && m.spurious == 0 {
                clean += 1;
            }
            worst = worst.max(m.error);
            spurious += m.spurious;
        }
        println!(
            "{name}: {clean}/{seeds} seeds from {first} anticipated at the end, largest error {worst:.1}, {spurious} spurious"
        );
    }
    Ok(())
}
