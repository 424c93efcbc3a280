//! `btc irace`: a drop-in command line for R irace's main use. It reads an irace scenario
//! file and irace's command-line options (same names, flags override the scenario), runs
//! the target runner with irace's protocol (`CONFIG_ID INSTANCE_ID SEED INSTANCE
//! --switch value …`, cost = first number on stdout), several at once with `--parallel`,
//! and prints the elites as R irace does ("# Best configurations" and their command
//! lines). The algorithm is the `irace` crate's; options and the runner are
//! `irace::scenario_file` and `irace::target_runner`; this file only wires and prints.
//!
//! Differences from R irace 3.5, deliberate: `--quiet` still prints the final elites (R
//! prints nothing); the target runner's standard error is not mixed into its output (R
//! reads both); no `irace.Rdata` log, no testing phase; without `--seed` a seed is drawn
//! from the clock and printed, so the run can be repeated.

use super::output::{self, outln};
use irace::{random_search, Elite, Irace, IterationLog, Observer, Options, ParameterSpace};
use irace::{Configuration, TargetRunner, Value};
use std::cell::Cell;
use std::path::Path;
use std::time::Instant;

/// Arguments of `btc irace` (boxed: there are many).
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    flags: Box<Flags>,
}

/// The flags of `btc irace`. Every option is also readable from the scenario file under
/// irace's name (in parentheses); a flag overrides the scenario.
#[derive(clap::Args)]
struct Flags {
    /// Scenario file in irace's syntax (`name = value` lines, R strings and numbers, `#`
    /// comments). Relative paths inside it are relative to its directory. Default:
    /// ./scenario.txt if it exists. (scenarioFile)
    #[arg(short = 's', long, value_name = "FILE")]
    scenario: Option<String>,
    /// Parameter file in irace's syntax (default ./parameters.txt). (parameterFile)
    #[arg(short = 'p', long, value_name = "FILE")]
    parameter_file: Option<String>,
    /// File with one training instance per line (`#` comments). Each is prefixed with
    /// `--train-instances-dir/` unless that is empty ("" in the scenario), as irace does.
    /// (trainInstancesFile)
    #[arg(long, value_name = "FILE")]
    train_instances_file: Option<String>,
    /// Directory of training instances: every file in it (recursively), or the prefix of
    /// the names in --train-instances-file (default ./Instances). (trainInstancesDir)
    #[arg(long, value_name = "DIR")]
    train_instances_dir: Option<String>,
    /// The target runner, called as `EXE CONFIG_ID INSTANCE_ID SEED INSTANCE --switch value …`
    /// in --exec-dir; it prints the cost (minimised) as the first number on stdout and exits
    /// 0 (default ./target-runner). (targetRunner)
    #[arg(long, value_name = "EXE")]
    target_runner: Option<String>,
    /// Retries of a failing target run before the tuning stops. (targetRunnerRetries)
    #[arg(long, value_name = "N")]
    target_runner_retries: Option<u64>,
    /// Budget: the number of target runs (required, here or in the scenario).
    /// (maxExperiments)
    #[arg(long, value_name = "N")]
    max_experiments: Option<u64>,
    /// Seed of the run: same seed, same runner costs → same elites, whatever --parallel.
    /// Default: drawn from the clock and printed. (seed)
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Directory the target runner runs in (default: the current directory). (execDir)
    #[arg(long, value_name = "DIR")]
    exec_dir: Option<String>,
    /// Target runs at once (0 or 1: one at a time). (parallel)
    #[arg(long, value_name = "N")]
    parallel: Option<u64>,
    /// Decimal places of sampled real values, 1..15 (default 4). (digits)
    #[arg(long, value_name = "N")]
    digits: Option<u64>,
    /// File of forbidden configurations, one R expression per line. (forbiddenFile)
    #[arg(long, value_name = "FILE")]
    forbidden_file: Option<String>,
    /// Initial configurations: a header of parameter names, one configuration per line.
    /// (configurationsFile)
    #[arg(long, value_name = "FILE")]
    configurations_file: Option<String>,
    /// Instances seen before the first elimination test (default 5). (firstTest)
    #[arg(long, value_name = "N")]
    first_test: Option<u64>,
    /// Instances between elimination tests (default 1). (eachTest)
    #[arg(long, value_name = "N")]
    each_test: Option<u64>,
    /// Elimination test: F-test, t-test, t-test-holm or t-test-bonferroni. (testType)
    #[arg(long, value_name = "NAME")]
    test_type: Option<String>,
    /// Confidence level of the elimination tests (default 0.95). (confidence)
    #[arg(long, value_name = "X")]
    confidence: Option<f64>,
    /// Elitist racing, 0 or 1 (default 1). (elitist)
    #[arg(short = 'e', long, value_name = "0|1")]
    elitist: Option<String>,
    /// New instances each elitist race starts with (default 1). (elitistNewInstances)
    #[arg(long, value_name = "N")]
    elitist_new_instances: Option<u64>,
    /// Tests without elimination that end an elitist race (default 2). (elitistLimit)
    #[arg(long, value_name = "N")]
    elitist_limit: Option<u64>,
    /// Soft restart of converged models, 0 or 1 (default 1). (softRestart)
    #[arg(long, value_name = "0|1")]
    soft_restart: Option<String>,
    /// Threshold of the soft restart (default 10^-digits). (softRestartThreshold)
    #[arg(long, value_name = "X")]
    soft_restart_threshold: Option<f64>,
    /// Deterministic target: each instance once, 0 or 1 (default 0). (deterministic)
    #[arg(long, value_name = "0|1")]
    deterministic: Option<String>,
    /// Shuffle the instances, 0 or 1 (default 1). (sampleInstances)
    #[arg(long, value_name = "0|1")]
    sample_instances: Option<String>,
    /// Number of iterations (default 2 + log2(parameters)). (nbIterations)
    #[arg(long, value_name = "N")]
    iterations: Option<u64>,
    /// Experiments per iteration (default: automatic). (nbExperimentsPerIteration)
    #[arg(long, value_name = "N")]
    experiments_per_iteration: Option<u64>,
    /// Minimum number of survivors of a race (default 2 + log2(parameters)). (minNbSurvival)
    #[arg(long, value_name = "N")]
    min_survival: Option<u64>,
    /// Configurations per iteration (default: automatic). (nbConfigurations)
    #[arg(long, value_name = "N")]
    num_configurations: Option<u64>,
    /// The `mu` of the per-iteration configuration count (default 5). (mu)
    #[arg(long, value_name = "N")]
    mu: Option<u64>,
    /// Print only the final elites. (quiet)
    #[arg(short = 'q', long)]
    quiet: bool,
    /// Check the scenario, the parameter file and the instances, then stop.
    #[arg(short = 'c', long)]
    check: bool,
    /// Baseline for comparisons: uniform random search with the same budget instead of
    /// irace (budget / M configurations, each run on the same M instance entries, lowest
    /// mean cost wins).
    #[arg(long, hide = true)]
    random_search: bool,
    /// M of --random-search (default 5, irace's firstTest).
    #[arg(long, hide = true, value_name = "M", default_value_t = 5)]
    random_search_instances: usize,
}

