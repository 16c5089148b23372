//! Algorithm configurations and the parts of a generation they share.
//!
//! An [`Algorithm`] is plain, serialisable configuration; the [`crate::Executor`] owns the
//! loop. One generation of either algorithm is
//!
//! 1. **mating**: binary tournaments (NSGA-II: [`crate::nsga2`]'s rule; NSGA-III:
//!    violation, else random) choose pairs of parents; each pair gives two children by SBX,
//!    then each child is mutated by PM ([`crate::operators`]); with duplicate elimination
//!    on (the default, as pymoo), a child whose decision vector equals (bit for bit) a
//!    member of the population or an earlier child is dropped and mating repeats for the
//!    missing ones, at most 100 rounds;
//! 2. **evaluation** of the children as one batch ([`crate::Problem::evaluate`]);
//! 3. **survival** of `N` from parents ∪ children ([`crate::nsga2`], [`crate::nsga3`]).
//!
//! Generation 1 is the initial population, sampled uniformly in the bounds and put through
//! survival once to set ranks (as pymoo); a run of `G` generations with population `N`
//! evaluates `N + (G − 1) · N_off` candidates (`N_off = N` by default).

use crate::nsga2::{self, Nsga2Survival, Tournament};
use crate::nsga3::{self, HyperplaneNormalization};
use crate::operators::{Pm, Sbx};
use crate::refdirs;
use crate::rng::{permutation, uniform, Rng};
use crate::MogaError;
use serde::{Deserialize, Serialize};

/// One member of a population: its decision vector and evaluation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Individual {
    /// Decision variables `x` (within the bounds).
    #[serde(with = "crate::exact::vec")]
    pub x: Vec<f64>,
    /// Objectives `f(x)` (minimised). May be non-finite for a failed evaluation.
    #[serde(with = "crate::exact::vec")]
    pub objectives: Vec<f64>,
    /// Constraints `g(x)` (`≤ 0` feasible).
    #[serde(with = "crate::exact::vec")]
    pub constraints: Vec<f64>,
    /// Total constraint violation `CV` (0 = feasible, `+∞` for non-finite evaluations).
    #[serde(with = "crate::exact::scalar")]
    pub violation: f64,
    /// Front index under constraint-domination at the last survival (0 = non-dominated
    /// among the feasible).
    pub rank: usize,
    /// NSGA-II: crowding distance in its front (`+∞` at the extremes). NSGA-III: the
    /// perpendicular distance to its reference direction. 0 for infeasible members.
    #[serde(with = "crate::exact::scalar")]
    pub crowding: f64,
}

impl Individual {
    /// `CV = 0`.
    pub fn is_feasible(&self) -> bool {
        self.violation <= 0.0
    }
}

/// NSGA-II settings. `Nsga2::default()` is pymoo's `NSGA2()`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2 {
    /// Population size `N` (default 100).
    pub pop_size: usize,
    /// Offspring per generation (default `None` = `N`).
    pub n_offsprings: Option<usize>,
    /// Crossover (default SBX `η = 15`, `p = 0.9`, per variable 0.5).
    pub crossover: Sbx,
    /// Mutation (default PM `η = 20`, per variable `1/n`).
    pub mutation: Pm,
    /// Drop children identical to a member or an earlier child (default `true`).
    pub eliminate_duplicates: bool,
    /// Survival rule (default rank and crowding).
    pub survival: Nsga2Survival,
    /// Tournament rule (default dominance then crowding, as pymoo).
    pub tournament: Tournament,
}

impl Default for Nsga2 {
    fn default() -> Self {
        Nsga2 {
            pop_size: 100,
            n_offsprings: None,
            crossover: Sbx::default(),
            mutation: Pm::default(),
            eliminate_duplicates: true,
            survival: Nsga2Survival::RankAndCrowding,
            tournament: Tournament::DominanceAndCrowding,
        }
    }
}

impl Nsga2 {
    /// A MATLAB `gamultiobj`-like preset: NSGA-II with controlled elitism and a Pareto
    /// fraction of 0.35 (population 100, pymoo's operators).
    pub fn gamultiobj() -> Self {
        Nsga2 {
            survival: Nsga2Survival::ControlledElitism {
                pareto_fraction: 0.35,
            },
            ..Nsga2::default()
        }
    }
}

/// Which reference directions NSGA-III uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RefDirs {
    /// [`refdirs::default_ref_dirs`]: Das–Dennis with 12 partitions for 3 objectives, 6 for
    /// 5, and the table in [`crate::refdirs`] otherwise.
    Default,
    /// Das–Dennis with this many partitions.
    DasDennis(usize),
    /// Two layers `(outer, inner)` partitions (Deb & Jain 2014).
    TwoLayer(usize, usize),
    /// Explicit directions (each with `n_obj` non-negative entries, not all zero).
    Custom(Vec<Vec<f64>>),
}

