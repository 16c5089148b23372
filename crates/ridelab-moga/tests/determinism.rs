//! Determinism across thread counts, resume-equals-uninterrupted, non-finite evaluations,
//! termination reasons and configuration errors.

use ridelab_moga::problems::{by_name, Dtlz, DtlzKind, Zdt, ZdtKind};
use ridelab_moga::{
    Algorithm, Checkpoint, CheckpointWriter, ElementwiseProblem, Evaluation, Executor, Flow,
    GenerationView, HypervolumeSetting, MogaError, Nsga3, Observer, Parallel, Problem, RunResult,
    Termination, TerminationReason,
};
use std::time::Duration;

/// Two objectives, one constraint (x₁ ≥ 1), and a region (x₂ > 3) where the "simulation"
/// diverges to NaN, another (x₂ < −4) where a constraint is +∞.
struct Awkward {
    bounds: Vec<(f64, f64)>,
}

impl Awkward {
    fn new() -> Self {
        Awkward {
            bounds: vec![(-5.0, 5.0); 3],
        }
    }
}

impl ElementwiseProblem for Awkward {
    fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    fn n_obj(&self) -> usize {
        2
    }
    fn n_constr(&self) -> usize {
        1
    }
    fn evaluate_one(&self, x: &[f64], out: &mut Evaluation) {
        if x[1] > 3.0 {
            out.objectives = vec![f64::NAN, 1.0];
            out.constraints[0] = 0.0;
            return;
        }
        out.objectives[0] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
        out.objectives[1] = (x[0] - 2.0).powi(2) + x[1] * x[1] + x[2].abs();
        out.constraints[0] = if x[1] < -4.0 {
            f64::INFINITY
        } else {
            1.0 - x[0]
        };
    }
}

/// Bit-exact fingerprint of a run: population, counts and history without wall times.
fn fingerprint(r: &RunResult) -> String {
    let hist: Vec<_> = r
        .history
        .iter()
        .map(|h| {
            (
                h.generation,
                h.evaluations,
                h.front_size,
                h.n_feasible,
                h.hypervolume.map(f64::to_bits),
            )
        })
        .collect();
    format!(
        "{}|{}|{}|{:?}|{}",
        serde_json::to_string(&r.population).unwrap(),
        r.generations,
        r.evaluations,
        hist,
        serde_json::to_string(&r.checkpoint.rng).unwrap()
    )
}

fn run(problem: &dyn Problem, alg: &Algorithm, gens: u64, seed: u64) -> RunResult {
    Executor::new(problem, alg.clone())
        .seed(seed)
        .termination(Termination::generations(gens))
        .run()
        .unwrap()
}

#[test]
fn identical_for_any_thread_count() {
    let zdt = Zdt::new(ZdtKind::Zdt1);
    let one = fingerprint(&run(&Parallel::new(&zdt, 1), &Algorithm::nsga2(), 30, 7));
    for t in [2, 3] {
        assert_eq!(
            one,
            fingerprint(&run(&Parallel::new(&zdt, t), &Algorithm::nsga2(), 30, 7)),
            "threads {t}"
        );
    }
    // the plain (sequential) problem too
    assert_eq!(one, fingerprint(&run(&zdt, &Algorithm::nsga2(), 30, 7)));
    let dtlz = Dtlz::new(DtlzKind::Dtlz2, 3);
    let a = fingerprint(&run(&Parallel::new(&dtlz, 1), &Algorithm::nsga3(), 20, 3));
    let b = fingerprint(&run(&Parallel::new(&dtlz, 2), &Algorithm::nsga3(), 20, 3));
    assert_eq!(a, b);
    let awk = Awkward::new();
    let a = fingerprint(&run(&Parallel::new(&awk, 1), &Algorithm::nsga2(), 25, 5));
    let b = fingerprint(&run(&Parallel::new(&awk, 2), &Algorithm::nsga2(), 25, 5));
    assert_eq!(a, b);
    // and a different seed gives a different run
    assert_ne!(one, fingerprint(&run(&zdt, &Algorithm::nsga2(), 30, 8)));
}

/// Saves the checkpoint of one generation to a file, through the atomic writer.
struct SaveAt {
    generation: u64,
    path: std::path::PathBuf,
}

impl Observer for SaveAt {
    fn on_generation(&mut self, view: &GenerationView<'_>) -> Flow {
        if view.generation() == self.generation {
            view.checkpoint().save(&self.path).unwrap();
        }
        Flow::Continue
    }
}

