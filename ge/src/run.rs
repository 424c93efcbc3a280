//! Cedrata-GE as a [`Method`] of the shared generational run (`bt_eval::generational`):
//! PonyGE2's generational loop.
//!
//! Generation 0 evaluates `population` individuals from `uniform_tree`. Each later
//! generation: truncation (best 50 %, invalid individuals left out), pairs of distinct
//! parents crossed until `population − elites` children exist (PonyGE2 makes pairs, so 100
//! children for 99 places), every child mutated, the valid children evaluated, and the next
//! population is the elite(s) of the old one followed by the children, best first, cut to
//! `population` (the worst child is dropped, as in PonyGE2).
//!
//! All individuals of a generation are evaluated on the same seeds, as a PonyGE2 fitness
//! script that samples instances per generation does; elites keep the fitness they earned,
//! as in PonyGE2. Invalid children cost nothing (they get the worst fitness); identical
//! trees in one generation are evaluated once (the simulation is a pure function of tree
//! and seed).
//!
//! The loop itself — seeds, evaluation, the evaluator's budget, the best tree, the log,
//! checkpoints — is [`bt_eval::generational::Run`]'s; this file holds only GE's genome,
//! operators, selection and mapping.

use crate::grammar::Grammar;
use crate::mapper::{Invalid, MapLimits, Scratch};
use crate::ops;
use bt_eval::generational::{self, sort_best_first, text_hash, Method, Scored, Settings};
use bt_grammar::Tree;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::Arc;

pub use bt_eval::generational::{Control, RunError, SeedSchedule, STALL_GENERATIONS};

/// Cedrata-GE's parameters (paper Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeConfig {
    /// Population (Table 2: 100), elites (Table 2: 1; the best old individuals copied into
    /// the next generation), seeds per evaluation (Cedrata-GE: 10), seed schedule and
    /// generation limit.
    #[serde(flatten)]
    pub run: Settings,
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
}

impl Default for GeConfig {
    fn default() -> Self {
        GeConfig {
            run: Settings::new(100, 1),
            selection_proportion: 0.5,
            p_crossover: 0.9,
            p_mutation: 0.01,
            codon_size: 1000,
            map_limits: MapLimits::default(),
            max_genome_length: None,
        }
    }
}

/// What a GE generation report adds to the shared one.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GeCounts {
    /// Invalid children (worst fitness, not simulated).
    pub invalid: usize,
    /// The invalid children by reason.
    pub invalid_reasons: InvalidCounts,
    /// Mean used codons (of the valid individuals) and mean genome length of the new
    /// population.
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

/// What one generation did.
pub type GenerationReport = generational::GenerationReport<GeCounts>;
/// A finished run.
pub type GeResult = generational::RunResult<GeCounts>;
/// A resumable snapshot of a run between generations (the population as genomes; the
/// mapping is recomputed on resume).
pub type GeCheckpoint = generational::CheckpointOf<Ge>;
/// A Cedrata-GE run that advances one generation per [`GeRun::step`].
pub type GeRun = generational::Run<Ge>;

impl GeConfig {
    /// Checks GE's own parameters (the run checks the [`Settings`]), so that no setting
    /// can make the run panic or loop.
    fn validate(&self) -> Result<(), String> {
        for (name, p) in [
            ("selection proportion", self.selection_proportion),
            ("crossover probability", self.p_crossover),
            ("mutation probability", self.p_mutation),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("{name} must be in [0, 1], not {p}"));
            }
        }
        if self.codon_size < 16 {
            return Err(format!("codon size {} is too small", self.codon_size));
        }
        if self.max_genome_length == Some(0) {
            return Err("max genome length must be positive".into());
        }
        Ok(())
    }
}

/// One individual: genome and its mapping.
#[derive(Clone, Debug)]
pub struct Individual {
    genome: Vec<u32>,
    /// Used codons when valid.
    used: Option<usize>,
    /// The checked tree and its canonical text, when valid.
    tree: Option<Arc<(Tree, String)>>,
    invalid: Option<Invalid>,
}

/// Cedrata-GE's part of a run: its configuration, the grammar, and the mapper's memories.
pub struct Ge {
    cfg: GeConfig,
    grammar: Grammar,
    /// Checked trees by phenotype text, so a phenotype is parsed once per run.
    trees: HashMap<String, Result<Arc<(Tree, String)>, String>>,
    scratch: Scratch,
}

