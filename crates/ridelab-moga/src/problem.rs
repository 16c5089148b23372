//! The problem vocabulary: what the algorithms optimise.
//!
//! A problem has `n` decision variables `x ∈ [l, u] ⊂ ℝⁿ` (box bounds on every variable),
//! `m ≥ 1` objectives `f(x) ∈ ℝᵐ`, all **minimised**, and `q ≥ 0` inequality constraints
//! `g(x) ∈ ℝ^q`, feasible when `gⱼ(x) ≤ 0` for every `j` (pymoo's convention).
//!
//! # Constraint violation
//!
//! The algorithms see a candidate's constraints only through its total violation
//!
//! ```text
//! CV(x) = Σⱼ max(0, gⱼ(x))            (Deb 2000, eq. 8, unweighted as pymoo)
//! CV(x) = +∞  if any fⱼ(x) or gⱼ(x) is NaN or ±∞
//! ```
//!
//! so a candidate whose evaluation diverges (a simulation blowing up, a NaN) is simply the
//! worst kind of infeasible and never aborts the run. Candidates with equal violation
//! (in particular all the non-finite ones) keep their population order, so the ordering is
//! deterministic.
//!
//! # Batches and threads
//!
//! [`Problem::evaluate`] receives a whole batch (one generation's offspring), so an
//! implementation may parallelise, vectorise or batch its evaluations. For the common case
//! of a pure per-candidate function, implement [`ElementwiseProblem`] and wrap it in
//! [`Parallel`], which splits the batch into contiguous chunks over `T` scoped threads and
//! writes each result at its candidate's index: the output is identical for any `T`.

/// The objectives and constraints of one candidate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluation {
    /// `f(x)`, minimised; length [`Problem::n_obj`].
    pub objectives: Vec<f64>,
    /// `g(x)`, feasible when every entry is `≤ 0`; length [`Problem::n_constr`].
    pub constraints: Vec<f64>,
}

impl Evaluation {
    /// An evaluation with `n_obj` objectives and `n_constr` constraints, all `NaN`
    /// (so a problem that forgets to write a value produces an infeasible candidate).
    pub fn unset(n_obj: usize, n_constr: usize) -> Self {
        Evaluation {
            objectives: vec![f64::NAN; n_obj],
            constraints: vec![f64::NAN; n_constr],
        }
    }

    /// The total constraint violation `CV` (see the module docs): `+∞` when any value is
    /// non-finite, else the sum of the positive parts of the constraints.
    pub fn violation(&self) -> f64 {
        violation(&self.objectives, &self.constraints)
    }
}

/// `CV` of an objective and constraint vector (see the module docs).
pub fn violation(objectives: &[f64], constraints: &[f64]) -> f64 {
    if objectives.iter().chain(constraints).any(|v| !v.is_finite()) {
        return f64::INFINITY;
    }
    constraints.iter().map(|g| g.max(0.0)).sum()
}

/// A job of the engine's handed to [`Problem::evaluate_beside`]: it keeps its result
/// itself (in a cell it shares with the engine) and may run on any thread.
pub type BesideJob = Box<dyn FnOnce() + Send>;

/// A multi-objective minimisation problem evaluated a batch at a time.
///
/// `Sync` so that an implementation (or the [`Parallel`] adapter) may share `&self` across
/// threads. Evaluations must be **pure**: the same `x` always gives the same result,
/// whatever the batch it arrives in, or determinism across thread counts and resumption
/// is lost.
pub trait Problem: Sync {
    /// Box bounds `(lower, upper)` of every variable, `lower ≤ upper`, both finite.
    fn bounds(&self) -> &[(f64, f64)];
    /// Number of decision variables `n` (defaults to the number of bounds).
    fn n_var(&self) -> usize {
        self.bounds().len()
    }
    /// Number of objectives `m ≥ 1`.
    fn n_obj(&self) -> usize;
    /// Number of inequality constraints `q` (default 0).
    fn n_constr(&self) -> usize {
        0
    }
    /// Evaluate `xs[i]` into `out[i]` for every `i`. `out` has the same length as `xs`;
    /// each entry arrives sized `n_obj`/`n_constr` and filled with `NaN`.
    fn evaluate(&self, xs: &[Vec<f64>], out: &mut [Evaluation]);
    /// [`Problem::evaluate`], also running every job of `beside` (work of the engine's
    /// that does not depend on this batch) exactly once, on any thread, before it
    /// returns: a problem that spreads the batch over threads may hand them to whichever
    /// thread is free. The default runs them after the batch, in order.
    fn evaluate_beside(&self, xs: &[Vec<f64>], out: &mut [Evaluation], beside: Vec<BesideJob>) {
        self.evaluate(xs, out);
        beside.into_iter().for_each(|job| job());
    }
    /// Variable names for reports; default `x1 … xn`.
    fn var_names(&self) -> Vec<String> {
        (1..=self.n_var()).map(|i| format!("x{i}")).collect()
    }
    /// Objective names for reports; default `f1 … fm`.
    fn obj_names(&self) -> Vec<String> {
        (1..=self.n_obj()).map(|i| format!("f{i}")).collect()
    }
}

