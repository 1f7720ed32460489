//! The facade's `cli` feature: a library user who turns default features off depends on the
//! three crates only, not on the command-line tool's dependencies.

use std::process::Command;

#[test]
fn library_without_default_features_builds_no_cli_dependency() {
    let out = Command::new(env!("CARGO"))
        .args([
            "tree",
            "--offline",
            "-e",
            "normal",
            "--no-default-features",
            "-p",
            "rotcal",
            "--prefix",
            "none",
            "--format",
            "{p}",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let tree = String::from_utf8_lossy(&out.stdout);
    let crates: Vec<&str> = tree
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert!(crates.contains(&"rotcal-core"), "tree: {tree}");
    for cli_only in ["clap", "plotters", "indicatif", "mcap"] {
        assert!(
            !crates.contains(&cli_only),
            "{cli_only} is built without the cli feature:\n{tree}"
        );
    }
}

/// Every published crate packages on its own: description, licence, versioned path
/// dependencies, and no file included from outside the crate.
#[test]
fn every_crate_packages() {
    let target = tempfile::tempdir().expect("temporary folder");
    let out = Command::new(env!("CARGO"))
        .args([
            "package",
            "--workspace",
            "--exclude",
            "rotcal-py",
            "--no-verify",
            "--allow-dirty",
            "--target-dir",
        ])
        .arg(target.path())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo package failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["rotcal", "rotcal-core", "rotcal-plan", "rotcal-calib"] {
        let file = target
            .path()
            .join("package")
            .join(format!("{name}-{}.crate", env!("CARGO_PKG_VERSION")));
        assert!(file.is_file(), "{} was not made", file.display());
    }
}