impl Ge {
    /// Maps a genome and, when valid, checks its text into a tree (once per phenotype). A
    /// valid individual is still to be evaluated (NaN); an invalid one has the worst
    /// fitness.
    fn individual(&mut self, genome: Vec<u32>) -> Scored<Individual> {
        let invalid = |genome, why| Scored {
            ind: Individual {
                genome,
                used: None,
                tree: None,
                invalid: Some(why),
            },
            fitness: f64::NEG_INFINITY,
        };
        match self
            .grammar
            .map(&genome, self.cfg.map_limits, &mut self.scratch)
        {
            Err(e) => invalid(genome, e),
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
                    Ok(t) => Scored::new(Individual {
                        genome,
                        used: Some(m.used_codons),
                        tree: Some(t),
                        invalid: None,
                    }),
                    Err(msg) => invalid(genome, Invalid::Rejected(msg)),
                }
            }
        }
    }

    /// The tree of a valid individual (only valid ones are evaluated: invalid ones are
    /// born with the worst fitness).
    fn valid(ind: &Individual) -> &(Tree, String) {
        ind.tree
            .as_deref()
            .expect("only valid GE individuals are evaluated")
    }
}

impl Method for Ge {
    const NAME: &'static str = "GE";
    type Config = GeConfig;
    type Individual = Individual;
    /// The codons.
    type Saved = Vec<u32>;
    type Counts = GeCounts;

    fn settings(cfg: &GeConfig) -> &Settings {
        &cfg.run
    }
    fn settings_mut(cfg: &mut GeConfig) -> &mut Settings {
        &mut cfg.run
    }

    fn new(cfg: &GeConfig) -> Result<Ge, String> {
        cfg.validate()?;
        let grammar = Grammar::cedrata().map_err(|e| format!("the Cedrata grammar: {e}"))?;
        Ok(Ge {
            cfg: cfg.clone(),
            grammar,
            trees: HashMap::new(),
            scratch: Scratch::default(),
        })
    }

    fn config(&self) -> &GeConfig {
        &self.cfg
    }

    fn initial(&mut self, rng: &mut ChaCha8Rng) -> Vec<Scored<Individual>> {
        let mut pop = Vec::with_capacity(self.cfg.run.population);
        for _ in 0..self.cfg.run.population {
            // uniform_tree derivations are valid by construction except for the count
            // limits; redraw those (PonyGE2's grammar has no such limit).
            let mut ind = None;
            for _ in 0..1000 {
                let genome = ops::uniform_tree(
                    &self.grammar,
                    rng,
                    self.cfg.codon_size,
                    self.cfg.map_limits.max_depth,
                );
                let cand = self.individual(genome);
                let ok = cand.ind.invalid.is_none();
                ind = Some(cand);
                if ok {
                    break;
                }
            }
            if let Some(ind) = ind {
                pop.push(ind);
            }
        }
        pop
    }

    fn breed(
        &mut self,
        rng: &mut ChaCha8Rng,
        population: &[Scored<Individual>],
    ) -> Vec<Scored<Individual>> {
        let cfg = self.cfg.clone();
        // Truncation over the sorted population; invalid parents are left out so that
        // crossover never sees them (PonyGE2 raises an exception there).
        let keep = ((cfg.run.population as f64 * cfg.selection_proportion) as usize).max(2);
        let mut parents: Vec<usize> = (0..population.len())
            .filter(|&i| population[i].ind.invalid.is_none())
            .take(keep)
            .collect();
        if parents.len() < 2 {
            parents = (0..population.len().min(keep)).collect();
        }
        let wanted = cfg.run.population - cfg.run.elites;
        let mut kids: Vec<Scored<Individual>> = Vec::with_capacity(wanted + 1);
        while kids.len() < wanted {
            // Two distinct parents, uniform (PonyGE2's random.sample(parents, 2)).
            let n = parents.len();
            let (a, b) = if n < 2 {
                (parents[0], parents[0])
            } else {
                let i = rng.random_range(0..n);
                let mut j = rng.random_range(0..n - 1);
                if j >= i {
                    j += 1;
                }
                (parents[i], parents[j])
            };
            let (pa, pb) = (&population[a].ind, &population[b].ind);
            let ma = pa.used.unwrap_or(pa.genome.len());
            let mb = pb.used.unwrap_or(pb.genome.len());
            let (c0, c1) =
                ops::variable_onepoint(rng, &pa.genome, ma, &pb.genome, mb, cfg.p_crossover);
            for mut c in [c0, c1] {
                if let Some(cap) = cfg.max_genome_length {
                    c.truncate(cap);
                }
                // Map after crossover to know the used region, mutate it, map again.
                let region = match self.grammar.map(&c, cfg.map_limits, &mut self.scratch) {
                    Ok(m) => m.used_codons.min(c.len()),
                    Err(_) => c.len(),
                };
                ops::int_flip_per_codon(rng, &mut c, region, cfg.p_mutation, cfg.codon_size);
                kids.push(self.individual(c));
            }
        }
        kids
    }