pub fn run(args: Args) -> u8 {
    match tune(&args.flags) {
        Ok(()) => super::OK,
        Err(Stop::Failed(code, m)) => {
            eprintln!("error: {m}");
            code
        }
        Err(Stop::Output(code)) => code,
    }
}

/// Why `btc irace` stopped before the end.
enum Stop {
    /// The exit code and the message.
    Failed(u8, String),
    /// Stdout cannot be written (already said).
    Output(u8),
}

impl From<u8> for Stop {
    fn from(code: u8) -> Stop {
        Stop::Output(code)
    }
}

/// An error of the options or of the files they name. One located in a file (the
/// scenario, parameter, forbidden, configurations or instances file) is invalid contents
/// (exit 1); one that is not is about the command line itself — a flag's value, a file
/// named on it that cannot be read, no budget — (exit 2).
impl From<irace::OptionError> for Stop {
    fn from(e: irace::OptionError) -> Stop {
        let code = if e.file.is_some() {
            super::REJECTED
        } else {
            super::USAGE
        };
        Stop::Failed(code, e.to_string())
    }
}

/// An error of the tuning: a budget below irace's minimum, or a scenario at odds with the
/// instances, is a usage error (found before any target run); the rest is a failed run or
/// files that do not fit together (exit 1).
impl From<irace::IraceError> for Stop {
    fn from(e: irace::IraceError) -> Stop {
        let code = match e {
            irace::IraceError::InsufficientBudget { .. } | irace::IraceError::Scenario(_) => {
                super::USAGE
            }
            _ => super::REJECTED,
        };
        Stop::Failed(code, e.to_string())
    }
}

