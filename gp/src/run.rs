//! One Cedrata-GP run: DEAP's elitist generational loop under a budget of simulation runs.
//!
//! Generation 0 evaluates `population` half-and-half trees. Each later generation (the
//! "usual elitist variant" of reference/ge-gp-spec.md §2.6): `population − elites`
//! offspring are cloned from tournament winners (3 aspirants drawn with replacement, the
//! first best wins ties); consecutive pairs are crossed with probability `p_crossover`;
//! every offspring goes through the mutation chain; offspring that differ from their parent
//! are evaluated, unchanged ones keep their parent's fitness (DEAP re-evaluates only
//! invalidated fitnesses); the next population is the offspring plus the `elites` best
//! distinct trees so far (DEAP's hall of fame, not re-evaluated).
//!
//! Fitness is the mean objective over `seeds_per_evaluation` mission seeds. With
//! [`SeedSchedule::FreshPerGeneration`] (the default) every generation draws new seeds from
//! the design seed, shared by all its evaluations; [`SeedSchedule::Fixed`] uses one set for
//! the whole run, so a tree seen before is never simulated again.
//!
//! Budget: a generation costs (distinct changed trees) × seeds runs. When it cannot be
//! paid in full, the offspring it can pay for are evaluated, the rest dropped, and the run
//! ends; the budget is never exceeded. When the evaluator keeps its own budget of
//! simulations actually run (bt-eval's cache), that one governs (see `budget.rs`).

use crate::budget;
use crate::gen::{self, TreeShape};
use crate::genome::Genome;
use crate::ops::{self, MutationRates};
use bt_eval::Evaluator;
use bt_grammar::Tree;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Cedrata-GP's parameters (paper Table 2) and the run's budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GpConfig {
    /// Individuals per generation (Table 2: 25).
    pub population: usize,
    /// Best distinct trees carried over unchanged (Table 2: 3).
    pub elites: usize,
    /// Aspirants per tournament (Table 2: 3).
    pub tournament: usize,
    /// Probability that a pair of offspring is crossed (Table 2: 0.8).
    pub p_crossover: f64,
    /// Mutation probabilities (Table 2: uniform 0.05, shrink 0.1, node replacement 0.5,
    /// ephemeral 0.5), applied independently in that order.
    pub mutation: MutationRates,
    /// Probability that a level-2 node of a *grow* or regenerated subtree is a control
    /// node.
    pub p_subtree: f64,
    /// Mission seeds averaged per fitness (10, as Cedrata-GE; the paper does not say for
    /// GP).
    pub seeds_per_evaluation: usize,
    pub seed_schedule: SeedSchedule,
    /// Simulation runs the design may use.
    pub budget: u64,
    /// Stop after this many generations even if budget is left (`None`: budget only).
    pub max_generations: Option<usize>,
}

impl Default for GpConfig {
    fn default() -> Self {
        GpConfig {
            population: 25,
            elites: 3,
            tournament: 3,
            p_crossover: 0.8,
            mutation: MutationRates {
                uniform: 0.05,
                shrink: 0.1,
                node_replacement: 0.5,
                ephemeral: 0.5,
            },
            p_subtree: 0.5,
            seeds_per_evaluation: 10,
            seed_schedule: SeedSchedule::FreshPerGeneration,
            budget: 20_000,
            max_generations: None,
        }
    }
}

/// Which mission seeds a fitness averages over.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SeedSchedule {
    /// New seeds every generation, shared by the generation's evaluations.
    FreshPerGeneration,
    /// The same seeds for the whole run.
    Fixed,
}

/// What the caller's hook tells the run after each generation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    Continue,
    Stop,
}

/// What one generation did, for progress bars and the JSON log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationReport {
    /// 0 is the initial population.
    pub generation: usize,
    /// Individuals that received a fresh fitness (evaluated or memo hits).
    pub evaluated: usize,
    /// Offspring identical to their parent, which kept its fitness.
    pub unchanged: usize,
    /// Offspring dropped because the budget could not pay for them.
    pub unaffordable: usize,
    /// Distinct trees sent to the evaluator.
    pub distinct_trees: usize,
    /// Simulation runs requested in this generation, and in the whole run so far.
    pub runs: u64,
    pub runs_total: u64,
    pub budget: u64,
    /// Best and mean fitness of this generation's evaluated individuals.
    pub generation_best: Option<f64>,
    pub generation_mean: Option<f64>,
    /// Best fitness so far and its tree (canonical one-line text).
    #[serde(with = "budget::fitness_serde")]
    pub best_fitness: f64,
    pub best_tree: String,
    /// Mean number of nodes in the new population.
    pub mean_size: f64,
}

