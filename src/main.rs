//! The `lightcuts` command: parses the command line and maps errors to exit codes (2 for bad
//! input, 1 for internal errors). Everything else lives in the library.

use clap::Parser;

fn main() {
    let cli = lightcuts::cli::Cli::parse();
    if let Err(e) = lightcuts::cli::run(cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