fn options(args: &Flags) -> Result<Options, Stop> {
    let mut o = Options::new();
    match &args.scenario {
        Some(s) => o.read_scenario_file(Path::new(s), s)?,
        None if Path::new("scenario.txt").is_file() => {
            eprintln!("warning: reading the default scenario file ./scenario.txt");
            o.read_scenario_file(Path::new("scenario.txt"), "scenario.txt")?
        }
        None => {}
    }
    let strs: [(&str, &Option<String>); 11] = [
        ("parameterFile", &args.parameter_file),
        ("trainInstancesFile", &args.train_instances_file),
        ("trainInstancesDir", &args.train_instances_dir),
        ("targetRunner", &args.target_runner),
        ("execDir", &args.exec_dir),
        ("forbiddenFile", &args.forbidden_file),
        ("configurationsFile", &args.configurations_file),
        ("testType", &args.test_type),
        ("elitist", &args.elitist),
        ("softRestart", &args.soft_restart),
        ("deterministic", &args.deterministic),
    ];
    for (name, v) in strs {
        if let Some(v) = v {
            o.set_command_line(name, v);
        }
    }
    if let Some(v) = &args.sample_instances {
        o.set_command_line("sampleInstances", v);
    }
    let ints: [(&str, Option<u64>); 15] = [
        ("targetRunnerRetries", args.target_runner_retries),
        ("maxExperiments", args.max_experiments),
        ("seed", args.seed),
        ("parallel", args.parallel),
        ("digits", args.digits),
        ("firstTest", args.first_test),
        ("eachTest", args.each_test),
        ("elitistNewInstances", args.elitist_new_instances),
        ("elitistLimit", args.elitist_limit),
        ("nbIterations", args.iterations),
        ("nbExperimentsPerIteration", args.experiments_per_iteration),
        ("minNbSurvival", args.min_survival),
        ("nbConfigurations", args.num_configurations),
        ("mu", args.mu),
        ("quiet", args.quiet.then_some(1)),
    ];
    for (name, v) in ints {
        if let Some(v) = v {
            o.set_command_line(name, &v.to_string());
        }
    }
    for (name, v) in [
        ("confidence", args.confidence),
        ("softRestartThreshold", args.soft_restart_threshold),
    ] {
        if let Some(v) = v {
            o.set_command_line(name, &v.to_string());
        }
    }
    Ok(o)
}

fn tune(args: &Flags) -> Result<(), Stop> {
    let t0 = Instant::now();
    let o = options(args)?;
    let setup = o.resolve()?;
    for w in &setup.warnings {
        eprintln!("warning: {w}");
    }
    let quiet = setup.quiet;
    let seed = setup.seed.unwrap_or_else(clock_seed);
    let sc = &setup.scenario;
    let space = &setup.space;
    if !quiet || args.check {
        outln!("# btc irace: Iterated F-race (the algorithm of R irace 3.5)")?;
        outln!(
            "# called with: {}",
            std::env::args().skip(1).collect::<Vec<_>>().join(" ")
        )?;
        outln!("# nbParameters: {}", space.n_variable())?;
        outln!("# instances: {}", setup.instances.len())?;
        outln!("# targetRunner: {}", setup.target_runner.display())?;
        outln!("# execDir: {}", setup.exec_dir.display())?;
        outln!("# seed: {seed}")?;
        outln!("# budget: {}", sc.max_experiments)?;
        outln!("# parallel: {}", setup.parallel)?;
        outln!(
            "# testType: {}, confidence level: {}, firstTest: {}, eachTest: {}, elitist: {}",
            sc.test_type.irace_name(),
            sc.confidence,
            sc.first_test,
            sc.each_test,
            u8::from(sc.elitist)
        )?;
    }
    if args.check {
        outln!("# the scenario, parameter file and instances are valid")?;
        return Ok(());
    }
    let mut runner = TargetRunner::new(
        space,
        setup.target_runner.clone(),
        setup.exec_dir.clone(),
        &setup.instances,
    );
    runner.parallel = setup.parallel;
    runner.retries = setup.retries;
    // Once stdout fails, the printer says so here and the next batch of target runs is
    // refused, so that the tuning stops (the race has no other way out).
    let output = Cell::new(None);
    let mut runner = Runs {
        runner,
        output: &output,
    };
    let order = if sc.test_type.ranks_by_friedman() {
        "sum of ranks"
    } else {
        "mean value"
    };
    let (elites, used, stop) = if args.random_search {
        let all = random_search(space, sc, seed, args.random_search_instances, &mut runner)?;
        let used = (all.len() * args.random_search_instances.max(1)) as u64;
        let n = all.len();
        let elites: Vec<Elite> = all.into_iter().take(5).collect();
        let order_note = "mean value";
        if !quiet {
            outln!("# random search: {n} configurations sampled uniformly, each run on the same {} instances", args.random_search_instances.max(1))?;
        }
        (elites, used, format!("random search done ({order_note})"))
    } else {
        let mut printer = Printer {
            space,
            quiet,
            order,
            output: &output,
        };
        let result = Irace::new(space, sc)
            .initial_configurations(setup.initial.clone())
            .run_observed(seed, &mut runner, &mut printer);
        if let Some(code) = output.get() {
            return Err(Stop::Output(code));
        }
        let result = result?;
        for w in &result.log.warnings {
            eprintln!("warning: {w}");
        }
        (
            result.elites,
            result.log.experiments_used,
            result.log.stop_reason.clone(),
        )
    };
    let wall = t0.elapsed();
    let outside = wall.saturating_sub(runner.runner.wall);
    if !quiet {
        outln!("# Stopped: {stop}")?;
        outln!("# experimentsUsedSoFar: {used}")?;
        outln!(
            "# Wall-clock time: {:.3} s, of which outside the target runs: {:.3} s ({:.1} µs per experiment)",
            wall.as_secs_f64(),
            outside.as_secs_f64(),
            outside.as_secs_f64() * 1e6 / used.max(1) as f64
        )?;
    }
    let order = if args.random_search {
        "mean value"
    } else {
        order
    };
    outln!(
        "# Best configurations (first number is the configuration ID; listed from best to worst according to the {order}):"
    )?;
    let configs: Vec<&Configuration> = elites.iter().map(|e| &e.configuration).collect();
    output::print(&configurations_table(space, &configs))?;
    outln!(
        "# Best configurations as commandlines (first number is the configuration ID; same order as above):"
    )?;
    output::print(&command_lines(space, &configs))?;
    Ok(())
}