/// A finished run.
#[derive(Clone, Debug, Serialize)]
pub struct GpResult {
    #[serde(skip)]
    pub best: Tree,
    /// The best tree's canonical text.
    pub best_text: String,
    #[serde(with = "budget::fitness_serde")]
    pub best_fitness: f64,
    /// Generations run after the initial population.
    pub generations: usize,
    pub runs_used: u64,
    pub log: Vec<GenerationReport>,
}

/// Why a run could not start or produced nothing.
#[derive(Clone, Debug, PartialEq)]
pub enum GpError {
    Config(String),
    /// No individual could be evaluated.
    NothingEvaluated,
}

impl std::fmt::Display for GpError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GpError::Config(m) => write!(f, "invalid GP configuration: {m}"),
            GpError::NothingEvaluated => write!(f, "no individual was evaluated"),
        }
    }
}

impl std::error::Error for GpError {}

impl GpConfig {
    /// Checks the parameters, so that no setting can make the run panic or loop.
    pub fn validate(&self) -> Result<(), GpError> {
        let bad = |m: String| Err(GpError::Config(m));
        if self.population < 2 {
            return bad(format!(
                "population must be at least 2, not {}",
                self.population
            ));
        }
        if self.elites >= self.population {
            return bad(format!(
                "elites ({}) must be fewer than the population ({})",
                self.elites, self.population
            ));
        }
        if self.tournament == 0 {
            return bad("tournament size must be at least 1".into());
        }
        let m = self.mutation;
        for (name, p) in [
            ("crossover probability", self.p_crossover),
            ("uniform mutation probability", m.uniform),
            ("shrink mutation probability", m.shrink),
            ("node replacement probability", m.node_replacement),
            ("ephemeral mutation probability", m.ephemeral),
            ("subtree probability", self.p_subtree),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(format!("{name} must be in [0, 1], not {p}"));
            }
        }
        if self.seeds_per_evaluation == 0 {
            return bad("seeds per evaluation must be at least 1".into());
        }
        if self.budget < self.seeds_per_evaluation as u64 {
            return bad(format!(
                "budget {} cannot pay for one evaluation of {} seeds",
                self.budget, self.seeds_per_evaluation
            ));
        }
        Ok(())
    }

    fn shape(&self) -> TreeShape {
        TreeShape {
            p_subtree: self.p_subtree,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Individual {
    genome: Genome,
    /// Structural hash, so that identical trees are found without comparing them gene by
    /// gene (the canonical text is made only for the best tree, the memo and checkpoints).
    hash: u64,
    fitness: f64,
}

impl Individual {
    fn new(genome: Genome) -> Individual {
        Individual {
            hash: genome.hash64(),
            genome,
            fitness: f64::NAN,
        }
    }
    fn text(&self) -> String {
        self.genome.one_line()
    }
    fn same(&self, other: &Individual) -> bool {
        self.hash == other.hash && self.genome == other.genome
    }
}

/// A resumable snapshot of a run between generations.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GpCheckpoint {
    pub config: GpConfig,
    pub seed: u64,
    pub generation: usize,
    pub runs_used: u64,
    pub finished: bool,
    pub idle: usize,
    pub rng_word_pos: u128,
    pub seed_rng_word_pos: u128,
    /// Canonical texts and fitnesses of the population, best first.
    #[serde(with = "budget::pairs_serde")]
    pub population: Vec<(String, f64)>,
    #[serde(with = "budget::pairs_serde")]
    pub best: Vec<(String, f64)>,
    pub fixed_seeds: Vec<u64>,
    #[serde(with = "budget::pairs_serde")]
    pub memo: Vec<(String, f64)>,
    pub log: Vec<GenerationReport>,
}

/// Consecutive generations without a simulation after which a run ends (all offspring
/// unchanged or memo hits: the search has stalled and would never spend its budget).
pub const STALL_GENERATIONS: usize = 1000;

const OPERATOR_STREAM: u64 = 0;
const SEED_STREAM: u64 = 1;

/// A Cedrata-GP run that advances one generation per [`GpRun::step`].
pub struct GpRun {
    cfg: GpConfig,
    seed: u64,
    rng: ChaCha8Rng,
    seed_rng: ChaCha8Rng,
    /// Best first.
    population: Vec<Individual>,
    generation: usize,
    started: bool,
    finished: bool,
    idle: usize,
    runs_used: u64,
    best: Option<Individual>,
    best_text: String,
    fixed_seeds: Vec<u64>,
    memo: HashMap<String, f64>,
    log: Vec<GenerationReport>,
    /// Trees handed to the evaluator, overwritten each generation (not part of the state).
    trees: Vec<Tree>,
}

impl GpRun {
    /// A run of `cfg` from the design seed `seed`.
    pub fn new(cfg: &GpConfig, seed: u64) -> Result<GpRun, GpError> {
        cfg.validate()?;
        // Operators and mission seeds use separate streams, so changing an operator never
        // changes which mission seeds are drawn.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(OPERATOR_STREAM);
        let mut seed_rng = ChaCha8Rng::seed_from_u64(seed);
        seed_rng.set_stream(SEED_STREAM);
        Ok(GpRun {
            cfg: cfg.clone(),
            seed,
            rng,
            seed_rng,
            population: Vec::new(),
            generation: 0,
            started: false,
            finished: false,
            idle: 0,
            runs_used: 0,
            best: None,
            best_text: String::new(),
            fixed_seeds: Vec::new(),
            memo: HashMap::new(),
            log: Vec::new(),
            trees: Vec::new(),
        })
    }

    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Simulation runs requested so far.
    pub fn runs_used(&self) -> u64 {
        self.runs_used
    }

    /// Runs the next generation (the first call evaluates the initial population).
    /// Returns `None` once the budget is spent.
    pub fn step(&mut self, ev: &dyn Evaluator) -> Option<GenerationReport> {
        if self.finished {
            return None;
        }
        let report = if self.started {
            if self.population.len() < 2 {
                // Nothing to breed from (e.g. a checkpoint with an empty population).
                self.finished = true;
                return None;
            }
            self.generation += 1;
            self.next_generation(ev)
        } else {
            self.started = true;
            self.initial(ev)
        };
        if self
            .cfg
            .max_generations
            .is_some_and(|m| self.generation >= m)
        {
            self.finished = true;
        }
        self.idle = if report.runs == 0 { self.idle + 1 } else { 0 };
        if self.idle >= STALL_GENERATIONS {
            self.finished = true;
        }
        self.log.push(report.clone());
        Some(report)
    }

    /// The best tree found, its fitness, and the log.
    pub fn result(&self) -> Result<GpResult, GpError> {
        let best = self.best.as_ref().ok_or(GpError::NothingEvaluated)?;
        Ok(GpResult {
            best: best.genome.to_tree(),
            best_text: self.best_text.clone(),
            best_fitness: best.fitness,
            generations: self.generation,
            runs_used: self.runs_used,
            log: self.log.clone(),
        })
    }

    fn initial(&mut self, ev: &dyn Evaluator) -> GenerationReport {
        let shape = self.cfg.shape();
        let mut pop: Vec<Individual> = (0..self.cfg.population)
            .map(|_| Individual::new(gen::half_and_half(&mut self.rng, shape)))
            .collect();
        if self.cfg.seed_schedule == SeedSchedule::Fixed {
            self.fixed_seeds = (0..self.cfg.seeds_per_evaluation)
                .map(|_| self.seed_rng.random())
                .collect();
        }
        let all: Vec<usize> = (0..pop.len()).collect();
        let stats = self.evaluate(&mut pop, &all, ev);
        pop.retain(|i| !i.fitness.is_nan());
        sort_best_first(&mut pop);
        self.population = pop;
        self.report(stats)
    }

    /// The best `elites` distinct trees of the population (best first), topped up with
    /// duplicates when there are fewer distinct ones.
    fn elites(&self) -> Vec<Individual> {
        let e = self.cfg.elites;
        let mut out: Vec<Individual> = Vec::with_capacity(e);
        for ind in &self.population {
            if out.len() == e {
                break;
            }
            if !out.iter().any(|o| o.same(ind)) {
                out.push(*ind);
            }
        }
        let mut k = 0;
        while out.len() < e && k < self.population.len() {
            out.push(self.population[k]);
            k += 1;
        }
        out
    }

    /// Tournament: `tournament` aspirants with replacement, the best wins, the first
    /// drawn wins ties (DEAP's `selTournament`).
    fn tournament(&mut self) -> usize {
        let n = self.population.len();
        let mut best = self.rng.random_range(0..n);
        for _ in 1..self.cfg.tournament {
            let c = self.rng.random_range(0..n);
            if key(self.population[c].fitness) > key(self.population[best].fitness) {
                best = c;
            }
        }
        best
    }

    fn next_generation(&mut self, ev: &dyn Evaluator) -> GenerationReport {
        let cfg = self.cfg.clone();
        let shape = cfg.shape();
        let elites = self.elites();
        let n_off = cfg.population - cfg.elites;
        // Clone each tournament winner's tree once; its parent stays in the population
        // for the "did anything change" test.
        let parents: Vec<usize> = (0..n_off).map(|_| self.tournament()).collect();
        let mut trees: Vec<Genome> = parents.iter().map(|&w| self.population[w].genome).collect();
        for pair in trees.chunks_mut(2) {
            if let [a, b] = pair {
                if self.rng.random_bool(cfg.p_crossover) {
                    ops::crossover(&mut self.rng, a, b);
                }
            }
        }
        for t in trees.iter_mut() {
            ops::mutate(&mut self.rng, t, cfg.mutation, shape);
        }
        let mut off: Vec<Individual> = Vec::with_capacity(cfg.population);
        let mut changed = Vec::new();
        let mut unchanged = 0;
        for (t, &w) in trees.into_iter().zip(&parents) {
            let ind = Individual::new(t);
            let parent = &self.population[w];
            if ind.same(parent) {
                unchanged += 1;
                off.push(Individual {
                    fitness: parent.fitness,
                    ..ind
                });
            } else {
                changed.push(off.len());
                off.push(ind);
            }
        }
        let mut stats = self.evaluate(&mut off, &changed, ev);
        stats.unchanged = unchanged;
        off.retain(|i| !i.fitness.is_nan());
        off.extend(elites);
        sort_best_first(&mut off);
        self.population = off;
        self.report(stats)
    }

    /// Evaluates `inds[which]` on this generation's seeds (identical trees once); NaN
    /// marks an individual the budget could not pay for.
    fn evaluate(
        &mut self,
        inds: &mut [Individual],
        which: &[usize],
        ev: &dyn Evaluator,
    ) -> EvalStats {
        let seeds: Vec<u64> = match self.cfg.seed_schedule {
            SeedSchedule::Fixed => self.fixed_seeds.clone(),
            SeedSchedule::FreshPerGeneration => (0..self.cfg.seeds_per_evaluation)
                .map(|_| self.seed_rng.random())
                .collect(),
        };
        let mut stats = EvalStats::default();
        let fixed = self.cfg.seed_schedule == SeedSchedule::Fixed;
        let mut distinct = Distinct::default();
        let mut slot: Vec<Option<usize>> = vec![None; inds.len()];
        let mut memo_hits: Vec<(usize, f64)> = Vec::new();
        for &i in which {
            if fixed {
                if let Some(&f) = self.memo.get(&inds[i].text()) {
                    memo_hits.push((i, f));
                    continue;
                }
            }
            slot[i] = Some(distinct.find_or_add(inds, i));
        }
        let distinct = distinct.first_of;
        // The evaluator's boundary: only the distinct trees it is asked about are built,
        // into the trees of earlier generations.
        let mut pool = std::mem::take(&mut self.trees);
        for (k, &i) in distinct.iter().enumerate() {
            match pool.get_mut(k) {
                Some(t) => inds[i].genome.write_tree(t),
                None => pool.push(inds[i].genome.to_tree()),
            }
        }
        let trees: Vec<&Tree> = pool[..distinct.len()].iter().collect();
        let own_left = self.cfg.budget.saturating_sub(self.runs_used);
        let (objectives, paid) = budget::pay(ev, &trees, &seeds, own_left);
        drop(trees);
        self.trees = pool;
        let s = seeds.len();
        let fits: Vec<f64> = (0..paid)
            .map(|d| budget::mean_objective(objectives.get(d * s..(d + 1) * s)))
            .collect();
        if self.cfg.seed_schedule == SeedSchedule::Fixed {
            for (d, &f) in fits.iter().enumerate() {
                self.memo.insert(inds[distinct[d]].text(), f);
            }
        }
        for (i, f) in memo_hits {
            inds[i].fitness = f;
            stats.evaluated += 1;
        }
        for &i in which {
            match slot[i] {
                Some(d) if d < paid => {
                    inds[i].fitness = fits[d];
                    stats.evaluated += 1;
                }
                Some(_) => {
                    inds[i].fitness = f64::NAN;
                    stats.unaffordable += 1;
                }
                None => {}
            }
        }
        stats.distinct = paid;
        stats.runs = (paid * s) as u64;
        self.runs_used += stats.runs;
        if paid < distinct.len()
            || !budget::can_pay(ev, s, self.cfg.budget.saturating_sub(self.runs_used))
        {
            self.finished = true;
        }
        let mut sum = 0.0;
        for &i in which {
            let f = inds[i].fitness;
            if f.is_nan() {
                continue;
            }
            sum += f;
            if stats.generation_best.is_none_or(|b| f > b) {
                stats.generation_best = Some(f);
            }
            if self.best.as_ref().is_none_or(|b| f > b.fitness) {
                self.best = Some(inds[i]);
                self.best_text = inds[i].text();
            }
        }
        stats.generation_mean = (stats.evaluated > 0).then(|| sum / stats.evaluated as f64);
        stats
    }

    fn report(&self, s: EvalStats) -> GenerationReport {
        let n = self.population.len().max(1) as f64;
        let size: usize = self.population.iter().map(|i| i.genome.len()).sum();
        let (best_fitness, best_tree) = match &self.best {
            Some(b) => (b.fitness, self.best_text.clone()),
            None => (f64::NEG_INFINITY, String::new()),
        };
        GenerationReport {
            generation: self.generation,
            evaluated: s.evaluated,
            unchanged: s.unchanged,
            unaffordable: s.unaffordable,
            distinct_trees: s.distinct,
            runs: s.runs,
            runs_total: self.runs_used,
            budget: self.cfg.budget,
            generation_best: s.generation_best,
            generation_mean: s.generation_mean,
            best_fitness,
            best_tree,
            mean_size: size as f64 / n,
        }
    }

    /// A snapshot from which [`GpRun::resume`] continues bit for bit.
    pub fn checkpoint(&self) -> GpCheckpoint {
        let mut memo: Vec<(String, f64)> = self.memo.iter().map(|(k, v)| (k.clone(), *v)).collect();
        memo.sort_by(|a, b| a.0.cmp(&b.0));
        GpCheckpoint {
            config: self.cfg.clone(),
            seed: self.seed,
            generation: self.generation,
            runs_used: self.runs_used,
            finished: self.finished,
            idle: self.idle,
            rng_word_pos: self.rng.get_word_pos(),
            seed_rng_word_pos: self.seed_rng.get_word_pos(),
            population: self
                .population
                .iter()
                .map(|i| (i.text(), i.fitness))
                .collect(),
            best: self
                .best
                .iter()
                .map(|b| (self.best_text.clone(), b.fitness))
                .collect(),
            fixed_seeds: self.fixed_seeds.clone(),
            memo,
            log: self.log.clone(),
        }
    }

    /// Continues a run from a checkpoint.
    pub fn resume(ck: &GpCheckpoint) -> Result<GpRun, GpError> {
        let mut run = GpRun::new(&ck.config, ck.seed)?;
        run.rng.set_word_pos(ck.rng_word_pos);
        run.seed_rng.set_word_pos(ck.seed_rng_word_pos);
        run.generation = ck.generation;
        run.runs_used = ck.runs_used;
        run.finished = ck.finished;
        run.idle = ck.idle;
        run.started = true;
        run.fixed_seeds = ck.fixed_seeds.clone();
        run.memo = ck.memo.iter().cloned().collect();
        run.log = ck.log.clone();
        let load = |text: &str, fitness: f64| -> Result<Individual, GpError> {
            let tree = bt_grammar::parse_and_check(text).map_err(|p| {
                GpError::Config(format!(
                    "checkpoint tree `{text}`: {}",
                    p.first().map_or("", |p| p.message.as_str())
                ))
            })?;
            let genome = Genome::from_tree(&tree)
                .map_err(|e| GpError::Config(format!("checkpoint tree `{text}`: {e}")))?;
            let mut ind = Individual::new(genome);
            ind.fitness = fitness;
            Ok(ind)
        };
        for (text, f) in &ck.population {
            run.population.push(load(text, *f)?);
        }
        if let Some((text, f)) = ck.best.first() {
            run.best = Some(load(text, *f)?);
            run.best_text = text.clone();
        }
        Ok(run)
    }
}

/// Distinct trees in order of first appearance, found by hash and confirmed gene by gene.
#[derive(Default)]
struct Distinct {
    /// Index (in the individuals) of each distinct tree's first occurrence.
    first_of: Vec<usize>,
    /// The first distinct tree with a hash.
    by_hash: HashMap<u64, usize, BuildHasherDefault<KeyIsHash>>,
    /// The next distinct tree with the same hash (a collision), per distinct tree.
    next: Vec<Option<usize>>,
}

impl Distinct {
    /// The distinct tree that `inds[i]` is, added if it is new.
    fn find_or_add(&mut self, inds: &[Individual], i: usize) -> usize {
        let mut at = self.by_hash.get(&inds[i].hash).copied();
        let mut last = None;
        while let Some(d) = at {
            if inds[self.first_of[d]].same(&inds[i]) {
                return d;
            }
            last = Some(d);
            at = self.next[d];
        }
        let new = self.first_of.len();
        self.first_of.push(i);
        self.next.push(None);
        match last {
            Some(l) => self.next[l] = Some(new),
            None => {
                self.by_hash.insert(inds[i].hash, new);
            }
        }
        new
    }
}

/// A hasher for keys that are already hashes ([`Genome::hash64`]).
#[derive(Default)]
struct KeyIsHash(u64);

impl Hasher for KeyIsHash {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = x;
    }
}