fn resume_equals_uninterrupted(problem: &dyn Problem, alg: Algorithm, g: u64, total: u64) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.checkpoint.json");
    let mut saver = SaveAt {
        generation: g,
        path: path.clone(),
    };
    let full = Executor::new(problem, alg.clone())
        .seed(42)
        .termination(Termination::generations(total))
        .observer(&mut saver)
        .run()
        .unwrap();
    let cp = Checkpoint::load(&path).unwrap();
    assert_eq!(cp.generation, g);
    let resumed = Executor::resume(problem, cp)
        .unwrap()
        .termination(Termination::generations(total))
        .run()
        .unwrap();
    assert_eq!(fingerprint(&full), fingerprint(&resumed));
    assert_eq!(resumed.history.len() as u64, total);
    // no temporary files are left behind
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn resume_from_checkpoint_equals_uninterrupted_nsga2() {
    resume_equals_uninterrupted(&Zdt::new(ZdtKind::Zdt1), Algorithm::nsga2(), 13, 30);
    resume_equals_uninterrupted(&Awkward::new(), Algorithm::nsga2(), 1, 20);
    resume_equals_uninterrupted(&Awkward::new(), Algorithm::gamultiobj(), 7, 20);
}

#[test]
fn resume_from_checkpoint_equals_uninterrupted_nsga3() {
    resume_equals_uninterrupted(&Dtlz::new(DtlzKind::Dtlz2, 3), Algorithm::nsga3(), 9, 25);
    let small = Algorithm::Nsga3(Nsga3 {
        pop_size: Some(12),
        ref_dirs: ridelab_moga::RefDirs::DasDennis(10),
        ..Nsga3::default()
    });
    resume_equals_uninterrupted(&Awkward::new(), small, 5, 20);
}

#[test]
fn checkpoint_writer_and_resume_checks() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cp.json");
    let p = Zdt::new(ZdtKind::Zdt2);
    let mut w = CheckpointWriter::new(&path);
    let r = Executor::new(&p, Algorithm::nsga2())
        .seed(1)
        .termination(Termination::generations(5))
        .observer(&mut w)
        .run()
        .unwrap();
    assert!(w.error.is_none());
    let cp = Checkpoint::load(&path).unwrap();
    assert_eq!(cp.generation, 5);
    assert_eq!(
        serde_json::to_string(&cp.population).unwrap(),
        serde_json::to_string(&r.population).unwrap()
    );
    // a checkpoint of another problem is refused
    let other = Zdt::new(ZdtKind::Zdt4);
    assert!(matches!(
        Executor::resume(&other, cp.clone()),
        Err(MogaError::CheckpointMismatch(_))
    ));
    // resuming at the budget already reached stops at once with the same result
    let again = Executor::resume(&p, cp)
        .unwrap()
        .termination(Termination::generations(5))
        .run()
        .unwrap();
    assert_eq!(again.termination, TerminationReason::MaxGenerations);
    assert_eq!(fingerprint(&again), fingerprint(&r));
}

#[test]
fn non_finite_evaluations_are_infeasible_never_fatal() {
    let p = Awkward::new();
    let r = run(&p, &Algorithm::nsga2(), 40, 11);
    assert!(!r.pareto.is_empty());
    for m in &r.pareto {
        assert!(m.is_feasible() && m.objectives.iter().all(|v| v.is_finite()));
        assert!(m.x[0] >= 1.0 && m.x[1] <= 3.0);
    }
    // an all-NaN problem runs to the end with no feasible member
    struct AllNan(Vec<(f64, f64)>);
    impl ElementwiseProblem for AllNan {
        fn bounds(&self) -> &[(f64, f64)] {
            &self.0
        }
        fn n_obj(&self) -> usize {
            3
        }
        fn evaluate_one(&self, _x: &[f64], _out: &mut Evaluation) {}
    }
    let r = run(&AllNan(vec![(0.0, 1.0); 2]), &Algorithm::nsga3(), 3, 1);
    assert!(r.pareto.is_empty());
    assert_eq!(r.generations, 3);
    assert!(r.population.iter().all(|i| i.violation == f64::INFINITY));
    assert!(r.history.iter().all(|h| h.hypervolume.is_none()));
}

