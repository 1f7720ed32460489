//! Geometry, k-d tree, pruning, B-spline and virtual-goal checks against analytic truth.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_plan::kdtree::{squared_distance, KdTree};
use rotcal_plan::map::{Map2, Map3};
use rotcal_plan::obstacles::{Ball, ConvexPolygon, Obstacle2, Obstacle3, Prism, Shape};
use rotcal_plan::postprocess::{
    prune_farthest, prune_one_way, prune_two_way, shortcut, smooth_bspline, BSplineCurve, Smoothing,
};
use rotcal_plan::space::path_length;
use rotcal_plan::{Bounds, ConfigurationSpace};

#[test]
fn signed_distances_match_closed_forms() {
    let disc = Ball::new([0.0, 0.0], 2.0).unwrap();
    assert!((disc.signed_distance(&[3.0, 4.0]) - 3.0).abs() < 1e-12);
    assert!((disc.signed_distance(&[0.5, 0.0]) + 1.5).abs() < 1e-12);
    // Unit square [0, 1]^2: outside a corner, outside a face, inside.
    let sq = ConvexPolygon::rectangle([0.5, 0.5], [1.0, 1.0], 0.0).unwrap();
    assert!((sq.signed_distance(&[4.0, 5.0]) - 5.0).abs() < 1e-12);
    assert!((sq.signed_distance(&[0.5, 3.0]) - 2.0).abs() < 1e-12);
    assert!((sq.signed_distance(&[0.5, 0.6]) + 0.4).abs() < 1e-12);
    // A square rotated by 45 degrees has its vertex at distance sqrt(2)/2 on the x axis.
    let diamond =
        ConvexPolygon::rectangle([0.0, 0.0], [1.0, 1.0], std::f64::consts::FRAC_PI_4).unwrap();
    assert!((diamond.signed_distance(&[2.0, 0.0]) - (2.0 - 0.5f64.sqrt())).abs() < 1e-12);
    // Hexagonal prism, circumradius 1 (inradius sqrt(3)/2), z in [0, 2].
    let hex = Prism::hexagonal([0.0, 0.0], 1.0, 0.0, 2.0, 0.0).unwrap();
    let inr = 3f64.sqrt() / 2.0;
    assert!((hex.signed_distance(&[0.0, 3.0, 1.0]) - (3.0 - inr)).abs() < 1e-12); // face
    assert!((hex.signed_distance(&[0.0, 0.0, 5.0]) - 3.0).abs() < 1e-12); // above
    assert!((hex.signed_distance(&[0.0, 3.0, 6.0]) - (3.0 - inr).hypot(4.0)).abs() < 1e-12); // edge
    assert!((hex.signed_distance(&[0.0, 0.0, 0.5]) + 0.5).abs() < 1e-12); // inside, bottom nearest
    assert!((hex.signed_distance(&[3.0, 0.0, 1.0]) - 2.0).abs() < 1e-12); // vertex at (1, 0)
}