/// The target runner, refusing to run more once stdout has failed.
struct Runs<'a, 'r> {
    runner: TargetRunner<'r>,
    /// The exit code a failed stdout write called for.
    output: &'a Cell<Option<u8>>,
}

impl irace::Evaluator for Runs<'_, '_> {
    fn evaluate(&mut self, jobs: &[irace::Job<'_>]) -> Result<Vec<f64>, irace::EvalError> {
        if self.output.get().is_some() {
            return Err(irace::EvalError("stdout cannot be written".into()));
        }
        self.runner.evaluate(jobs)
    }
}

/// A seed for a run without `--seed` (printed, so the run can be repeated).
fn clock_seed() -> u64 {
    let ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    (ns % 2_147_483_647) as u64 + 1
}

/// Prints each iteration's elites as R irace does.
struct Printer<'a> {
    space: &'a ParameterSpace,
    quiet: bool,
    order: &'static str,
    /// Set when stdout fails: nothing more is printed, and no more target runs are made.
    output: &'a Cell<Option<u8>>,
}

impl Observer for Printer<'_> {
    fn iteration(&mut self, log: &IterationLog) {
        if self.quiet || self.output.get().is_some() {
            return;
        }
        if let Err(code) = self.print(log) {
            self.output.set(Some(code));
        }
    }
}

impl Printer<'_> {
    fn print(&self, log: &IterationLog) -> Result<(), u8> {
        outln!()?;
        outln!("# Iteration {} of {}", log.iteration, log.n_iterations)?;
        outln!("# currentBudget: {}", log.budget)?;
        outln!("# nbConfigurations: {}", log.n_configurations)?;
        outln!(
            "# experiments: {} (so far {}); the race stopped: {}",
            log.experiments,
            log.experiments_used,
            log.race_stop
        )?;
        if log.soft_restart {
            outln!("# soft restart")?;
        }
        if let Some(best) = log.elites.first() {
            outln!(
                "Best-so-far configuration: {:>11}    mean value: {:>16}",
                best.id,
                format!("{:.10}", best.mean_cost)
            )?;
        }
        outln!(
            "# Elite configurations (first number is the configuration ID; listed from best to worst according to the {}):",
            self.order
        )?;
        let rows: Vec<(u32, Vec<Option<String>>)> = log
            .elites
            .iter()
            .map(|e| {
                let cells = self
                    .space
                    .params()
                    .iter()
                    .map(|p| {
                        e.values
                            .0
                            .iter()
                            .find(|(k, _)| k == &p.name)
                            .map(|(_, v)| v.clone())
                    })
                    .collect();
                (e.id, cells)
            })
            .collect();
        output::print(&table(self.space, &rows))
    }
}

