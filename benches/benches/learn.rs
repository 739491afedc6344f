//! `anticipate learn` throughput on a 10 million-row CSV file, as a ratio to the bare
//! parse of the same file with the csv crate (every record read, the same three fields
//! parsed to f64), timed in alternating rounds in one run (issue 4: target ≥ 50 %; issue 14:
//! ≥ 75 %). Also two bare parses at once against one (what the machine's two cores give when
//! both work, which bounds a pipeline of two threads), the CPU time of each of learn's two
//! threads (reading, learning) as a ratio to the bare parse's, `learn` with both threads on
//! one CPU (the sum of their work, whatever the host does with its second CPU), and the peak
//! memory after 1 and after 10 million rows: constant if streamed.
//!
//! Run: `cargo bench -p anticipate-benches --bench learn` (writes the file once, ~330 MB,
//! under target/bench-data).

use anticipate_benches::{compare, keep};
use anticipate_stream::input::{Columns, Format};
use anticipate_stream::session::{run_on, Options};
use std::io::Write;
use std::path::{Path, PathBuf};

fn data_file(rows: usize) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-data");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("learn-{rows}.csv"));
    if !path.exists() {
        let tmp = path.with_extension("tmp");
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp).unwrap());
        writeln!(w, "t,x,reward").unwrap();
        for i in 0..rows {
            let phase = (i * 5 + 250) % 1000;
            let x = if phase <= 500 { phase } else { 1000 - phase } as f64
                + ((i * 7919) % 100) as f64 * 0.01;
            let r = (-((x - 75.0) / 20.0).powi(2))
                .exp()
                .max((-((x - 425.0) / 20.0).powi(2)).exp());
            writeln!(w, "{:.2},{x:.2},{r:.6}", i as f64 * 0.01).unwrap();
        }
        w.flush().unwrap();
        drop(w);
        std::fs::rename(&tmp, &path).unwrap();
    }
    path
}

fn options() -> Options {
    let columns = Columns {
        sensation: vec!["x".into()],
        reward: "reward".into(),
        time: Some("t".into()),
    };
    Options {
        format: Some(Format::Csv),
        ..Options::new(columns)
    }
}

fn learn(path: &Path) {
    let file = std::fs::File::open(path).unwrap();
    let summary = run_on(
        &options(),
        "bench",
        Box::new(file),
        Box::new(std::io::sink()),
    )
    .unwrap();
    keep(summary);
}

fn bare_parse(path: &Path) {
    let mut reader =
        csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(std::io::BufReader::with_capacity(
                1 << 16,
                std::fs::File::open(path).unwrap(),
            ));
    let mut record = csv::ByteRecord::new();
    let mut sum = 0.0;
    while reader.read_byte_record(&mut record).unwrap() {
        for field in record.iter() {
            sum += std::str::from_utf8(field).unwrap().parse::<f64>().unwrap();
        }
    }
    keep(sum);
}

/// Our reader alone: the rows `learn` would see, without learning them.
fn reader_only(path: &Path) {
    use anticipate_stream::input::{CsvRows, Row, Rows};
    let file = std::io::BufReader::with_capacity(1 << 16, std::fs::File::open(path).unwrap());
    let mut rows = CsvRows::new(file, &options().columns).unwrap();
    let mut row = Row::default();
    let mut sum = 0.0;
    while rows.next_row(&mut row).unwrap() {
        sum += row.reward + row.sensation[0] + row.time.unwrap_or(0.0);
    }
    keep(sum);
}

/// Two bare parses of the file at once, one on each of two threads: what the machine's
/// two cores give when both work (shared caches, memory bandwidth, the host's scheduling of
/// its virtual CPUs). A pipeline of two threads can go no faster than this lets it.
fn two_bare_parses(path: &Path) {
    std::thread::scope(|s| {
        let other = s.spawn(|| bare_parse(path));
        bare_parse(path);
        other.join().unwrap();
    });
}

/// The flag on which this program runs `learn` once on the file that follows it, pinned to
/// one CPU, and exits: a process of its own, because `learn` asks how many CPUs it has once
/// per process.
const ONE_CPU: &str = "--learn-on-one-cpu";

/// `learn` on one CPU, in a process of its own: its two threads take turns, so its time is
/// the sum of their work, which is what a host with a second CPU to spare could split
/// between two. (Includes starting the process, a millisecond against seconds.)
fn learn_on_one_cpu(path: &Path) {
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .arg(ONE_CPU)
        .arg(path)
        .status()
        .unwrap();
    assert!(status.success(), "learn on one CPU: {status}");
}

/// Pins this process to the CPU it is running on (its threads to come inherit it).
fn pin_to_one_cpu() {
    // SAFETY: plain system calls on a zeroed, stack-owned CPU set.
    unsafe {
        let cpu = libc::sched_getcpu().max(0) as usize;
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        let done = libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
        assert_eq!(
            done,
            0,
            "sched_setaffinity: {}",
            std::io::Error::last_os_error()
        );
    }
    assert_eq!(
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        1,
        "pinned to one CPU"
    );
}

