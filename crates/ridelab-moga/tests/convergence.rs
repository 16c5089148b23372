//! Convergence against analytic fronts (pymoo's defaults, small budgets so the suite stays
//! fast in debug mode; the release-mode study at 100 × 250 is `examples/igd_study.rs`).
//!
//! Stated thresholds (IGD against a 1000-point sample of the true front, every seed must
//! pass):
//! * NSGA-II, pop 100 × 200 generations, seeds 1–3: IGD < 0.01 on ZDT1, ZDT2 and ZDT3;
//! * NSGA-III, default directions and population (92 for 3 objectives, 212 for 5), DTLZ2:
//!   IGD within 5 % of the IGD of the ideal answer (the reference directions projected
//!   onto the front: 0.0535 for 3 objectives, 0.1598 for 5) and mean distance to the front
//!   `mean |‖f‖ − 1|` below 0.01 after 100 generations (3 objectives, seeds 1–3), below
//!   0.02 after 200 generations (5 objectives, seeds 1–2);
//! * NSGA-III on DTLZ2 with objective `i` scaled by `10^i`: unscaled IGD within 10 % of the
//!   ideal answer's after 150 generations (seeds 1–2), which needs the normalisation;
//! * the `gamultiobj` preset (NSGA-II, Pareto fraction 0.35, so only 35 members on the
//!   front) on ZDT1: IGD < 0.02 at 100 × 200 (seeds 1–2).

use ridelab_moga::problems::by_name;
use ridelab_moga::refdirs::default_ref_dirs;
use ridelab_moga::{igd, Algorithm, Executor, HypervolumeSetting, Termination};

fn run(name: &str, m: usize, alg: Algorithm, gens: u64, seed: u64) -> Vec<Vec<f64>> {
    let p = by_name(name, m).unwrap();
    Executor::new(&p, alg)
        .seed(seed)
        .termination(Termination::generations(gens))
        .hypervolume(HypervolumeSetting::Off)
        .run()
        .unwrap()
        .pareto_objectives()
}

fn nsga2_zdt(name: &str) {
    let reference = by_name(name, 2).unwrap().pareto_front(1000);
    for seed in 1..=3 {
        let f = run(name, 2, Algorithm::nsga2(), 200, seed);
        let v = igd(&f, &reference);
        eprintln!("{name} seed {seed}: IGD {v:.5} ({} points)", f.len());
        assert!(v < 0.01, "{name} seed {seed}: IGD {v}");
    }
}

#[test]
fn nsga2_zdt1() {
    nsga2_zdt("zdt1");
}

#[test]
fn nsga2_zdt2() {
    nsga2_zdt("zdt2");
}

#[test]
fn nsga2_zdt3() {
    nsga2_zdt("zdt3");
}

fn nsga3_dtlz2(m: usize, gens: u64, seeds: u64, max_distance: f64) {
    let p = by_name("dtlz2", m).unwrap();
    let reference = p.pareto_front(1000);
    let ideal: Vec<Vec<f64>> = default_ref_dirs(m)
        .into_iter()
        .map(|w| {
            let n = w.iter().map(|v| v * v).sum::<f64>().sqrt();
            w.into_iter().map(|v| v / n).collect()
        })
        .collect();
    let floor = igd(&ideal, &reference);
    for seed in 1..=seeds {
        let f = run("dtlz2", m, Algorithm::nsga3(), gens, seed);
        let gd = f
            .iter()
            .map(|v| (v.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs())
            .sum::<f64>()
            / f.len() as f64;
        let v = igd(&f, &reference);
        eprintln!("dtlz2/{m} seed {seed}: IGD {v:.5} (ideal {floor:.5}), distance {gd:.5}");
        assert!(gd < max_distance, "distance to front {gd}");
        assert!(v < 1.05 * floor, "IGD {v} vs ideal {floor}");
    }
}

#[test]
fn nsga3_dtlz2_3_objectives() {
    nsga3_dtlz2(3, 100, 3, 0.01);
}

#[test]
fn nsga3_dtlz2_5_objectives() {
    nsga3_dtlz2(5, 200, 2, 0.02);
}

/// DTLZ2 with objective `i` scaled by `10^i` (Deb & Jain 2014, §VI-B): only a working
/// normalisation spreads NSGA-III's population over the whole (scaled) front.
struct ScaledDtlz2(ridelab_moga::problems::Dtlz);

impl ridelab_moga::ElementwiseProblem for ScaledDtlz2 {
    fn bounds(&self) -> &[(f64, f64)] {
        self.0.bounds()
    }
    fn n_obj(&self) -> usize {
        3
    }
    fn evaluate_one(&self, x: &[f64], out: &mut ridelab_moga::Evaluation) {
        self.0.evaluate_one(x, out);
        for (i, f) in out.objectives.iter_mut().enumerate() {
            *f *= 10f64.powi(i as i32);
        }
    }
}

#[test]
fn nsga3_normalisation_on_scaled_dtlz2() {
    use ridelab_moga::problems::{Dtlz, DtlzKind};
    let p = ScaledDtlz2(Dtlz::new(DtlzKind::Dtlz2, 3));
    let reference = Dtlz::new(DtlzKind::Dtlz2, 3).pareto_front(1000);
    let floor = 0.0535; // IGD of the 91 directions projected onto the front
    for seed in 1..=2 {
        let f: Vec<Vec<f64>> = Executor::new(&p, Algorithm::nsga3())
            .seed(seed)
            .termination(Termination::generations(150))
            .hypervolume(HypervolumeSetting::Off)
            .run()
            .unwrap()
            .pareto_objectives()
            .into_iter()
            .map(|v| {
                v.iter()
                    .enumerate()
                    .map(|(i, x)| x / 10f64.powi(i as i32))
                    .collect()
            })
            .collect();
        let v = igd(&f, &reference);
        eprintln!("scaled dtlz2 seed {seed}: IGD (unscaled) {v:.5}");
        assert!(v < 1.1 * floor, "IGD {v}");
    }
}

#[test]
fn gamultiobj_preset_converges_on_zdt1() {
    let reference = by_name("zdt1", 2).unwrap().pareto_front(1000);
    for seed in 1..=2 {
        let f = run("zdt1", 2, Algorithm::gamultiobj(), 200, seed);
        let v = igd(&f, &reference);
        eprintln!(
            "gamultiobj zdt1 seed {seed}: IGD {v:.5} ({} points)",
            f.len()
        );
        assert!(v < 0.02, "IGD {v}");
    }
}
