//! NSGA-II (Deb, Pratap, Agarwal, Meyarivan 2002): fast non-dominated sort, crowding distance,
//! binary tournament on the crowded comparison, simulated binary crossover (SBX) and polynomial
//! mutation (their bounded forms, as in Deb's reference code), elitist (μ + λ) survival.
//!
//! Determinism (DESIGN §9): candidate `index` of generation `g` comes from
//! `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(g << 32 | k)`, where k = index for the
//! initial population (g = 0) and k = index / 2 for offspring (the two children of one SBX
//! pair share the pair's stream). Evaluations run in parallel and are collected in index
//! order, so a run is bit-identical for any number of threads.
//!
//! Constraints are handled by Deb's constrained domination (Deb 2000; NSGA-II paper §VI): a
//! candidate's total constraint violation (≥ 0, 0 = feasible) is told with its objectives;
//! every feasible candidate ranks before every infeasible one, feasible ones are sorted on
//! their objectives, infeasible ones by their violation alone. With no violations told the
//! search is exactly the unconstrained one.
//!
//! The loop is also available as ask/tell ([`Nsga2::ask`], [`Nsga2::tell`]) so that one
//! generation's evaluations can be sharded over machines (see [`crate::sweep`]); the state is
//! serde-serialisable between the two.

use crate::error::DesignError;
use crate::pareto::{ParetoWorkspace, Sense};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Parents closer than this in one variable are copied instead of crossed (Deb's EPS).
const SBX_MIN_DISTANCE: f64 = 1e-14;

/// One decision variable: its bounds, and whether it is an integer (decoded by rounding).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variable {
    /// Name, for reports and error messages.
    pub name: String,
    /// Lower bound (inclusive).
    pub lower: f64,
    /// Upper bound (inclusive).
    pub upper: f64,
    /// Integer variable: the gene lives on [lower − ½, upper + ½] and is decoded to the nearest
    /// integer in [lower, upper], so every integer gets an equal share of the gene's range.
    pub integer: bool,
}

impl Variable {
    /// A continuous variable on [lower, upper].
    #[must_use]
    pub fn continuous(name: &str, lower: f64, upper: f64) -> Self {
        Self {
            name: name.into(),
            lower,
            upper,
            integer: false,
        }
    }

    /// An integer variable on lower..=upper.
    #[must_use]
    pub fn integer(name: &str, lower: i64, upper: i64) -> Self {
        Self {
            name: name.into(),
            lower: lower as f64,
            upper: upper as f64,
            integer: true,
        }
    }

    /// The range the gene (the search's continuous encoding) lives on.
    #[must_use]
    pub fn gene_bounds(&self) -> (f64, f64) {
        if self.integer {
            (self.lower - 0.5, self.upper + 0.5)
        } else {
            (self.lower, self.upper)
        }
    }

    /// The variable's value of a gene: clamped, and rounded for integers.
    #[must_use]
    pub fn decode(&self, gene: f64) -> f64 {
        let v = if self.integer { gene.round() } else { gene };
        v.clamp(self.lower, self.upper)
    }

    fn validate(&self, index: usize) -> Result<(), DesignError> {
        let field = |what: &str| format!("variables[{index}] ({}).{what}", self.name);
        for (what, v) in [("lower", self.lower), ("upper", self.upper)] {
            if !v.is_finite() {
                return Err(DesignError::invalid(field(what), v, "finite"));
            }
            if self.integer && v.fract() != 0.0 {
                return Err(DesignError::invalid(field(what), v, "an integer"));
            }
        }
        if !(self.upper >= self.lower) {
            return Err(DesignError::invalid(
                field("upper"),
                self.upper,
                format!(">= lower = {:?}", self.lower),
            ));
        }
        Ok(())
    }
}

