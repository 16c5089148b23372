//! The commands that write files: each runs its study through `ridelab_study`, draws
//! its figures and report through `ridelab_report`, writes the files (each atomically)
//! and prints what it did.

use std::path::Path;

use anyhow::Context;
use ridelab_report::Document;
use ridelab_sim::Indicators;
use ridelab_study::format::secs;
use ridelab_study::half_car::HalfCarIndicators;
use ridelab_study::output;
use ridelab_study::progress::Counter;
use ridelab_study::robustness::{self, Columns, IndicatorSummary, Study};
use ridelab_study::scenario::{ControllerKind, InputError};
use ridelab_study::{
    compare, frequency, half_car, reproduce, simulate, units, warnings, Progress, Scenario,
};

use crate::terminal::{print_warnings, Terminal};

/// A plain-text table of the indicators.
pub fn indicator_table(i: &Indicators) -> String {
    let mut s = String::new();
    for (ind, (_, v)) in
        units::indicators(&Indicators::NAMES).zip(output::IndicatorValues(*i).entries())
    {
        let shown = match v {
            output::Number::Count(n) => n.to_string(),
            output::Number::Real(x) if x.is_finite() => format!("{x:.6e}"),
            output::Number::Real(_) => "n/a".into(),
        };
        let &units::Indicator { key, unit, what } = ind;
        s.push_str(&format!("  {key:<22} {shown:>14} {unit:<6} {what}\n"));
    }
    s
}

/// What `simulate` writes besides `indicators.json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimulateOptions {
    /// Write `trace.csv` with every `n`-th sample (`Some(1)`: every sample); `None`: no
    /// trace. The indicators always come from every sample.
    pub trace_every: Option<usize>,
    /// Write the standard figures of the run (`plots/*.svg`, [`ridelab_report::run_figures`]).
    pub plot: bool,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        Self {
            trace_every: Some(1),
            plot: false,
        }
    }
}

/// `ridelab simulate` with [`Options`].
pub fn simulate_with(
    scenario: &Scenario,
    out: &Path,
    options: &SimulateOptions,
) -> anyhow::Result<()> {
    let (dir, _lock) = output_folder(out)?;
    if scenario.half_car().is_some() {
        return simulate_half_car(scenario, out, &dir, options);
    }
    let spec = *scenario.controller();
    let src = scenario
        .source()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "the embedded paper scenario".into());
    let gains = simulate::gains_line(scenario, &spec);
    println!(
        "{}{} on {} ({} samples, Ts = {} s)",
        spec.kind().name(),
        if gains.is_empty() {
            String::new()
        } else {
            format!(" ({gains})")
        },
        src,
        ridelab_sim::sample_count(scenario.duration(), scenario.sample_time())
            .map_or_else(|_| "?".into(), |n| n.to_string()),
        scenario.sample_time()
    );
    // the samples go to trace.csv as they are computed; only --plot keeps them
    let sim = scenario.simulator_with(true)?;
    let mut trace = options.plot.then(|| sim.empty_trace());
    let trace_csv = dir.join("trace.csv");
    let mut written = vec![format!("{}/indicators.json", out.display())];
    let streamed = match options.trace_every {
        Some(every) => {
            let mut ran = None;
            let wrote = output::write_atomic_with(&trace_csv, |w| {
                let kt = scenario.vehicle().tire_stiffness;
                let mut csv = output::TraceCsv::new(w, sim.car_signals(), kt, every)?;
                let run = simulate::stream(scenario, &sim, &spec, &mut (&mut csv, trace.as_mut()));
                let ok = run.is_ok();
                ran = Some(run);
                if ok {
                    csv.finish()
                } else {
                    Err(std::io::Error::other("the run failed"))
                }
            });
            // the run's own error first (the file is then not written)
            let streamed = ran.transpose()?;
            wrote?;
            written.push(format!("{}/trace.csv", out.display()));
            streamed
                .ok_or_else(|| anyhow::anyhow!("{}: the run did not start", trace_csv.display()))?
        }
        None => {
            // a trace of an earlier run would look like this one's
            let _ = std::fs::remove_file(&trace_csv);
            simulate::stream(scenario, &sim, &spec, &mut trace.as_mut())?
        }
    };
    let warnings = warnings::run(scenario, &streamed.checks, &streamed.indicators);
    let samples = streamed.checks.samples();
    let doc =
        simulate::indicators_document(scenario, &spec, &streamed.indicators, samples, &warnings)?;
    if let Some(trace) = trace {
        let plots = dir.join("plots");
        std::fs::create_dir_all(&plots)
            .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", plots.display()))?;
        let run = simulate::Run {
            controller: spec,
            trace,
            indicators: streamed.indicators,
            checks: streamed.checks,
        };
        let figures = ridelab_report::run_figures::run_figures(scenario, &run)?;
        for (file, svg) in &figures {
            output::write_atomic(&plots.join(file), svg.as_bytes())?;
        }
        let files: Vec<&str> = figures.iter().map(|f| f.0).collect();
        written.push(format!("{}/plots/ ({})", out.display(), files.join(", ")));
    }
    output::write_atomic(
        &dir.join("indicators.json"),
        output::json_document(&doc)?.as_bytes(),
    )?;
    print!("{}", indicator_table(&streamed.indicators));
    let bands: Vec<&str> =
        ridelab_model::iso2631::comfort_reactions(streamed.indicators.comfort.aw_rms).collect();
    println!(
        "  ISO 2631-1 comfort (Annex C) for aw_rms: {}",
        bands.join("; ")
    );
    if let Some(s) = scenario.stability(&spec) {
        println!(
            "  stability conditions (D = {} N, Δ = {:.6} m/s²): {}",
            scenario.tuning().disturbance_bound(),
            s.delta,
            if s.satisfied { "met" } else { "NOT met" }
        );
    }
    println!("wrote {}", written.join(", "));
    print_warnings(&warnings);
    Ok(())
}

