//! System momentum and kinetic energy.

use nalgebra::{DMatrix, Matrix3, UnitQuaternion, Vector3};

use super::tip_map::Arithmetic;

/// Linear and angular momentum of the whole system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Momentum {
    /// Linear momentum.
    pub linear: Vector3<f64>,
    /// Angular momentum about the reference point.
    pub angular: Vector3<f64>,
}

/// `[p; L]` = the first six rows of M eta: momentum in base-frame
/// components, angular momentum about the base origin.
pub fn base_momentum(m: &DMatrix<f64>, eta: &[f64]) -> Momentum {
    assert_eq!((m.nrows(), m.ncols()), (eta.len(), eta.len()), "M is nv x nv");
    let row = base_rows(m.as_slice(), eta, -0.0);
    Momentum {
        linear: Vector3::new(row[0], row[1], row[2]),
        angular: Vector3::new(row[3], row[4], row[5]),
    }
}

/// The first six rows of M eta (`m` column-major, nv = `eta.len()`), each
/// row's sum in column order from `minus_zero` (-0.0, as `Iterator::sum`),
/// a column at a time: [`base_momentum`] over any arithmetic (`f64`, or
/// `Lanes<N>` for runs in lockstep, bit for bit the same per lane).
#[inline]
pub fn base_rows<T: Arithmetic>(m: &[T], eta: &[T], minus_zero: T) -> [T; 6] {
    let mut row = [minus_zero; 6];
    for (column, &e) in m.chunks_exact(eta.len()).zip(eta) {
        for (r, &v) in row.iter_mut().zip(&column[..6]) {
            *r = *r + v * e;
        }
    }
    row
}

/// The momentum in inertial components, angular momentum about the inertial
/// origin, for a base at `r0` with attitude `quat` (base -> inertial).
pub fn inertial_momentum(base: &Momentum, r0: &Vector3<f64>, quat: &UnitQuaternion<f64>) -> Momentum {
    let r: Matrix3<f64> = quat.to_rotation_matrix().into_inner();
    let p = r * base.linear;
    Momentum {
        linear: p,
        angular: r * base.angular + r0.cross(&p),
    }
}

/// Kinetic energy 1/2 eta^T M eta.
pub fn kinetic_energy(m: &DMatrix<f64>, eta: &[f64]) -> f64 {
    let nv = eta.len();
    let mut t = 0.0;
    for i in 0..nv {
        for j in 0..nv {
            t += eta[i] * m[(i, j)] * eta[j];
        }
    }
    0.5 * t
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// The first six rows of M eta, each summed over j as written.
    fn rows(m: &DMatrix<f64>, eta: &[f64]) -> [f64; 6] {
        std::array::from_fn(|r| (0..eta.len()).map(|j| m[(r, j)] * eta[j]).sum())
    }

    #[test]
    fn base_momentum_is_each_row_of_m_eta_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for nv in [6, 7, 18] {
            for case in 0..50 {
                let mut m = DMatrix::from_fn(nv, nv, |_, _| rng.random_range(-3.0..3.0));
                let mut eta: Vec<f64> = (0..nv).map(|_| rng.random_range(-1.0..1.0)).collect();
                if case == 0 {
                    // Every product -0.0: a sum from +0.0 would give +0.0.
                    m = m.abs();
                    eta.fill(-0.0);
                }
                let p = base_momentum(&m, &eta);
                let got = [
                    p.linear.x,
                    p.linear.y,
                    p.linear.z,
                    p.angular.x,
                    p.angular.y,
                    p.angular.z,
                ];
                assert_eq!(
                    got.map(f64::to_bits),
                    rows(&m, &eta).map(f64::to_bits),
                    "nv {nv}, case {case}"
                );
            }
        }
    }
}