#[test]
fn termination_reasons() {
    let p = Zdt::new(ZdtKind::Zdt1);
    let r = Executor::new(&p, Algorithm::nsga2())
        .termination(Termination::generations(1000).max_evaluations(1050))
        .run()
        .unwrap();
    assert_eq!(
        (r.termination, r.evaluations, r.generations),
        (TerminationReason::MaxEvaluations, 1100, 11)
    );
    let r = Executor::new(&p, Algorithm::nsga2())
        .termination(Termination::generations(1000).max_time(Duration::ZERO))
        .run()
        .unwrap();
    assert_eq!(
        (r.termination, r.generations),
        (TerminationReason::MaxTime, 1)
    );
    // a problem whose front is reached at once: the hypervolume stalls
    let flat = by_name("dtlz2", 2).unwrap();
    let r = Executor::new(&flat, Algorithm::nsga2())
        .termination(Termination::generations(2000).hv_stall(10, 1e-3))
        .run()
        .unwrap();
    assert_eq!(r.termination, TerminationReason::HypervolumeStall);
    assert!(r.generations < 2000);
    struct StopAt(u64);
    impl Observer for StopAt {
        fn on_generation(&mut self, v: &GenerationView<'_>) -> Flow {
            if v.generation() >= self.0 {
                Flow::Stop
            } else {
                Flow::Continue
            }
        }
    }
    let mut stop = StopAt(4);
    let r = Executor::new(&p, Algorithm::nsga2())
        .termination(Termination::generations(100))
        .observer(&mut stop)
        .run()
        .unwrap();
    assert_eq!(
        (r.termination, r.generations),
        (TerminationReason::Observer, 4)
    );
}

#[test]
fn configuration_errors_are_typed() {
    let p = by_name("dtlz2", 5).unwrap();
    let small = Algorithm::Nsga3(Nsga3 {
        pop_size: Some(100),
        ..Nsga3::default()
    });
    let e = Executor::new(&p, small).run().unwrap_err();
    assert!(
        matches!(
            e,
            MogaError::PopulationTooSmall {
                pop_size: 100,
                n_ref_dirs: 210
            }
        ),
        "{e}"
    );
    let e = Executor::new(&p, Algorithm::nsga2())
        .termination(Termination::default())
        .run()
        .unwrap_err();
    assert!(matches!(e, MogaError::InvalidConfig(_)));
    let e = Executor::new(&p, Algorithm::nsga2())
        .hypervolume(HypervolumeSetting::Off)
        .termination(Termination::generations(5).hv_stall(3, 0.0))
        .run()
        .unwrap_err();
    assert!(matches!(e, MogaError::InvalidConfig(_)));
    struct BadBounds(Vec<(f64, f64)>);
    impl ElementwiseProblem for BadBounds {
        fn bounds(&self) -> &[(f64, f64)] {
            &self.0
        }
        fn n_obj(&self) -> usize {
            2
        }
        fn evaluate_one(&self, _x: &[f64], _out: &mut Evaluation) {}
    }
    let e = Executor::new(&BadBounds(vec![(1.0, 0.0)]), Algorithm::nsga2())
        .run()
        .unwrap_err();
    assert!(matches!(e, MogaError::InvalidProblem(_)));
    struct WrongShape(Vec<(f64, f64)>);
    impl ElementwiseProblem for WrongShape {
        fn bounds(&self) -> &[(f64, f64)] {
            &self.0
        }
        fn n_obj(&self) -> usize {
            2
        }
        fn evaluate_one(&self, _x: &[f64], out: &mut Evaluation) {
            out.objectives = vec![0.0];
        }
    }
    let e = Executor::new(&WrongShape(vec![(0.0, 1.0)]), Algorithm::nsga2())
        .run()
        .unwrap_err();
    assert!(matches!(
        e,
        MogaError::EvaluationShape {
            got_obj: 1,
            n_obj: 2,
            ..
        }
    ));
}

#[test]
fn exhausted_search_space_ends_the_run() {
    struct Fixed(Vec<(f64, f64)>);
    impl ElementwiseProblem for Fixed {
        fn bounds(&self) -> &[(f64, f64)] {
            &self.0
        }
        fn n_obj(&self) -> usize {
            2
        }
        fn evaluate_one(&self, x: &[f64], out: &mut Evaluation) {
            out.objectives = vec![x[0], -x[0]];
        }
    }
    let r = Executor::new(&Fixed(vec![(1.0, 1.0)]), Algorithm::nsga2())
        .termination(Termination::generations(10).max_evaluations(10_000))
        .run()
        .unwrap();
    assert_eq!(
        (r.termination, r.generations, r.evaluations),
        (TerminationReason::NoOffspring, 1, 100)
    );
    let row = r.history[0].csv_row();
    assert_eq!(
        row.split(',').count(),
        ridelab_moga::GenerationRecord::CSV_HEADER
            .split(',')
            .count()
    );
    assert!(row.starts_with("1,100,100,100,"), "{row}");
}

