//! The `ridelab` command line.

#![forbid(unsafe_code)]

use std::path::PathBuf;
use std::process::ExitCode;

use clap::builder::TypedValueParser;
use clap::{Parser, Subcommand, ValueEnum};
use ridelab_study::scenario::{tunable_kinds, ControllerKind, InputError};
use ridelab_study::tune::{self, ManifestTarget, Outcome, Target, TuneSettings, TuningProblem};
use ridelab_study::{compare, reproduce, simulate, Scenario};

mod commands;
mod export;
mod lock;
mod terminal;

use terminal::{print_warnings, Terminal};

/// Exit status of a run halted by `--halt-after` (as if interrupted).
const HALTED: u8 = 3;

/// Exit status of a run interrupted by Ctrl-C: 128 + SIGINT, as shells report it.
const INTERRUPTED: u8 = 130;

/// Design and tune sliding mode controllers for active vehicle suspensions.
#[derive(Parser)]
#[command(name = "ridelab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// `--controller`: a tunable kind, with the parameters it tunes as its help.
fn tunable_controller() -> impl TypedValueParser<Value = ControllerKind> {
    let values = tunable_kinds().map(|t| {
        let kind = t.kind();
        let always: Vec<_> = kind
            .tuned_parameters()
            .iter()
            .filter(|p| p.default_bounds.is_some())
            .map(|p| p.name)
            .collect();
        let optional: Vec<_> = kind
            .tuned_parameters()
            .iter()
            .filter(|p| p.default_bounds.is_none())
            .map(|p| p.name)
            .collect();
        let mut help = format!("{}: tunes {}", kind.label(), always.join(", "));
        if !optional.is_empty() {
            help += &format!(" (and {} if bounded)", optional.join(", "));
        }
        clap::builder::PossibleValue::new(kind.name()).help(help)
    });
    clap::builder::PossibleValuesParser::new(values)
        .map(|name| ControllerKind::parse(&name).expect("clap accepts only the kinds' names"))
}

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    /// NSGA-II with pymoo's defaults.
    Nsga2,
    /// NSGA-III with Das–Dennis reference directions.
    Nsga3,
    /// NSGA-II with controlled elitism (Pareto fraction 0.35), like MATLAB's gamultiobj.
    Gamultiobj,
}

