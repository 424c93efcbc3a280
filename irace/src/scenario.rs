//! The scenario: budget and the options of the algorithm (irace 3.5's
//! scenario options with their defaults).

use crate::elimination::TestType;
use serde::{Deserialize, Serialize};

/// The options of a run. Defaults are irace 3.5's; [`Scenario::new`] only
/// needs the budget.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// `maxExperiments`: the budget, in target runs (evaluations). A run never
    /// uses more.
    pub max_experiments: u64,
    /// Number of training instances. A job names an instance by its index
    /// in `0..instances` and carries a seed of its own, so a caller whose
    /// "instances" are only seeds (e.g. simulation seeds) can use a single
    /// instance: every instance-log entry still gets a fresh seed.
    pub instances: usize,
    /// `digits`: decimal places of sampled real values (1..=15).
    pub digits: u32,
    /// `firstTest`: instances seen before the first elimination test.
    pub first_test: u32,
    /// `eachTest`: instances between elimination tests.
    pub each_test: u32,
    /// `mu`: the effective value is `max(mu, first_test)`.
    pub mu: u32,
    /// `testType`.
    pub test_type: TestType,
    /// `confidence`: of the elimination tests (alpha = 1 − confidence).
    pub confidence: f64,
    /// `elitist`: elitist racing (elites carry their results over and cannot
    /// be eliminated before the race has revisited their instances).
    pub elitist: bool,
    /// `elitistNewInstances`: new instances every elitist race starts with.
    pub elitist_new_instances: u32,
    /// `elitistLimit`: stop a race after this many tests without elimination
    /// once no elite is protected (0 = no limit).
    pub elitist_limit: u32,
    /// `softRestart`.
    pub soft_restart: bool,
    /// `softRestartThreshold`; `None` means `10^-digits` (irace 3.5).
    pub soft_restart_threshold: Option<f64>,
    /// `deterministic`: each instance is used once, with a single seed.
    pub deterministic: bool,
    /// `sampleInstances`: shuffle the instances (otherwise in index order).
    pub sample_instances: bool,
    /// `nbIterations` (0 = `floor(2 + log2(N_param))`).
    pub nb_iterations: u32,
    /// `nbExperimentsPerIteration` (0 = automatic).
    pub nb_experiments_per_iteration: u64,
    /// `minNbSurvival` (0 = `floor(2 + log2(N_param))`).
    pub min_nb_survival: u32,
    /// `nbConfigurations` (0 = automatic).
    pub nb_configurations: u32,
}

impl Default for Scenario {
    fn default() -> Scenario {
        Scenario {
            max_experiments: 0,
            instances: 1,
            digits: 4,
            first_test: 5,
            each_test: 1,
            mu: 5,
            test_type: TestType::FTest,
            confidence: 0.95,
            elitist: true,
            elitist_new_instances: 1,
            elitist_limit: 2,
            soft_restart: true,
            soft_restart_threshold: None,
            deterministic: false,
            sample_instances: true,
            nb_iterations: 0,
            nb_experiments_per_iteration: 0,
            min_nb_survival: 0,
            nb_configurations: 0,
        }
    }
}

impl Scenario {
    /// irace's defaults with a budget of `max_experiments` target runs and
    /// a single instance.
    pub fn new(max_experiments: u64) -> Scenario {
        Scenario {
            max_experiments,
            ..Scenario::default()
        }
    }