#[derive(Default)]
struct EvalStats {
    evaluated: usize,
    unchanged: usize,
    unaffordable: usize,
    distinct: usize,
    runs: u64,
    generation_best: Option<f64>,
    generation_mean: Option<f64>,
}

/// Fitness as a sort key: NaN is the worst.
fn key(f: f64) -> f64 {
    if f.is_nan() {
        f64::NEG_INFINITY
    } else {
        f
    }
}

/// Best first; stable, so ties keep their order. Sorts indices and then moves each
/// individual once (an individual is a 750-byte genome).
fn sort_best_first(pop: &mut Vec<Individual>) {
    let mut order: Vec<(f64, usize)> = pop.iter().map(|i| (key(i.fitness), 0)).collect();
    for (k, o) in order.iter_mut().enumerate() {
        o.1 = k;
    }
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    if order.iter().enumerate().all(|(k, o)| o.1 == k) {
        return;
    }
    *pop = order.iter().map(|o| pop[o.1]).collect();
}

/// Runs Cedrata-GP to the end of its budget or until `on_generation` says stop.
pub fn run(
    cfg: &GpConfig,
    ev: &dyn Evaluator,
    seed: u64,
    mut on_generation: impl FnMut(&GenerationReport) -> Control,
) -> Result<GpResult, GpError> {
    let mut r = GpRun::new(cfg, seed)?;
    while let Some(rep) = r.step(ev) {
        if on_generation(&rep) == Control::Stop {
            break;
        }
    }
    r.result()
}

