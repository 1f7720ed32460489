//! Output files of the subcommands: nothing that exists is overwritten without `--force`.

use std::path::Path;

use super::staging::Staged;

/// Names the file `path` in an error of reading or using it, unless the message names it
/// already: `paper_2d.toml: start state is in collision`.
pub(crate) fn in_file<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> String + '_ {
    move |e| {
        let message = e.to_string();
        let shown = path.display().to_string();
        if message.contains(&shown) {
            message
        } else {
            format!("{shown}: {message}")
        }
    }
}

/// Fails when `path` exists and `force` is not set.
pub(crate) fn check_writable(path: &Path, force: bool) -> Result<(), String> {
    if path.exists() && !force {
        return Err(format!(
            "{} exists (use --force to overwrite)",
            path.display()
        ));
    }
    Ok(())
}

/// Fails when the output `out` is the input file `input` (also through links or `..`), which
/// writing would destroy.
pub(crate) fn check_not_input(out: &Path, input: &Path) -> Result<(), String> {
    let same = match (std::fs::canonicalize(out), std::fs::canonicalize(input)) {
        (Ok(a), Ok(b)) => a == b,
        _ => out == input,
    };
    if same {
        return Err(format!(
            "{}: the output would overwrite the input file",
            out.display()
        ));
    }
    Ok(())
}

/// Writes `contents` to `path` (an existing file needs `force`) through a temporary sibling
/// renamed into place ([`Staged::file`]): the file appears whole or not at all.
pub(crate) fn write_new(path: &Path, contents: &str, force: bool) -> Result<(), String> {
    let staged = Staged::file(path, force)?;
    std::fs::write(staged.path(), contents).map_err(|e| format!("{}: {e}", path.display()))?;
    staged.commit().map(|_| ())
}

/// Writes `text` to standard output. A closed pipe (`rotcal robot info arm.urdf | head -1`)
/// ends the program quietly with success, as a pipeline expects; any other failure (a full
/// disk: `> /dev/full`) is an error naming standard output.
pub(crate) fn print_out(text: &str) -> Result<(), String> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(format!("standard output: {e}")),
    }
}

/// [`print_out`] of `text` and a newline.
pub(crate) fn print_line(text: &str) -> Result<(), String> {
    print_out(&format!("{text}\n"))
}

/// Writes a line to standard error, ignoring failures (there is nowhere left to report them).
pub(crate) fn print_err(text: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{text}");
}
