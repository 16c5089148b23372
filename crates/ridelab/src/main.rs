//! The `ridelab` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use ridelab::{simulate, Scenario};

/// Design and tune sliding mode controllers for active vehicle suspensions.
#[derive(Parser)]
#[command(name = "ridelab", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one scenario: writes DIR/indicators.json and DIR/trace.csv.
    Simulate {
        /// Scenario file (TOML); without it, the embedded paper scenario.
        scenario: Option<PathBuf>,
        /// Output folder (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Validate a scenario file and print it with every default filled in.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate { scenario, out } => Scenario::load_or_paper(scenario.as_deref())
            .map_err(anyhow::Error::from)
            .and_then(|s| simulate::command(&s, &out)),
        Command::Check { scenario } => Scenario::load(&scenario)
            .map(|s| {
                println!("# {} is valid; resolved scenario:", scenario.display());
                print!("{}", s.to_toml());
            })
            .map_err(anyhow::Error::from),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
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