/// NSGA-III settings. `Nsga3::default()` is pymoo's `NSGA3` with Deb & Jain's population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga3 {
    /// Population size; `None` (default) = the smallest multiple of 4 at or above the number
    /// of reference directions `H` (Deb & Jain 2014: 92 for `H = 91`, 212 for 210). A size
    /// below `H` is [`MogaError::PopulationTooSmall`].
    pub pop_size: Option<usize>,
    /// Offspring per generation (default `None` = the population size).
    pub n_offsprings: Option<usize>,
    /// Reference directions (default [`RefDirs::Default`]).
    pub ref_dirs: RefDirs,
    /// Crossover (default SBX `η = 30`, `p = 1`, per variable 0.5, as pymoo's NSGA3).
    pub crossover: Sbx,
    /// Mutation (default PM `η = 20`, per variable `1/n`).
    pub mutation: Pm,
    /// As [`Nsga2::eliminate_duplicates`] (default `true`).
    pub eliminate_duplicates: bool,
}

impl Default for Nsga3 {
    fn default() -> Self {
        Nsga3 {
            pop_size: None,
            n_offsprings: None,
            ref_dirs: RefDirs::Default,
            crossover: Sbx {
                eta: 30.0,
                prob: 1.0,
                ..Sbx::default()
            },
            mutation: Pm::default(),
            eliminate_duplicates: true,
        }
    }
}

impl Nsga3 {
    /// The reference directions for `n_obj` objectives.
    pub fn directions(&self, n_obj: usize) -> Vec<Vec<f64>> {
        match &self.ref_dirs {
            RefDirs::Default => refdirs::default_ref_dirs(n_obj),
            RefDirs::DasDennis(p) => refdirs::das_dennis(*p, n_obj),
            RefDirs::TwoLayer(a, b) => refdirs::two_layer(*a, *b, n_obj),
            RefDirs::Custom(d) => d.clone(),
        }
    }
}

/// The algorithms the executor can run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Algorithm {
    /// NSGA-II ([`crate::nsga2`]).
    Nsga2(Nsga2),
    /// NSGA-III ([`crate::nsga3`]).
    Nsga3(Nsga3),
}

impl From<Nsga2> for Algorithm {
    fn from(a: Nsga2) -> Self {
        Algorithm::Nsga2(a)
    }
}

impl From<Nsga3> for Algorithm {
    fn from(a: Nsga3) -> Self {
        Algorithm::Nsga3(a)
    }
}

