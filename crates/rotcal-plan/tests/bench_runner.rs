//! The Table 5 / Table 6 runner on the shipped scenarios, with few trials.

use std::path::PathBuf;

use rotcal_plan::bench_runner::{run_table5, run_table6, BenchOptions, TABLE5, TABLE6};

fn file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/scenarios")
        .join(name)
}

#[test]
fn table5_and_table6_reports_have_every_row_and_both_writers() {
    let opts = BenchOptions {
        trials: Some(3),
        ..BenchOptions::default()
    };
    for (report, paper) in [
        (run_table5(&file("paper_2d.toml"), &opts).unwrap(), TABLE5),
        (run_table6(&file("paper_3d.toml"), &opts).unwrap(), TABLE6),
    ] {
        assert_eq!(report.rows.len(), 4 + 6);
        for (row, p) in report.rows.iter().zip(paper) {
            assert_eq!(row.paper, Some(p));
        }
        assert!(report.rows[4..].iter().all(|r| r.paper.is_none()));
        let ours = &report.rows[3];
        assert_eq!(ours.solved, 3, "improved RRT must solve every trial");
        assert!(
            ours.mean_cost >= report.straight_line && ours.mean_cost <= ours.mean_raw_cost + 1e-9
        );
        let md = report.to_markdown();
        assert_eq!(
            md.lines().filter(|l| l.starts_with("| ")).count(),
            1 + report.rows.len()
        );
        let csv = report.to_csv();
        assert_eq!(csv.lines().count(), 1 + report.rows.len());
        assert!(csv.lines().all(|l| l.split(',').count() == 13));
        let json = serde_json::to_string(&report).unwrap();
        assert!(json.contains("\"planner\":\"RRT*\""));
    }
    assert!(run_table6(&file("paper_2d.toml"), &opts).is_err());
}