/// A multi-objective problem for NSGA-II. Objectives are reported in their own sense
/// (a volume to maximise is returned positive); the search minimises `sense.to_minimised(f)`.
pub trait Problem: Sync {
    /// The decision variables.
    fn variables(&self) -> &[Variable];
    /// One sense per objective.
    fn senses(&self) -> &[Sense];
    /// Writes the objectives of `candidate` (its decoded `variables`) into `objectives`
    /// (one per sense). Must depend only on the candidate, so that evaluations can run in any
    /// order, thread or shard.
    fn evaluate(&self, candidate: &Candidate, objectives: &mut [f64]) -> Result<(), DesignError>;
}

/// NSGA-II settings (Deb 2002's defaults for real-coded variables).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nsga2Options {
    /// Population size N (even, ≥ 4); N offspring per generation.
    pub population: usize,
    /// Offspring generations after the initial population (N·(generations + 1) evaluations).
    pub generations: usize,
    /// Seed of every random stream.
    pub seed: u64,
    /// Probability that a pair of parents is crossed (0.9).
    pub crossover_probability: f64,
    /// SBX distribution index η_c (20).
    pub crossover_eta: f64,
    /// Per-variable mutation probability; `None`: 1/(number of variables).
    pub mutation_probability: Option<f64>,
    /// Polynomial-mutation distribution index η_m (20).
    pub mutation_eta: f64,
}

impl Default for Nsga2Options {
    /// N = 100, 250 generations, seed 0, p_c = 0.9, η_c = 20, p_m = 1/n, η_m = 20.
    fn default() -> Self {
        Self {
            population: 100,
            generations: 250,
            seed: 0,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
        }
    }
}

impl Nsga2Options {
    fn validate(&self, variables: usize) -> Result<(), DesignError> {
        let n = self.population;
        if n < 4 || !n.is_multiple_of(2) || n > u32::MAX as usize {
            return Err(DesignError::invalid(
                "population",
                n as f64,
                "even, >= 4 and < 2^32",
            ));
        }
        if self.generations >= u32::MAX as usize {
            return Err(DesignError::invalid(
                "generations",
                self.generations as f64,
                "< 2^32 - 1",
            ));
        }
        let probability = |field: &str, p: f64| {
            if (0.0..=1.0).contains(&p) {
                Ok(())
            } else {
                Err(DesignError::invalid(field, p, "in [0, 1]"))
            }
        };
        probability("crossover_probability", self.crossover_probability)?;
        if let Some(p) = self.mutation_probability {
            probability("mutation_probability", p)?;
        }
        for (field, eta) in [
            ("crossover_eta", self.crossover_eta),
            ("mutation_eta", self.mutation_eta),
        ] {
            if !(eta >= 0.0) || !eta.is_finite() {
                return Err(DesignError::invalid(field, eta, ">= 0 and finite"));
            }
        }
        if variables == 0 {
            return Err(DesignError::Empty { what: "variables" });
        }
        Ok(())
    }
}

/// Where a candidate comes from: its generation (0 = the initial population) and its index in
/// that generation's batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct CandidateId {
    /// Generation (0 = initial population).
    pub generation: u32,
    /// Index within the generation's batch.
    pub index: u32,
}

impl CandidateId {
    /// The item id (generation << 32 | index) that seeds anything random in the candidate's
    /// evaluation (DESIGN §9: results depend on the item, never on the thread or shard).
    #[must_use]
    pub fn item(self) -> u64 {
        (u64::from(self.generation) << 32) | u64::from(self.index)
    }
}

/// A point of the search: its genes and its decoded variables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Generation and index.
    pub id: CandidateId,
    /// The continuous encoding the operators act on.
    pub genes: Vec<f64>,
    /// The decoded decision vector (integers rounded) the problem evaluates.
    pub variables: Vec<f64>,
}

/// A member of the population: a candidate, its objectives and its NSGA-II standing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    /// The candidate.
    pub candidate: Candidate,
    /// Its objectives, in their own senses.
    pub objectives: Vec<f64>,
    /// Its total constraint violation (0 = feasible; absent in files written before
    /// constraints were told).
    #[serde(default)]
    pub violation: f64,
    /// Its front in the last survival sort (0 = non-dominated; infeasible members rank after
    /// every feasible front, by violation).
    pub rank: usize,
    /// Its crowding distance in that front (∞ at the extremes; `null` in JSON).
    #[serde(with = "infinity_as_null")]
    pub crowding: f64,
}