#[cfg(test)]
mod tests {
    use super::*;
    use bt_eval::contract::distinct_modules;
    use bt_eval::FnEvaluator;
    use std::sync::atomic::{AtomicU64, Ordering};

    fn small(budget: u64) -> GpConfig {
        GpConfig {
            seeds_per_evaluation: 2,
            budget,
            ..GpConfig::default()
        }
    }

    bt_eval::run_contract_tests! {
        config: GpConfig,
        state: GpRun,
        checkpoint: GpCheckpoint,
        budgets: [(50, 2), (1000, 3), (1237, 3), (777, 10), (20_000, 10)],
        resume_after: 7,
    }

    #[test]
    fn improves_over_generations() {
        let ev = FnEvaluator(distinct_modules);
        let cfg = GpConfig {
            seeds_per_evaluation: 1,
            budget: 25 + 22 * 150,
            ..GpConfig::default()
        };
        let r = run(&cfg, &ev, 1, |_| Control::Continue).unwrap();
        let first = &r.log[0];
        let last = r.log.last().unwrap();
        assert!(r.generations >= 100, "{}", r.generations);
        assert!(r.best_fitness >= first.generation_best.unwrap() + 1.0);
        assert!(last.generation_mean.unwrap() > first.generation_mean.unwrap() + 1.0);
        assert!(r.best_fitness.floor() >= 7.0, "{}", r.best_fitness);
        validate_text(&r.best_text);
        crate::validate(&r.best).unwrap();
        // elites survive: the best fitness never goes down
        for w in r.log.windows(2) {
            assert!(w[1].best_fitness >= w[0].best_fitness);
        }
    }

