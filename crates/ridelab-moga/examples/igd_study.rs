//! IGD study and engine timings (run in release mode):
//!
//! ```text
//! cargo run --release -p ridelab-moga --example igd_study
//! ```
//!
//! Prints, for NSGA-II on ZDT1–3 and NSGA-II / NSGA-III on DTLZ2 (3 objectives), the
//! median IGD over seeds 1–5 at population 100 × 250 generations, against a 1000-point
//! sample of the true front; NSGA-III on DTLZ2 with 5 objectives (pop 212) and NSGA-II
//! on it at pop 100 (the shape of a ridelab tuning run); the engine's
//! time per generation excluding evaluation (with and without the per-generation
//! hypervolume); and the exact hypervolume's cost on fronts of 100–200 points in 2–5
//! objectives.
//!
//! Arguments: `[generations] [seeds] [problem prefix]` (defaults 250, 5, all), or `hv`
//! for the hypervolume timing alone.

use ridelab_moga::problems::{by_name, TestProblem};
use ridelab_moga::{
    hypervolume, igd, igd_plus, Algorithm, Executor, HypervolumeSetting, Nsga3, Termination,
};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

struct Row {
    igd: f64,
    igd_plus: f64,
    engine_ms_per_gen: f64,
    front: usize,
}

fn run(
    p: &TestProblem,
    alg: &Algorithm,
    gens: u64,
    seed: u64,
    hv: HypervolumeSetting,
    reference: &[Vec<f64>],
) -> Row {
    let r = Executor::new(p, alg.clone())
        .seed(seed)
        .termination(Termination::generations(gens))
        .hypervolume(hv)
        .run()
        .expect("run");
    let f = r.pareto_objectives();
    let engine = r.elapsed.as_secs_f64() - r.evaluation_time.as_secs_f64();
    Row {
        igd: igd(&f, reference),
        igd_plus: igd_plus(&f, reference),
        engine_ms_per_gen: 1e3 * engine / gens as f64,
        front: f.len(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("hv") {
        hv_timing(201);
        return;
    }
    let gens: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(250);
    let seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    println!("IGD / IGD+ medians over seeds 1..={seeds}, {gens} generations; reference front 1000 points");
    println!(
        "{:<8} {:<7} {:>5} {:>10} {:>10} {:>6} {:>14} {:>14}",
        "problem", "alg", "pop", "IGD", "IGD+", "front", "ms/gen (hv)", "ms/gen (no hv)"
    );
    let nsga3_100 = Algorithm::Nsga3(Nsga3 {
        pop_size: Some(100),
        ..Nsga3::default()
    });
    let cases: Vec<(&str, usize, Algorithm)> = vec![
        ("zdt1", 2, Algorithm::nsga2()),
        ("zdt2", 2, Algorithm::nsga2()),
        ("zdt3", 2, Algorithm::nsga2()),
        ("dtlz2", 3, Algorithm::nsga2()),
        ("dtlz2", 3, nsga3_100),
        ("dtlz2", 5, Algorithm::nsga3()),
        // the shape of ridelab's tuning runs: NSGA-II, pop 100, five objectives
        ("dtlz2", 5, Algorithm::nsga2()),
    ];
    let only = args.get(3).cloned().unwrap_or_default();
    for (name, m, alg) in cases {
        if !name.starts_with(only.as_str()) {
            continue;
        }
        let p = by_name(name, m).unwrap();
        let reference = p.pareto_front(1000);
        let mut rows = Vec::new();
        let mut no_hv = Vec::new();
        for seed in 1..=seeds {
            rows.push(run(
                &p,
                &alg,
                gens,
                seed,
                HypervolumeSetting::Normalized,
                &reference,
            ));
            no_hv.push(
                run(&p, &alg, gens, seed, HypervolumeSetting::Off, &reference).engine_ms_per_gen,
            );
        }
        let pop = match &alg {
            Algorithm::Nsga2(a) => a.pop_size,
            Algorithm::Nsga3(a) => a
                .pop_size
                .unwrap_or(ridelab_moga::refdirs::default_ref_dirs(m).len().div_ceil(4) * 4),
        };
        println!(
            "{:<8} {:<7} {:>5} {:>10.5} {:>10.5} {:>6.0} {:>14.3} {:>14.3}",
            format!("{name}/{m}"),
            alg.name(),
            pop,
            median(rows.iter().map(|r| r.igd).collect()),
            median(rows.iter().map(|r| r.igd_plus).collect()),
            median(rows.iter().map(|r| r.front as f64).collect()),
            median(rows.iter().map(|r| r.engine_ms_per_gen).collect()),
            median(no_hv),
        );
    }

    hv_timing(21);
}

fn hv_timing(reps: usize) {
    println!("\nexact hypervolume (WFG), median of {reps} repetitions, points on the unit sphere's positive orthant");
    println!("{:>3} {:>5} {:>12}", "m", "n", "time [ms]");
    for m in [2usize, 3, 4, 5] {
        for n in [100usize, 200] {
            let pts = sphere_points(n, m, 7);
            let mut times = Vec::new();
            let mut v = 0.0;
            for _ in 0..reps {
                let t = Instant::now();
                v = hypervolume(&pts, &vec![1.1; m]);
                times.push(t.elapsed().as_secs_f64() * 1e3);
            }
            assert!(v > 0.0);
            println!("{m:>3} {n:>5} {:>12.4}", median(times));
        }
    }
}

/// `n` pseudo-random points on the positive orthant of the unit sphere (mutually
/// non-dominated), from a simple LCG so the example needs no extra dependency.
fn sphere_points(n: usize, m: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut s = seed;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    };
    (0..n)
        .map(|_| {
            let v: Vec<f64> = (0..m).map(|_| next() + 1e-9).collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            v.into_iter().map(|x| x / norm).collect()
        })
        .collect()
}
