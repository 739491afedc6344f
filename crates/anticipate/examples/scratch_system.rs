// Scratch, not committed: the paper's system on the update bench's sweep.
use anticipate::Params;
use std::time::Instant;
const N: usize = 4096;
fn main() {
    let d: Vec<(f64, f64)> = (0..N)
        .map(|i| {
            let phase = (i * 5) % 1000;
            let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
            let r = (-((s - 75.0) / 20.0).powi(2))
                .exp()
                .max((-((s - 425.0) / 20.0).powi(2)).exp());
            let wobble = ((i * 2654435761) % 1000) as f64 * 1e-5;
            (s, r * 0.5 + wobble)
        })
        .collect();
    let file = std::env::var("ROWS").ok();
    let rows: Vec<(f64, f64, f64)> = match &file {
        Some(f) => {
            let text = std::fs::read_to_string(f).unwrap();
            let mut prev = None;
            let mut out = Vec::new();
            for line in text.lines().skip(1).take(1_000_000) {
                let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
                let dt = match prev {
                    Some(p) => v[0] - p,
                    None => 1.0,
                };
                prev = Some(v[0]);
                out.push((
                    v[1],
                    v[2] * std::env::var("RSCALE")
                        .map(|x| x.parse().unwrap())
                        .unwrap_or(1.0),
                    if std::env::var_os("DT1").is_some() {
                        1.0
                    } else {
                        dt
                    },
                ));
            }
            out
        }
        None => d.iter().map(|&(s, r)| (s, r, 1.0)).collect(),
    };
    let reps: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(5000);
    let mut a = Params::new().build::<f64, _>([0.0]).unwrap();
    let mut sum = 0.0;
    for round in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            for &(s, r, dt) in &rows {
                a.update_dt(&[s], r, dt).unwrap();
            }
        }
        sum += a.desired()[0] + a.desired_max()[0] + a.avoided_min()[0];
        let ns = t.elapsed().as_nanos() as f64 / (reps * rows.len()) as f64;
        println!("round {round}: {ns:.2} ns/update");
    }
    println!("{sum}");
}