/// Serde helper: JSON has no ∞, so a crowding distance of ∞ is written as `null`.
mod infinity_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_some(v)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// Buffers of the survival step (not serialised: rebuilt on demand).
#[derive(Clone, Debug, Default)]
struct Workspace {
    pareto: ParetoWorkspace,
    minimised: Vec<f64>,
    feasible: Vec<usize>,
    fronts: Vec<Vec<usize>>,
    selected: Vec<usize>,
}

/// The state of an NSGA-II run between generations.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Nsga2 {
    variables: Vec<Variable>,
    senses: Vec<Sense>,
    options: Nsga2Options,
    /// The generation the next [`Nsga2::ask`] produces (0: the initial population).
    generation: u32,
    population: Vec<Individual>,
    /// Candidates handed out by `ask` and not yet told.
    pending: Vec<Candidate>,
    #[serde(skip)]
    workspace: Workspace,
}

impl Nsga2 {
    /// A new run; nothing is drawn until the first [`Nsga2::ask`].
    pub fn new(
        variables: Vec<Variable>,
        senses: Vec<Sense>,
        options: Nsga2Options,
    ) -> Result<Self, DesignError> {
        options.validate(variables.len())?;
        for (i, v) in variables.iter().enumerate() {
            v.validate(i)?;
        }
        if senses.is_empty() {
            return Err(DesignError::Empty { what: "senses" });
        }
        Ok(Self {
            variables,
            senses,
            workspace: Workspace {
                pareto: ParetoWorkspace::with_capacity(2 * options.population),
                ..Workspace::default()
            },
            options,
            generation: 0,
            population: Vec::new(),
            pending: Vec::new(),
        })
    }

