//! `ridelab frequency`: the closed loop's response to sine roads (docs/model.md §13).
//!
//! For every frequency of `[frequency]`'s grid, one run of the scenario's loop (vehicle,
//! actuator, limits, delay, sensors, controller) on the road `a·sin(2πf t)`, the
//! disturbance off unless `keep_disturbance`; the first-harmonic gain of `ys`, `ÿs`, the
//! suspension travel, the dynamic tire force and `ū` over the measured window
//! ([`ridelab_sim::frequency`]). The runs are independent and spread over the threads;
//! the files do not depend on the thread count.
//!
//! Files: `frequency.csv` (the first controller: the scenario's, or the first of
//! `--controllers`), `frequency-<kind>.csv` for every controller of `--controllers`, and
//! `frequency.svg` (gains of body acceleration, suspension travel and tire force,
//! log–log, every controller overlaid). For the passive car the csv also has the exact
//! magnitudes of the continuous transfer functions (`*_exact`).

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use plotters::prelude::*;
use ridelab_model::{Disturbance, QuarterCarPlant};
use ridelab_sim::frequency::{measure, passive_response, Gains, SIGNALS};

use crate::output::{self, num};
use crate::progress::{self, Counter};
use crate::scenario::{ControllerKind, ControllerSpec, InputError, Scenario};

/// The measured response of one controller.
#[derive(Clone, Debug)]
pub struct Response {
    /// The controller.
    pub spec: ControllerSpec,
    /// Frequencies (Hz).
    pub frequencies: Vec<f64>,
    /// Gains per frequency (see [`ridelab_sim::frequency::Gains`]).
    pub gains: Vec<Gains>,
    /// For the passive car: the exact `|H|` of `[ys, ÿs, travel, tire force]`.
    pub exact: Option<Vec<[f64; 4]>>,
}

/// The controller of `kind` on `scenario`: the scenario's own when it is of that kind,
/// else the kind's defaults (docs/model.md §4, §12).
pub fn spec_for(scenario: &Scenario, kind: ControllerKind) -> ControllerSpec {
    if scenario.controller().kind() == kind {
        *scenario.controller()
    } else {
        ControllerSpec::default_for(kind)
    }
}

/// Parse `--controllers a,b,c` (names as in `[controller] kind`).
pub fn parse_kinds(list: &str) -> Result<Vec<ControllerKind>, InputError> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let k = ControllerKind::parse(name).ok_or_else(|| {
            InputError(format!(
                "--controllers: unknown controller `{name}`; expected a list of {}",
                ControllerKind::ALL.map(|k| k.name()).join(", ")
            ))
        })?;
        if out.contains(&k) {
            return Err(InputError(format!(
                "--controllers: `{name}` is listed twice"
            )));
        }
        out.push(k);
    }
    if out.is_empty() {
        return Err(InputError(
            "--controllers: expected at least one controller".into(),
        ));
    }
    Ok(out)
}

/// Measure the response of `spec` on `scenario` on `threads` threads.
pub fn response(
    scenario: &Scenario,
    spec: &ControllerSpec,
    threads: usize,
    counter: &Counter,
) -> anyhow::Result<Response> {
    let fs = scenario.frequency();
    let frequencies = fs.frequencies();
    let config = scenario.loop_config(false)?;
    let car = scenario.car();
    let disturbance = if fs.keep_disturbance() {
        *scenario.disturbance()
    } else {
        Disturbance::None
    };
    let controller = scenario.build_controller(spec)?;
    let ts = scenario.sample_time();
    let a = fs.amplitude();
    let results = progress::parallel_map(frequencies.len(), threads, counter, |j| {
        measure(
            car,
            &config,
            &disturbance,
            &mut { controller },
            (a, frequencies[j]),
            ts,
        )
    });
    let mut gains = Vec::with_capacity(results.len());
    for (r, f) in results.into_iter().zip(&frequencies) {
        gains.push(r.with_context(|| format!("{} at {f} Hz", spec.kind().name()))?);
    }
    let exact = (spec.kind() == ControllerKind::Passive && !fs.keep_disturbance()).then(|| {
        let plant = QuarterCarPlant::new(car, config.actuator).expect("validated actuator");
        frequencies
            .iter()
            .map(|&f| passive_response(&plant, f))
            .collect()
    });
    Ok(Response {
        spec: *spec,
        frequencies,
        gains,
        exact,
    })
}

/// `frequency.csv` of one response.
pub fn write_csv(w: &mut dyn Write, r: &Response) -> std::io::Result<()> {
    let mut header = vec!["frequency_hz".to_string()];
    header.extend(SIGNALS.iter().map(|s| s.to_string()));
    if r.exact.is_some() {
        header.extend(SIGNALS[..4].iter().map(|s| format!("{s}_exact")));
    }
    writeln!(w, "{}", header.join(","))?;
    for (j, f) in r.frequencies.iter().enumerate() {
        let mut row: Vec<String> = vec![num(*f)];
        row.extend(r.gains[j].iter().map(|v| num(*v)));
        if let Some(e) = &r.exact {
            row.extend(e[j].iter().map(|v| num(*v)));
        }
        writeln!(w, "{}", row.join(","))?;
    }
    Ok(())
}

