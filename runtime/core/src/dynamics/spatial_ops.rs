//! Spatial cross products and inertia operators on `[linear; angular]` vectors.

use crate::scalar::Scalar;
use crate::spatial::{BodyInertia, Vec3, add, cross};

/// A spatial vector `[linear; angular]`.
pub type Spatial<S> = [Vec3<S>; 2];

/// Motion cross product `s x u` = `[w x v_u + v x w_u; w x w_u]`.
pub fn cross_motion<S: Scalar>(s: &Spatial<S>, u: &Spatial<S>) -> Spatial<S> {
    let [v, w] = s;
    [add(cross(*w, u[0]), cross(*v, u[1])), cross(*w, u[1])]
}

/// Force cross product `s x* f` = `[w x f; w x n + v x f]`.
pub fn cross_force<S: Scalar>(s: &Spatial<S>, f: &Spatial<S>) -> Spatial<S> {
    let [v, w] = s;
    [cross(*w, f[0]), add(cross(*w, f[1]), cross(*v, f[0]))]
}

/// Dot product of a motion and a force vector.
pub fn dot6<S: Scalar>(a: &Spatial<S>, b: &Spatial<S>) -> S {
    crate::spatial::dot(a[0], b[0]) + crate::spatial::dot(a[1], b[1])
}

/// `I u` for a spatial inertia.
pub fn inertia_mul<S: Scalar>(i: &BodyInertia<S>, u: &Spatial<S>) -> Spatial<S> {
    i.mul_twist(u[0], u[1])
}

/// `(d/dt) (I u)` when the body turns with unit rate about `s` and `u` is fixed:
/// `s x* (I u) - I (s x u)`.
pub fn inertia_rate_mul<S: Scalar>(i: &BodyInertia<S>, s: &Spatial<S>, u: &Spatial<S>) -> Spatial<S> {
    let a = cross_force(s, &inertia_mul(i, u));
    let b = inertia_mul(i, &cross_motion(s, u));
    [crate::spatial::sub(a[0], b[0]), crate::spatial::sub(a[1], b[1])]
}

/// The unit spatial vector along coordinate `c` (0..6).
pub fn unit<S: Scalar>(c: usize) -> Spatial<S> {
    let mut e = [[S::zero(); 3]; 2];
    e[c / 3][c % 3] = S::one();
    e
}

/// Flattens a spatial vector to six scalars.
pub fn flat<S: Scalar>(v: &Spatial<S>) -> [S; 6] {
    [v[0][0], v[0][1], v[0][2], v[1][0], v[1][1], v[1][2]]
}
