//! Outputs that appear whole or not at all: every command writes its output folder (or file)
//! under a temporary sibling name, `.<name>.rotcal-tmp-<pid>`, and renames it into place only
//! when the run has succeeded. A failed run, a panic or an interrupt (SIGINT, SIGTERM, SIGHUP:
//! [`install_interrupt_handler`]) removes the temporary output and leaves the old one as it
//! was; `--force` replaces the old folder as a whole, so no stale file of an earlier run
//! survives next to the new ones.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, Once};

/// Temporary outputs of the runs in progress, removed by the interrupt handler. Held while an
/// output is renamed into place, so that an interrupt waits for the rename to complete.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The exit status of an interrupted run (128 + SIGINT, as shells report it).
pub const INTERRUPTED: i32 = 130;

/// Set by the interrupt handler before it cleans up: the run's own error (its output folder
/// vanished under it) must not win the race for the exit status.
static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// Whether an interrupt arrived; the caller then exits with [`INTERRUPTED`].
pub fn interrupted() -> bool {
    INTERRUPT.load(Ordering::SeqCst)
}

fn pending() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Installs (once) the handler of SIGINT / SIGTERM / SIGHUP: it removes every temporary
/// output in progress, says so on stderr and exits with [`INTERRUPTED`].
pub fn install_interrupt_handler() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Without a handler (another one already installed) an interrupt kills the process
        // and the temporary output stays behind under its hidden name; the old output is
        // intact either way.
        let _ = ctrlc::set_handler(|| {
            INTERRUPT.store(true, Ordering::SeqCst);
            let paths = pending();
            for p in paths.iter() {
                remove(p);
            }
            eprintln!("rotcal: interrupted; the output was left as it was");
            std::process::exit(INTERRUPTED);
        });
    });
}

/// Removes a file or a directory tree, ignoring errors (it may be gone already).
fn remove(path: &Path) {
    if path.is_dir() {
        let _ = std::fs::remove_dir_all(path);
    } else {
        let _ = std::fs::remove_file(path);
    }
}

/// `<parent>/.<name>.rotcal-<tag>-<pid>` next to `path`.
fn sibling(path: &Path, tag: &str) -> Result<PathBuf, String> {
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file or folder name", path.display()))?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(parent.join(format!(
        ".{}.rotcal-{tag}-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// An output (folder or file) being written under its temporary name.
#[derive(Debug)]
pub struct Staged {
    target: PathBuf,
    tmp: PathBuf,
    committed: bool,
}

impl Staged {
    /// Stages the output folder `dir`. An existing `dir` must be a folder, and empty unless
    /// `force` is set (it is replaced as a whole on [`Staged::commit`]).
    pub fn dir(dir: &Path, force: bool) -> Result<Self, String> {
        let shown = || dir.display().to_string();
        if dir.exists() {
            if !dir.is_dir() {
                return Err(format!("{} exists and is not a folder", shown()));
            }
            let non_empty = std::fs::read_dir(dir)
                .map_err(|e| format!("{}: {e}", shown()))?
                .next()
                .is_some();
            if non_empty && !force {
                return Err(format!(
                    "{} exists and is not empty (use --force to replace it)",
                    shown()
                ));
            }
        }
        let staged = Self::register(dir, true)?;
        std::fs::create_dir(&staged.tmp).map_err(|e| format!("{}: {e}", staged.tmp.display()))?;
        Ok(staged)
    }

    /// Stages the output file `file` (created on [`Staged::commit`]; an existing one needs
    /// `force`).
    pub fn file(file: &Path, force: bool) -> Result<Self, String> {
        if file.exists() && !force {
            return Err(format!(
                "{} exists (use --force to overwrite)",
                file.display()
            ));
        }
        if file.is_dir() {
            return Err(format!("{} is a folder", file.display()));
        }
        Self::register(file, false)
    }

    /// Creates the parents of `target` (with `create_parents`; else they must exist), clears
    /// a stale temporary path and registers the new one with the interrupt handler.
    fn register(target: &Path, create_parents: bool) -> Result<Self, String> {
        let tmp = sibling(target, "tmp")?;
        if let Some(parent) = tmp.parent() {
            if create_parents {
                std::fs::create_dir_all(parent)
                    .map_err(|e| format!("{}: {e}", parent.display()))?;
            } else if !parent.is_dir() {
                return Err(format!(
                    "{}: the folder {} does not exist",
                    target.display(),
                    parent.display()
                ));
            }
        }
        remove(&tmp);
        pending().push(tmp.clone());
        Ok(Self {
            target: target.to_path_buf(),
            tmp,
            committed: false,
        })
    }

    /// Where to write meanwhile: the temporary folder or file.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Renames the temporary output into place, replacing the old one as a whole (a file by
    /// one atomic rename; a folder by moving the old one aside first and removing it after).
    /// On failure the old output is restored.
    pub fn commit(mut self) -> Result<PathBuf, String> {
        let mut paths = pending();
        let fail = |e: std::io::Error, p: &Path| format!("{}: {e}", p.display());
        if self.tmp.is_dir() && self.target.exists() {
            let old = sibling(&self.target, "old")?;
            remove(&old);
            std::fs::rename(&self.target, &old).map_err(|e| fail(e, &self.target))?;
            if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
                let _ = std::fs::rename(&old, &self.target);
                return Err(fail(e, &self.target));
            }
            remove(&old);
        } else {
            std::fs::rename(&self.tmp, &self.target).map_err(|e| fail(e, &self.target))?;
        }
        paths.retain(|p| p != &self.tmp);
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for Staged {
    /// An uncommitted output (an error or a panic on the way) is removed.
    fn drop(&mut self) {
        if !self.committed {
            let mut paths = pending();
            remove(&self.tmp);
            paths.retain(|p| p != &self.tmp);
        }
    }
}