impl Algorithm {
    /// NSGA-II with pymoo's defaults.
    pub fn nsga2() -> Self {
        Nsga2::default().into()
    }
    /// NSGA-III with the defaults of [`Nsga3`].
    pub fn nsga3() -> Self {
        Nsga3::default().into()
    }
    /// The [`Nsga2::gamultiobj`] preset.
    pub fn gamultiobj() -> Self {
        Nsga2::gamultiobj().into()
    }
    /// Short name: `"nsga2"`, `"nsga3"`.
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::Nsga2(_) => "nsga2",
            Algorithm::Nsga3(_) => "nsga3",
        }
    }

    /// Validate against a problem with `n_obj` objectives and resolve sizes and directions.
    pub(crate) fn prepare(&self, n_obj: usize) -> Result<Prepared, MogaError> {
        let bad = |s: String| Err(MogaError::InvalidConfig(s));
        match self {
            Algorithm::Nsga2(a) => {
                a.crossover.validate()?;
                a.mutation.validate()?;
                if a.pop_size < 2 {
                    return bad(format!("NSGA-II population size {} < 2", a.pop_size));
                }
                if let Nsga2Survival::ControlledElitism { pareto_fraction } = a.survival {
                    if !(pareto_fraction > 0.0 && pareto_fraction <= 1.0) {
                        return bad(format!("Pareto fraction {pareto_fraction} not in (0, 1]"));
                    }
                }
                let n_off = a.n_offsprings.unwrap_or(a.pop_size);
                if n_off == 0 {
                    return bad("zero offspring per generation".into());
                }
                Ok(Prepared {
                    pop_size: a.pop_size,
                    n_offsprings: n_off,
                    ref_dirs: Vec::new(),
                })
            }
            Algorithm::Nsga3(a) => {
                a.crossover.validate()?;
                a.mutation.validate()?;
                let dirs = a.directions(n_obj);
                if dirs.is_empty() {
                    return bad("no reference directions".into());
                }
                for w in &dirs {
                    let ok = w.len() == n_obj
                        && w.iter().all(|v| v.is_finite() && *v >= 0.0)
                        && w.iter().any(|v| *v > 0.0);
                    if !ok {
                        return bad(format!(
                            "reference direction {w:?}: need {n_obj} non-negative finite entries, not all zero"
                        ));
                    }
                }
                let h = dirs.len();
                let pop = a.pop_size.unwrap_or(h.div_ceil(4) * 4).max(2);
                if pop < h {
                    return Err(MogaError::PopulationTooSmall {
                        pop_size: pop,
                        n_ref_dirs: h,
                    });
                }
                let n_off = a.n_offsprings.unwrap_or(pop);
                if n_off == 0 {
                    return bad("zero offspring per generation".into());
                }
                Ok(Prepared {
                    pop_size: pop,
                    n_offsprings: n_off,
                    ref_dirs: dirs,
                })
            }
        }
    }

    fn operators(&self) -> (&Sbx, &Pm, bool) {
        match self {
            Algorithm::Nsga2(a) => (&a.crossover, &a.mutation, a.eliminate_duplicates),
            Algorithm::Nsga3(a) => (&a.crossover, &a.mutation, a.eliminate_duplicates),
        }
    }

    /// Make the offspring decision vectors of one generation.
    pub(crate) fn mate(
        &self,
        prep: &Prepared,
        rng: &mut Rng,
        bounds: &[(f64, f64)],
        pop: &[Individual],
    ) -> Vec<Vec<f64>> {
        let (sbx, pm, dedup) = self.operators();
        let n_off = prep.n_offsprings;
        let mut seen = SeenSet::new(bounds.len());
        if dedup {
            for i in pop {
                seen.insert(&i.x);
            }
        }
        let mut off: Vec<Vec<f64>> = Vec::with_capacity(n_off);
        let (mut c1, mut c2) = (Vec::new(), Vec::new());
        for _round in 0..100 {
            let remaining = n_off - off.len();
            let n_matings = remaining.div_ceil(2);
            let parents = self.select(rng, pop, 2 * n_matings);
            let mut batch: Vec<Vec<f64>> = Vec::with_capacity(2 * n_matings);
            for pair in parents.chunks(2) {
                sbx.cross(
                    rng,
                    bounds,
                    &pop[pair[0]].x,
                    &pop[pair[1]].x,
                    &mut c1,
                    &mut c2,
                );
                pm.mutate(rng, bounds, &mut c1);
                pm.mutate(rng, bounds, &mut c2);
                batch.push(c1.clone());
                batch.push(c2.clone());
            }
            for child in batch {
                if off.len() == n_off {
                    break;
                }
                if !dedup || seen.insert(&child) {
                    off.push(child);
                }
            }
            if off.len() == n_off {
                break;
            }
        }
        off
    }

    /// `k` parent indices by binary tournaments over concatenated random permutations.
    fn select(&self, rng: &mut Rng, pop: &[Individual], k: usize) -> Vec<usize> {
        let n = pop.len();
        let needed = 2 * k;
        let mut entrants = Vec::with_capacity(needed + n);
        while entrants.len() < needed {
            entrants.extend(permutation(rng, n));
        }
        entrants
            .chunks(2)
            .take(k)
            .map(|p| {
                let (a, b) = (p[0], p[1]);
                let winner = match self {
                    Algorithm::Nsga2(cfg) => nsga2::tournament(&pop[a], &pop[b], cfg.tournament),
                    Algorithm::Nsga3(_) => {
                        let (va, vb) = (pop[a].violation, pop[b].violation);
                        if va > 0.0 || vb > 0.0 {
                            match va.total_cmp(&vb) {
                                std::cmp::Ordering::Less => Some(true),
                                std::cmp::Ordering::Greater => Some(false),
                                std::cmp::Ordering::Equal => None,
                            }
                        } else {
                            None
                        }
                    }
                };
                match winner {
                    Some(true) => a,
                    Some(false) => b,
                    None if uniform(rng) < 0.5 => a,
                    None => b,
                }
            })
            .collect()
    }

    /// Keep `prep.pop_size` of `merged`.
    pub(crate) fn survive(
        &self,
        prep: &Prepared,
        rng: &mut Rng,
        merged: Vec<Individual>,
        n_obj: usize,
        norm: &mut Option<HyperplaneNormalization>,
    ) -> Vec<Individual> {
        let n = prep.pop_size.min(merged.len());
        match self {
            Algorithm::Nsga2(a) => nsga2::survive(rng, merged, n, n_obj, a.survival),
            Algorithm::Nsga3(_) => nsga3::survive(rng, merged, n, n_obj, &prep.ref_dirs, norm),
        }
    }
}

/// Resolved sizes and directions of an algorithm for one problem.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    pub pop_size: usize,
    pub n_offsprings: usize,
    pub ref_dirs: Vec<Vec<f64>>,
}

