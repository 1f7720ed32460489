//! The paper's Tables 2–4 experiments, small runs on synthetic scenes with known truth.

use rotcal_calib::pointcloud::experiments::{
    table2, table3, table4, Condition, PositioningOptions, Table2Options,
};

#[test]
fn table2_rates_are_sane_and_easy_rows_succeed() {
    let t = table2(&Table2Options {
        trials: 2,
        seed: 7,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(t.rows.len(), Condition::ALL.len());
    for r in &t.rows {
        eprintln!("{r:?}");
        assert!(r.template_points > 0);
        assert!((0.0..=100.0).contains(&r.matching_rate_pct), "{r:?}");
        assert!((0.0..=100.0).contains(&r.success_rate_pct), "{r:?}");
        assert!(r.matched_points <= r.template_points as f64);
        assert!(r.mean_time_ms > 0.0 && r.mean_time_ms.is_finite());
    }
    // No disturbance beyond 0.3 mm noise: every trial within 1° and 1 mm, and a
    // correct registration must match some template features.
    let rot = &t.rows[0];
    assert_eq!(rot.condition, Condition::Rotations);
    assert_eq!(rot.success_rate_pct, 100.0, "{rot:?}");
    assert!(rot.matching_rate_pct > 0.0, "{rot:?}");
}

#[test]
fn table3_flat_parts_in_plane_errors_within_the_papers_bound() {
    let t = table3(&PositioningOptions::default()).unwrap();
    for o in &t.objects {
        eprintln!("{o:?}");
    }
    assert_eq!(t.objects.len(), 5);
    assert_eq!(t.pairs.len(), 10);
    // Flat parts under a camera tilted about its x axis: α is the tilt, β zero (see
    // `ObjectPose`); the bound covers the estimation error.
    let tilt = PositioningOptions::default().tilt.to_degrees();
    for o in &t.objects {
        assert!(
            (o.alpha_deg - tilt).abs() < 1.0 && o.beta_deg.abs() < 1.0,
            "{o:?}"
        );
        assert!(
            o.position_error_mm < 1.0 && o.rotation_error_deg < 1.0,
            "{o:?}"
        );
    }
    // Corner-to-corner distances are about 100 mm (jitter 3 mm per axis), diagonals 141 mm.
    for p in &t.pairs {
        eprintln!("{p:?}");
        assert!(p.truth_mm > 60.0 && p.truth_mm < 150.0, "{p:?}");
    }
    // The paper's bound is 2.5 mm; synthetic 0.3 mm depth noise must do better than that.
    assert!(
        t.max_error_mm < 2.5,
        "max in-plane error {} mm",
        t.max_error_mm
    );
}

#[test]
fn table4_stacked_parts_depth_errors_small() {
    let t = table4(&PositioningOptions::default()).unwrap();
    for o in &t.objects {
        eprintln!("{o:?}");
    }
    assert_eq!(t.pairs.len(), 5);
    for p in &t.pairs {
        eprintln!("{p:?}");
    }
    // Object 4 sits on the 56 mm shelf, object 2 on the 36 mm one, both nearer the camera (+y) than 1 and 3 on 4 mm plates: 4 is nearest.
    let z = |n: usize| t.objects[n - 1].z_mm;
    assert!(z(4) < z(2) && z(2) < z(1) && z(2) < z(3), "{:?}", t.objects);
    // The paper's relative depth errors reach 0.6 mm; allow 1 mm.
    assert!(
        t.max_error_mm < 1.0,
        "max depth error {} mm",
        t.max_error_mm
    );
}

#[test]
fn bad_options_are_errors() {
    assert!(table2(&Table2Options {
        trials: 0,
        ..Default::default()
    })
    .is_err());
    assert!(table3(&PositioningOptions {
        roi_radius: f64::NAN,
        ..Default::default()
    })
    .is_err());
}

#[test]
fn table2_clutter_row_succeeds_on_seeded_trials() {
    // Seed 1's third clutter scene (more distractor points than part points) defeated a
    // 4000-sample SAC-IA cap; every trial must land within 1° and 1 mm of the truth.
    let t = table2(&Table2Options {
        trials: 3,
        seed: 1,
        ..Default::default()
    })
    .unwrap();
    let clutter = t
        .rows
        .iter()
        .find(|r| r.condition == Condition::Clutter)
        .unwrap();
    assert_eq!(clutter.failures, 0, "{clutter:?}");
    assert_eq!(clutter.success_rate_pct, 100.0, "{clutter:?}");
    assert!(clutter.mean_rotation_error_deg < 0.5, "{clutter:?}");
}
