//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use rotcal_plan::scenario::Scenario;
use rotcal_plan::space::ConfigurationSpace;

/// `<repo>/../shared/motionbenchmaker`, or `None` (with a message) when it is absent.
pub fn mbm_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/motionbenchmaker");
    if dir.join("ur5/box.json").exists() {
        Some(dir)
    } else {
        eprintln!("skipping: {} not found", dir.display());
        None
    }
}

/// `<repo>/data/scenarios/<name>`.
pub fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/scenarios")
        .join(name);
    Scenario::from_file(&path).expect("shipped scenario parses")
}

/// Check a returned path edge by edge: starts at `start`, ends at `goal`, every state in bounds
/// and valid, every edge valid, and additionally every edge sampled densely (`spacing`) valid.
pub fn assert_path_valid<const N: usize, S: ConfigurationSpace<N>>(
    space: &S,
    path: &[[f64; N]],
    start: &[f64; N],
    goal: &[f64; N],
    spacing: f64,
) {
    assert!(path.len() >= 2, "path has {} states", path.len());
    assert_eq!(&path[0], start, "path does not start at the start");
    assert_eq!(path.last().unwrap(), goal, "path does not end at the goal");
    for (i, w) in path.windows(2).enumerate() {
        assert!(space.bounds().contains(&w[0]), "state {i} out of bounds");
        assert!(space.is_valid(&w[0]), "state {i} in collision");
        assert!(space.motion_valid(&w[0], &w[1]), "edge {i} in collision");
        let len: f64 = (0..N)
            .map(|k| (w[1][k] - w[0][k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let n = (len / spacing).ceil() as usize;
        for j in 0..=n {
            let t = j as f64 / n.max(1) as f64;
            let p: [f64; N] = std::array::from_fn(|k| w[0][k] + t * (w[1][k] - w[0][k]));
            assert!(space.is_valid(&p), "edge {i} sample {j} in collision");
        }
    }
}