const PANELS: [(usize, &str); 3] = [
    (1, "body acceleration |ÿs/y0| (1/s²)"),
    (2, "suspension travel |(ys − yus)/y0| (–)"),
    (3, "tire force |kt(yus − y0)/y0| (N/m)"),
];

/// `frequency.svg`: three log–log panels, every response overlaid.
pub fn figure(responses: &[Response]) -> anyhow::Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 940)).into_drawing_area();
        root.fill(&WHITE)?;
        // one legend above the panels, outside the data
        let (top, body) = root.split_vertically(40);
        let mut entries: Vec<(String, RGBAColor, bool)> = responses
            .iter()
            .enumerate()
            .map(|(i, r)| {
                (
                    r.spec.kind().name().to_string(),
                    Palette99::pick(i).to_rgba(),
                    false,
                )
            })
            .collect();
        if responses.iter().any(|r| r.exact.is_some()) {
            entries.push(("passive, exact |H(j2πf)|".into(), BLACK.to_rgba(), true));
        }
        let mut x = 70;
        for (label, color, dashed) in &entries {
            let y = 20;
            if *dashed {
                for k in 0..3 {
                    top.draw(&PathElement::new(
                        vec![(x + 9 * k, y), (x + 9 * k + 5, y)],
                        color.stroke_width(2),
                    ))?;
                }
            } else {
                top.draw(&PathElement::new(
                    vec![(x, y), (x + 24, y)],
                    color.stroke_width(2),
                ))?;
            }
            top.draw(&Text::new(
                label.clone(),
                (x + 30, y - 7),
                ("sans-serif", 14),
            ))?;
            x += 40 + 8 * label.chars().count() as i32;
        }
        let panels = body.split_evenly((3, 1));
        let (fmin, fmax) = responses
            .iter()
            .flat_map(|r| r.frequencies.iter().copied())
            .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
        for (area, (sig, title)) in panels.iter().zip(PANELS) {
            let values = responses
                .iter()
                .flat_map(|r| r.gains.iter().map(move |g| g[sig]))
                .filter(|v| *v > 0.0 && v.is_finite());
            let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
            let (lo, hi) = if lo < hi {
                (lo / 1.5, hi * 1.5)
            } else {
                (1e-3, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d((fmin..fmax).log_scale(), (lo..hi).log_scale())?;
            chart
                .configure_mesh()
                .light_line_style(TRANSPARENT)
                .x_desc("frequency (Hz)")
                .x_label_formatter(&|v| format!("{v}"))
                .y_label_formatter(&|v| format!("{v:.1e}"))
                .draw()?;
            for (i, r) in responses.iter().enumerate() {
                let color = Palette99::pick(i).to_rgba();
                let pts: Vec<(f64, f64)> = r
                    .frequencies
                    .iter()
                    .zip(&r.gains)
                    .map(|(f, g)| (*f, g[sig]))
                    .filter(|p| p.1 > 0.0)
                    .collect();
                chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
                chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled())))?;
                if let Some(e) = &r.exact {
                    let ex: Vec<(f64, f64)> = r
                        .frequencies
                        .iter()
                        .zip(e)
                        .map(|(f, v)| (*f, v[sig]))
                        .collect();
                    chart.draw_series(DashedLineSeries::new(ex, 6, 4, BLACK.stroke_width(1)))?;
                }
            }
        }
        root.present()?;
    }
    Ok(svg)
}

/// `ridelab frequency`: measure and write the files into `out`.
pub fn command(
    scenario: &Scenario,
    out: &Path,
    kinds: Option<Vec<ControllerKind>>,
    threads: usize,
    quiet: bool,
) -> anyhow::Result<()> {
    let dir = output::prepare_dir(out)?;
    let explicit = kinds.is_some();
    let kinds = kinds.unwrap_or_else(|| vec![scenario.controller().kind()]);
    let specs: Vec<ControllerSpec> = kinds.iter().map(|&k| spec_for(scenario, k)).collect();
    for s in &specs {
        scenario.build_controller(s)?;
    }
    let points = scenario.frequency().points();
    let counter = Counter::new("frequency", points * specs.len(), quiet);
    let mut responses = Vec::new();
    for s in &specs {
        responses.push(response(scenario, s, threads, &counter)?);
    }
    drop(counter);
    output::write_atomic_with(&dir.join("frequency.csv"), |w| write_csv(w, &responses[0]))?;
    if explicit {
        for r in &responses {
            let name = format!("frequency-{}.csv", r.spec.kind().name());
            output::write_atomic_with(&dir.join(name), |w| write_csv(w, r))?;
        }
    }
    output::write_atomic(&dir.join("frequency.svg"), figure(&responses)?.as_bytes())?;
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
    for r in &responses {
        // local maxima of |ÿs/y0| inside the grid (a rise to the grid's end is no peak)
        let g: Vec<f64> = r.gains.iter().map(|g| g[1]).collect();
        let peaks: Vec<String> = (1..g.len().saturating_sub(1))
            .filter(|&j| g[j] > g[j - 1] && g[j] >= g[j + 1])
            .map(|j| format!("{:.3} Hz ({:.4e} 1/s²)", r.frequencies[j], g[j]))
            .collect();
        println!(
            "  {:<8} peaks of |ÿs/y0| on the grid: {}",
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
