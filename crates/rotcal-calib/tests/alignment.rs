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

/// 100 seeded cells × 3 stations, with the harsh settings too (1 px noise, 5× the
/// hand–eye error): no run raises, every converged run is truly within the tolerances, and
/// the insertion rate falls as the clearance shrinks.
#[test]
fn converged_means_aligned_over_a_hundred_cells() {
    use rotcal_calib::alignment::{insertion, AlignmentStatus};
    let options = AlignmentOptions::default();
    for (pixel_noise, hand_eye_scale) in [(0.2, 1.0), (1.0, 1.0), (0.2, 5.0)] {
        let (mut converged, mut failed, mut stopped, mut reacquired) = (0, 0, 0, 0);
        let mut required = Vec::new();
        for cell_seed in 0..100u64 {
            let defaults = CellOptions::default();
            let cell = AlignmentCell::paper(&CellOptions {
                seed: cell_seed,
                pixel_noise,
                hand_eye_translation_error: defaults.hand_eye_translation_error * hand_eye_scale,
                hand_eye_rotation_error: defaults.hand_eye_rotation_error * hand_eye_scale,
                ..defaults
            })
            .unwrap();
            for st in 0..3 {
                let seed = 1000 * cell_seed + st as u64;
                let run =
                    align(&cell, st, &cell.start_configuration(seed), &options, seed).unwrap();
                reacquired += run.reacquisitions;
                match run.status {
                    AlignmentStatus::Converged => {
                        converged += 1;
                        let d = run.last();
                        assert!(
                            d.within(options.translation_tolerance, options.rotation_tolerance),
                            "cell {cell_seed} station {st}: converged but {d:?}"
                        );
                    }
                    AlignmentStatus::Stopped => {
                        stopped += 1;
                        assert!(run.estimated_error.is_some());
                    }
                    AlignmentStatus::Failed => failed += 1,
                }
                required.push(
                    run.insertion
                        .map_or(f64::INFINITY, |i| i.required_clearance_mm()),
                );
            }
        }
        let clearances = [0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.5, 2.0];
        let rates = insertion::success_rate(&required, &clearances);
        eprintln!(
            "pixel noise {pixel_noise} px, hand-eye x{hand_eye_scale}: {converged} converged, {stopped} stopped, \
             {failed} failed, {reacquired} re-acquisitions; insertion rate {rates:?} at {clearances:?} mm"
        );
        assert!(failed <= 3, "{failed} failed runs");
        assert!(rates.windows(2).all(|w| w[0] <= w[1]), "{rates:?}");
        assert!(rates[0] < 0.5 && rates[rates.len() - 1] > 0.95, "{rates:?}");
        if hand_eye_scale > 1.0 {
            // The camera loop cannot see the hand-eye error: few runs are aligned, and the
            // verification says so.
            assert!(
                stopped > converged,
                "{converged} converged vs {stopped} stopped"
            );
        }
    }
}

#[test]
fn touch_off_corrections_and_settings() {
    let cell = AlignmentCell::paper(&CellOptions::default()).unwrap();
    let corrected = AlignmentOptions {
        max_verified_corrections: 3,
        ..Default::default()
    };
    let stats = repeat_alignment(&cell, 0, 20, &corrected, 5).unwrap();
    let plain = repeat_alignment(&cell, 0, 20, &AlignmentOptions::default(), 5).unwrap();
    eprintln!(
        "corrected: {} converged, {:.4} mm; camera only: {} converged, {:.4} mm",
        stats.converged, stats.mean_distance_mm, plain.converged, plain.mean_distance_mm
    );
    assert!(stats.converged > plain.converged);
    assert!(stats.mean_distance_mm < plain.mean_distance_mm);
    assert_eq!(stats.converged + stats.stopped + stats.failed, 20);
    // Bad settings and starts are errors, not runs.
    let q = cell.start_configuration(0);
    for bad in [
        AlignmentOptions {
            translation_tolerance: f64::NAN,
            ..Default::default()
        },
        AlignmentOptions {
            rotation_tolerance: -1.0,
            ..Default::default()
        },
        AlignmentOptions {
            max_fine_steps: 0,
            ..Default::default()
        },
    ] {
        assert!(align(&cell, 0, &q, &bad, 0).is_err());
    }
    assert!(align(
        &cell,
        0,
        &[0.0, 9.0, 0.0, 0.0, 0.0, 0.0],
        &AlignmentOptions::default(),
        0
    )
    .is_err());
    assert!(align(&cell, 0, &[f64::NAN; 6], &AlignmentOptions::default(), 0).is_err());
    for bad in [
        CellOptions {
            pixel_noise: -1.0,
            ..Default::default()
        },
        CellOptions {
            standoff: -0.01,
            ..Default::default()
        },
        CellOptions {
            shaft_diameter: 10.5e-3, // wider than hole 1
            ..Default::default()
        },
    ] {
        assert!(AlignmentCell::paper(&bad).is_err());
    }
}

