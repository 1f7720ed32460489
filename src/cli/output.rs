//! Output files of the subcommands: nothing that exists is overwritten without `--force`.

use std::path::Path;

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

/// Writes `contents` to `path` after [`check_writable`].
pub(crate) fn write_new(path: &Path, contents: &str, force: bool) -> Result<(), String> {
    check_writable(path, force)?;
    std::fs::write(path, contents).map_err(|e| format!("{}: {e}", path.display()))
}

/// Creates the directory `dir` (and its parents) after checking that none of `files` exists
/// in it unless `force` is set, so that a refused run writes nothing.
pub(crate) fn prepare_dir(dir: &Path, files: &[&str], force: bool) -> Result<(), String> {
    for f in files {
        check_writable(&dir.join(f), force)?;
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))
}