    /// Checks the options as irace's `checkScenario` does.
    pub fn validate(&self) -> Result<(), String> {
        if self.max_experiments == 0 {
            return Err("maxExperiments must be > 0".into());
        }
        if self.instances == 0 {
            return Err("at least one instance is needed".into());
        }
        if !(1..=15).contains(&self.digits) {
            return Err("digits must be within [1,15]".into());
        }
        if self.first_test <= 1 {
            return Err("firstTest must be larger than 1".into());
        }
        if self.each_test == 0 {
            return Err("eachTest must be positive".into());
        }
        if !self.first_test.is_multiple_of(self.each_test) {
            return Err("firstTest must be a multiple of eachTest".into());
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err("confidence must be within (0, 1)".into());
        }
        if let Some(t) = self.soft_restart_threshold {
            if !(0.0..=1.0).contains(&t) {
                return Err("softRestartThreshold must be within [0, 1]".into());
            }
        }
        if self.deterministic && (self.first_test as usize) > self.instances {
            return Err(format!(
                "when deterministic, the number of instances ({}) cannot be smaller than firstTest ({})",
                self.instances, self.first_test
            ));
        }
        Ok(())
    }

    /// The effective `mu`: `max(mu, firstTest)`.
    pub fn mu_eff(&self) -> u64 {
        self.mu.max(self.first_test) as u64
    }

    /// The soft-restart threshold in force.
    pub fn soft_restart_threshold(&self) -> f64 {
        self.soft_restart_threshold
            .unwrap_or_else(|| 10f64.powi(-(self.digits as i32)))
    }

    /// Sets an option by its irace scenario-file name (`maxExperiments`,
    /// `digits`, `testType`, `firstTest`, …) from its textual value (R
    /// syntax: numbers, `0`/`1`/`TRUE`/`FALSE`, optionally quoted strings).
    /// Returns `Ok(false)` for an irace option that this library does not
    /// handle (files, target runner, parallelism, …), so that a front end
    /// can deal with it.
    pub fn set_irace_option(&mut self, name: &str, value: &str) -> Result<bool, String> {
        let v = value.trim().trim_matches(|c| c == '"' || c == '\'');
        let int = |v: &str| -> Result<u64, String> {
            let x: f64 = v
                .parse()
                .map_err(|_| format!("'{name}' must be an integer, not '{v}'"))?;
            if x < 0.0 || x.fract() != 0.0 {
                return Err(format!(
                    "'{name}' must be a non-negative integer, not '{v}'"
                ));
            }
            Ok(x as u64)
        };
        let boolean = |v: &str| -> Result<bool, String> {
            match v {
                "1" | "TRUE" | "T" | "true" => Ok(true),
                "0" | "FALSE" | "F" | "false" => Ok(false),
                _ => Err(format!("'{name}' must be either 0 or 1, not '{v}'")),
            }
        };
        let real = |v: &str| -> Result<f64, String> {
            v.parse()
                .map_err(|_| format!("'{name}' must be a number, not '{v}'"))
        };
        match name {
            "maxExperiments" => self.max_experiments = int(v)?,
            "digits" => self.digits = int(v)? as u32,
            "firstTest" => self.first_test = int(v)? as u32,
            "eachTest" => self.each_test = int(v)? as u32,
            "mu" => self.mu = int(v)? as u32,
            "testType" => {
                self.test_type = TestType::from_irace_name(v)
                    .ok_or_else(|| format!("invalid value '{v}' of 'testType'"))?
            }
            "confidence" => self.confidence = real(v)?,
            "elitist" => self.elitist = boolean(v)?,
            "elitistNewInstances" => self.elitist_new_instances = int(v)? as u32,
            "elitistLimit" => self.elitist_limit = int(v)? as u32,
            "softRestart" => self.soft_restart = boolean(v)?,
            "softRestartThreshold" => {
                self.soft_restart_threshold = if v.is_empty() || v == "NA" {
                    None
                } else {
                    Some(real(v)?)
                }
            }
            "deterministic" => self.deterministic = boolean(v)?,
            "sampleInstances" => self.sample_instances = boolean(v)?,
            "nbIterations" => self.nb_iterations = int(v)? as u32,
            "nbExperimentsPerIteration" => self.nb_experiments_per_iteration = int(v)?,
            "minNbSurvival" => self.min_nb_survival = int(v)? as u32,
            "nbConfigurations" => self.nb_configurations = int(v)? as u32,
            _ => return Ok(false),
        }
        Ok(true)
    }
}
