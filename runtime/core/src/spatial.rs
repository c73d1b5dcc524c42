//! Small fixed-size 3-D algebra generic over [`Scalar`]: vectors, rotations,
//! rigid-body inertias and spatial (6-D) motion and force vectors.
//!
//! Spatial vectors are in `[linear; angular]` order, as in SPEC section 3:
//! a twist is `[v; w]` with `v` the velocity of the point at the frame origin,
//! a wrench is `[f; n]` with `n` the moment about the frame origin.

use crate::scalar::Scalar;

/// A 3-vector.
pub type Vec3<S> = [S; 3];
/// A 3x3 matrix, row-major.
pub type Mat3<S> = [[S; 3]; 3];

/// Lifts a constant vector.
pub fn vconst<S: Scalar>(v: [f64; 3]) -> Vec3<S> {
    v.map(S::constant)
}

/// Lifts a constant matrix.
pub fn mconst<S: Scalar>(m: [[f64; 3]; 3]) -> Mat3<S> {
    m.map(|r| r.map(S::constant))
}

/// `a + b`.
pub fn add<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
pub fn sub<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `k a`.
pub fn scale<S: Scalar>(k: S, a: Vec3<S>) -> Vec3<S> {
    [k * a[0], k * a[1], k * a[2]]
}

/// `a . b`.
pub fn dot<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b`.
pub fn cross<S: Scalar>(a: Vec3<S>, b: Vec3<S>) -> Vec3<S> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `A x`.
pub fn mul_mv<S: Scalar>(a: &Mat3<S>, x: Vec3<S>) -> Vec3<S> {
    [dot(a[0], x), dot(a[1], x), dot(a[2], x)]
}

/// `A^T x`.
pub fn mul_mtv<S: Scalar>(a: &Mat3<S>, x: Vec3<S>) -> Vec3<S> {
    let col = |j: usize| a[0][j] * x[0] + a[1][j] * x[1] + a[2][j] * x[2];
    [col(0), col(1), col(2)]
}

/// `A B`.
pub fn mul_mm<S: Scalar>(a: &Mat3<S>, b: &Mat3<S>) -> Mat3<S> {
    let cols = transpose(b);
    a.map(|row| [dot(row, cols[0]), dot(row, cols[1]), dot(row, cols[2])])
}

/// `A^T`.
pub fn transpose<S: Scalar>(a: &Mat3<S>) -> Mat3<S> {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

/// Column `j` of `A`.
pub fn column<S: Scalar>(a: &Mat3<S>, j: usize) -> Vec3<S> {
    [a[0][j], a[1][j], a[2][j]]
}

/// `A Rz(q)` from `(sin q, cos q)`: the rotation of a revolute joint about local z.
pub fn mul_rz<S: Scalar>(a: &Mat3<S>, (s, c): (S, S)) -> Mat3<S> {
    a.map(|r| [r[0] * c + r[1] * s, r[1] * c - r[0] * s, r[2]])
}

/// The identity matrix.
pub fn identity<S: Scalar>() -> Mat3<S> {
    let (o, l) = (S::zero(), S::one());
    [[l, o, o], [o, l, o], [o, o, l]]
}

/// Mass properties of a rigid body about a frame origin: mass, first moment
/// `h = m c` and the rotational inertia `I` about the origin (symmetric).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInertia<S> {
    pub mass: S,
    pub h: Vec3<S>,
    /// Upper triangle of the symmetric inertia: `[xx, yy, zz, xy, xz, yz]`.
    pub i: [S; 6],
}

impl<S: Scalar> BodyInertia<S> {
    /// The zero inertia.
    pub fn zero() -> Self {
        let o = S::zero();
        BodyInertia {
            mass: o,
            h: [o; 3],
            i: [o; 6],
        }
    }

    /// Lifts constant mass properties.
    pub fn constant(b: &BodyInertia<f64>) -> Self {
        BodyInertia {
            mass: S::constant(b.mass),
            h: vconst(b.h),
            i: b.i.map(S::constant),
        }
    }

    /// Sum of two inertias about the same origin.
    pub fn plus(&self, o: &Self) -> Self {
        BodyInertia {
            mass: self.mass + o.mass,
            h: add(self.h, o.h),
            i: std::array::from_fn(|k| self.i[k] + o.i[k]),
        }
    }

    /// `I w` for the rotational part.
    pub fn rot_mul(&self, w: Vec3<S>) -> Vec3<S> {
        let [xx, yy, zz, xy, xz, yz] = self.i;
        [
            xx * w[0] + xy * w[1] + xz * w[2],
            xy * w[0] + yy * w[1] + yz * w[2],
            xz * w[0] + yz * w[1] + zz * w[2],
        ]
    }

    /// Momentum `[m v - h x w; h x v + I w]` of the body moving with twist `[v; w]`.
    pub fn mul_twist(&self, v: Vec3<S>, w: Vec3<S>) -> [Vec3<S>; 2] {
        let lin = sub(scale(self.mass, v), cross(self.h, w));
        let ang = add(cross(self.h, v), self.rot_mul(w));
        [lin, ang]
    }

    /// The same body seen from a frame in which this body's frame has rotation
    /// `r` and origin `p`.
    pub fn transformed(&self, r: &Mat3<S>, p: Vec3<S>) -> Self {
        let m = self.mass;
        let [xx, yy, zz, xy, xz, yz] = self.i;
        let ia = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]];
        // Rotate: I' = R I R^T, h' = R h.
        let ri = mul_mm(r, &ia);
        let rot = |a: usize, b: usize| dot(ri[a], r[b]);
        let hr = mul_mv(r, self.h);
        // Translate: h'' = h' + m p; I'' = I' - [p]x[h']x - [h'']x[p]x.
        let h = add(hr, scale(m, p));
        let t = |a: usize, b: usize| {
            let diag = if a == b {
                S::constant(2.0) * dot(p, hr) + m * dot(p, p)
            } else {
                S::zero()
            };
            diag - (p[a] * hr[b] + hr[a] * p[b]) - m * p[a] * p[b]
        };
        BodyInertia {
            mass: m,
            h,
            i: [
                rot(0, 0) + t(0, 0),
                rot(1, 1) + t(1, 1),
                rot(2, 2) + t(2, 2),
                rot(0, 1) + t(0, 1),
                rot(0, 2) + t(0, 2),
                rot(1, 2) + t(1, 2),
            ],
        }
    }
}
