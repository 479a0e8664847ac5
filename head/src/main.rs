//! `cafesim`: the operator command line.

fn main() -> std::process::ExitCode {
    cafesim_head::cli::main()
}
