//! The `smpc` command.

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = smpc::cli::Cli::parse();
    match smpc::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
