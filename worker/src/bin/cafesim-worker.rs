//! `cafesim-worker`: runs simcore jobs for a head (`cafesim-worker --head http://HOST:PORT`).

use clap::Parser;

/// A cafesim worker: connects to a head, runs the jobs it is given, streams the results back.
#[derive(Debug, Parser)]
#[command(name = "cafesim-worker", version, about)]
struct Cli {
    #[command(flatten)]
    args: cafesim_worker::cli::WorkerArgs,
}

fn main() -> std::process::ExitCode {
    cafesim_worker::cli::main_with(Cli::parse().args)
}
