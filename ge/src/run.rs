//! One Cedrata-GE run: PonyGE2's generational loop under a budget of simulation runs.
//!
//! Generation 0 evaluates `population` individuals from `uniform_tree`. Each later
//! generation: truncation (best 50 %, invalid individuals left out), pairs of distinct
//! parents crossed until `population − elites` children exist (PonyGE2 makes pairs, so 100
//! children for 99 places), every child mutated, the valid children evaluated, and the next
//! population is the elite(s) of the old one followed by the children, best first, cut to
//! `population` (the worst child is dropped, as in PonyGE2).
//!
//! Fitness is the mean objective over `seeds_per_evaluation` mission seeds. With
//! [`SeedSchedule::FreshPerGeneration`] (the default) every generation draws new seeds from
//! the design seed and all its individuals are evaluated on the same seeds, as a PonyGE2
//! fitness script that samples instances per generation does; elites keep the fitness they
//! earned, as in PonyGE2. [`SeedSchedule::Fixed`] uses one set of seeds for the whole run,
//! so a tree seen before is never simulated again.
//!
//! Budget: a generation costs (distinct valid trees evaluated) × seeds runs. Invalid
//! children cost nothing; identical trees in one generation are evaluated once (the
//! simulation is a pure function of tree and seed). When the budget cannot pay for the
//! whole generation, the children it can pay for are evaluated and the rest dropped, and
//! the run ends; the budget is never exceeded. When the evaluator keeps its own budget of
//! simulations actually run (bt-eval's cache), that one governs (see `budget.rs`).

use crate::budget;
use crate::grammar::{Grammar, GrammarError};
use crate::mapper::{Invalid, MapLimits, Scratch};
use crate::ops;
use bt_eval::Evaluator;
use bt_grammar::Tree;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Arc;

/// Cedrata-GE's parameters (paper Table 2) and the run's budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeConfig {
    /// Individuals per generation (Table 2: 100).
    pub population: usize,
    /// Best old individuals copied into the next generation (Table 2: 1).
    pub elites: usize,
    /// Fraction of the population that truncation keeps as parents (Table 2: 50 %).
    pub selection_proportion: f64,
    /// Probability that a pair of parents is crossed (Table 2: 0.9).
    pub p_crossover: f64,
    /// Probability that a used codon is redrawn (Table 2: 0.01).
    pub p_mutation: f64,
    /// Codons are drawn in `0..=codon_size` (Table 2: 1000, PonyGE2's inclusive bound).
    pub codon_size: u32,
    /// Wrapping and depth limit of the mapper (PonyGE2 defaults: no wrapping, depth 90).
    pub map_limits: MapLimits,
    /// Longest genome a child may have; longer children are cut. PonyGE2 has no cap (its
    /// genomes grow about 50× in 200 generations); `None` keeps that.
    pub max_genome_length: Option<usize>,
    /// Mission seeds averaged per fitness (Cedrata-GE: 10).
    pub seeds_per_evaluation: usize,
    pub seed_schedule: SeedSchedule,
    /// Simulation runs the design may use.
    pub budget: u64,
    /// Stop after this many generations even if budget is left (`None`: budget only).
    pub max_generations: Option<usize>,
}

