//! The `cafesim` command line, built for the harness.

fn main() -> std::process::ExitCode {
    cafesim_head::cli::main()
}