impl AlgorithmArg {
    fn name(self) -> &'static str {
        match self {
            Self::Nsga2 => "nsga2",
            Self::Nsga3 => "nsga3",
            Self::Gamultiobj => "gamultiobj",
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one scenario: writes DIR/indicators.json and DIR/trace.csv (and with
    /// --plot the figures DIR/plots/*.svg).
    Simulate {
        /// Scenario file (TOML); without it, the embedded paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Write no trace.csv (a stale one in DIR is removed).
        #[arg(long, conflicts_with = "trace_every")]
        no_trace: bool,
        /// Write every N-th sample to trace.csv (rows k = 0, N, 2N, …); the indicators
        /// still come from every sample [default: 1].
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        trace_every: Option<u64>,
        /// Also write the standard figures of the run as SVG into DIR/plots/.
        #[arg(long)]
        plot: bool,
        /// Override a scenario key, e.g. --set controller.kind=smc --set controller.k=0.8
        /// (repeatable; checked like the file's own keys).
        /// Remove a scenario key before the --set's (repeatable), e.g. --unset
        /// controller.alpha to leave it out when --set changes the kind.
        #[arg(long = "unset", value_name = "TABLE.KEY")]
        unset: Vec<String>,
        #[arg(long = "set", value_name = "TABLE.KEY=VALUE")]
        set: Vec<String>,
    },
    /// Validate a scenario file and print it with every default filled in.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Override a scenario key (repeatable), as for simulate.
        /// Remove a scenario key before the --set's (repeatable), e.g. --unset
        /// controller.alpha to leave it out when --set changes the kind.
        #[arg(long = "unset", value_name = "TABLE.KEY")]
        unset: Vec<String>,
        #[arg(long = "set", value_name = "TABLE.KEY=VALUE")]
        set: Vec<String>,
    },
    /// Tune a controller's gains on psi1..psi5 (or run a test problem): writes
    /// DIR/pareto.csv, DIR/compromise.json, DIR/compromise.toml, DIR/history.csv and a
    /// checkpoint.
    Tune {
        /// Scenario file (TOML); without it, the embedded paper scenario.
        scenario: Option<PathBuf>,
        /// The controller to tune.
        #[arg(
            long,
            value_parser = tunable_controller(),
            required_unless_present = "problem",
            conflicts_with = "problem"
        )]
        controller: Option<ControllerKind>,
        /// A test problem with a known front instead: zdt1..4, zdt6, dtlz1..4.
        #[arg(long)]
        problem: Option<String>,
        /// Number of objectives of a DTLZ problem, 2 to 15 [default: 3] (ZDT problems have 2).
        #[arg(long, value_name = "M")]
        objectives: Option<usize>,
        /// Output folder (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Population size, at most 100000 [default: [tuning] population, else 100 for
        /// NSGA-II and the reference-direction count rounded up to a multiple of 4 for
        /// NSGA-III].
        #[arg(long, value_name = "N")]
        pop: Option<usize>,
        /// Generations [default: [tuning] generations, else 100].
        #[arg(long, value_name = "G")]
        gen: Option<u64>,
        /// Also stop after N evaluations.
        #[arg(long, value_name = "N")]
        max_evals: Option<u64>,
        /// Also stop after SECONDS of wall time (the only criterion that depends on timing;
        /// at most 1e15 s; omit it for no limit).
        #[arg(long, value_name = "SECONDS")]
        max_time: Option<f64>,
        /// Also stop when the hypervolume gains at most TOL (relative) over WINDOW
        /// generations, e.g. 20,1e-4.
        #[arg(long, value_name = "WINDOW,TOL", value_parser = parse_stall)]
        hv_stall: Option<(usize, f64)>,
        /// Seed of the ChaCha8 generator [default: [tuning] seed, else 1].
        #[arg(long, value_name = "S")]
        seed: Option<u64>,
        /// Evaluation threads, at most the machine's cores; results do not depend on it
        /// [default: all cores].
        #[arg(long, value_name = "T")]
        threads: Option<usize>,
        /// The algorithm [default: [tuning] algorithm, else nsga2].
        #[arg(long, value_enum)]
        algorithm: Option<AlgorithmArg>,
        /// Make the stability conditions of docs/model.md §4 constraints (else [tuning]).
        #[arg(long)]
        stability_constraint: bool,
        /// Continue the interrupted run found in --out (same other arguments); one
        /// stopped before its first checkpoint starts again from its seed.
        #[arg(long)]
        resume: bool,
        /// Start afresh in an --out that holds an interrupted run, discarding it (without
        /// --force or --resume such a folder is an error).
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a scenario key (repeatable), as for simulate.
        /// Remove a scenario key before the --set's (repeatable), e.g. --unset
        /// controller.alpha to leave it out when --set changes the kind.
        #[arg(long = "unset", value_name = "TABLE.KEY")]
        unset: Vec<String>,
        #[arg(long = "set", value_name = "TABLE.KEY=VALUE")]
        set: Vec<String>,
        /// Testing aid: stop after generation N as if interrupted (exit status 3).
        #[arg(long, hide = true, value_name = "N")]
        halt_after: Option<u64>,
        /// Testing aid: after generation N, say so on standard error and wait forever
        /// (for a test to kill the process at a known point).
        #[arg(long, hide = true, value_name = "N")]
        stall_after: Option<u64>,
        /// Testing aid: the least time between two checkpoints (default 1 s).
        #[arg(long, hide = true, value_name = "SECONDS")]
        checkpoint_interval: Option<f64>,
    },
    /// Frequency response to sine roads (docs/model.md §13): writes DIR/frequency.csv and
    /// DIR/frequency.svg.
    Frequency {
        /// Scenario file (TOML); without it, the embedded paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Controllers to overlay, e.g. passive,skyhook,lqr,smc,hosmc (each with the
        /// scenario's gains if it is the scenario's kind, else its defaults); also writes
        /// DIR/frequency-<kind>.csv for each [default: the scenario's controller].
        #[arg(long, value_name = "LIST")]
        controllers: Option<String>,
        /// Threads, at most the machine's cores; results do not depend on it [default: all
        /// cores].
        #[arg(long, value_name = "T")]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a scenario key (repeatable), as for simulate.
        /// Remove a scenario key before the --set's (repeatable), e.g. --unset
        /// controller.alpha to leave it out when --set changes the kind.
        #[arg(long = "unset", value_name = "TABLE.KEY")]
        unset: Vec<String>,
        #[arg(long = "set", value_name = "TABLE.KEY=VALUE")]
        set: Vec<String>,
    },
    /// Every controller on the same population of plants drawn from [uncertainty]
    /// (docs/model.md §11): writes DIR/samples.csv, DIR/summary.json, DIR/robustness.svg.
    Robustness {
        /// Scenario file (TOML); without it, the embedded paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Number of plants [default: [uncertainty] samples, else 1000].
        #[arg(long, value_name = "N")]
        samples: Option<usize>,
        /// Seed of the draws [default: [uncertainty] seed, else 1].
        #[arg(long, value_name = "S")]
        seed: Option<u64>,
        /// Controllers, e.g. passive,skyhook,lqr,smc,hosmc (each with the scenario's gains
        /// if it is the scenario's kind, else its defaults) [default: the scenario's].
        #[arg(long, value_name = "LIST")]
        controllers: Option<String>,
        /// Also write sample I as DIR/sample-I.toml (replays with ridelab simulate).
        #[arg(long, value_name = "I")]
        write_scenario: Option<usize>,
        /// Threads, at most the machine's cores; results do not depend on it [default: all
        /// cores].
        #[arg(long, value_name = "T")]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Override a scenario key (repeatable), as for simulate.
        /// Remove a scenario key before the --set's (repeatable), e.g. --unset
        /// controller.alpha to leave it out when --set changes the kind.
        #[arg(long = "unset", value_name = "TABLE.KEY")]
        unset: Vec<String>,
        #[arg(long = "set", value_name = "TABLE.KEY=VALUE")]
        set: Vec<String>,
    },
    /// Export the scenario's controller for use outside ridelab (docs/model.md §15): writes
    /// DIR/ridelab_controller.h, DIR/libridelab_controller.a and .so, DIR/NAME.params,
    /// DIR/example.c with its Makefile, and the FMI 2.0 co-simulation FMU DIR/NAME.fmu.
    Export {
        /// Scenario file (TOML); without it, the embedded paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Override a scenario key (repeatable), as for simulate.
        /// Remove a scenario key before the --set's (repeatable), e.g. --unset
        /// controller.alpha to leave it out when --set changes the kind.
        #[arg(long = "unset", value_name = "TABLE.KEY")]
        unset: Vec<String>,
        #[arg(long = "set", value_name = "TABLE.KEY=VALUE")]
        set: Vec<String>,
    },
    /// Run the paper's study end to end (tune, simulate, sampling study): writes
    /// DIR/report.html, DIR/report.md with its SVG figures, and the data behind them.
    Reproduce(ReproduceArgs),
    /// Compare controllers on one scenario — each with its scenario gains and, with
    /// --tune, tuned on [tuning] — and, with --samples, on plants drawn from
    /// [uncertainty]: writes DIR/report.html, DIR/report.md with its SVG figures,
    /// DIR/results.json and one scenario file per case.
    Compare(CompareArgs),
}

