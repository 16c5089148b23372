//! `ridelab export`: the files of [`ridelab_study::export`] (docs/model.md §15) with the
//! libraries that this binary carries ([`ridelab_embed`]), each written atomically, all
//! computed before the first is written.

use std::path::Path;

use ridelab_study::export::{self, Libraries};
use ridelab_study::scenario::InputError;
use ridelab_study::{output, Scenario};

/// Export `scenario`'s controller into `out`.
pub fn run(scenario: &Scenario, out: &Path) -> anyhow::Result<()> {
    if !ridelab_embed::BUILT {
        return Err(InputError(format!(
            "ridelab export writes x86_64 Linux libraries (the FMU's linux64) and this ridelab was built for {}",
            ridelab_embed::TARGET
        ))
        .into());
    }
    let libraries = Libraries {
        header: ridelab_embed::HEADER,
        static_library: ridelab_embed::STATIC_LIBRARY,
        shared_library: ridelab_embed::SHARED_LIBRARY,
        fmu_library: ridelab_embed::FMU_LIBRARY,
        static_link_libs: ridelab_embed::STATIC_LINK_LIBS,
    };
    let e = export::export(scenario, &libraries)?;
    let dir = output::prepare_dir(out)?;
    for (file, bytes) in &e.files {
        output::write_atomic(&dir.join(file), bytes)?;
    }
    let names: Vec<&str> = e.files.iter().map(|f| f.0.as_str()).collect();
    println!(
        "{} controller of {} ({}, Ts = {} s) exported to {}: {}",
        e.params.kind_name().unwrap_or("?"),
        scenario.file_name(),
        if e.params.corners == 2 {
            "half car"
        } else {
            "quarter car"
        },
        e.params.sample_time,
        out.display(),
        names.join(", ")
    );
    println!(
        "  C: make -C {0} && {0}/example TRACE.csv   (prints the commands for a trace's measurements)",
        out.display()
    );
    println!("  FMI 2.0 co-simulation: {}/{}.fmu", out.display(), e.name);
    Ok(())
}
