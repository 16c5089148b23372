//! The genetic algorithm's serial work per generation of a 5-objective tuning run
//! (population 100): the non-dominated sort of parents and offspring (200 points) and
//! the exact hypervolume of a 100-point front.
//!
//!     cargo bench -p ridelab-moga --bench engine
use criterion::{criterion_group, criterion_main, Criterion};
use ridelab_moga::dominance::non_dominated_sort;
use ridelab_moga::{hypervolume, HypervolumeTerms};
use std::hint::black_box;

/// `n` points in 5 objectives: about half on a curved front (mutually non-dominated),
/// the rest pushed behind it (dominated, in several layers).
fn points(n: usize, seed: u64) -> Vec<Vec<f64>> {
    // xorshift64*: uniform in (0, 1]
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        ((state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    };
    (0..n)
        .map(|i| {
            let p: Vec<f64> = (0..5).map(|_| uniform() + 1e-3).collect();
            let norm = p.iter().map(|v| v * v).sum::<f64>().sqrt();
            let behind = if i % 2 == 0 {
                1.0
            } else {
                1.0 + 0.3 * uniform()
            };
            p.iter().map(|v| v / norm * behind).collect()
        })
        .collect()
}

fn engine(c: &mut Criterion) {
    let merged = points(200, 1);
    c.bench_function("non_dominated_sort 200 x 5", |b| {
        b.iter(|| non_dominated_sort(black_box(&merged)))
    });
    let front: Vec<Vec<f64>> = points(200, 2).into_iter().step_by(2).collect();
    let r = vec![1.1; 5];
    c.bench_function("hypervolume 100 x 5", |b| {
        b.iter(|| hypervolume(black_box(&front), &r))
    });
    c.bench_function("hypervolume terms set-up 100 x 5", |b| {
        b.iter(|| HypervolumeTerms::new(black_box(&front), &r))
    });
}

criterion_group!(benches, engine);
criterion_main!(benches);