/// Segment tests agree with dense point sampling on random segments.
#[test]
fn segment_tests_agree_with_dense_sampling() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let shapes2 = [
        Obstacle2::Circle(Ball::new([0.0, 0.0], 1.0).unwrap()),
        Obstacle2::Polygon(ConvexPolygon::regular([0.3, -0.2], 1.2, 6, 0.4).unwrap()),
    ];
    let shapes3 = [
        Obstacle3::Sphere(Ball::new([0.0, 0.0, 0.0], 1.0).unwrap()),
        Obstacle3::Prism(Prism::hexagonal([0.2, 0.1], 1.0, -0.5, 0.8, 0.3).unwrap()),
        Obstacle3::Prism(Prism::cuboid([0.0, 0.0, 0.0], [1.5, 0.7, 1.0], 0.6).unwrap()),
    ];
    let (mut hits, mut misses) = (0, 0);
    for _ in 0..2000 {
        let a: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.5..2.5));
        let b: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.5..2.5));
        let sampled = |contains: &dyn Fn(&[f64; 3]) -> bool| {
            (0..=4000).any(|k| {
                let t = k as f64 / 4000.0;
                contains(&std::array::from_fn(|i| a[i] + t * (b[i] - a[i])))
            })
        };
        for s in &shapes2 {
            let exact = s.intersects_segment(&[a[0], a[1]], &[b[0], b[1]]);
            let dense = sampled(&|p: &[f64; 3]| s.contains(&[p[0], p[1]]));
            // Dense sampling can miss a grazing hit, never invent one.
            assert!(exact || !dense, "2-D: sampling hit but exact test missed");
            if exact && !dense {
                assert!(
                    s.signed_distance(&[a[0], a[1]])
                        .min(s.signed_distance(&[b[0], b[1]]))
                        > -1e-3
                );
            }
            if exact {
                hits += 1
            } else {
                misses += 1
            }
        }
        for s in &shapes3 {
            let exact = s.intersects_segment(&a, &b);
            let dense = sampled(&|p: &[f64; 3]| s.contains(p));
            assert!(exact || !dense, "3-D: sampling hit but exact test missed");
            if exact == dense {
                continue;
            }
            // Exact hit not seen by sampling: the segment only grazes the shape.
            let min_sd = (0..=4000)
                .map(|k| {
                    let t = k as f64 / 4000.0;
                    s.signed_distance(&std::array::from_fn(|i| a[i] + t * (b[i] - a[i])))
                })
                .fold(f64::INFINITY, f64::min);
            assert!(min_sd < 2e-3, "exact test reports a hit {min_sd} away");
        }
    }
    assert!(
        hits > 200 && misses > 200,
        "test segments not varied: {hits} hits, {misses} misses"
    );
}

#[test]
fn map_clearance_is_the_minimum_over_obstacles() {
    let bounds = Bounds::new([0.0; 3], [10.0; 3]).unwrap();
    let map = Map3::new(
        bounds,
        vec![
            Obstacle3::Sphere(Ball::new([2.0, 2.0, 2.0], 1.0).unwrap()),
            Obstacle3::Prism(Prism::cuboid([8.0, 8.0, 5.0], [2.0, 2.0, 10.0], 0.0).unwrap()),
        ],
    )
    .unwrap();
    assert!((map.clearance(&[2.0, 2.0, 5.0]).unwrap() - 2.0).abs() < 1e-12);
    assert!((map.clearance(&[7.0, 4.0, 5.0]).unwrap() - 3.0).abs() < 1e-12);
    assert!(!map.is_valid(&[2.0, 2.5, 2.0]) && map.is_valid(&[5.0, 5.0, 5.0]));
    assert!(!map.motion_valid(&[0.5, 0.5, 0.5], &[3.5, 3.5, 3.5]));
    assert!(map.motion_valid(&[0.5, 0.5, 5.0], &[3.5, 3.5, 5.0]));
}

#[test]
fn kdtree_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut tree = KdTree::<4>::new();
    let mut pts = Vec::new();
    for i in 0..3000 {
        // Many points share coordinates (clamped to 0), the case that breaks bucketed trees.
        let p: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0f64..1.0).max(0.0));
        tree.insert(p, i);
        pts.push(p);
    }
    let mut buf = Vec::new();
    for _ in 0..200 {
        let q: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let mut brute: Vec<(usize, f64)> = pts
            .iter()
            .enumerate()
            .map(|(i, p)| (i, squared_distance(p, &q)))
            .collect();
        brute.sort_by(|a, b| a.1.total_cmp(&b.1));
        assert_eq!(tree.nearest(&q).unwrap().1, brute[0].1);
        tree.k_nearest(&q, 7, &mut buf);
        let d: Vec<f64> = buf.iter().map(|e| e.1).collect();
        assert_eq!(d, brute[..7].iter().map(|e| e.1).collect::<Vec<_>>());
        tree.within(&q, 0.3, &mut buf);
        assert_eq!(buf.len(), brute.iter().filter(|e| e.1 <= 0.09).count());
    }
}