/// `ridelab compare` arguments.
#[derive(clap::Args, Clone, Debug)]
struct CompareArgs {
    /// Scenario file (TOML); without it, the embedded paper scenario.
    scenario: Option<PathBuf>,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// The controllers to compare, each with its scenario gains, and cases of the
    /// scenario's [compare.cases] by name [default: its [compare] controllers, else
    /// passive,skyhook,lqr,smc,hosmc and its cases].
    #[arg(long, value_name = "LIST")]
    controllers: Option<String>,
    /// Also tune every tunable controller (smc, hosmc, skyhook, lqr) on the scenario's
    /// [tuning] objectives, constraints and budget.
    #[arg(long)]
    tune: bool,
    /// Population of each tuning [default: [tuning] population, else the algorithm's].
    #[arg(long, value_name = "N", requires = "tune")]
    pop: Option<usize>,
    /// Generations of each tuning [default: [tuning] generations].
    #[arg(long, value_name = "G", requires = "tune")]
    gen: Option<u64>,
    /// Seed of every tuning [default: [tuning] seed].
    #[arg(long, value_name = "S", requires = "tune")]
    seed: Option<u64>,
    /// Also run every case on N plants drawn from [uncertainty] (docs/model.md §11).
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Threads, at most the machine's cores; the results do not depend on it [default:
    /// all cores].
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
    /// Remove a scenario key before the --set's (repeatable), as for simulate.
    #[arg(long = "unset", value_name = "TABLE.KEY")]
    unset: Vec<String>,
    /// Override a scenario key (repeatable), as for simulate.
    #[arg(long = "set", value_name = "TABLE.KEY=VALUE")]
    set: Vec<String>,
}