impl Default for GeConfig {
    fn default() -> Self {
        GeConfig {
            population: 100,
            elites: 1,
            selection_proportion: 0.5,
            p_crossover: 0.9,
            p_mutation: 0.01,
            codon_size: 1000,
            map_limits: MapLimits::default(),
            max_genome_length: None,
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
    /// New seeds every generation, shared by the generation's individuals.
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
    /// Individuals that received a fitness (valid ones, including memo hits).
    pub evaluated: usize,
    /// Invalid children (worst fitness, not simulated).
    pub invalid: usize,
    /// The invalid children by reason.
    pub invalid_reasons: InvalidCounts,
    /// Valid children dropped because the budget could not pay for them.
    pub unaffordable: usize,
    /// Distinct trees sent to the evaluator.
    pub distinct_trees: usize,
    /// Simulation runs requested in this generation, and in the whole run so far.
    pub runs: u64,
    pub runs_total: u64,
    pub budget: u64,
    /// Best fitness of this generation's evaluated individuals (None if there were none).
    pub generation_best: Option<f64>,
    /// Mean fitness of this generation's evaluated individuals.
    pub generation_mean: Option<f64>,
    /// Best fitness so far and its tree (canonical one-line text).
    #[serde(with = "budget::fitness_serde")]
    pub best_fitness: f64,
    pub best_tree: String,
    /// Mean used codons and mean genome length of the new population.
    pub mean_used_codons: f64,
    pub mean_genome_length: f64,
}

/// Invalid individuals by reason (see [`Invalid`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct InvalidCounts {
    pub codons_exhausted: usize,
    pub too_many_actions: usize,
    pub too_many_conditions: usize,
    pub too_deep: usize,
    pub rejected_by_checker: usize,
}

impl InvalidCounts {
    fn add(&mut self, why: &Invalid) {
        match why {
            Invalid::CodonsExhausted { .. } => self.codons_exhausted += 1,
            Invalid::TooMany { what, .. } if *what == "actions" => self.too_many_actions += 1,
            Invalid::TooMany { .. } => self.too_many_conditions += 1,
            Invalid::TooDeep { .. } => self.too_deep += 1,
            Invalid::Rejected(_) => self.rejected_by_checker += 1,
        }
    }
}

/// A finished run.
#[derive(Clone, Debug, Serialize)]
pub struct GeResult {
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
pub enum GeError {
    Config(String),
    Grammar(GrammarError),
    /// No valid individual could be evaluated (e.g. a budget below one evaluation).
    NothingEvaluated,
}

impl std::fmt::Display for GeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GeError::Config(m) => write!(f, "invalid GE configuration: {m}"),
            GeError::Grammar(e) => write!(f, "grammar: {e}"),
            GeError::NothingEvaluated => write!(f, "no valid individual was evaluated"),
        }
    }
}

impl std::error::Error for GeError {}

impl GeConfig {
    /// Checks the parameters, so that no setting can make the run panic or loop.
    pub fn validate(&self) -> Result<(), GeError> {
        let bad = |m: String| Err(GeError::Config(m));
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
        for (name, p) in [
            ("selection proportion", self.selection_proportion),
            ("crossover probability", self.p_crossover),
            ("mutation probability", self.p_mutation),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(format!("{name} must be in [0, 1], not {p}"));
            }
        }
        if self.seeds_per_evaluation == 0 {
            return bad("seeds per evaluation must be at least 1".into());
        }
        if self.codon_size < 16 {
            return bad(format!("codon size {} is too small", self.codon_size));
        }
        if self.max_genome_length == Some(0) {
            return bad("max genome length must be positive".into());
        }
        if self.budget < self.seeds_per_evaluation as u64 {
            return bad(format!(
                "budget {} cannot pay for one evaluation of {} seeds",
                self.budget, self.seeds_per_evaluation
            ));
        }
        Ok(())
    }
}

/// One individual: genome, its mapping, and its fitness once evaluated.
#[derive(Clone, Debug)]
struct Individual {
    genome: Vec<u32>,
    /// Used codons when valid.
    used: Option<usize>,
    /// The checked tree and its canonical text, when valid.
    tree: Option<Arc<(Tree, String)>>,
    invalid: Option<Invalid>,
    fitness: f64,
}

/// A resumable snapshot of a run between generations.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GeCheckpoint {
    pub config: GeConfig,
    pub seed: u64,
    pub generation: usize,
    pub runs_used: u64,
    pub finished: bool,
    pub rng_word_pos: u128,
    pub seed_rng_word_pos: u128,
    /// Genomes and fitnesses of the population (the mapping is recomputed on resume).
    #[serde(with = "budget::pairs_serde")]
    pub population: Vec<(Vec<u32>, f64)>,
    #[serde(with = "budget::pairs_serde")]
    pub best: Vec<(String, f64)>,
    pub fixed_seeds: Vec<u64>,
    #[serde(with = "budget::pairs_serde")]
    pub memo: Vec<(String, f64)>,
    pub log: Vec<GenerationReport>,
}