/// A U-shaped detour around a wall: pruning keeps the two corners only.
#[test]
fn two_way_pruning_removes_redundant_nodes() {
    let bounds = Bounds::new([0.0, 0.0], [10.0, 10.0]).unwrap();
    let wall = Obstacle2::Polygon(ConvexPolygon::rectangle([5.0, 3.0], [1.0, 6.0], 0.0).unwrap());
    let map = Map2::new(bounds, vec![wall]).unwrap();
    // Start (1, 1) -> up to y = 7 in small steps -> across -> down to (9, 1).
    let mut path = vec![[1.0, 1.0]];
    for k in 1..=6 {
        path.push([1.0, 1.0 + k as f64]);
    }
    for k in 1..=8 {
        path.push([1.0 + k as f64, 7.0]);
    }
    for k in 1..=6 {
        path.push([9.0, 7.0 - k as f64]);
    }
    let mut mv = |a: &[f64; 2], b: &[f64; 2]| map.motion_valid(a, b);
    for p in [prune_one_way(&path, &mut mv), prune_two_way(&path, &mut mv)] {
        assert!(p.len() < 6, "pruned path keeps {} nodes", p.len());
        assert_eq!(p[0], [1.0, 1.0]);
        assert_eq!(*p.last().unwrap(), [9.0, 1.0]);
        for w in p.windows(2) {
            assert!(map.motion_valid(&w[0], &w[1]));
        }
        assert!(path_length(&p) < path_length(&path));
    }
    let two = prune_two_way(&path, &mut mv);
    assert!(path_length(&two) <= path_length(&prune_one_way(&path, &mut mv)) + 1e-12);
    // Lower bound: around the wall's top corners (4.5, 6) and (5.5, 6).
    let bound = (3.5f64.hypot(5.0)) + 1.0 + 3.5f64.hypot(5.0);
    assert!(path_length(&two) >= bound - 1e-9);
}

#[test]
fn bspline_interpolates_its_data_points_with_natural_ends() {
    let q = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.0], [6.0, 1.0]];
    let c = BSplineCurve::interpolate(&q).unwrap();
    assert_eq!(c.spans(), 4);
    for (i, qi) in q.iter().enumerate().take(4) {
        let p = c.eval(i, 0.0);
        assert!(
            (p[0] - qi[0]).abs() < 1e-12 && (p[1] - qi[1]).abs() < 1e-12,
            "span {i} start {p:?}"
        );
    }
    let end = c.eval(3, 1.0);
    assert!((end[0] - 6.0).abs() < 1e-12 && (end[1] - 1.0).abs() < 1e-12);
    // Continuity between spans and zero second derivative at the ends (finite differences).
    for i in 0..3 {
        let (a, b) = (c.eval(i, 1.0), c.eval(i + 1, 0.0));
        assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
    }
    let h = 1e-4;
    let (p0, p1, p2) = (c.eval(0, 0.0), c.eval(0, h), c.eval(0, 2.0 * h));
    let second = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| (c[1] - 2.0 * b[1] + a[1]) / (h * h);
    assert!(
        second(p0, p1, p2).abs() < 1e-2,
        "end curvature {}",
        second(p0, p1, p2)
    );
    // An interior joint bends (so the check above can fail).
    assert!(second(c.eval(1, 0.0), c.eval(1, h), c.eval(1, 2.0 * h)).abs() > 0.5);
    // Collinear, evenly spaced points give the straight segment.
    let line =
        BSplineCurve::interpolate(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]).unwrap();
    let p = line.eval(1, 0.37);
    assert!((p[0] - 1.37).abs() < 1e-12 && (p[1] - 1.37).abs() < 1e-12);
}

#[test]
fn smoothing_repairs_a_curve_that_cuts_a_corner() {
    // An L-shaped path hugging the corner of a box: the interpolating spline overshoots into it.
    let bounds = Bounds::new([0.0, 0.0], [10.0, 10.0]).unwrap();
    let block = Obstacle2::Polygon(ConvexPolygon::rectangle([6.0, 4.0], [4.0, 4.0], 0.0).unwrap());
    let map = Map2::new(bounds, vec![block]).unwrap();
    let path = vec![[1.0, 6.05], [3.95, 6.05], [3.95, 1.0]];
    let mut mv = |a: &[f64; 2], b: &[f64; 2]| map.motion_valid(a, b);
    let smooth = smooth_bspline(&path, &Smoothing::default(), &mut mv);
    let no_repair = smooth_bspline(
        &path,
        &Smoothing {
            samples_per_span: 8,
            max_repairs: 0,
            ..Smoothing::default()
        },
        &mut |_, _| true,
    );
    assert!(
        no_repair
            .windows(2)
            .any(|w| !map.motion_valid(&w[0], &w[1])),
        "test path should need repair"
    );
    assert_eq!(smooth[0], path[0]);
    assert_eq!(*smooth.last().unwrap(), path[2]);
    for w in smooth.windows(2) {
        assert!(map.motion_valid(&w[0], &w[1]));
    }
}