/// The decision vectors met so far, by their bits with −0 folded into +0 (so equal
/// vectors, and only those, are the same key: `NaN`s with equal bits too): one flat
/// list of keys and an open-addressing table of their indices, without an allocation
/// per vector. What is asked of it is only membership, so its hash does not need to be
/// keyed or stable: no output depends on it.
struct SeenSet {
    n_var: usize,
    keys: Vec<u64>,
    /// Key indices, [`Self::EMPTY`] for a free slot; a power of two long.
    slots: Vec<u32>,
}

impl SeenSet {
    const EMPTY: u32 = u32::MAX;

    fn new(n_var: usize) -> Self {
        SeenSet {
            n_var,
            keys: Vec::new(),
            slots: vec![Self::EMPTY; 256],
        }
    }

    fn hash(key: impl Iterator<Item = u64>) -> u64 {
        // a multiply-rotate mix per word and a final avalanche (splitmix64's)
        let mut h = 0x9e37_79b9_7f4a_7c15u64;
        for w in key {
            h = (h ^ w).wrapping_mul(0xbf58_476d_1ce4_e5b9).rotate_left(31);
        }
        h ^= h >> 30;
        h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^= h >> 27;
        h = h.wrapping_mul(0x94d0_49bb_1331_11eb);
        h ^ (h >> 31)
    }

    /// Add `x`; whether it was new.
    fn insert(&mut self, x: &[f64]) -> bool {
        debug_assert_eq!(x.len(), self.n_var);
        let bits = |v: &f64| (v + 0.0).to_bits();
        if 2 * (self.keys.len() / self.n_var.max(1) + 1) > self.slots.len() {
            self.grow();
        }
        let mask = self.slots.len() - 1;
        let mut s = Self::hash(x.iter().map(bits)) as usize & mask;
        loop {
            match self.slots[s] {
                Self::EMPTY => break,
                k => {
                    let at = k as usize * self.n_var;
                    let row = &self.keys[at..at + self.n_var];
                    if row.iter().zip(x).all(|(&a, b)| a == bits(b)) {
                        return false;
                    }
                }
            }
            s = (s + 1) & mask;
        }
        self.slots[s] = (self.keys.len() / self.n_var.max(1)) as u32;
        self.keys.extend(x.iter().map(bits));
        true
    }

    fn grow(&mut self) {
        let n = self.slots.len() * 2;
        self.slots = vec![Self::EMPTY; n];
        let count = self.keys.len() / self.n_var.max(1);
        for k in 0..count {
            let row = &self.keys[k * self.n_var..(k + 1) * self.n_var];
            let mut s = Self::hash(row.iter().copied()) as usize & (n - 1);
            while self.slots[s] != Self::EMPTY {
                s = (s + 1) & (n - 1);
            }
            self.slots[s] = k as u32;
        }
    }
}

/// A uniform random sample of `n` decision vectors in the bounds.
pub(crate) fn sample(rng: &mut Rng, bounds: &[(f64, f64)], n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            bounds
                .iter()
                .map(|&(lo, hi)| lo + (hi - lo) * uniform(rng))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The duplicate check against a standard hash set of the keys' bits, over enough
    /// vectors to grow the table several times, with repeats, −0 against +0 (the same
    /// vector) and NaNs (equal bits: the same vector).
    #[test]
    fn seen_set_is_a_set_of_bit_patterns() {
        let mut rng = Rng::seed_from_u64(5);
        for n_var in [1, 2, 5] {
            let mut seen = SeenSet::new(n_var);
            let mut reference = std::collections::HashSet::new();
            for _ in 0..5000 {
                let x: Vec<f64> = (0..n_var)
                    .map(|_| match crate::rng::below(&mut rng, 6) {
                        0 => 0.0,
                        1 => -0.0,
                        2 => f64::NAN,
                        _ => crate::rng::below(&mut rng, 40) as f64 * 0.5,
                    })
                    .collect();
                let key: Vec<u64> = x.iter().map(|v| (v + 0.0).to_bits()).collect();
                assert_eq!(seen.insert(&x), reference.insert(key), "{x:?}");
            }
            assert!(
                n_var == 1 || reference.len() > 500,
                "the table grew: {}",
                reference.len()
            );
        }
    }

    #[test]
    fn nsga3_population_checks() {
        let a = Algorithm::nsga3();
        assert_eq!(a.prepare(3).unwrap().pop_size, 92);
        assert_eq!(a.prepare(5).unwrap().pop_size, 212);
        let small = Algorithm::Nsga3(Nsga3 {
            pop_size: Some(100),
            ..Nsga3::default()
        });
        assert!(matches!(
            small.prepare(5),
            Err(MogaError::PopulationTooSmall {
                pop_size: 100,
                n_ref_dirs: 210
            })
        ));
        assert_eq!(small.prepare(3).unwrap().pop_size, 100);
    }
}