impl From<CompareArgs> for compare::Args {
    fn from(a: CompareArgs) -> Self {
        Self {
            scenario: a.scenario,
            out: a.out,
            controllers: a.controllers,
            tune: a.tune,
            pop: a.pop,
            gen: a.gen,
            seed: a.seed,
            samples: a.samples,
            threads: a.threads,
            unset: a.unset,
            set: a.set,
        }
    }
}

/// `ridelab reproduce` arguments.
#[derive(clap::Args, Clone, Debug)]
struct ReproduceArgs {
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", default_value = "report")]
    out: PathBuf,
    /// Smoke-test budget (population 20 × 8 generations): fronts NOT converged.
    #[arg(long)]
    quick: bool,
    /// Population of each tuning [default: 100; 20 with --quick].
    #[arg(long, value_name = "N")]
    pop: Option<usize>,
    /// Generations of each tuning [default: 200; 8 with --quick].
    #[arg(long, value_name = "G")]
    gen: Option<u64>,
    /// Seed of both tunings (ChaCha8).
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Evaluation threads, at most the machine's cores; the results do not depend on it
    /// [default: all cores].
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
}

impl From<ReproduceArgs> for reproduce::Args {
    fn from(a: ReproduceArgs) -> Self {
        Self {
            out: a.out,
            quick: a.quick,
            pop: a.pop,
            gen: a.gen,
            seed: a.seed,
            threads: a.threads,
        }
    }
}

/// `WINDOW,TOL` of `--hv-stall`.
fn parse_stall(s: &str) -> Result<(usize, f64), String> {
    let bad = || format!("expected WINDOW,TOL with an integer WINDOW >= 1 and TOL >= 0, found {s}");
    let (w, t) = s.split_once(',').ok_or_else(bad)?;
    let w: usize = w.trim().parse().map_err(|_| bad())?;
    let t: f64 = t.trim().parse().map_err(|_| bad())?;
    if w == 0 || !(t.is_finite() && t >= 0.0) {
        return Err(bad());
    }
    Ok((w, t))
}