    /// The generation the next `ask` produces (0 before the initial population is told).
    #[must_use]
    pub fn generation(&self) -> u32 {
        self.generation
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &Nsga2Options {
        &self.options
    }

    /// The current population (empty before the first `tell`), ordered by survival: fronts
    /// in order, the last admitted front by decreasing crowding.
    #[must_use]
    pub fn population(&self) -> &[Individual] {
        &self.population
    }

    /// The non-dominated feasible members of the current population (rank 0, no
    /// violation; empty when no member is feasible).
    #[must_use]
    pub fn pareto_front(&self) -> Vec<&Individual> {
        self.population
            .iter()
            .filter(|i| i.rank == 0 && i.violation == 0.0)
            .collect()
    }

    /// The candidates to evaluate next: the initial population, then each generation's
    /// offspring. Calling it again before [`Nsga2::tell`] returns the same candidates.
    pub fn ask(&mut self) -> &[Candidate] {
        if self.pending.is_empty() {
            let g = self.generation;
            let n = self.options.population;
            self.pending = if g == 0 {
                (0..n).map(|k| self.random_candidate(k)).collect()
            } else {
                (0..n / 2).flat_map(|p| self.offspring_pair(g, p)).collect()
            };
        }
        &self.pending
    }

    /// Reports the objectives of the candidates of the last `ask` (same order, in their own
    /// senses) and runs the (μ + λ) survival. Errors, leaving the state unchanged, on a count
    /// or length mismatch or a non-finite objective.
    pub fn tell(&mut self, objectives: Vec<Vec<f64>>) -> Result<(), DesignError> {
        let feasible = vec![0.0; objectives.len()];
        self.tell_constrained(objectives, feasible)
    }

    /// [`Nsga2::tell`] with each candidate's total constraint violation (finite, ≥ 0; 0 =
    /// feasible): survival by constrained domination (see the module docs). The objectives
    /// of an infeasible candidate must still be finite; they do not affect its rank.
    pub fn tell_constrained(
        &mut self,
        objectives: Vec<Vec<f64>>,
        violations: Vec<f64>,
    ) -> Result<(), DesignError> {
        if self.pending.is_empty() {
            return Err(DesignError::Empty {
                what: "candidates awaiting objectives (call ask first)",
            });
        }
        if objectives.len() != self.pending.len() {
            return Err(DesignError::DimensionMismatch {
                what: "objectives (one row per candidate)".into(),
                expected: self.pending.len(),
                got: objectives.len(),
            });
        }
        if violations.len() != self.pending.len() {
            return Err(DesignError::DimensionMismatch {
                what: "constraint violations (one per candidate)".into(),
                expected: self.pending.len(),
                got: violations.len(),
            });
        }
        for ((c, row), &v) in self.pending.iter().zip(&objectives).zip(&violations) {
            check_objectives(c.id, row, self.senses.len())?;
            if !(v.is_finite() && v >= 0.0) {
                return Err(DesignError::invalid(
                    format!(
                        "constraint violation of candidate {}/{} (generation/index)",
                        c.id.generation, c.id.index
                    ),
                    v,
                    "finite and >= 0 (0 = feasible)",
                ));
            }
        }
        let offspring = std::mem::take(&mut self.pending);
        let mut all = std::mem::take(&mut self.population);
        all.extend(offspring.into_iter().zip(objectives).zip(violations).map(
            |((candidate, objectives), violation)| Individual {
                candidate,
                objectives,
                violation,
                rank: 0,
                crowding: 0.0,
            },
        ));
        self.population = self.survive(all);
        self.generation += 1;
        Ok(())
    }

    /// Ranks `all` and keeps the best N: whole fronts while they fit, then the most crowded-
    /// distant members of the front that does not.
    fn survive(&mut self, mut all: Vec<Individual>) -> Vec<Individual> {
        let m = self.senses.len();
        let ws = &mut self.workspace;
        // The feasible members, in order: with no violations this is everyone, and the sort
        // below is the unconstrained one.
        ws.feasible.clear();
        ws.feasible
            .extend((0..all.len()).filter(|&i| all[i].violation == 0.0));
        ws.minimised.clear();
        for &i in &ws.feasible {
            ws.minimised.extend(
                all[i]
                    .objectives
                    .iter()
                    .zip(&self.senses)
                    .map(|(&f, s)| s.to_minimised(f)),
            );
        }
        ws.pareto.sort(&ws.minimised, m);
        for (k, &i) in ws.feasible.iter().enumerate() {
            all[i].rank = ws.pareto.rank[k];
            all[i].crowding = ws.pareto.crowding[k];
        }
        // Fronts as lists of indices into `all`: the feasible fronts, then one front per
        // distinct violation, least violated first.
        ws.fronts.clear();
        for f in 0..ws.pareto.fronts() {
            ws.fronts
                .push(ws.pareto.front(f).iter().map(|&k| ws.feasible[k]).collect());
        }
        let mut infeasible: Vec<usize> =
            (0..all.len()).filter(|&i| all[i].violation > 0.0).collect();
        infeasible.sort_by(|&a, &b| {
            all[a]
                .violation
                .total_cmp(&all[b].violation)
                .then(a.cmp(&b))
        });
        let violations: Vec<f64> = infeasible.iter().map(|&i| all[i].violation).collect();
        let mut start = 0;
        while start < infeasible.len() {
            let end = start
                + violations[start..]
                    .iter()
                    .take_while(|&&v| v == violations[start])
                    .count();
            let rank = ws.fronts.len();
            for &i in &infeasible[start..end] {
                all[i].rank = rank;
                all[i].crowding = 0.0;
            }
            ws.fronts.push(infeasible[start..end].to_vec());
            start = end;
        }
        let n = self.options.population;
        ws.selected.clear();
        for front in &ws.fronts {
            if ws.selected.len() + front.len() <= n {
                ws.selected.extend_from_slice(front);
            } else {
                let start = ws.selected.len();
                ws.selected.extend_from_slice(front);
                ws.selected[start..].sort_unstable_by(|&a, &b| {
                    all[b].crowding.total_cmp(&all[a].crowding).then(a.cmp(&b))
                });
                ws.selected.truncate(n);
            }
            if ws.selected.len() >= n {
                break;
            }
        }
        let mut slots: Vec<Option<Individual>> = all.drain(..).map(Some).collect();
        ws.selected
            .iter()
            .filter_map(|&i| slots[i].take())
            .collect()
    }

    fn rng(&self, generation: u32, key: usize) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(self.options.seed);
        rng.set_stream((u64::from(generation) << 32) | key as u64);
        rng
    }

