//! The `rotcal` command-line tool.

fn main() -> std::process::ExitCode {
    rotcal::cli::run()
}