/// A problem defined one candidate at a time; see [`Parallel`] for the batch adapter.
pub trait ElementwiseProblem: Sync {
    /// As [`Problem::bounds`].
    fn bounds(&self) -> &[(f64, f64)];
    /// As [`Problem::n_obj`].
    fn n_obj(&self) -> usize;
    /// As [`Problem::n_constr`].
    fn n_constr(&self) -> usize {
        0
    }
    /// Evaluate one candidate `x` into `out` (pre-sized, filled with `NaN`).
    fn evaluate_one(&self, x: &[f64], out: &mut Evaluation);
    /// As [`Problem::var_names`].
    fn var_names(&self) -> Vec<String> {
        (1..=self.bounds().len()).map(|i| format!("x{i}")).collect()
    }
    /// As [`Problem::obj_names`].
    fn obj_names(&self) -> Vec<String> {
        (1..=self.n_obj()).map(|i| format!("f{i}")).collect()
    }
}

/// Evaluates an [`ElementwiseProblem`]'s batches on `threads` scoped threads
/// (`std::thread::scope`).
///
/// The batch of `N` candidates is cut into `T = min(threads, N)` contiguous chunks of
/// `⌈N/T⌉`; chunk `c` is evaluated by thread `c` into the matching slice of the output, so
/// every result lands at its candidate's index and the outcome does not depend on `T`
/// or on scheduling. With `threads ≤ 1` everything runs on the calling thread.
#[derive(Debug, Clone)]
pub struct Parallel<P> {
    /// The wrapped problem.
    pub inner: P,
    /// Number of threads (`0` and `1` both mean the calling thread only).
    pub threads: usize,
}

impl<P: ElementwiseProblem> Parallel<P> {
    /// Wrap `inner`, evaluating on `threads` threads.
    pub fn new(inner: P, threads: usize) -> Self {
        Parallel { inner, threads }
    }
}

impl<P: ElementwiseProblem> Problem for Parallel<P> {
    fn bounds(&self) -> &[(f64, f64)] {
        self.inner.bounds()
    }
    fn n_obj(&self) -> usize {
        self.inner.n_obj()
    }
    fn n_constr(&self) -> usize {
        self.inner.n_constr()
    }
    fn evaluate(&self, xs: &[Vec<f64>], out: &mut [Evaluation]) {
        let n = xs.len();
        let t = self.threads.max(1).min(n.max(1));
        if t <= 1 {
            for (x, o) in xs.iter().zip(out.iter_mut()) {
                self.inner.evaluate_one(x, o);
            }
            return;
        }
        let chunk = n.div_ceil(t);
        let inner = &self.inner;
        std::thread::scope(|s| {
            for (xc, oc) in xs.chunks(chunk).zip(out.chunks_mut(chunk)) {
                s.spawn(move || {
                    for (x, o) in xc.iter().zip(oc.iter_mut()) {
                        inner.evaluate_one(x, o);
                    }
                });
            }
        });
    }
    fn var_names(&self) -> Vec<String> {
        self.inner.var_names()
    }
    fn obj_names(&self) -> Vec<String> {
        self.inner.obj_names()
    }
}

