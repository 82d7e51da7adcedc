//! The `smpc` command.

use clap::Parser;

/// jemalloc, whose background thread returns freed memory (ended sessions) to the system.
#[global_allocator]
static ALLOCATOR: tikv_jemallocator::Jemalloc = tikv_jemallocator::Jemalloc;

fn main() -> std::process::ExitCode {
    // purging in the background; without it an idle server keeps what it freed
    let _ = tikv_jemalloc_ctl::background_thread::write(true);
    let cli = smpc::cli::Cli::parse();
    match smpc::cli::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
