//! The orthogonal Procrustes problem (Kabsch): the rotation that best aligns paired vectors.
//! Shared by the point-cloud rigid fit ([`crate::pointcloud::sac_ia::rigid_fit`]) and
//! Park–Martin hand–eye calibration.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// The rotation `R` minimising `Σ |R aᵢ − bᵢ|²` given the correlation matrix
/// `C = Σ bᵢ aᵢᵀ` (equivalently maximising `tr(Rᵀ C)`): `U diag(1, 1, det(U Vᵀ)) Vᵀ` for
/// the SVD `C = U Σ Vᵀ` (Kabsch 1976; the determinant term rules out reflections). `None`
/// when `C` is not finite or has rank below two (the pairs do not fix the rotation).
pub fn kabsch_rotation(c: &Matrix3<f64>) -> Option<Rotation3<f64>> {
    if c.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let svd = c.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let s = &svd.singular_values;
    let smax = s.max();
    if smax <= 0.0 || s.iter().filter(|&&v| v > 1e-9 * smax).count() < 2 {
        return None;
    }
    let d = (u * vt).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    Some(Rotation3::from_matrix_unchecked(r))
}