/// The elites as R prints a data frame of configurations: IDs as row names (left
/// aligned), one right-aligned column per parameter, numbers of a column with the same
/// decimals, `NA` for an inactive number, `<NA>` for an inactive categorical value.
pub fn configurations_table(space: &ParameterSpace, configs: &[&Configuration]) -> String {
    let rows: Vec<(u32, Vec<Option<String>>)> = configs
        .iter()
        .map(|c| {
            let cells = space
                .assignment(&c.values)
                .into_iter()
                .map(|(_, v)| v)
                .collect();
            (c.id, cells)
        })
        .collect();
    table(space, &rows)
}

fn table(space: &ParameterSpace, rows: &[(u32, Vec<Option<String>>)]) -> String {
    let params = space.params();
    let mut columns: Vec<Vec<String>> = Vec::with_capacity(params.len());
    for (j, p) in params.iter().enumerate() {
        let cells: Vec<Option<&String>> = rows.iter().map(|(_, c)| c[j].as_ref()).collect();
        let col: Vec<String> = if p.domain.is_numeric() {
            let nums: Vec<Option<f64>> = cells
                .iter()
                .map(|c| c.and_then(|s| s.parse::<f64>().ok()))
                .collect();
            let decimals = nums
                .iter()
                .flatten()
                .map(|&x| {
                    let s = irace::expr::r_number_fixed(x);
                    s.split_once('.').map(|(_, d)| d.len()).unwrap_or(0)
                })
                .max()
                .unwrap_or(0);
            nums.iter()
                .map(|x| match x {
                    Some(x) => format!("{x:.decimals$}"),
                    None => "NA".into(),
                })
                .collect()
        } else {
            cells
                .iter()
                .map(|c| c.cloned().unwrap_or_else(|| "<NA>".into()))
                .collect()
        };
        columns.push(col);
    }
    let ids: Vec<String> = rows.iter().map(|(id, _)| id.to_string()).collect();
    let wid = ids.iter().map(String::len).max().unwrap_or(0);
    let widths: Vec<usize> = params
        .iter()
        .zip(&columns)
        .map(|(p, c)| {
            c.iter()
                .map(String::len)
                .chain([p.name.len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = format!("{:wid$}", "");
    for (p, w) in params.iter().zip(&widths) {
        out.push_str(&format!(" {:>w$}", p.name));
    }
    out.push('\n');
    for (r, id) in ids.iter().enumerate() {
        out.push_str(&format!("{id:<wid$}"));
        for (c, w) in columns.iter().zip(&widths) {
            out.push_str(&format!(" {:>w$}", c[r]));
        }
        out.push('\n');
    }
    out
}

/// `configurations.print.command`: the ID (left-aligned) and the switches.
pub fn command_lines(space: &ParameterSpace, configs: &[&Configuration]) -> String {
    let w = configs
        .iter()
        .map(|c| c.id.to_string().len())
        .max()
        .unwrap_or(0);
    configs
        .iter()
        .map(|c| {
            let active: Vec<Value> = c.values.clone();
            format!("{:<w$}  {}\n", c.id, space.command_line(&active).join(" "))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_print_as_r_does() {
        let space = ParameterSpace::parse(
            "algo \"--algo \" c (a, b, c)\nn \"--n \" i (1, 100)\nx \"--x \" r (-5, 5)\n\
             y \"--y \" r (0, 10) | algo == \"b\"\nk \"--k \" c (u, v) | algo == \"b\"\n",
        )
        .unwrap();
        let c1 = Configuration {
            id: 172,
            values: vec![
                Value::Cat(0),
                Value::Int(43),
                Value::Real(0.9796),
                Value::Na,
                Value::Na,
            ],
            parent: None,
        };
        let c2 = Configuration {
            id: 9,
            values: vec![
                Value::Cat(1),
                Value::Int(7),
                Value::Real(-1.5),
                Value::Real(3.0),
                Value::Cat(1),
            ],
            parent: None,
        };
        assert_eq!(
            configurations_table(&space, &[&c1, &c2]),
            "    algo  n       x  y    k\n\
             172    a 43  0.9796 NA <NA>\n\
             9      b  7 -1.5000  3    v\n"
        );
        assert_eq!(
            command_lines(&space, &[&c1, &c2]),
            "172  --algo a --n 43 --x 0.9796\n9    --algo b --n 7 --x -1.5 --y 3 --k v\n"
        );
    }
}