/// CPU time used so far (user + system, in clock ticks) by the process (`/proc/self/stat`)
/// or by the calling thread (`/proc/thread-self/stat`): fields 14 and 15 of proc(5).
fn cpu_ticks(of: &str) -> u64 {
    let text = std::fs::read_to_string(of).unwrap_or_default();
    // The name, in parentheses, may hold spaces: count fields after its closing one.
    let rest = text.rsplit_once(") ").map_or("", |(_, r)| r);
    let fields: Vec<u64> = rest
        .split_whitespace()
        .map(|f| f.parse().unwrap_or(0))
        .collect();
    fields.get(11).copied().unwrap_or(0) + fields.get(12).copied().unwrap_or(0)
}

/// The CPU time of each thread of `learn` against the bare parse's, in rounds: the reading
/// thread's (the process's less this one's) and the learning thread's (this one's). Each
/// includes the time the thread spent checking for a batch while it waited (it spins before
/// it sleeps), so neither is the work alone.
fn thread_cpu(path: &Path, rounds: usize) -> (f64, f64) {
    let (mut reading, mut learning) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let (p0, t0) = (
            cpu_ticks("/proc/self/stat"),
            cpu_ticks("/proc/thread-self/stat"),
        );
        learn(path);
        let (p1, t1) = (
            cpu_ticks("/proc/self/stat"),
            cpu_ticks("/proc/thread-self/stat"),
        );
        let b0 = cpu_ticks("/proc/thread-self/stat");
        bare_parse(path);
        let bare = (cpu_ticks("/proc/thread-self/stat") - b0).max(1) as f64;
        learning.push((t1 - t0) as f64 / bare);
        reading.push(((p1 - p0) - (t1 - t0)) as f64 / bare);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    (median(&mut reading), median(&mut learning))
}

fn peak_rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(at) = args.iter().position(|a| a == ONE_CPU) {
        pin_to_one_cpu();
        learn(Path::new(&args[at + 1]));
        return;
    }
    let quick = std::env::args().any(|a| a == "--quick" || a == "--test");
    let (rows, rounds) = if quick { (100_000, 3) } else { (10_000_000, 9) };
    let small = data_file(rows / 10);
    let big = data_file(rows);
    learn(&small);
    let rss_small = peak_rss_kib();
    let r = compare(
        "learn vs bare csv parse",
        rounds,
        1,
        |_| learn(&big),
        |_| bare_parse(&big),
    );
    let reader = compare(
        "our reader alone vs bare csv parse",
        rounds,
        1,
        |_| reader_only(&big),
        |_| bare_parse(&big),
    );
    let both = compare(
        "two bare parses at once vs one",
        rounds,
        1,
        |_| two_bare_parses(&big),
        |_| bare_parse(&big),
    );
    let one_cpu = compare(
        "learn on one CPU vs bare csv parse",
        rounds,
        1,
        |_| learn_on_one_cpu(&big),
        |_| bare_parse(&big),
    );
    let (reading, learning) = thread_cpu(&big, rounds);
    let rss_big = peak_rss_kib();
    let per_row = |ns: f64| ns / rows as f64;
    println!("| comparison | subject ns/row | bare parse ns/row | throughput, learn / bare (median) | p10–p90 |");
    println!("|---|---|---|---|---|");
    println!(
        "| {} rows: {} | {:.1} | {:.1} | {:.0} % | {:.0}–{:.0} % |",
        rows,
        r.name,
        per_row(r.subject_ns),
        per_row(r.baseline_ns),
        100.0 / r.median,
        100.0 / r.spread.1,
        100.0 / r.spread.0
    );
    println!(
        "| {} rows: {} | {:.1} | {:.1} | {:.0} % | {:.0}–{:.0} % |",
        rows,
        reader.name,
        per_row(reader.subject_ns),
        per_row(reader.baseline_ns),
        100.0 / reader.median,
        100.0 / reader.spread.1,
        100.0 / reader.spread.0
    );
    println!(
        "| {} rows: {} (time for both / time for one) | {:.1} | {:.1} | {:.0} % | {:.0}–{:.0} % |",
        rows,
        both.name,
        per_row(both.subject_ns),
        per_row(both.baseline_ns),
        100.0 / both.median,
        100.0 / both.spread.1,
        100.0 / both.spread.0
    );
    println!(
        "| {} rows: {} (both threads' work, one after the other) | {:.1} | {:.1} | {:.0} % | {:.0}–{:.0} % |",
        rows,
        one_cpu.name,
        per_row(one_cpu.subject_ns),
        per_row(one_cpu.baseline_ns),
        100.0 / one_cpu.median,
        100.0 / one_cpu.spread.1,
        100.0 / one_cpu.spread.0
    );
    println!();
    // Two threads share the work at best evenly: on two CPUs to themselves, learn takes at
    // least half of what it takes on one.
    println!(
        "bound on two CPUs that are both free, the work split evenly: {:.0} % of the bare parse ({:.2}× its time on one CPU; 75 % needs ≤ 2.67×)",
        200.0 / one_cpu.median,
        one_cpu.median,
    );
    // Not a bound on the wall clock: a thread waiting for a batch spins for a while
    // (session::SPIN), and that counts as its CPU time.
    println!(
        "CPU time of learn's threads / the bare parse's (medians of {rounds} rounds), waiting included: reading {:.2}, learning {:.2}",
        reading,
        learning,
    );
    println!("peak resident memory: {rss_small} KiB after {} rows, {rss_big} KiB after {rows} rows (both runs, the bare parse included)", rows / 10);
}