/// A Cedrata-GE run that advances one generation per [`GeRun::step`].
pub struct GeRun {
    cfg: GeConfig,
    grammar: Grammar,
    seed: u64,
    rng: ChaCha8Rng,
    seed_rng: ChaCha8Rng,
    population: Vec<Individual>,
    generation: usize,
    started: bool,
    finished: bool,
    runs_used: u64,
    best: Option<(Arc<(Tree, String)>, f64)>,
    fixed_seeds: Vec<u64>,
    /// Fitness by canonical text, under the fixed seed schedule.
    memo: HashMap<String, f64>,
    /// Checked trees by phenotype text, so a phenotype is parsed once per run.
    trees: HashMap<String, Result<Arc<(Tree, String)>, String>>,
    scratch: Scratch,
    log: Vec<GenerationReport>,
    idle: usize,
}

/// Consecutive generations without a simulation after which a run ends.
pub const STALL_GENERATIONS: usize = 1000;

/// Stream of the operators' random numbers; evaluation seeds come from another stream, so
/// changing an operator never changes which mission seeds are used.
const OPERATOR_STREAM: u64 = 0;
const SEED_STREAM: u64 = 1;

fn streams(seed: u64) -> (ChaCha8Rng, ChaCha8Rng) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(OPERATOR_STREAM);
    let mut seed_rng = ChaCha8Rng::seed_from_u64(seed);
    seed_rng.set_stream(SEED_STREAM);
    (rng, seed_rng)
}

impl GeRun {
    /// A run of `cfg` from the design seed `seed` over the Cedrata grammar.
    pub fn new(cfg: &GeConfig, seed: u64) -> Result<GeRun, GeError> {
        cfg.validate()?;
        let grammar = Grammar::cedrata().map_err(GeError::Grammar)?;
        let (rng, seed_rng) = streams(seed);
        Ok(GeRun {
            cfg: cfg.clone(),
            grammar,
            seed,
            rng,
            seed_rng,
            population: Vec::new(),
            generation: 0,
            started: false,
            finished: false,
            runs_used: 0,
            best: None,
            fixed_seeds: Vec::new(),
            memo: HashMap::new(),
            trees: HashMap::new(),
            scratch: Scratch::default(),
            log: Vec::new(),
            idle: 0,
        })
    }