#[test]
fn background_checkpoint_writer_leaves_the_last_generation_and_resumes_exactly() {
    use ridelab_moga::BackgroundCheckpointWriter;
    let problem = Zdt::new(ZdtKind::Zdt1);
    let alg = Algorithm::nsga2();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cp.json");
    let mut w = BackgroundCheckpointWriter::new(&path);
    let part = Executor::new(&problem, alg.clone())
        .seed(3)
        .termination(Termination::generations(7))
        .observer(&mut w)
        .run()
        .unwrap();
    w.finish().unwrap();
    let cp = Checkpoint::load(&path).unwrap();
    assert_eq!(cp.generation, 7, "the file holds the last generation");
    assert_eq!(
        serde_json::to_string(&cp.population).unwrap(),
        serde_json::to_string(&part.checkpoint.population).unwrap()
    );
    let resumed = Executor::resume(&problem, cp)
        .unwrap()
        .termination(Termination::generations(12))
        .run()
        .unwrap();
    assert_eq!(
        fingerprint(&resumed),
        fingerprint(&run(&problem, &alg, 12, 3))
    );
    // an unwritable target stops the run and reports the error (writing as often as the
    // generations end, so that the first write fails early)
    let bad = dir.path().join("missing-folder").join("cp.json");
    let mut w = BackgroundCheckpointWriter::with_interval(&bad, std::time::Duration::ZERO);
    let r = Executor::new(&problem, alg)
        .seed(3)
        .termination(Termination::generations(500))
        .observer(&mut w)
        .run()
        .unwrap();
    assert!(r.generations < 500);
    assert!(w.finish().is_err());
}

