//! Cedrata-GP as a [`Method`] of the shared generational run (`bt_eval::generational`):
//! DEAP's elitist generational loop.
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
//! The loop itself — seeds, evaluation, the evaluator's budget, the best tree, the log,
//! checkpoints — is [`bt_eval::generational::Run`]'s; this file holds only GP's genome,
//! operators, selection and decoding.

use crate::gen::{self, TreeShape};
use crate::genome::Genome;
use crate::ops::{self, MutationRates};
use bt_eval::generational::{self, sort_best_first, Method, Scored, Settings};
use bt_grammar::Tree;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

pub use bt_eval::generational::{Control, RunError, SeedSchedule, STALL_GENERATIONS};

/// Cedrata-GP's parameters (paper Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GpConfig {
    /// Population (Table 2: 25), elites (Table 2: 3; the best distinct trees carried over
    /// unchanged), seeds per evaluation, seed schedule and generation limit.
    #[serde(flatten)]
    pub run: Settings,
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
}

impl Default for GpConfig {
    fn default() -> Self {
        GpConfig {
            run: Settings::new(25, 3),
            tournament: 3,
            p_crossover: 0.8,
            mutation: MutationRates {
                uniform: 0.05,
                shrink: 0.1,
                node_replacement: 0.5,
                ephemeral: 0.5,
            },
            p_subtree: 0.5,
        }
    }
}

impl GpConfig {
    /// Checks GP's own parameters (the run checks the [`Settings`]), so that no setting
    /// can make the run panic or loop.
    fn validate(&self) -> Result<(), String> {
        if self.tournament == 0 {
            return Err("tournament size must be at least 1".into());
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
                return Err(format!("{name} must be in [0, 1], not {p}"));
            }
        }
        Ok(())
    }

    fn shape(&self) -> TreeShape {
        TreeShape {
            p_subtree: self.p_subtree,
        }
    }
}

/// What a GP generation report adds to the shared one.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GpCounts {
    /// Offspring identical to their parent, which kept its fitness.
    pub unchanged: usize,
    /// Mean number of nodes in the new population.
    pub mean_size: f64,
}

/// What one generation did.
pub type GenerationReport = generational::GenerationReport<GpCounts>;
/// A finished run.
pub type GpResult = generational::RunResult<GpCounts>;
/// A resumable snapshot of a run between generations (the population as canonical texts).
pub type GpCheckpoint = generational::CheckpointOf<Gp>;
/// A Cedrata-GP run that advances one generation per [`GpRun::step`].
pub type GpRun = generational::Run<Gp>;

/// A GP individual: its genome and the genome's structural hash, so that identical trees
/// are found without comparing them gene by gene (the canonical text is made only for the
/// best tree, the memo and checkpoints).
#[derive(Clone, Copy, Debug)]
pub struct Individual {
    genome: Genome,
    hash: u64,
}

impl Individual {
    fn new(genome: Genome) -> Individual {
        Individual {
            hash: genome.hash64(),
            genome,
        }
    }
    fn same(&self, other: &Individual) -> bool {
        self.hash == other.hash && self.genome == other.genome
    }
}

/// Cedrata-GP's part of a run: its configuration and the trees handed to the evaluator
/// (overwritten each generation, so that building them allocates nothing; not part of the
/// state).
pub struct Gp {
    cfg: GpConfig,
    trees: Vec<Tree>,
}

impl Gp {
    /// The best `elites` distinct trees of the population (best first), topped up with
    /// duplicates when there are fewer distinct ones.
    fn elites(&self, population: &[Scored<Individual>]) -> Vec<Scored<Individual>> {
        let e = self.cfg.run.elites;
        let mut out: Vec<Scored<Individual>> = Vec::with_capacity(e);
        for s in population {
            if out.len() == e {
                break;
            }
            if !out.iter().any(|o| o.ind.same(&s.ind)) {
                out.push(*s);
            }
        }
        let mut k = 0;
        while out.len() < e && k < population.len() {
            out.push(population[k]);
            k += 1;
        }
        out
    }

    /// Tournament: `tournament` aspirants with replacement, the best wins, the first
    /// drawn wins ties (DEAP's `selTournament`).
    fn tournament(&self, rng: &mut ChaCha8Rng, population: &[Scored<Individual>]) -> usize {
        let n = population.len();
        let mut best = rng.random_range(0..n);
        for _ in 1..self.cfg.tournament {
            let c = rng.random_range(0..n);
            if key(population[c].fitness) > key(population[best].fitness) {
                best = c;
            }
        }
        best
    }
}

impl Method for Gp {
    const NAME: &'static str = "GP";
    type Config = GpConfig;
    type Individual = Individual;
    /// The canonical one-line text.
    type Saved = String;
    type Counts = GpCounts;

    fn settings(cfg: &GpConfig) -> &Settings {
        &cfg.run
    }
    fn settings_mut(cfg: &mut GpConfig) -> &mut Settings {
        &mut cfg.run
    }

    fn new(cfg: &GpConfig) -> Result<Gp, String> {
        cfg.validate()?;
        Ok(Gp {
            cfg: cfg.clone(),
            trees: Vec::new(),
        })
    }

    fn config(&self) -> &GpConfig {
        &self.cfg
    }