/// `ridelab frequency`: measure and write the files into `out`.
pub fn frequency(
    scenario: &Scenario,
    out: &Path,
    kinds: Option<Vec<ControllerKind>>,
    threads: usize,
    quiet: bool,
) -> anyhow::Result<()> {
    let (dir, _lock) = output_folder(out)?;
    let explicit = kinds.is_some();
    let kinds = kinds.unwrap_or_else(|| vec![scenario.controller().kind()]);
    let responses = frequency::responses(scenario, &kinds, threads, &Terminal::new(None, quiet))?;
    output::write_atomic_with(&dir.join("frequency.csv"), |w| {
        frequency::write_csv(w, &responses[0])
    })?;
    if explicit {
        for r in &responses {
            let name = format!("frequency-{}.csv", r.spec.kind().name());
            output::write_atomic_with(&dir.join(name), |w| frequency::write_csv(w, r))?;
        }
    }
    output::write_atomic(
        &dir.join("frequency.svg"),
        ridelab_report::frequency::figure(&responses)?.as_bytes(),
    )?;
    let fs = scenario.frequency();
    println!(
        "frequency response: {} points from {} to {} Hz, road amplitude {} m, Ts = {} s{}",
        fs.points(),
        fs.min(),
        fs.max(),
        fs.amplitude(),
        scenario.sample_time(),
        if fs.keep_disturbance() {
            ", with the disturbance"
        } else {
            ", disturbance off"
        }
    );
    let (body, label) = match scenario.half_car() {
        Some(_) => ("z_ddot", "|z̈/yf|"),
        None => ("ys_ddot", "|ÿs/y0|"),
    };
    for r in &responses {
        // local maxima of the body acceleration's gain inside the grid (a rise to the
        // grid's end is no peak)
        let i = r.signal(body).unwrap_or(1);
        let g: Vec<f64> = r.gains.iter().map(|g| g[i]).collect();
        let peaks: Vec<String> = (1..g.len().saturating_sub(1))
            .filter(|&j| g[j] > g[j - 1] && g[j] >= g[j + 1])
            .map(|j| format!("{:.3} Hz ({:.4e} 1/s²)", r.frequencies[j], g[j]))
            .collect();
        println!(
            "  {:<8} peaks of {label} on the grid: {}",
            r.spec.kind().name(),
            if peaks.is_empty() {
                "none".to_string()
            } else {
                peaks.join(", ")
            }
        );
    }
    println!(
        "wrote {}/frequency.csv{} and {}/frequency.svg",
        out.display(),
        if explicit {
            " (and one csv per controller)"
        } else {
            ""
        },
        out.display()
    );
    Ok(())
}

