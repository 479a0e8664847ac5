//! `cafesim`: the operator command line (thin: parses arguments and calls the library).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// cafesim: vehicle technology simulations for fuel-economy rulemaking.
#[derive(Debug, Parser)]
#[command(name = "cafesim", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate one vehicle on a procedure or on a drive trace of your own.
    Simulate {
        /// Vehicle file (TOML).
        vehicle: PathBuf,
        /// Procedure: epa2cycle, udds, hwfet or us06.
        #[arg(long, default_value = "epa2cycle")]
        procedure: String,
        /// Simulation step (s).
        #[arg(long, default_value_t = 0.1)]
        step: f64,
        /// Drive this trace (CSV: time_s, speed_mps|speed_mph|speed_kmh, optional grade) instead of
        /// the procedure's cycles.
        #[arg(long)]
        trace: Option<PathBuf>,
        /// Write the time series of every simulated cycle to this CSV file.
        #[arg(long)]
        record: Option<PathBuf>,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Run a study: size the references, simulate every variant, write the export (in this
    /// process on a thread pool; the head with its workers comes with issue 4).
    Run {
        /// Study file (TOML).
        study: PathBuf,
        /// Where results go (results.csv inside).
        #[arg(long, default_value = "cafesim-data")]
        data: PathBuf,
        /// Threads (default: one per core).
        #[arg(long)]
        workers: Option<usize>,
        /// Simulation step (s).
        #[arg(long, default_value_t = 0.1)]
        step: f64,
    },
    /// Show how far the run stored in a data directory is.
    Status {
        /// The run's data directory.
        #[arg(long, default_value = "cafesim-data")]
        data: PathBuf,
    },
    /// Write the stored results of a run.
    Export {
        /// The run's data directory.
        #[arg(long, default_value = "cafesim-data")]
        data: PathBuf,
        /// Output format (csv).
        #[arg(long, default_value = "csv")]
        format: String,
        /// Output file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Validate and expand a study, and print what running it takes (variants, references, jobs,
    /// cycles) without running it.
    Plan {
        /// Study file (TOML).
        study: PathBuf,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Print the technology catalog, or write an engine's generated map.
    Catalog {
        #[command(subcommand)]
        what: CatalogCommand,
    },
    /// Size the engine of a vehicle to its class's performance targets (Table 73, 6 % grade).
    Size {
        /// Vehicle file (TOML).
        vehicle: PathBuf,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Debug, Subcommand)]
enum CatalogCommand {
    /// Engines of Table 64 with their generated maps' figures.
    Engines {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Transmissions of Table 56 with the ratios of Table 59.
    Transmissions {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Vehicle classes and performance categories.
    Classes {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Mass, drag and rolling-resistance reduction levels.
    Levels {
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// One engine: write its generated map.
    Engine {
        /// Engine name (`eng01`).
        name: String,
        /// Write the map here (CSV: speed_rpm, torque_nm, fuel_gps, wot_torque_nm, ctt_torque_nm).
        #[arg(long)]
        map: Option<PathBuf>,
        /// Draw its BSFC map with the full-load curve here (PNG).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate {
            vehicle,
            procedure,
            step,
            trace,
            record,
            json,
        } => cafesim_head::commands::simulate(&cafesim_head::commands::SimulateArgs {
            vehicle,
            procedure,
            step,
            trace,
            record,
            json,
        }),
        Command::Size { vehicle, json } => cafesim_head::commands::size(&vehicle, json),
        Command::Plan { study, json } => cafesim_head::commands::plan(&study, json),
        Command::Status { data } => cafesim_head::commands::status(&data),
        Command::Export { data, format, out } => {
            cafesim_head::commands::export(&data, &format, &out)
        }
        Command::Run {
            study,
            data,
            workers,
            step,
        } => cafesim_head::commands::run(&study, &data, workers, step),
        Command::Catalog { what } => {
            use cafesim_head::catalog_cmd::{engine, list, Listing};
            match what {
                CatalogCommand::Engines { json } => list(Listing::Engines, json),
                CatalogCommand::Transmissions { json } => list(Listing::Transmissions, json),
                CatalogCommand::Classes { json } => list(Listing::Classes, json),
                CatalogCommand::Levels { json } => list(Listing::Levels, json),
                CatalogCommand::Engine { name, map, plot } => {
                    engine(&name, map.as_deref(), plot.as_deref())
                }
            }
        }
    };
    match result {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