    /// Whether the budget is spent (or the last generation could not be paid in full).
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
        if self.cfg.budget.saturating_sub(self.runs_used) < self.cfg.seeds_per_evaluation as u64
            || self
                .cfg
                .max_generations
                .is_some_and(|m| self.generation >= m)
        {
            self.finished = true;
        }
        // Generations that cost nothing (all memo hits or all invalid) do not spend the
        // budget; a long run of them means the search has stalled.
        self.idle = if report.runs == 0 { self.idle + 1 } else { 0 };
        if self.idle >= STALL_GENERATIONS {
            self.finished = true;
        }
        self.log.push(report.clone());
        Some(report)
    }

    /// The best tree found, its fitness, and the log.
    pub fn result(&self) -> Result<GeResult, GeError> {
        let (best, fit) = self.best.as_ref().ok_or(GeError::NothingEvaluated)?;
        Ok(GeResult {
            best: best.0.clone(),
            best_text: best.1.clone(),
            best_fitness: *fit,
            generations: self.generation,
            runs_used: self.runs_used,
            log: self.log.clone(),
        })
    }

    fn initial(&mut self, ev: &dyn Evaluator) -> GenerationReport {
        let mut pop = Vec::with_capacity(self.cfg.population);
        for _ in 0..self.cfg.population {
            // uniform_tree derivations are valid by construction except for the count
            // limits; redraw those (PonyGE2's grammar has no such limit).
            let mut ind = None;
            for _ in 0..1000 {
                let genome = ops::uniform_tree(
                    &self.grammar,
                    &mut self.rng,
                    self.cfg.codon_size,
                    self.cfg.map_limits.max_depth,
                );
                let cand = self.individual(genome);
                let ok = cand.invalid.is_none();
                ind = Some(cand);
                if ok {
                    break;
                }
            }
            if let Some(ind) = ind {
                pop.push(ind);
            }
        }
        if self.cfg.seed_schedule == SeedSchedule::Fixed {
            self.fixed_seeds = (0..self.cfg.seeds_per_evaluation)
                .map(|_| self.seed_rng.random())
                .collect();
        }
        let stats = self.evaluate(&mut pop, ev);
        sort_best_first(&mut pop);
        self.population = pop;
        self.report(stats)
    }

    fn next_generation(&mut self, ev: &dyn Evaluator) -> GenerationReport {
        let cfg = self.cfg.clone();
        // Truncation over the sorted population; invalid parents are left out so that
        // crossover never sees them (PonyGE2 raises an exception there).
        let keep = ((cfg.population as f64 * cfg.selection_proportion) as usize).max(2);
        let mut parents: Vec<usize> = (0..self.population.len())
            .filter(|&i| self.population[i].invalid.is_none())
            .take(keep)
            .collect();
        if parents.len() < 2 {
            parents = (0..self.population.len().min(keep)).collect();
        }
        let wanted = cfg.population - cfg.elites;
        let mut kids: Vec<Individual> = Vec::with_capacity(wanted + 1);
        while kids.len() < wanted {
            // Two distinct parents, uniform (PonyGE2's random.sample(parents, 2)).
            let n = parents.len();
            let (a, b) = if n < 2 {
                (parents[0], parents[0])
            } else {
                let i = self.rng.random_range(0..n);
                let mut j = self.rng.random_range(0..n - 1);
                if j >= i {
                    j += 1;
                }
                (parents[i], parents[j])
            };
            let (pa, pb) = (&self.population[a], &self.population[b]);
            let ma = pa.used.unwrap_or(pa.genome.len());
            let mb = pb.used.unwrap_or(pb.genome.len());
            let (c0, c1) = ops::variable_onepoint(
                &mut self.rng,
                &pa.genome,
                ma,
                &pb.genome,
                mb,
                cfg.p_crossover,
            );
            for mut c in [c0, c1] {
                if let Some(cap) = cfg.max_genome_length {
                    c.truncate(cap);
                }
                // Map after crossover to know the used region, mutate it, map again.
                let region = match self.grammar.map(&c, cfg.map_limits, &mut self.scratch) {
                    Ok(m) => m.used_codons.min(c.len()),
                    Err(_) => c.len(),
                };
                ops::int_flip_per_codon(
                    &mut self.rng,
                    &mut c,
                    region,
                    cfg.p_mutation,
                    cfg.codon_size,
                );
                let kid = self.individual(c);
                kids.push(kid);
            }
        }
        let stats = self.evaluate(&mut kids, ev);
        kids.retain(|k| !k.fitness.is_nan());
        sort_best_first(&mut kids);
        let mut next: Vec<Individual> =
            self.population[..cfg.elites.min(self.population.len())].to_vec();
        next.extend(kids);
        sort_best_first(&mut next);
        next.truncate(cfg.population);
        self.population = next;
        self.report(stats)
    }

    /// Maps a genome and, when valid, checks its text into a tree (once per phenotype).
    fn individual(&mut self, genome: Vec<u32>) -> Individual {
        match self
            .grammar
            .map(&genome, self.cfg.map_limits, &mut self.scratch)
        {
            Err(e) => Individual {
                genome,
                used: None,
                tree: None,
                invalid: Some(e),
                fitness: f64::NEG_INFINITY,
            },
            Ok(m) => {
                let text = &self.scratch.text;
                let checked = match self.trees.get(text) {
                    Some(t) => t.clone(),
                    None => {
                        let t = check_phenotype(text);
                        self.trees.insert(text.clone(), t.clone());
                        t
                    }
                };
                match checked {
                    Ok(t) => Individual {
                        genome,
                        used: Some(m.used_codons),
                        tree: Some(t),
                        invalid: None,
                        fitness: f64::NAN,
                    },
                    Err(msg) => Individual {
                        genome,
                        used: None,
                        tree: None,
                        invalid: Some(Invalid::Rejected(msg)),
                        fitness: f64::NEG_INFINITY,
                    },
                }
            }
        }
    }

    /// Gives every valid individual a fitness (NaN marks "budget could not pay"), invalid
    /// ones the worst fitness; returns (evaluated, invalid, unaffordable, distinct, runs).
    fn evaluate(&mut self, inds: &mut [Individual], ev: &dyn Evaluator) -> EvalStats {
        let seeds: Vec<u64> = match self.cfg.seed_schedule {
            SeedSchedule::Fixed => self.fixed_seeds.clone(),
            SeedSchedule::FreshPerGeneration => (0..self.cfg.seeds_per_evaluation)
                .map(|_| self.seed_rng.random())
                .collect(),
        };
        let n_seeds = seeds.len() as u64;
        let mut stats = EvalStats::default();
        // Distinct trees in order of first appearance; an individual points at its tree.
        let mut distinct: Vec<Arc<(Tree, String)>> = Vec::new();
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut slot: Vec<Option<usize>> = vec![None; inds.len()];
        for (i, ind) in inds.iter_mut().enumerate() {
            let Some(t) = &ind.tree else {
                ind.fitness = f64::NEG_INFINITY;
                stats.invalid += 1;
                if let Some(why) = &ind.invalid {
                    stats.reasons.add(why);
                }
                continue;
            };
            if let Some(&f) = self.memo.get(&t.1) {
                ind.fitness = f;
                stats.evaluated += 1;
                continue;
            }
            if let Some(&d) = index.get(t.1.as_str()) {
                slot[i] = Some(d);
                continue;
            }
            index.insert(t.1.clone(), distinct.len());
            slot[i] = Some(distinct.len());
            distinct.push(t.clone());
        }
        let trees: Vec<&Tree> = distinct.iter().map(|t| &t.0).collect();
        let own_left = self.cfg.budget.saturating_sub(self.runs_used);
        let (objectives, paid) = budget::pay(ev, &trees, &seeds, own_left);
        let fits: Vec<f64> = (0..paid)
            .map(|d| budget::mean_objective(objectives.get(d * seeds.len()..(d + 1) * seeds.len())))
            .collect();
        for (i, ind) in inds.iter_mut().enumerate() {
            match slot[i] {
                Some(d) if d < paid => {
                    ind.fitness = fits[d];
                    stats.evaluated += 1;
                }
                Some(_) => {
                    // The budget could not pay for this tree: it is dropped.
                    ind.fitness = f64::NAN;
                    stats.unaffordable += 1;
                }
                None => {}
            }
        }
        if self.cfg.seed_schedule == SeedSchedule::Fixed {
            for (t, &f) in distinct.iter().zip(&fits) {
                self.memo.insert(t.1.clone(), f);
            }
        }
        stats.distinct = paid;
        stats.runs = paid as u64 * n_seeds;
        self.runs_used += stats.runs;
        if paid < distinct.len()
            || !budget::can_pay(
                ev,
                seeds.len(),
                self.cfg.budget.saturating_sub(self.runs_used),
            )
        {
            self.finished = true;
        }
        let mut gen_best: Option<f64> = None;
        let mut sum = 0.0;
        for ind in inds.iter() {
            if let (Some(t), false) = (&ind.tree, ind.fitness.is_nan()) {
                sum += ind.fitness;
                if gen_best.is_none_or(|b| ind.fitness > b) {
                    gen_best = Some(ind.fitness);
                }
                if self.best.as_ref().is_none_or(|(_, b)| ind.fitness > *b) {
                    self.best = Some((t.clone(), ind.fitness));
                }
            }
        }
        stats.generation_best = gen_best;
        stats.generation_mean = (stats.evaluated > 0).then(|| sum / stats.evaluated as f64);
        stats
    }

    fn report(&self, s: EvalStats) -> GenerationReport {
        let n = self.population.len().max(1) as f64;
        let used: usize = self.population.iter().filter_map(|i| i.used).sum();
        let valid = self
            .population
            .iter()
            .filter(|i| i.used.is_some())
            .count()
            .max(1);
        let len: usize = self.population.iter().map(|i| i.genome.len()).sum();
        let (best_fitness, best_tree) = match &self.best {
            Some((t, f)) => (*f, t.1.clone()),
            None => (f64::NEG_INFINITY, String::new()),
        };
        GenerationReport {
            generation: self.generation,
            evaluated: s.evaluated,
            invalid: s.invalid,
            invalid_reasons: s.reasons,
            unaffordable: s.unaffordable,
            distinct_trees: s.distinct,
            runs: s.runs,
            runs_total: self.runs_used,
            budget: self.cfg.budget,
            generation_best: s.generation_best,
            generation_mean: s.generation_mean,
            best_fitness,
            best_tree,
            mean_used_codons: used as f64 / valid as f64,
            mean_genome_length: len as f64 / n,
        }
    }

    /// A snapshot from which [`GeRun::resume`] continues bit for bit.
    pub fn checkpoint(&self) -> GeCheckpoint {
        GeCheckpoint {
            config: self.cfg.clone(),
            seed: self.seed,
            generation: self.generation,
            runs_used: self.runs_used,
            finished: self.finished,
            rng_word_pos: self.rng.get_word_pos(),
            seed_rng_word_pos: self.seed_rng.get_word_pos(),
            population: self
                .population
                .iter()
                .map(|i| (i.genome.clone(), i.fitness))
                .collect(),
            best: self.best.iter().map(|(t, f)| (t.1.clone(), *f)).collect(),
            fixed_seeds: self.fixed_seeds.clone(),
            memo: {
                let mut m: Vec<(String, f64)> =
                    self.memo.iter().map(|(k, v)| (k.clone(), *v)).collect();
                m.sort_by(|a, b| a.0.cmp(&b.0));
                m
            },
            log: self.log.clone(),
        }
    }

    /// Continues a run from a checkpoint (started, i.e. after at least generation 0).
    pub fn resume(ck: &GeCheckpoint) -> Result<GeRun, GeError> {
        let mut run = GeRun::new(&ck.config, ck.seed)?;
        run.rng.set_word_pos(ck.rng_word_pos);
        run.seed_rng.set_word_pos(ck.seed_rng_word_pos);
        run.generation = ck.generation;
        run.runs_used = ck.runs_used;
        run.finished = ck.finished;
        run.started = true;
        run.fixed_seeds = ck.fixed_seeds.clone();
        run.memo = ck.memo.iter().cloned().collect();
        run.log = ck.log.clone();
        for (genome, fitness) in &ck.population {
            let mut ind = run.individual(genome.clone());
            ind.fitness = *fitness;
            run.population.push(ind);
        }
        if let Some((text, f)) = ck.best.first() {
            let t = check_phenotype(text)
                .map_err(|m| GeError::Config(format!("checkpoint's best tree: {m}")))?;
            run.best = Some((t, *f));
        }
        Ok(run)
    }
}

