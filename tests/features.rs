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