    fn survivors(
        &self,
        old: Option<&[Scored<Individual>]>,
        mut kids: Vec<Scored<Individual>>,
    ) -> Vec<Scored<Individual>> {
        let Some(old) = old else {
            // Generation 0 is the population as drawn, best first.
            sort_best_first(&mut kids);
            return kids;
        };
        kids.retain(|k| !k.fitness.is_nan());
        sort_best_first(&mut kids);
        let mut next: Vec<Scored<Individual>> = old[..self.cfg.run.elites.min(old.len())].to_vec();
        next.extend(kids);
        sort_best_first(&mut next);
        next.truncate(self.cfg.run.population);
        next
    }

    fn hash(&self, ind: &Individual) -> u64 {
        ind.tree.as_ref().map_or(0, |t| text_hash(&t.1))
    }
    fn same(&self, a: &Individual, b: &Individual) -> bool {
        self.text(a) == self.text(b)
    }
    fn text<'a>(&self, ind: &'a Individual) -> Cow<'a, str> {
        Cow::Borrowed(ind.tree.as_ref().map_or("", |t| t.1.as_str()))
    }

    fn trees<'a>(&'a mut self, inds: &'a [Scored<Individual>], which: &[usize]) -> Vec<&'a Tree> {
        which.iter().map(|&i| &Ge::valid(&inds[i].ind).0).collect()
    }

    fn tree(&self, ind: &Individual) -> Tree {
        Ge::valid(ind).0.clone()
    }

    fn save(&self, ind: &Individual) -> Vec<u32> {
        ind.genome.clone()
    }

    fn load(&mut self, genome: &Vec<u32>) -> Result<Individual, String> {
        Ok(self.individual(genome.clone()).ind)
    }

    fn offspring_counts(&self, offspring: &[Scored<Individual>]) -> GeCounts {
        let mut c = GeCounts::default();
        for why in offspring.iter().filter_map(|s| s.ind.invalid.as_ref()) {
            c.invalid += 1;
            c.invalid_reasons.add(why);
        }
        c
    }

    fn population_counts(&self, population: &[Scored<Individual>], c: &mut GeCounts) {
        let n = population.len().max(1) as f64;
        let used: usize = population.iter().filter_map(|s| s.ind.used).sum();
        let valid = population
            .iter()
            .filter(|s| s.ind.used.is_some())
            .count()
            .max(1);
        let len: usize = population.iter().map(|s| s.ind.genome.len()).sum();
        c.mean_used_codons = used as f64 / valid as f64;
        c.mean_genome_length = len as f64 / n;
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use bt_eval::contract::{self, budgeted};

    fn small() -> GeConfig {
        let mut cfg = GeConfig::default();
        cfg.run.population = 30;
        cfg.run.seeds_per_evaluation = 2;
        cfg
    }

    bt_eval::run_contract_tests! {
        method: Ge,
        small: small(),
        budgets: [(60, 2), (1000, 3), (1237, 3), (777, 10)],
        resume_after: 4,
    }

    #[test]
    fn improves_over_generations() {
        let r = contract::improves_over_generations::<Ge>(&GeConfig::default(), 100 * 60, 40);
        // the best tree is a Cedrata tree with its fitness' distinct modules
        let (a, c) = r.best.leaf_counts();
        assert!(a <= 4 && c <= 4);
    }

    #[test]
    fn fixed_seeds_never_pay_twice_for_a_tree() {
        contract::fixed_seeds_never_pay_twice_for_a_tree::<Ge>(&small(), 30);
    }

    #[test]
    fn mostly_invalid_populations_do_not_stop_the_run() {
        // Genomes cut to 6 codons cannot finish a tree: nearly every child is invalid.
        let ev = budgeted(100_000);
        let mut cfg = GeConfig {
            max_genome_length: Some(6),
            ..small()
        };
        cfg.run.max_generations = Some(20);
        let r = generational::run::<Ge>(&cfg, &ev, 4, |_| Control::Continue).unwrap();
        assert_eq!(r.generations, 20);
        let late = &r.log[5].counts;
        assert!(late.invalid * 2 > cfg.run.population, "{late:?}");
        assert_eq!(
            late.invalid_reasons.codons_exhausted, late.invalid,
            "{late:?}"
        );
    }

    #[test]
    fn bad_configurations_are_errors() {
        let bad: [fn(&mut GeConfig); 3] = [
            |c| c.p_crossover = 1.5,
            |c| c.codon_size = 3,
            |c| c.max_genome_length = Some(0),
        ];
        for spoil in bad {
            let mut cfg = small();
            spoil(&mut cfg);
            assert!(
                matches!(GeRun::new(&cfg, 0), Err(RunError::Config(_))),
                "{cfg:?}"
            );
        }
    }
}
