//! The `rotcal` command-line tool.
// No `unwrap` / `expect` outside tests (issue 17): a panic across the FFI or in the CLI is a
// crash; the few invariants that remain carry an `allow` with their reason.
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]
#![forbid(unsafe_code)]

fn main() -> std::process::ExitCode {
    rotcal::cli::run()
}