/// A right-then-down L path around the top-left corner of a box (x in [4, 8], y in [2, 6]).
fn l_path() -> (Map2, Vec<[f64; 2]>) {
    let bounds = Bounds::new([0.0, 0.0], [10.0, 10.0]).unwrap();
    let block = Obstacle2::Polygon(ConvexPolygon::rectangle([6.0, 4.0], [4.0, 4.0], 0.0).unwrap());
    // A post inside the turn where a wide corner cut would pass.
    let post = Obstacle2::Circle(Ball::new([3.68, 5.78], 0.06).unwrap());
    let map = Map2::new(bounds, vec![block, post]).unwrap();
    (map, vec![[1.0, 6.05], [3.95, 6.05], [3.95, 1.0]])
}

#[test]
fn corner_cut_smoothing_is_never_longer_and_repairs_into_the_corner() {
    let (map, path) = l_path();
    let s = Smoothing::corner_cut(0.5);
    // Free space: d = 0.5 * min(2.95, 5.05) = 1.475, so the curve's corner point is
    // v + ((a - v) + (b - v)) / 6 = v + 1.475 / 6 * (-1, -1).
    let free = s.apply(&path, &mut |_: &[f64; 2], _: &[f64; 2]| true);
    let tip = [3.95 - 1.475 / 6.0, 6.05 - 1.475 / 6.0];
    assert!(
        free.iter()
            .any(|p| (p[0] - tip[0]).abs() < 1e-12 && (p[1] - tip[1]).abs() < 1e-12),
        "corner point {tip:?} missing"
    );
    assert!(path_length(&free) < path_length(&path) - 0.2);
    // The post blocks that cut: the checked result must go around it, closer to the corner.
    let mut mv = |a: &[f64; 2], b: &[f64; 2]| map.motion_valid(a, b);
    assert!(
        free.windows(2).any(|w| !mv(&w[0], &w[1])),
        "post must block the wide cut"
    );
    let out = s.apply(&path, &mut mv);
    assert_eq!(out[0], path[0]);
    assert_eq!(*out.last().unwrap(), path[2]);
    for w in out.windows(2) {
        assert!(mv(&w[0], &w[1]));
    }
    assert!(path_length(&out) <= path_length(&path));
    assert!(
        path_length(&out) < path_length(&path) - 1e-3,
        "corner not cut at all"
    );
}

#[test]
fn farthest_pruning_and_shortcuts_shorten_a_detour() {
    let (map, _) = l_path();
    let mut mv = |a: &[f64; 2], b: &[f64; 2]| map.motion_valid(a, b);
    // A zig-zag from (1, 9) to (9, 9) above the block: every vertex sees the goal.
    let zig: Vec<[f64; 2]> = (0..=8)
        .map(|k| [1.0 + k as f64, if k % 2 == 0 { 9.0 } else { 7.0 }])
        .collect();
    assert_eq!(prune_farthest(&zig, &mut mv), vec![zig[0], zig[8]]);
    // Around the block's left side, the farthest-visible rule keeps a corner near (4, 6) and
    // the result stays valid.
    let around = vec![
        [1.0, 6.5],
        [2.0, 8.0],
        [3.0, 6.5],
        [3.5, 3.0],
        [3.0, 1.0],
        [6.0, 1.0],
    ];
    let pruned = prune_farthest(&around, &mut mv);
    assert!(pruned.len() < around.len() && path_length(&pruned) < path_length(&around));
    for w in pruned.windows(2) {
        assert!(mv(&w[0], &w[1]));
    }
    let cut = shortcut(&around, 32, &mut mv);
    assert_eq!(cut[0], around[0]);
    assert_eq!(*cut.last().unwrap(), around[5]);
    assert!(path_length(&cut) < path_length(&around) - 1.0);
    for w in cut.windows(2) {
        assert!(mv(&w[0], &w[1]));
    }
    // No path is shorter than the straight line from start to goal.
    assert!(path_length(&cut) >= 5.0f64.hypot(5.5) - 1e-9);
}