    fn initial(&mut self, rng: &mut ChaCha8Rng) -> Vec<Scored<Individual>> {
        let shape = self.cfg.shape();
        (0..self.cfg.run.population)
            .map(|_| Scored::new(Individual::new(gen::half_and_half(rng, shape))))
            .collect()
    }

    fn breed(
        &mut self,
        rng: &mut ChaCha8Rng,
        population: &[Scored<Individual>],
    ) -> Vec<Scored<Individual>> {
        let cfg = &self.cfg;
        let shape = cfg.shape();
        let n_off = cfg.run.population - cfg.run.elites;
        // Clone each tournament winner's tree once; its parent stays in the population
        // for the "did anything change" test.
        let parents: Vec<usize> = (0..n_off)
            .map(|_| self.tournament(rng, population))
            .collect();
        let mut trees: Vec<Genome> = parents.iter().map(|&w| population[w].ind.genome).collect();
        for pair in trees.chunks_mut(2) {
            if let [a, b] = pair {
                if rng.random_bool(cfg.p_crossover) {
                    ops::crossover(rng, a, b);
                }
            }
        }
        for t in trees.iter_mut() {
            ops::mutate(rng, t, cfg.mutation, shape);
        }
        trees
            .into_iter()
            .zip(&parents)
            .map(|(t, &w)| {
                let ind = Individual::new(t);
                let parent = &population[w];
                if ind.same(&parent.ind) {
                    Scored {
                        ind,
                        fitness: parent.fitness,
                    }
                } else {
                    Scored::new(ind)
                }
            })
            .collect()
    }

    fn survivors(
        &self,
        old: Option<&[Scored<Individual>]>,
        mut offspring: Vec<Scored<Individual>>,
    ) -> Vec<Scored<Individual>> {
        offspring.retain(|s| !s.fitness.is_nan());
        if let Some(old) = old {
            offspring.extend(self.elites(old));
        }
        sort_best_first(&mut offspring);
        offspring
    }

    fn hash(&self, ind: &Individual) -> u64 {
        ind.hash
    }
    fn same(&self, a: &Individual, b: &Individual) -> bool {
        a.same(b)
    }
    fn text<'a>(&self, ind: &'a Individual) -> Cow<'a, str> {
        Cow::Owned(ind.genome.one_line())
    }

    fn trees<'a>(&'a mut self, inds: &'a [Scored<Individual>], which: &[usize]) -> Vec<&'a Tree> {
        // Only the distinct trees the evaluator is asked about are built, into the trees
        // of earlier generations.
        for (k, &i) in which.iter().enumerate() {
            match self.trees.get_mut(k) {
                Some(t) => inds[i].ind.genome.write_tree(t),
                None => self.trees.push(inds[i].ind.genome.to_tree()),
            }
        }
        self.trees[..which.len()].iter().collect()
    }

    fn tree(&self, ind: &Individual) -> Tree {
        ind.genome.to_tree()
    }

    fn save(&self, ind: &Individual) -> String {
        ind.genome.one_line()
    }

    fn load(&mut self, text: &String) -> Result<Individual, String> {
        let tree = bt_grammar::parse_and_check(text).map_err(|p| {
            format!(
                "tree `{text}`: {}",
                p.first().map_or("", |p| p.message.as_str())
            )
        })?;
        let genome = Genome::from_tree(&tree).map_err(|e| format!("tree `{text}`: {e}"))?;
        Ok(Individual::new(genome))
    }

    fn offspring_counts(&self, offspring: &[Scored<Individual>]) -> GpCounts {
        GpCounts {
            unchanged: offspring.iter().filter(|s| !s.fitness.is_nan()).count(),
            mean_size: 0.0,
        }
    }

    fn population_counts(&self, population: &[Scored<Individual>], counts: &mut GpCounts) {
        let n = population.len().max(1) as f64;
        let size: usize = population.iter().map(|s| s.ind.genome.len()).sum();
        counts.mean_size = size as f64 / n;
    }
}

/// Fitness as a sort key: NaN is the worst.
fn key(f: f64) -> f64 {
    if f.is_nan() {
        f64::NEG_INFINITY
    } else {
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bt_eval::contract;

    fn small() -> GpConfig {
        let mut cfg = GpConfig::default();
        cfg.run.seeds_per_evaluation = 2;
        cfg
    }

    bt_eval::run_contract_tests! {
        method: Gp,
        small: small(),
        budgets: [(50, 2), (1000, 3), (1237, 3), (777, 10), (20_000, 10)],
        resume_after: 7,
    }

    #[test]
    fn improves_over_generations() {
        let r = contract::improves_over_generations::<Gp>(&small(), 25 + 22 * 150, 100);
        crate::validate(&r.best).unwrap();
    }

    #[test]
    fn unchanged_offspring_and_fixed_seeds_cost_nothing() {
        let r = contract::fixed_seeds_never_pay_twice_for_a_tree::<Gp>(&small(), 40);
        assert!(r.log.iter().any(|g| g.counts.unchanged > 0));
    }

    #[test]
    fn bad_configurations_are_errors() {
        let bad: [fn(&mut GpConfig); 3] = [
            |c| c.tournament = 0,
            |c| c.p_crossover = -0.1,
            |c| c.mutation.shrink = 2.0,
        ];
        for spoil in bad {
            let mut cfg = small();
            spoil(&mut cfg);
            assert!(
                matches!(GpRun::new(&cfg, 0), Err(RunError::Config(_))),
                "{cfg:?}"
            );
        }
    }
}
