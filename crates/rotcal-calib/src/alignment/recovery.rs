//! Re-acquiring a hole the local camera does not see (after a bad coarse step): a search
//! pattern of backed-off poses (a wider view) on a square spiral around the current hole
//! estimate and around the station's nominal (CAD) pose, alternately, until one view
//! measures the hole.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rotcal_core::simulation::Gaussian;

use super::cell::{AlignmentCell, Station};
use super::run::Deviation;
use crate::error::Result;

/// A global-camera estimate further than this from the CAD pose is not used, m.
const MAX_COARSE_OFFSET: f64 = 0.025;
/// ... or turned further than this, rad.
const MAX_COARSE_TURN: f64 = 0.17;
/// Spacing of the spiral, m.
const SPIRAL_STEP: f64 = 0.004;

/// Whether a hole estimate is close enough to the CAD pose to be used.
pub(crate) fn plausible(estimate: &Isometry3<f64>, cad: &Isometry3<f64>) -> bool {
    let (dt, dr) = rotcal_core::math::pose_distance(estimate, cad);
    dt.is_finite() && dt <= MAX_COARSE_OFFSET && dr <= MAX_COARSE_TURN
}

/// The `k`-th point of a square spiral (0, 0), (1, 0), (1, 1), (0, 1), (−1, 1), …
fn spiral(k: usize) -> (f64, f64) {
    let (mut x, mut y, mut dx, mut dy) = (0i64, 0i64, 1i64, 0i64);
    let (mut leg, mut walked, mut turns) = (1usize, 0usize, 0usize);
    for _ in 0..k {
        x += dx;
        y += dy;
        walked += 1;
        if walked == leg {
            walked = 0;
            (dx, dy) = (-dy, dx);
            turns += 1;
            if turns.is_multiple_of(2) {
                leg += 1;
            }
        }
    }
    (x as f64, y as f64)
}

/// The search pose `k`: the TCP `standoff` plus a back-off above a spiral point, in the frame
/// of the current estimate (even `k`) or the CAD pose (odd `k`).
pub(crate) fn pattern_pose(
    k: usize,
    estimate: &Isometry3<f64>,
    cad: &Isometry3<f64>,
    standoff: f64,
) -> Isometry3<f64> {
    let reference = if k.is_multiple_of(2) { estimate } else { cad };
    let (sx, sy) = spiral(k / 2);
    let back_off = 0.02 * (1.0 + (k / 16) as f64);
    *reference
        * Isometry3::from_parts(
            Translation3::new(sx * SPIRAL_STEP, sy * SPIRAL_STEP, standoff + back_off),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        )
}

/// The moves of a search and its outcome: the camera ← hole measurement, or why not.
pub(crate) type SearchResult =
    std::result::Result<(Isometry3<f64>, Vec<Deviation>), (Vec<Deviation>, String)>;

/// Searches for the hole of `station` from the estimate `estimate`: moves `q` through up to
/// `steps` pattern poses and measures at each. `deviation` records each move.
pub(crate) fn search(
    cell: &AlignmentCell,
    station: &Station,
    estimate: &Isometry3<f64>,
    q: &mut [f64; 6],
    steps: usize,
    noise: &mut Gaussian,
    deviation: impl Fn(&[f64; 6]) -> Result<Deviation>,
) -> SearchResult {
    let mut moves = Vec::new();
    let mut last = String::from("no search pose allowed (search_steps = 0)");
    for k in 0..steps {
        let target = pattern_pose(k, estimate, &station.hole, cell.options.standoff);
        let Ok(next) = cell.solve_nominal(&target, q) else {
            last = format!("search pose {k} is out of reach");
            continue;
        };
        *q = next;
        match deviation(q) {
            Ok(d) => moves.push(d),
            Err(e) => return Err((moves, e.to_string())),
        }
        let reference = if k.is_multiple_of(2) {
            estimate
        } else {
            &station.hole
        };
        match cell.measure_local(q, station, reference, noise) {
            Ok(m) => return Ok((m, moves)),
            Err(e) => last = e.to_string(),
        }
    }
    Err((moves, format!("{steps} search poses, last: {last}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hole_out_of_view_is_found_again() {
        use crate::alignment::{AlignmentCell, CellOptions};
        let cell = AlignmentCell::paper(&CellOptions::default()).unwrap();
        let st = cell.stations[0];
        // A wrong estimate: 50 mm off and turned 35°, the camera looks past the hole.
        let wrong = st.hole
            * Isometry3::from_parts(
                Translation3::new(0.05, 0.04, 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.6),
            );
        let mut q = cell
            .solve_nominal(
                &(wrong * cell.aligned_in_hole()),
                &cell.start_configuration(0),
            )
            .unwrap();
        let mut noise = Gaussian::new(1);
        assert!(cell.measure_local(&q, &st, &wrong, &mut noise).is_err());
        let (m, moves) = search(&cell, &st, &wrong, &mut q, 24, &mut noise, |_| {
            Ok(crate::alignment::Deviation::of(&Isometry3::identity()))
        })
        .unwrap();
        assert!(!moves.is_empty());
        // The measurement is the true camera ← hole, to PnP accuracy.
        let truth = (cell.truth.flange(&q).unwrap() * cell.hand_eye).inverse() * st.hole;
        let (dt, _) = rotcal_core::math::pose_distance(&m, &truth);
        assert!(dt < 1e-3, "{dt}");
        // With no search poses allowed it gives up, saying why.
        let e = search(
            &cell,
            &st,
            &wrong,
            &mut q.clone(),
            0,
            &mut noise,
            |_| unreachable!(),
        );
        assert!(e.is_err());
    }

    #[test]
    fn the_spiral_visits_each_ring_once() {
        let pts: Vec<(f64, f64)> = (0..9).map(spiral).collect();
        assert_eq!(pts[0], (0.0, 0.0));
        let mut sorted = pts.clone();
        sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
        sorted.dedup();
        assert_eq!(sorted.len(), 9);
        assert!(pts.iter().all(|(x, y)| x.abs() <= 1.0 && y.abs() <= 1.0));
    }
}