/// Every [`ElementwiseProblem`] is also a [`Problem`], evaluated sequentially on the
/// calling thread (wrap it in [`Parallel`] for threads).
impl<P: ElementwiseProblem + ?Sized> Problem for P {
    fn bounds(&self) -> &[(f64, f64)] {
        ElementwiseProblem::bounds(self)
    }
    fn n_obj(&self) -> usize {
        ElementwiseProblem::n_obj(self)
    }
    fn n_constr(&self) -> usize {
        ElementwiseProblem::n_constr(self)
    }
    fn evaluate(&self, xs: &[Vec<f64>], out: &mut [Evaluation]) {
        for (x, o) in xs.iter().zip(out.iter_mut()) {
            self.evaluate_one(x, o);
        }
    }
    fn var_names(&self) -> Vec<String> {
        ElementwiseProblem::var_names(self)
    }
    fn obj_names(&self) -> Vec<String> {
        ElementwiseProblem::obj_names(self)
    }
}

/// A reference to an elementwise problem is one too (so `Parallel::new(&p, t)` works).
impl<P: ElementwiseProblem + ?Sized> ElementwiseProblem for &P {
    fn bounds(&self) -> &[(f64, f64)] {
        (**self).bounds()
    }
    fn n_obj(&self) -> usize {
        (**self).n_obj()
    }
    fn n_constr(&self) -> usize {
        (**self).n_constr()
    }
    fn evaluate_one(&self, x: &[f64], out: &mut Evaluation) {
        (**self).evaluate_one(x, out)
    }
    fn var_names(&self) -> Vec<String> {
        (**self).var_names()
    }
    fn obj_names(&self) -> Vec<String> {
        (**self).obj_names()
    }
}

/// Check that a problem's description can be run.
pub(crate) fn validate(problem: &dyn Problem) -> Result<(), crate::MogaError> {
    use crate::MogaError::InvalidProblem;
    let b = problem.bounds();
    if problem.n_var() == 0 {
        return Err(InvalidProblem("no decision variables".into()));
    }
    if b.len() != problem.n_var() {
        return Err(InvalidProblem(format!(
            "{} bounds for {} variables",
            b.len(),
            problem.n_var()
        )));
    }
    if problem.n_obj() == 0 {
        return Err(InvalidProblem("no objectives".into()));
    }
    for (i, &(lo, hi)) in b.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(InvalidProblem(format!(
                "bounds of variable {} are [{lo}, {hi}]; need finite lower <= upper",
                i + 1
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Sq {
        b: Vec<(f64, f64)>,
    }
    impl ElementwiseProblem for Sq {
        fn bounds(&self) -> &[(f64, f64)] {
            &self.b
        }
        fn n_obj(&self) -> usize {
            2
        }
        fn n_constr(&self) -> usize {
            1
        }
        fn evaluate_one(&self, x: &[f64], out: &mut Evaluation) {
            out.objectives[0] = x[0] * x[0];
            out.objectives[1] = (x[0] - 2.0).powi(2);
            out.constraints[0] = x[0] - 1.0;
        }
    }

    #[test]
    fn violation_rules() {
        assert_eq!(violation(&[1.0], &[-1.0, 0.0]), 0.0);
        assert_eq!(violation(&[1.0], &[0.5, 2.0, -3.0]), 2.5);
        assert_eq!(violation(&[f64::NAN], &[]), f64::INFINITY);
        assert_eq!(violation(&[1.0], &[f64::NEG_INFINITY]), f64::INFINITY);
    }

    #[test]
    fn parallel_results_are_placed_by_index() {
        let p = Sq {
            b: vec![(-5.0, 5.0)],
        };
        let xs: Vec<Vec<f64>> = (0..37).map(|i| vec![i as f64 * 0.1]).collect();
        let mut reference = vec![Evaluation::unset(2, 1); xs.len()];
        Problem::evaluate(&p, &xs, &mut reference);
        for t in [0, 1, 2, 3, 8, 100] {
            let par = Parallel::new(&p, t);
            let mut out = vec![Evaluation::unset(2, 1); xs.len()];
            par.evaluate(&xs, &mut out);
            assert_eq!(out, reference, "threads = {t}");
        }
    }
}