/// A flag that the first Ctrl-C sets (the tuning then stops after the current generation,
/// its checkpoint written); a second Ctrl-C ends the process at once with status 130.
fn stop_on_ctrl_c() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let flag = std::sync::Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let installed = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            eprintln!(
                "\ninterrupted again: stopping now; --resume continues from the last checkpoint"
            );
            std::process::exit(i32::from(INTERRUPTED));
        }
    });
    if let Err(e) = installed {
        // without a handler Ctrl-C ends the run as before, losing at most one generation
        eprintln!("warning: cannot catch Ctrl-C ({e})");
    }
    flag
}

/// The scenario (with `--set`), the `--controllers` list and the thread count of the
/// batch commands (`frequency`, `robustness`).
fn batch_inputs(
    scenario: Option<PathBuf>,
    (unset, set): (&[String], &[String]),
    controllers: Option<String>,
    threads: Option<usize>,
) -> anyhow::Result<(Scenario, Option<Vec<ControllerKind>>, usize)> {
    let s = Scenario::load_changed(scenario.as_deref(), unset, set)?;
    let kinds = controllers
        .as_deref()
        .map(ridelab_study::frequency::parse_kinds)
        .transpose()?;
    Ok((s, kinds, ridelab_study::progress::threads(threads)?))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate {
            scenario,
            out,
            no_trace,
            trace_every,
            plot,
            unset,
            set,
        } => {
            let options = commands::SimulateOptions {
                trace_every: match (no_trace, trace_every) {
                    (true, _) => None,
                    (false, n) => Some(n.map_or(1, |n| usize::try_from(n).unwrap_or(usize::MAX))),
                },
                plot,
            };
            Scenario::load_changed(scenario.as_deref(), &unset, &set)
                .map_err(anyhow::Error::from)
                .and_then(|s| commands::simulate_with(&s, &out, &options))
                .map(|_| ExitCode::SUCCESS)
        }
        Command::Export {
            scenario,
            out,
            unset,
            set,
        } => Scenario::load_changed(scenario.as_deref(), &unset, &set)
            .map_err(anyhow::Error::from)
            .and_then(|s| export::run(&s, &out))
            .map(|_| ExitCode::SUCCESS),
        Command::Check {
            scenario,
            unset,
            set,
        } => Scenario::load_changed(Some(&scenario), &unset, &set)
            .map(|s| {
                println!(
                    "# {} is valid; resolved scenario (fingerprint {}):",
                    scenario.display(),
                    ridelab_study::output::scenario_fingerprint(&s)
                );
                print!("{}", s.to_toml());
                print_warnings(&ridelab_study::warnings::scenario(&s));
                ExitCode::SUCCESS
            })
            .map_err(anyhow::Error::from),
        Command::Tune {
            scenario,
            controller,
            problem,
            objectives,
            out,
            pop,
            gen,
            max_evals,
            max_time,
            hv_stall,
            seed,
            threads,
            algorithm,
            stability_constraint,
            resume,
            force,
            quiet,
            unset,
            set,
            halt_after,
            stall_after,
            checkpoint_interval,
        } => (|| -> anyhow::Result<ExitCode> {
            let threads = ridelab_study::progress::threads(threads)?;
            let (target, tuning, what) = match (&problem, controller) {
                (Some(name), _) => {
                    if scenario.is_some() || !set.is_empty() {
                        return Err(InputError(
                            "a scenario (file or --set) has no meaning with --problem".into(),
                        )
                        .into());
                    }
                    let t = tune::test_problem(name, objectives, threads)?;
                    let m = t.n_obj();
                    (
                        t,
                        Scenario::paper().tuning().clone(),
                        ManifestTarget::Problem {
                            problem: name.to_ascii_lowercase(),
                            objectives: m,
                        },
                    )
                }
                (None, Some(c)) => {
                    if objectives.is_some() {
                        return Err(InputError(
                            "--objectives applies to --problem dtlz1..4; a controller tuning \
                             has the five objectives psi1..psi5"
                                .into(),
                        )
                        .into());
                    }
                    let mut s = Scenario::load_changed(scenario.as_deref(), &unset, &set)?;
                    if stability_constraint {
                        s = s.with_stability_constraint(true);
                    }
                    let kind = c;
                    let p = TuningProblem::new(&s, kind, threads)?;
                    let what = ManifestTarget::Controller {
                        controller: kind.name(),
                        scenario: tune::scenario_manifest(&s)?,
                        unset: unset.clone(),
                        set: set.clone(),
                        stability_constraint: s.tuning().stability_constraint(),
                    };
                    (Target::Controller(Box::new(p)), s.tuning().clone(), what)
                }
                (None, None) => unreachable!("clap requires one"),
            };
            let tune::Budget {
                algorithm,
                population,
                generations,
                seed,
            } = tune::Budget::resolve(&tuning, algorithm.map(|a| a.name()), pop, gen, seed)?;
            if let Some(t) = max_time {
                tune::max_time(t)?;
            }
            let settings = TuneSettings {
                target,
                search: tune::Search {
                    algorithm,
                    population,
                    generations,
                    max_evaluations: max_evals,
                    max_time,
                    hv_stall,
                    seed,
                },
                recorded_target: what,
                out,
                resume,
                force,
                checkpoint_interval: checkpoint_interval
                    .map(std::time::Duration::try_from_secs_f64)
                    .transpose()
                    .map_err(|e| InputError(format!("--checkpoint-interval: {e}")))?,
                halt_after,
                interrupt: Some(stop_on_ctrl_c()),
            };
            let (_, _lock) = commands::output_folder(&settings.out)?;
            print!("{}", tune::header(&settings));
            // the scenario's warnings now, those of the compromise's run at the end
            let early = match &settings.target {
                Target::Controller(p) => ridelab_study::warnings::scenario(p.scenario()),
                Target::Test(_) => vec![],
            };
            print_warnings(&early);
            let terminal = terminal::StallAfter(Terminal::new(None, quiet), stall_after);
            match tune::run(&settings, &terminal)? {
                Outcome::Finished(f) => {
                    print!("{}", tune::summary(&settings, &f));
                    let late: Vec<_> = f
                        .warnings
                        .iter()
                        .filter(|w| !early.contains(w))
                        .cloned()
                        .collect();
                    print_warnings(&late);
                    Ok(ExitCode::SUCCESS)
                }
                Outcome::Interrupted(g) => {
                    eprintln!(
                        "interrupted at generation {g}; rerun with --resume to continue \
                         (checkpoint in {})",
                        settings.out.display()
                    );
                    Ok(ExitCode::from(INTERRUPTED))
                }
                Outcome::Halted(g) => {
                    eprintln!(
                        "halted after generation {g}; continue with --resume (checkpoint in {})",
                        settings.out.display()
                    );
                    Ok(ExitCode::from(HALTED))
                }
            }
        })(),
        Command::Frequency {
            scenario,
            out,
            controllers,
            threads,
            quiet,
            unset,
            set,
        } => (|| -> anyhow::Result<ExitCode> {
            let (s, kinds, threads) = batch_inputs(scenario, (&unset, &set), controllers, threads)?;
            commands::frequency(&s, &out, kinds, threads, quiet)?;
            Ok(ExitCode::SUCCESS)
        })(),
        Command::Robustness {
            scenario,
            out,
            samples,
            seed,
            controllers,
            write_scenario,
            threads,
            quiet,
            unset,
            set,
        } => (|| -> anyhow::Result<ExitCode> {
            let (s, kinds, threads) = batch_inputs(scenario, (&unset, &set), controllers, threads)?;
            commands::robustness(
                &s,
                &out,
                kinds,
                (samples, seed),
                write_scenario,
                threads,
                quiet,
            )?;
            Ok(ExitCode::SUCCESS)
        })(),
        Command::Reproduce(args) => commands::reproduce(&args.into()).map(|_| ExitCode::SUCCESS),
        Command::Compare(args) => commands::compare(&args.into()).map(|_| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in e.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            if simulate::is_input_error(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}