/// `ridelab robustness`.
pub fn robustness(
    scenario: &Scenario,
    out: &Path,
    kinds: Option<Vec<ControllerKind>>,
    (samples, seed): (Option<usize>, Option<u64>),
    write_scenario: Option<usize>,
    threads: usize,
    quiet: bool,
) -> anyhow::Result<()> {
    let (dir, _lock) = output_folder(out)?;
    let kinds = kinds.unwrap_or_else(|| vec![scenario.controller().kind()]);
    let study = Study::new(scenario, &kinds, seed)?;
    let n = samples.unwrap_or(scenario.uncertainty().samples());
    if n == 0 {
        return Err(InputError("--samples: expected at least 1 sample".into()).into());
    }
    if study.keys().is_empty() {
        print_warnings(&[warnings::nominal_samples(scenario)]);
    }
    if let Some(i) = write_scenario {
        // one file per controller: each carries its own gains and model, so that it
        // replays that controller's row (one controller: sample-I.toml)
        let specs = study.specs();
        for spec in specs {
            let s = study.sample_scenario(i, spec)?;
            let name = if specs.len() == 1 {
                format!("sample-{i}.toml")
            } else {
                format!("sample-{i}-{}.toml", spec.kind().name())
            };
            let path = dir.join(name);
            output::write_atomic(&path, s.to_toml().as_bytes())?;
            println!(
                "wrote {} (sample {i} with {}, replays its row with ridelab simulate)",
                path.display(),
                spec.kind().name()
            );
        }
    }
    let terminal = Terminal::new(None, quiet);
    let counter = Counter::new(&terminal, "robustness", n);
    let t0 = std::time::Instant::now();
    // samples.csv written as the samples come (a chunk at a time), keeping only the
    // summary's columns; a study that stops leaves no samples.csv
    let mut columns = Columns::new(&study).spill_to(&dir, robustness::SPILL_AFTER);
    let mut failed = None;
    let samples_csv = dir.join("samples.csv");
    let written = output::write_atomic_with(&samples_csv, |w| {
        let run = study.run_chunks(0..n, (threads, robustness::CHUNK), &counter, |chunk| {
            study
                .write_csv_rows(w, chunk, columns.is_empty())
                .with_context(|| format!("{}: cannot write", samples_csv.display()))?;
            columns
                .extend(chunk)
                .with_context(|| format!("{}: cannot keep the summary's columns", dir.display()))?;
            Ok(())
        });
        run.map_err(|e| {
            failed = Some(e);
            std::io::Error::other("the study stopped")
        })
    });
    drop(counter);
    if let Some(e) = failed {
        return Err(e);
    }
    written?;
    let seconds = t0.elapsed().as_secs_f64();
    let summary = study.summary_of(&columns)?;
    output::write_atomic(
        &dir.join("summary.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    output::write_atomic(
        &dir.join("robustness.svg"),
        ridelab_report::robustness::figure(&study, &columns)
            .context("robustness.svg")?
            .as_bytes(),
    )?;
    println!(
        "robustness: {n} plants × {} controllers in {seconds:.2} s (seed {}, {} drawn parameters: {})",
        study.specs().len(),
        study.seed(),
        study.keys().len(),
        study
            .keys()
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for (c, spec) in study.specs().iter().enumerate() {
        let name = spec.kind().name();
        let s = summary.controllers.get(name).map(|c| &c.indicators);
        let q = |k: &str| {
            let stat = |f: fn(&IndicatorSummary) -> Option<f64>| {
                s.and_then(|s| s.get(k)).and_then(f).unwrap_or(f64::NAN)
            };
            format!(
                "{k} p50 {:.4e} [p5 {:.4e}, p95 {:.4e}]",
                stat(|i| i.spread.p50),
                stat(|i| i.spread.p5),
                stat(|i| i.spread.p95)
            )
        };
        let diverged = columns.diverged(c);
        println!(
            "  {name:<8} {}; {}; diverged {diverged}",
            q("rci"),
            q("aw_rms")
        );
    }
    println!(
        "wrote {0}/samples.csv, {0}/summary.json and {0}/robustness.svg",
        out.display()
    );
    Ok(())
}

/// `ridelab compare`: run the comparison and write the report into `--out`.
pub fn compare(args: &compare::Args) -> anyhow::Result<()> {
    let scenario = Scenario::load_changed(args.scenario.as_deref(), &args.unset, &args.set)?;
    let settings = compare::Settings::from_args(args, &scenario)?;
    let (dir, _lock) = output_folder(&settings.out)?;
    let terminal = Terminal::new(Some("compare"), false);
    let mut study = compare::run_study(&settings, scenario, &terminal)?;
    terminal.note("rendering the figures and writing the report…");
    let doc = ridelab_report::compare::render(&mut study)?;
    write_files(&dir, compare::data_files(&study)?)?;
    write_document(&doc, &dir)?;
    let t = &study.timings;
    terminal.note(&format!(
        "done in {} s (simulation {} s, tuning {} s, tuned simulations {} s, frequency responses {} s, robustness {} s, figures {} s)",
        secs(t.total),
        secs(t.simulate),
        secs(t.tune),
        secs(t.simulate_tuned),
        secs(t.frequency),
        secs(t.robustness),
        secs(t.figures)
    ));
    println!(
        "wrote {0}/report.html and {0}/report.md ({1} figures), {0}/results.json, {0}/scenarios/",
        settings.out.display(),
        doc.figures.len()
    );
    Ok(())
}

/// `ridelab reproduce`: run the study and write the report into `settings.out`.
pub fn reproduce(args: &reproduce::Args) -> anyhow::Result<()> {
    let settings = reproduce::Settings::from_args(args)?;
    let (dir, _lock) = output_folder(&settings.out)?;
    let terminal = Terminal::new(Some("reproduce"), false);
    let mut study = reproduce::run_study(&settings, &terminal)?;
    terminal.note("rendering the figures and writing the report…");
    let report = ridelab_report::reproduce::render(&mut study)?;
    write_files(&dir, reproduce::data_files(&study)?)?;
    write_document(&report, &dir)?;
    let t = &study.timings;
    terminal.note(&format!(
        "done in {} s (tuning {} + {} s, simulation {} s, rig {} s, sampling study {} s, seed study {} s, figures {} s)",
        secs(t.total),
        secs(t.tune_smc),
        secs(t.tune_hosmc),
        secs(t.simulate),
        secs(t.rig),
        secs(t.sampling),
        secs(t.seeds),
        secs(t.figures)
    ));
    println!(
        "wrote {0}/report.html and {0}/report.md ({1} figures), {0}/results.json",
        settings.out.display(),
        report.figures.len()
    );
    Ok(())
}

/// Write the document's files into `dir`, each atomically (figures first, the reports
/// last).
pub fn write_document(doc: &Document, dir: &Path) -> anyhow::Result<()> {
    for (name, bytes) in doc.files() {
        output::write_atomic(&dir.join(name), &bytes)?;
    }
    Ok(())
}

/// `ridelab simulate` of a half car (docs/model.md §14): `indicators.json` and `trace.csv`.
fn simulate_half_car(
    scenario: &Scenario,
    out: &Path,
    dir: &Path,
    options: &SimulateOptions,
) -> anyhow::Result<()> {
    if options.plot {
        return Err(InputError(
            "--plot draws the quarter car's figures; the half car has none yet (leave out --plot)"
                .into(),
        )
        .into());
    }
    let spec = *scenario.controller();
    let gains = simulate::gains_line(scenario, &spec);
    println!(
        "half car, {}{} on {} ({} samples, Ts = {} s)",
        spec.kind().name(),
        if gains.is_empty() {
            String::new()
        } else {
            format!(" ({gains})")
        },
        scenario
            .source()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "an embedded scenario".into()),
        ridelab_sim::sample_count(scenario.duration(), scenario.sample_time())
            .map_or_else(|_| "?".into(), |n| n.to_string()),
        scenario.sample_time()
    );
    let run = half_car::simulate(scenario)?;
    let warnings = warnings::half_car_run(scenario, &run);
    let doc = half_car::document(scenario, &run, &warnings)?;
    let mut written = vec![format!("{}/indicators.json", out.display())];
    match options.trace_every {
        Some(every) => {
            let table = half_car::trace_table(&run.trace);
            let table = if every > 1 { table.every(every) } else { table };
            output::write_atomic_with(&dir.join("trace.csv"), |w| table.write_csv(w))?;
            written.push(format!("{}/trace.csv", out.display()));
        }
        None => {
            let _ = std::fs::remove_file(dir.join("trace.csv"));
        }
    }
    output::write_atomic(
        &dir.join("indicators.json"),
        output::json_document(&doc)?.as_bytes(),
    )?;
    for &units::Indicator { key, unit, .. } in units::indicators(&HalfCarIndicators::NAMES) {
        let v = run.indicators.get(key).unwrap_or(f64::NAN);
        if key == "psi3" {
            println!("  {key:<28} {:>14} {unit}", v as u64);
        } else {
            println!("  {key:<28} {v:>14.6e} {unit}");
        }
    }
    println!("wrote {}", written.join(", "));
    print_warnings(&warnings);
    Ok(())
}

/// The output folder `out`, created, checked writable and locked for this run
/// ([`crate::lock`]); every command that writes files opens its folder through this.
pub fn output_folder(out: &Path) -> anyhow::Result<(std::path::PathBuf, crate::lock::FolderLock)> {
    let dir = output::prepare_dir(out)?;
    let lock = crate::lock::lock(&dir)?;
    remove_stale_temporaries(&dir);
    Ok((dir, lock))
}

/// Remove the `.ridelab-*.tmp` files of `dir`: the half-written files of the atomic
/// writer (`output::write_atomic_with`) that a run killed while writing leaves behind —
/// a study streams `samples.csv` into one while it runs. With the folder's lock held no
/// other run writes there, so any such file is a dead run's. (Best effort: a file that
/// cannot be removed stays, hidden, and is never read.)
fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(".ridelab-") && name.ends_with(".tmp") {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Write `files` (`(path in dir, contents)`) into `dir`, each atomically, creating the
/// sub-folders they name.
fn write_files(dir: &Path, files: Vec<(String, Vec<u8>)>) -> anyhow::Result<()> {
    for (name, bytes) in files {
        let path = dir.join(&name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", parent.display()))?;
        }
        output::write_atomic(&path, &bytes)?;
    }
    Ok(())
}