/// Regression (issue 13, item 11): a checkpoint of format 1 (the generator in
/// `rand_chacha` 0.3's serde layout) or of an unknown newer format is refused with an error
/// that names the format, before the rest of the file is read.
#[test]
fn checkpoint_of_another_format_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cp.json");
    let p = Zdt::new(ZdtKind::Zdt1);
    let r = Executor::new(&p, Algorithm::nsga2())
        .seed(1)
        .termination(Termination::generations(2))
        .run()
        .unwrap();
    let json = r.checkpoint.to_json().unwrap();
    assert!(json.starts_with(&format!(
        "{{\"format\":{},",
        ridelab_moga::checkpoint::FORMAT
    )));
    // the generator is stored explicitly: algorithm, key, stream, word position
    assert!(
        json.contains(r#""rng":{"algorithm":"ChaCha8","key":""#),
        "{json}"
    );
    // the same run written by format 1
    let rng_at = json.find(r#""rng":"#).unwrap();
    let rng_end = rng_at + json[rng_at..].find('}').unwrap() + 1;
    let old = format!(
        "{{\"format\":1,{}\"rng\":{{\"seed\":[1,2,3],\"stream\":0,\"word_pos\":1}}{}",
        &json[json.find(',').unwrap() + 1..rng_at],
        &json[rng_end..]
    );
    std::fs::write(&path, &old).unwrap();
    match Checkpoint::load(&path) {
        Err(e @ MogaError::CheckpointFormat { found: 1, .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("format 1") && msg.contains("older version"),
                "{msg}"
            );
            assert!(msg.contains("cp.json"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
    assert!(Checkpoint::from_json(&old)
        .unwrap_err()
        .to_string()
        .contains("format 1 was written by an older version"));
    let newer = json.replacen(
        &format!("\"format\":{}", ridelab_moga::checkpoint::FORMAT),
        "\"format\":99",
        1,
    );
    std::fs::write(&path, &newer).unwrap();
    assert!(matches!(
        Checkpoint::load(&path),
        Err(MogaError::CheckpointFormat { found: 99, .. })
    ));
    // and the current format still loads
    std::fs::write(&path, &json).unwrap();
    assert_eq!(Checkpoint::load(&path).unwrap().generation, 2);
}

/// Regression (issue 13, item 7): a checkpoint whose elapsed time is not a duration (edited
/// or corrupt) is refused, never a panic in `Duration::from_secs_f64`.
#[test]
fn checkpoint_with_an_impossible_elapsed_time_is_refused() {
    let p = Zdt::new(ZdtKind::Zdt1);
    let r = Executor::new(&p, Algorithm::nsga2())
        .seed(1)
        .termination(Termination::generations(2))
        .run()
        .unwrap();
    for bad in [f64::NAN, -1.0, 1e20, f64::INFINITY] {
        let mut cp = r.checkpoint.clone();
        cp.elapsed_s = bad;
        match Executor::resume(&p, cp) {
            Err(MogaError::CheckpointMismatch(m)) => assert!(m.contains("elapsed"), "{m}"),
            Err(e) => panic!("{bad}: {e}"),
            Ok(_) => panic!("{bad}: accepted"),
        }
    }
}

/// Above `EXACT_MAX_OBJECTIVES` objectives the history's hypervolume is the Monte Carlo
/// estimate of the normalised front, and the search is the same as without it.
#[test]
fn many_objectives_get_an_estimated_hypervolume() {
    let m = ridelab_moga::HypervolumeSetting::EXACT_MAX_OBJECTIVES + 2;
    let p = Dtlz::new(DtlzKind::Dtlz2, m);
    let run = |hv| {
        Executor::new(&p, Algorithm::nsga2())
            .seed(4)
            .hypervolume(hv)
            .termination(Termination::generations(3))
            .run()
            .unwrap()
    };
    let with = run(ridelab_moga::HypervolumeSetting::Normalized);
    let without = run(ridelab_moga::HypervolumeSetting::Off);
    assert_eq!(
        serde_json::to_string(&with.population).unwrap(),
        serde_json::to_string(&without.population).unwrap()
    );
    let n = with.checkpoint.hv_normalization.clone().unwrap();
    let front: Vec<&[f64]> = with
        .pareto
        .iter()
        .map(|i| i.objectives.as_slice())
        .collect();
    let pts: Vec<Vec<f64>> = front.iter().map(|f| n.normalize(f)).collect();
    let expect = ridelab_moga::hypervolume_estimate(
        &pts,
        &vec![ridelab_moga::HvNormalization::REFERENCE; m],
        ridelab_moga::HypervolumeSetting::ESTIMATE_SAMPLES,
        ridelab_moga::HypervolumeSetting::ESTIMATE_SEED,
    );
    assert_eq!(with.history.last().unwrap().hypervolume, Some(expect));
    assert!(expect > 0.0);
}

/// Deferring the history's hypervolume to the next generation's evaluation changes
/// nothing in the result; observers see each value one generation late; a checkpoint
/// they take (its last value missing) resumes to the uninterrupted run, the value filled.
#[test]
fn deferred_hypervolume_gives_the_same_run_and_resumes_exactly() {
    struct Keep(Vec<Option<f64>>, Option<Checkpoint>);
    impl Observer for Keep {
        fn on_generation(&mut self, v: &GenerationView<'_>) -> Flow {
            self.0.push(v.record().hypervolume);
            if v.generation() == 9 {
                self.1 = Some(v.checkpoint());
            }
            Flow::Continue
        }
    }
    let problem = Dtlz::new(DtlzKind::Dtlz2, 3);
    let alg = Algorithm::nsga2();
    let plain = run(&problem, &alg, 15, 5);
    let mut keep = Keep(Vec::new(), None);
    let deferred = Executor::new(&problem, alg.clone())
        .seed(5)
        .termination(Termination::generations(15))
        .defer_hypervolume(true)
        .observer(&mut keep)
        .run()
        .unwrap();
    assert_eq!(fingerprint(&deferred), fingerprint(&plain));
    assert!(plain.history.iter().all(|r| r.hypervolume.is_some()));
    // each observer call saw the record before its hypervolume was computed
    assert!(keep.0.iter().all(|h| h.is_none()), "{:?}", keep.0);
    let cp = keep.1.unwrap();
    assert_eq!(cp.history.last().unwrap().hypervolume, None);
    let resumed = Executor::resume(&problem, cp)
        .unwrap()
        .termination(Termination::generations(15))
        .run()
        .unwrap();
    assert_eq!(fingerprint(&resumed), fingerprint(&plain));
}