    fn candidate(&self, id: CandidateId, genes: Vec<f64>) -> Candidate {
        let variables = self
            .variables
            .iter()
            .zip(&genes)
            .map(|(v, &g)| v.decode(g))
            .collect();
        Candidate {
            id,
            genes,
            variables,
        }
    }

    fn random_candidate(&self, index: usize) -> Candidate {
        let mut rng = self.rng(0, index);
        let genes = self
            .variables
            .iter()
            .map(|v| {
                let (lo, hi) = v.gene_bounds();
                lo + (hi - lo) * rng.random::<f64>()
            })
            .collect();
        self.candidate(
            CandidateId {
                generation: 0,
                index: index as u32,
            },
            genes,
        )
    }

    /// Binary tournament on the crowded comparison (rank, then crowding; the first drawn wins
    /// a full tie).
    fn tournament(&self, rng: &mut ChaCha8Rng) -> &Individual {
        let n = self.population.len() as u32;
        let a = &self.population[rng.random_range(0..n) as usize];
        let b = &self.population[rng.random_range(0..n) as usize];
        if b.rank < a.rank || (b.rank == a.rank && b.crowding > a.crowding) {
            b
        } else {
            a
        }
    }

    fn offspring_pair(&self, generation: u32, pair: usize) -> [Candidate; 2] {
        let mut rng = self.rng(generation, pair);
        let p1 = &self.tournament(&mut rng).candidate.genes;
        let p2 = &self.tournament(&mut rng).candidate.genes;
        let (mut c1, mut c2) = (p1.clone(), p2.clone());
        if rng.random::<f64>() <= self.options.crossover_probability {
            for (i, v) in self.variables.iter().enumerate() {
                let (lo, hi) = v.gene_bounds();
                (c1[i], c2[i]) = sbx(p1[i], p2[i], lo, hi, self.options.crossover_eta, &mut rng);
            }
        }
        let pm = self
            .options
            .mutation_probability
            .unwrap_or(1.0 / self.variables.len() as f64);
        for child in [&mut c1, &mut c2] {
            for (gene, v) in child.iter_mut().zip(&self.variables) {
                if rng.random::<f64>() <= pm {
                    let (lo, hi) = v.gene_bounds();
                    *gene = polynomial_mutation(*gene, lo, hi, self.options.mutation_eta, &mut rng);
                }
            }
        }
        let id = |k: usize| CandidateId {
            generation,
            index: (2 * pair + k) as u32,
        };
        [self.candidate(id(0), c1), self.candidate(id(1), c2)]
    }

    /// The run's result so far.
    #[must_use]
    pub fn report(&self) -> Nsga2Report {
        let generations = self.generation.saturating_sub(1) as usize;
        Nsga2Report {
            generations,
            evaluations: self.generation as usize * self.options.population,
            population: self.population.clone(),
        }
    }
}

fn check_objectives(id: CandidateId, row: &[f64], m: usize) -> Result<(), DesignError> {
    let what = || {
        format!(
            "objectives of candidate {}/{} (generation/index)",
            id.generation, id.index
        )
    };
    if row.len() != m {
        return Err(DesignError::DimensionMismatch {
            what: what(),
            expected: m,
            got: row.len(),
        });
    }
    if let Some(index) = modex_lie::finite::first_non_finite(row) {
        return Err(DesignError::NotFinite {
            what: what(),
            index,
            value: row[index],
        });
    }
    Ok(())
}