    fn validate_text(t: &str) {
        assert!(bt_grammar::parse_and_check(t).is_ok(), "{t}");
    }

    #[test]
    fn unchanged_offspring_and_fixed_seeds_cost_nothing() {
        let calls = AtomicU64::new(0);
        let ev = FnEvaluator(|t: &Tree, s: u64| {
            calls.fetch_add(1, Ordering::Relaxed);
            distinct_modules(t, s)
        });
        let cfg = GpConfig {
            seed_schedule: SeedSchedule::Fixed,
            max_generations: Some(40),
            ..small(1_000_000)
        };
        let r = run(&cfg, &ev, 2, |_| Control::Continue).unwrap();
        let evaluated: usize = r.log.iter().map(|g| g.evaluated).sum();
        let paid = calls.load(Ordering::Relaxed) as usize / 2;
        assert!(paid < evaluated, "{paid} vs {evaluated}");
        assert!(r.log.iter().any(|g| g.unchanged > 0));
        assert_eq!(r.generations, 40);
    }

    #[test]
    fn distinct_trees_are_found_through_hash_collisions() {
        let g = |src: &str| {
            Individual::new(Genome::from_tree(&bt_grammar::parse_and_check(src).unwrap()).unwrap())
        };
        let (a, b) = (g("sequence { stop }"), g("selector { stop }"));
        // b forced onto a's hash: a collision that only the genes can settle
        let b = Individual { hash: a.hash, ..b };
        let inds = [a, b, a, b, g("sequence { stop }")];
        let mut d = Distinct::default();
        let found: Vec<usize> = (0..inds.len()).map(|i| d.find_or_add(&inds, i)).collect();
        assert_eq!(found, vec![0, 1, 0, 1, 0]);
        assert_eq!(d.first_of, vec![0, 1]);
    }

    #[test]
    fn bad_configurations_are_errors() {
        let bad = [
            GpConfig {
                population: 1,
                ..small(100)
            },
            GpConfig {
                elites: 25,
                ..small(100)
            },
            GpConfig {
                tournament: 0,
                ..small(100)
            },
            GpConfig {
                p_crossover: -0.1,
                ..small(100)
            },
            GpConfig {
                seeds_per_evaluation: 0,
                ..small(100)
            },
            GpConfig {
                budget: 1,
                ..small(100)
            },
        ];
        for cfg in bad {
            assert!(
                matches!(GpRun::new(&cfg, 0), Err(GpError::Config(_))),
                "{cfg:?}"
            );
        }
    }
}
