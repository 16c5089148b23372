//! The tuning problem's simulation workers (kept between generations) give the
//! candidates' objectives bit for bit as one thread does, call after call, and a call
//! made while another is running (two threads sharing the problem) gets the same.

use ridelab_moga::{Evaluation, Problem};
use ridelab_study::scenario::{ControllerKind, Scenario};
use ridelab_study::tune::TuningProblem;

fn candidates(n: usize, shift: f64) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            let t = i as f64 / n as f64;
            vec![0.2 + 9.5 * t, 50.0 * ((t * 7.0 + shift) % 1.0)]
        })
        .collect()
}

fn evaluate(p: &TuningProblem, xs: &[Vec<f64>]) -> Vec<Vec<u64>> {
    let mut out = vec![Evaluation::unset(p.n_obj(), p.n_constr()); xs.len()];
    p.evaluate(xs, &mut out);
    out.iter()
        .map(|e| e.objectives.iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn workers_give_one_threads_bits_call_after_call_and_concurrently() {
    let s = Scenario::paper();
    let one = TuningProblem::new(&s, ControllerKind::Hosmc, 1).unwrap();
    let two = TuningProblem::new(&s, ControllerKind::Hosmc, 2).unwrap();
    // several calls: the workers are kept and reused
    for (n, shift) in [(37, 0.0), (100, 0.3), (5, 0.7), (64, 0.1)] {
        let xs = candidates(n, shift);
        assert_eq!(evaluate(&two, &xs), evaluate(&one, &xs), "{n} candidates");
    }
    // two callers at once on the same problem
    let (a, b) = (candidates(50, 0.2), candidates(70, 0.9));
    let (ra, rb) = std::thread::scope(|sc| {
        let ha = sc.spawn(|| evaluate(&two, &a));
        let hb = sc.spawn(|| evaluate(&two, &b));
        (ha.join().unwrap(), hb.join().unwrap())
    });
    assert_eq!(ra, evaluate(&one, &a));
    assert_eq!(rb, evaluate(&one, &b));
}
