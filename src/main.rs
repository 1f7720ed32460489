//! The `rotcal` command-line tool.
#![forbid(unsafe_code)]

fn main() -> std::process::ExitCode {
    rotcal::cli::run()
}
