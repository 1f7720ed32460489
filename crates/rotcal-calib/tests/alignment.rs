//! Multi-station alignment in simulation (§4.3): the paper's acceptance over 50 seeded runs.

use rotcal_calib::alignment::{
    align, repeat_alignment, AlignmentCell, AlignmentOptions, CellOptions,
};

#[test]
fn fifty_runs_meet_the_paper_tolerance() {
    let cell = AlignmentCell::paper(&CellOptions::default()).unwrap();
    let stats = repeat_alignment(&cell, 0, 50, &AlignmentOptions::default(), 100).unwrap();
    let first = &stats.all[0];
    for (k, s) in first.steps.iter().enumerate() {
        eprintln!("step {k}: {s:?}");
    }
    eprintln!(
        "mean {:?}\nmax {:?}\nstd {:?}\nangle {} dist {}",
        stats.mean, stats.max, stats.std, stats.mean_angle_deg, stats.mean_distance_mm
    );
    assert!(stats.mean_angle_deg <= 0.05, "{}", stats.mean_angle_deg);
    assert!(stats.mean_distance_mm <= 0.1, "{}", stats.mean_distance_mm);
    // The coarse step must leave a visible error for the fine steps to remove.
    assert!(first.steps[1].distance_mm > 5.0 * first.last().distance_mm);
}

#[test]
fn every_station_aligns() {
    let cell = AlignmentCell::paper(&CellOptions::default()).unwrap();
    for st in 0..3 {
        let run = align(
            &cell,
            st,
            &cell.start_configuration(7),
            &AlignmentOptions::default(),
            7,
        )
        .unwrap();
        let d = run.last();
        eprintln!(
            "station {st}: {} steps, {:.4} deg {:.4} mm",
            run.steps.len(),
            d.angle_deg,
            d.distance_mm
        );
        assert!(d.angle_deg < 0.1 && d.distance_mm < 0.2);
    }
}

#[test]
fn bad_arguments_are_errors() {
    let cell = AlignmentCell::paper(&CellOptions::default()).unwrap();
    let q = cell.start_configuration(0);
    assert!(align(&cell, 3, &q, &AlignmentOptions::default(), 0).is_err());
    let bad = AlignmentOptions {
        gain: 0.0,
        ..Default::default()
    };
    assert!(align(&cell, 0, &q, &bad, 0).is_err());
    assert!(repeat_alignment(&cell, 0, 0, &AlignmentOptions::default(), 0).is_err());
}

#[test]
fn stations_stay_reachable_for_other_error_draws_and_starts() {
    for cell_seed in 0..6 {
        let options = CellOptions {
            seed: cell_seed,
            ..CellOptions::default()
        };
        let cell = AlignmentCell::paper(&options).unwrap();
        for st in 0..3 {
            for run in 0..6 {
                let start = cell.start_configuration(run);
                let r = align(&cell, st, &start, &AlignmentOptions::default(), run)
                    .unwrap_or_else(|e| panic!("cell {cell_seed}, station {st}, run {run}: {e}"));
                assert!(
                    r.last().distance_mm < 0.3,
                    "cell {cell_seed}, station {st}, run {run}"
                );
            }
        }
    }
}