/// Bounded SBX of one variable (Deb & Agrawal 1995; the form of Deb's NSGA-II code): the
/// children's spread factor follows the polynomial density of index η, truncated to [lo, hi].
fn sbx(x1: f64, x2: f64, lo: f64, hi: f64, eta: f64, rng: &mut ChaCha8Rng) -> (f64, f64) {
    if rng.random::<f64>() > 0.5 || (x1 - x2).abs() <= SBX_MIN_DISTANCE {
        return (x1, x2);
    }
    let (y1, y2) = if x1 < x2 { (x1, x2) } else { (x2, x1) };
    let u = rng.random::<f64>();
    let exponent = 1.0 / (eta + 1.0);
    let spread = |beta: f64| {
        let alpha = 2.0 - beta.powf(-(eta + 1.0));
        if u <= 1.0 / alpha {
            (u * alpha).powf(exponent)
        } else {
            (1.0 / (2.0 - u * alpha)).powf(exponent)
        }
    };
    let d = y2 - y1;
    let c1 = 0.5 * ((y1 + y2) - spread(1.0 + 2.0 * (y1 - lo) / d) * d);
    let c2 = 0.5 * ((y1 + y2) + spread(1.0 + 2.0 * (hi - y2) / d) * d);
    let (c1, c2) = (c1.clamp(lo, hi), c2.clamp(lo, hi));
    if rng.random::<f64>() <= 0.5 {
        (c2, c1)
    } else {
        (c1, c2)
    }
}

/// Bounded polynomial mutation of one gene (Deb & Goyal 1996; the form of Deb's NSGA-II code).
fn polynomial_mutation(x: f64, lo: f64, hi: f64, eta: f64, rng: &mut ChaCha8Rng) -> f64 {
    let range = hi - lo;
    if !(range > 0.0) {
        return x;
    }
    let (d1, d2) = ((x - lo) / range, (hi - x) / range);
    let u = rng.random::<f64>();
    let power = 1.0 / (eta + 1.0);
    let dq = if u <= 0.5 {
        let v = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
        v.powf(power) - 1.0
    } else {
        let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
        1.0 - v.powf(power)
    };
    (x + dq * range).clamp(lo, hi)
}

/// The result of [`run`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nsga2Report {
    /// Offspring generations run (the budget: NSGA-II has no convergence test).
    pub generations: usize,
    /// Objective evaluations made.
    pub evaluations: usize,
    /// The final population (see [`Nsga2::population`]).
    pub population: Vec<Individual>,
}

impl Nsga2Report {
    /// The non-dominated feasible members of the final population.
    #[must_use]
    pub fn pareto_front(&self) -> Vec<&Individual> {
        self.population
            .iter()
            .filter(|i| i.rank == 0 && i.violation == 0.0)
            .collect()
    }
}

/// Objectives of every candidate, evaluated in parallel and collected in candidate order; the
/// error of the lowest-index failing candidate if any fails.
pub fn evaluate_all<P: Problem + ?Sized>(
    problem: &P,
    candidates: &[Candidate],
) -> Result<Vec<Vec<f64>>, DesignError> {
    let m = problem.senses().len();
    let results: Vec<Result<Vec<f64>, DesignError>> = candidates
        .par_iter()
        .map(|c| {
            let mut out = vec![0.0; m];
            problem.evaluate(c, &mut out).map(|()| out)
        })
        .collect();
    results.into_iter().collect()
}

/// Runs NSGA-II on `problem` for `options.generations` generations.
pub fn run<P: Problem + ?Sized>(
    problem: &P,
    options: &Nsga2Options,
) -> Result<Nsga2Report, DesignError> {
    let mut nsga = Nsga2::new(
        problem.variables().to_vec(),
        problem.senses().to_vec(),
        options.clone(),
    )?;
    for _ in 0..=options.generations {
        let objectives = evaluate_all(problem, nsga.ask())?;
        nsga.tell(objectives)?;
    }
    Ok(nsga.report())
}