/// A badly calibrated global camera sends the coarse step far off: implausible estimates are
/// replaced by the station's CAD pose, a hole out of the local camera's view is re-acquired
/// with the search pattern (see the unit test in `recovery`), and no run raises or fails.
#[test]
fn bad_coarse_steps_are_recovered() {
    use rotcal_calib::alignment::AlignmentStatus;
    let (mut reacquired, mut failed) = (0, 0);
    for cell_seed in 0..10u64 {
        let cell = AlignmentCell::paper(&CellOptions {
            seed: cell_seed,
            global_translation_error: 0.012,
            global_rotation_error: 0.6f64.to_radians(),
            ..CellOptions::default()
        })
        .unwrap();
        for st in 0..3 {
            let run = align(
                &cell,
                st,
                &cell.start_configuration(cell_seed),
                &AlignmentOptions::default(),
                cell_seed,
            )
            .unwrap();
            reacquired += run.reacquisitions;
            if run.status == AlignmentStatus::Failed {
                failed += 1;
                assert!(run.failure.is_some());
            } else {
                assert!(
                    run.last().distance_mm < 0.3,
                    "cell {cell_seed} station {st}: {:?}",
                    run.last()
                );
            }
        }
    }
    eprintln!("{reacquired} re-acquisitions, {failed} failed of 30");
    assert_eq!(failed, 0);
}

/// A custom cell from TOML: stations, camera poses and the calibration results. A perfect
/// hand–eye result lets the camera loop itself converge; an unreachable station or one the
/// global camera cannot see is refused when the cell is defined, by index.
#[test]
fn custom_cells_from_toml() {
    use rotcal_calib::alignment::{AlignmentStatus, CellSpec};
    let paper = AlignmentCell::paper(&CellOptions::default()).unwrap();
    let he = paper.hand_eye;
    let (t, q) = (he.translation.vector, he.rotation.coords);
    let text = |stations: &str, calibrated: bool| {
        let mut s =
            format!("robot = \"rotcal6\"\n{stations}\n[options]\npixel_noise = 0.1\nseed = 4\n");
        if calibrated {
            s = format!(
                "hand_eye_calibrated = {{ xyz = [{}, {}, {}], quat_xyzw = [{}, {}, {}, {}] }}\n{s}",
                t.x, t.y, t.z, q.x, q.y, q.z, q.w
            );
        }
        s
    };
    let two = "[[stations]]\nhole = { xyz = [0.55, 0.0, 0.20] }\ndiameter = 10.05e-3\n\
               [[stations]]\nhole = { xyz = [0.5, -0.2, 0.25], rpy_deg = [10.0, 0.0, 0.0] }\ndiameter = 10.2e-3\n";
    let dir = std::path::Path::new(".");
    let exact = CellSpec::from_toml_str(&text(two, true), "cell.toml")
        .unwrap()
        .build(dir)
        .unwrap();
    let plain = CellSpec::from_toml_str(&text(two, false), "cell.toml")
        .unwrap()
        .build(dir)
        .unwrap();
    assert_eq!(exact.stations.len(), 2);
    let (dt, dr) = rotcal_core::math::pose_distance(&exact.hand_eye_calibrated, &paper.hand_eye);
    assert!(dt < 1e-12 && dr < 1e-12);
    let count = |cell: &AlignmentCell| {
        (0..2)
            .flat_map(|st| (0..10).map(move |k| (st, k)))
            .filter(|&(st, k)| {
                align(
                    cell,
                    st,
                    &cell.start_configuration(k),
                    &AlignmentOptions::default(),
                    k,
                )
                .unwrap()
                .status
                    == AlignmentStatus::Converged
            })
            .count()
    };
    let (c_exact, c_plain) = (count(&exact), count(&plain));
    eprintln!("converged with an exact hand-eye result: {c_exact}/20, with the default error: {c_plain}/20");
    assert!(c_exact > c_plain);
    // Refused at definition, by index.
    let far = "[[stations]]\nhole = { xyz = [0.55, 0.0, 0.20] }\ndiameter = 10.05e-3\n\
               [[stations]]\nhole = { xyz = [2.5, 0.0, 0.2] }\ndiameter = 10.05e-3\n";
    let e = CellSpec::from_toml_str(&text(far, false), "cell.toml")
        .unwrap()
        .build(dir)
        .unwrap_err();
    assert!(e.to_string().contains("station 1"), "{e}");
    let narrow = "[[stations]]\nhole = { xyz = [0.55, 0.0, 0.20] }\ndiameter = 9.0e-3\n";
    let e = CellSpec::from_toml_str(&text(narrow, false), "cell.toml")
        .unwrap()
        .build(dir)
        .unwrap_err();
    assert!(e.to_string().contains("shaft diameter"), "{e}");
    let e = CellSpec::from_toml_str("stations = []\nbogus = 1\n", "cell.toml").unwrap_err();
    assert!(e.to_string().contains("bogus"), "{e}");
    let e = CellSpec::from_toml_str(
        &text(two, false).replace("pixel_noise = 0.1", "pixel_noise = -0.1"),
        "c",
    )
    .unwrap()
    .build(dir)
    .unwrap_err();
    assert!(e.to_string().contains("pixel_noise"), "{e}");
}