#[derive(Default)]
struct EvalStats {
    evaluated: usize,
    invalid: usize,
    reasons: InvalidCounts,
    unaffordable: usize,
    distinct: usize,
    runs: u64,
    generation_best: Option<f64>,
    generation_mean: Option<f64>,
}

/// Best first; stable, so ties keep their order (as PonyGE2's sort). NaN sorts last.
fn sort_best_first(pop: &mut [Individual]) {
    pop.sort_by(|a, b| {
        let fa = if a.fitness.is_nan() {
            f64::NEG_INFINITY
        } else {
            a.fitness
        };
        let fb = if b.fitness.is_nan() {
            f64::NEG_INFINITY
        } else {
            b.fitness
        };
        fb.total_cmp(&fa)
    });
}

/// Parses and checks a phenotype into a tree and its canonical one-line text.
fn check_phenotype(text: &str) -> Result<Arc<(Tree, String)>, String> {
    match bt_grammar::parse_and_check(text) {
        Ok(t) => {
            let canon = bt_grammar::print_one_line(&t);
            Ok(Arc::new((t, canon)))
        }
        Err(ps) => Err(ps
            .iter()
            .map(|p| p.message.clone())
            .collect::<Vec<_>>()
            .join("; ")),
    }
}

/// Runs Cedrata-GE to the end of its budget or until `on_generation` says stop.
pub fn run(
    cfg: &GeConfig,
    ev: &dyn Evaluator,
    seed: u64,
    mut on_generation: impl FnMut(&GenerationReport) -> Control,
) -> Result<GeResult, GeError> {
    let mut r = GeRun::new(cfg, seed)?;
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
    use bt_grammar::LeafKind;
    use std::sync::atomic::{AtomicU64, Ordering};

    fn small(budget: u64) -> GeConfig {
        GeConfig {
            population: 30,
            seeds_per_evaluation: 2,
            budget,
            ..GeConfig::default()
        }
    }

    bt_eval::run_contract_tests! {
        config: GeConfig,
        state: GeRun,
        checkpoint: GeCheckpoint,
        budgets: [(60, 2), (1000, 3), (1237, 3), (777, 10)],
        resume_after: 4,
    }

    #[test]
    fn improves_over_generations() {
        let ev = FnEvaluator(distinct_modules);
        let cfg = GeConfig {
            seeds_per_evaluation: 1,
            budget: 100 * 60,
            ..GeConfig::default()
        };
        let r = run(&cfg, &ev, 1, |_| Control::Continue).unwrap();
        let first = &r.log[0];
        let last = r.log.last().unwrap();
        assert!(r.generations >= 40, "{}", r.generations);
        assert!(
            r.best_fitness >= first.generation_best.unwrap() + 1.0,
            "{} vs {:?}",
            r.best_fitness,
            first.generation_best
        );
        assert!(last.generation_mean.unwrap() > first.generation_mean.unwrap() + 1.0);
        // the best tree is a valid Cedrata tree with its fitness' distinct modules
        let (a, c) = r.best.leaf_counts();
        assert!(a <= 4 && c <= 4);
        assert!(r.best_fitness.floor() >= 7.0, "{}", r.best_fitness);
        assert!(bt_grammar::parse_and_check(&r.best_text).is_ok());
        let _ = LeafKind::Action;
    }

    #[test]
    fn fixed_seeds_never_pay_twice_for_a_tree() {
        let calls = AtomicU64::new(0);
        let ev = FnEvaluator(|t: &Tree, s: u64| {
            calls.fetch_add(1, Ordering::Relaxed);
            distinct_modules(t, s)
        });
        let cfg = GeConfig {
            seed_schedule: SeedSchedule::Fixed,
            max_generations: Some(30),
            ..small(1_000_000)
        };
        let r = run(&cfg, &ev, 2, |_| Control::Continue).unwrap();
        let evaluated: usize = r.log.iter().map(|g| g.evaluated).sum();
        let paid = calls.load(Ordering::Relaxed) as usize / 2;
        assert!(
            paid < evaluated,
            "memo hits are free: {paid} vs {evaluated}"
        );
        assert_eq!(r.generations, 30);
    }

    #[test]
    fn mostly_invalid_populations_do_not_stop_the_run() {
        // Genomes cut to 6 codons cannot finish a tree: nearly every child is invalid.
        let ev = FnEvaluator(distinct_modules);
        let cfg = GeConfig {
            max_genome_length: Some(6),
            max_generations: Some(20),
            ..small(100_000)
        };
        let r = run(&cfg, &ev, 4, |_| Control::Continue).unwrap();
        assert_eq!(r.generations, 20);
        let late = &r.log[5];
        assert!(late.invalid * 2 > cfg.population, "{late:?}");
        assert_eq!(
            late.invalid_reasons.codons_exhausted, late.invalid,
            "{late:?}"
        );
    }

    #[test]
    fn bad_configurations_are_errors() {
        let bad = [
            GeConfig {
                population: 1,
                ..small(100)
            },
            GeConfig {
                elites: 30,
                ..small(100)
            },
            GeConfig {
                p_crossover: 1.5,
                ..small(100)
            },
            GeConfig {
                seeds_per_evaluation: 0,
                ..small(100)
            },
            GeConfig {
                budget: 1,
                ..small(100)
            },
        ];
        for cfg in bad {
            assert!(
                matches!(GeRun::new(&cfg, 0), Err(GeError::Config(_))),
                "{cfg:?}"
            );
        }
    }
}
