//! The exact search structures of the pipeline against brute force: the k-d tree's nearest,
//! k-nearest and radius queries ([`KdTree`]), nearest surface samples ([`SurfaceIndex`]) and
//! nearest FPFH descriptors ([`DescriptorIndex`]).

use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotcal_calib::pointcloud::experiments::table2_part;
use rotcal_calib::pointcloud::fpfh::{Fpfh, FPFH_LEN};
use rotcal_calib::pointcloud::kdtree::{KdTree, LEAF_SIZE};
use rotcal_calib::pointcloud::matching::{nearest_descriptors, DescriptorIndex};
use rotcal_calib::pointcloud::surface_index::{SurfaceIndex, BUILD_AFTER};

#[test]
fn kd_tree_queries_match_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // A scattered cloud, a flat patch (zero-width leaf boxes) and a pile of coincident
    // points larger than a leaf.
    let mut pts: Vec<Point3<f64>> = (0..3000)
        .map(|_| Point3::from(Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0))))
        .collect();
    pts.extend((0..500).map(|_| {
        Point3::new(
            rng.random_range(-1.0..1.0),
            0.25,
            rng.random_range(-1.0..1.0),
        )
    }));
    pts.extend((0..3 * LEAF_SIZE).map(|_| Point3::new(0.5, 0.5, 0.5)));
    let tree = KdTree::new(&pts);
    let d2 = |q: &Point3<f64>| -> Vec<(usize, f64)> {
        let mut all: Vec<(usize, f64)> = pts
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (p - q).norm_squared()))
            .collect();
        all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        all
    };
    let mut out = Vec::new();
    for k in 0..600 {
        let spread = [0.01, 0.3, 3.0][k % 3];
        let q = pts[rng.random_range(0..pts.len())]
            + Vector3::from_fn(|_, _| rng.random_range(-spread..spread));
        let brute = d2(&q);
        let nearest = tree.nearest(&q).unwrap();
        assert_eq!(nearest.1, brute[0].1, "nearest of {q:?}");
        for max_d2 in [1e-4, 1e-2, 1.0] {
            let got = tree.nearest_within(&q, max_d2).map(|e| e.1);
            assert_eq!(
                got,
                Some(brute[0].1).filter(|&d| d <= max_d2),
                "nearest within {max_d2} of {q:?}"
            );
        }
        for kk in [1, 5, 40] {
            tree.knn(&q, kk, &mut out);
            let got: Vec<f64> = out.iter().map(|e| e.1).collect();
            let want: Vec<f64> = brute[..kk].iter().map(|e| e.1).collect();
            assert_eq!(got, want, "{kk} nearest of {q:?}");
        }
        let r = [0.05, 0.2][k % 2];
        tree.radius(&q, r, &mut out);
        let mut got: Vec<usize> = out.iter().map(|e| e.0).collect();
        got.sort_unstable();
        let mut want: Vec<usize> = brute.iter().filter(|e| e.1 <= r * r).map(|e| e.0).collect();
        want.sort_unstable();
        assert_eq!(got, want, "radius {r} around {q:?}");
    }
}

#[test]
fn surface_index_returns_the_brute_force_nearest_sample() {
    let mesh = table2_part().unwrap();
    let samples = mesh.sample(5000, 3).unwrap().cloud.points().to_vec();
    let index = SurfaceIndex::new(&samples);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for k in 0..5000 {
        // Queries near samples (inside the listed band), far from them (the cells' distance
        // bounds) and outside the grid (the bounding box's).
        let s = samples[rng.random_range(0..samples.len())];
        let spread = [0.5e-3, 2e-3, 6e-3, 30e-3, 150e-3][k % 5];
        let q = s + Vector3::from_fn(|_, _| rng.random_range(-spread..spread));
        let max_d2 = [1e-6, 9e-6, 1e-4, 4e-3, f64::INFINITY][(k / 5) % 5];
        let brute = samples
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (p - q).norm_squared()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .filter(|e| e.1 <= max_d2);
        // The first queries of a cell go to the k-d tree, the later ones to its list.
        for _ in 0..=BUILD_AFTER {
            assert_eq!(index.nearest_within(&q, max_d2), brute, "query {q:?}");
        }
    }
    assert_eq!(
        SurfaceIndex::new(&[Point3::origin()]).nearest_within(&Point3::new(1.0, 0.0, 0.0), 2.0),
        Some((0, 1.0))
    );
}

#[test]
fn descriptor_index_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut random = |n: usize| -> Vec<Fpfh> {
        (0..n)
            .map(|_| {
                let mut f = [0.0f32; FPFH_LEN];
                for block in f.chunks_mut(11) {
                    let peak = rng.random_range(0..11);
                    for (b, v) in block.iter_mut().enumerate() {
                        let d = b as f32 - peak as f32;
                        *v = (-d * d / 4.0).exp() + rng.random::<f32>() * 0.3;
                    }
                    let s: f32 = block.iter().sum();
                    block.iter_mut().for_each(|v| *v *= 100.0 / s);
                }
                f
            })
            .collect()
    };
    let (reference, query) = (random(700), random(120));
    let code = |f: &Fpfh| f.map(|v| (v.clamp(0.0, 100.0) * 50.0).round() as i64);
    let limit = 450;
    let got = DescriptorIndex::new(&reference).nearest(&query, 3, limit);
    for (q, g) in query.iter().zip(&got) {
        let cq = code(q);
        let mut all: Vec<(i64, usize)> = reference[..limit]
            .iter()
            .enumerate()
            .map(|(j, r)| {
                let cr = code(r);
                (cq.iter().zip(&cr).map(|(a, b)| (a - b) * (a - b)).sum(), j)
            })
            .collect();
        all.sort();
        let want: Vec<usize> = all.iter().take(3).map(|e| e.1).collect();
        assert_eq!(g, &want);
    }
    assert_eq!(
        nearest_descriptors(&query[..2], &reference, 1),
        DescriptorIndex::new(&reference).nearest(&query[..2], 1, reference.len())
    );
    assert!(nearest_descriptors(&query, &[], 3)
        .iter()
        .all(Vec::is_empty));
}
