//! Rigid transforms and mass properties, as the import composes them.
//!
//! Rotations are plain row-major 3x3 arrays so that quarter turns stay
//! exact: a rotation built from exact angles has exact zeros and ones, and
//! composing two of them multiplies only by 0 and +-1. A transform keeps the
//! rpy angles it was written with: composing it with the identity gives it
//! back unchanged, so a URDF exported from a description imports to the very
//! same numbers.

use crate::description::{Angle, Inertia, Placement};

pub type Vec3 = [f64; 3];
pub type Mat3 = [[f64; 3]; 3];

pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A child frame in its parent frame: `p_parent = rot * p_child + xyz`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xform {
    pub xyz: Vec3,
    /// Roll, pitch, yaw of `rot` (URDF convention).
    pub rpy: [Angle; 3],
    pub rot: Mat3,
}

impl Xform {
    pub const IDENTITY: Xform = Xform {
        xyz: [0.0; 3],
        rpy: [Angle::ZERO; 3],
        rot: IDENTITY,
    };

    /// The transform written as a translation and rpy angles.
    pub fn from_rpy(xyz: Vec3, rpy: [Angle; 3]) -> Xform {
        let rot = Placement { xyz, rpy }.rotation();
        Xform { xyz, rpy, rot }
    }

    /// The transform of a rotation matrix; its rpy angles are recovered.
    pub fn from_rot(xyz: Vec3, rot: Mat3) -> Xform {
        Xform {
            xyz,
            rpy: rpy_of(&rot),
            rot,
        }
    }

    pub fn is_identity(&self) -> bool {
        self.xyz == [0.0; 3] && self.rot == IDENTITY
    }

    /// `self * other`: `other`'s frame expressed in `self`'s parent frame.
    pub fn then(&self, other: &Xform) -> Xform {
        if self.is_identity() {
            return *other;
        }
        if other.is_identity() {
            return *self;
        }
        let xyz = add(mul_vec(&self.rot, other.xyz), self.xyz);
        Xform::from_rot(xyz, mul(&self.rot, &other.rot))
    }

    /// The parent frame in the child frame.
    pub fn inverse(&self) -> Xform {
        if self.is_identity() {
            return *self;
        }
        let rt = transpose(&self.rot);
        let p = mul_vec(&rt, self.xyz);
        Xform::from_rot([-p[0], -p[1], -p[2]], rt)
    }

    /// A point of the child frame in the parent frame.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        if self.is_identity() {
            return p;
        }
        add(mul_vec(&self.rot, p), self.xyz)
    }

    pub fn placement(&self) -> Placement {
        Placement {
            xyz: self.xyz,
            rpy: self.rpy,
        }
    }
}

/// Roll, pitch, yaw with `Rz(yaw) Ry(pitch) Rx(roll) = r`, robust at
/// pitch = +-pi/2: roll is taken from what remains once yaw and pitch are
/// undone, so the three angles always rebuild `r` to rounding.
pub fn rpy_of(r: &Mat3) -> [Angle; 3] {
    let yaw = Angle::from(r[1][0].atan2(r[0][0]));
    let pitch = Angle::from((-r[2][0]).atan2(r[0][0].hypot(r[1][0])));
    let rest = mul(&transpose(&rot_y(pitch)), &mul(&transpose(&rot_z(yaw)), r));
    let roll = Angle::from(rest[2][1].atan2(rest[1][1]));
    [roll, pitch, yaw]
}

fn rot_y(a: Angle) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

fn rot_z(a: Angle) -> Mat3 {
    let (s, c) = a.sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// A rotation that takes the z axis to the unit vector `axis`: exact quarter
/// turns for the six signed coordinate axes, the shortest rotation otherwise.
pub fn z_to(axis: Vec3) -> Mat3 {
    match axis {
        [0.0, 0.0, 1.0] => IDENTITY,
        [0.0, 0.0, -1.0] => [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        [1.0, 0.0, 0.0] => [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]],
        [-1.0, 0.0, 0.0] => [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
        [0.0, 1.0, 0.0] => [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
        [0.0, -1.0, 0.0] => [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        [x, y, z] if z < 0.0 => {
            // Through -z: Rx(pi) first, then the short way from -z.
            let flip = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
            let short = shortest(-z, [0.0, 0.0, -1.0], [x, y, z]);
            mul(&short, &flip)
        }
        [x, y, z] => shortest(z, [0.0, 0.0, 1.0], [x, y, z]),
    }
}

/// Rodrigues' rotation from unit `from` to unit `to`, `c = from . to > 0`.
fn shortest(c: f64, from: Vec3, to: Vec3) -> Mat3 {
    let k = cross(from, to);
    let f = 1.0 / (1.0 + c);
    let kx = skew(k);
    let kx2 = mul(&kx, &kx);
    let mut r = IDENTITY;
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v += kx[i][j] + f * kx2[i][j];
        }
    }
    r
}

/// Rotation by `angle` about the unit vector `axis`.
pub fn about(axis: Vec3, angle: Angle) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let kx = skew(axis);
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let diagonal = if i == j { c } else { 0.0 };
            *v = diagonal + s * kx[i][j] + (1.0 - c) * axis[i] * axis[j];
        }
    }
    r
}

/// Mass properties of one rigid body in some frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mass {
    pub mass: f64,
    pub com: Vec3,
    /// About the CoM, in the frame's axes.
    pub inertia: Mat3,
}

impl Mass {
    /// The same body seen from the parent frame of `x`.
    pub fn moved(&self, x: &Xform) -> Mass {
        if x.is_identity() {
            return *self;
        }
        let r = &x.rot;
        Mass {
            mass: self.mass,
            com: x.apply(self.com),
            inertia: mul(&mul(r, &self.inertia), &transpose(r)),
        }
    }

    /// Several bodies fixed together (one body comes back unchanged).
    pub fn combined(bodies: &[Mass]) -> Option<Mass> {
        match bodies {
            [] => None,
            [one] => Some(*one),
            _ => {
                let mass: f64 = bodies.iter().map(|b| b.mass).sum();
                let mut com = [0.0; 3];
                for b in bodies {
                    for (c, bc) in com.iter_mut().zip(b.com) {
                        *c += b.mass * bc / mass;
                    }
                }
                let mut inertia = [[0.0; 3]; 3];
                for b in bodies {
                    let d = [b.com[0] - com[0], b.com[1] - com[1], b.com[2] - com[2]];
                    let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    for i in 0..3 {
                        for j in 0..3 {
                            let shift = if i == j { d2 } else { 0.0 } - d[i] * d[j];
                            inertia[i][j] += b.inertia[i][j] + b.mass * shift;
                        }
                    }
                }
                Some(Mass { mass, com, inertia })
            }
        }
    }

    /// The six tensor elements; the off-diagonal pairs are averaged (they
    /// agree to rounding).
    pub fn inertia_elements(&self) -> Inertia {
        let m = &self.inertia;
        let avg = |a: f64, b: f64| if a == b { a } else { 0.5 * (a + b) };
        Inertia {
            ixx: m[0][0],
            iyy: m[1][1],
            izz: m[2][2],
            ixy: avg(m[0][1], m[1][0]),
            ixz: avg(m[0][2], m[2][0]),
            iyz: avg(m[1][2], m[2][1]),
        }
    }
}

pub fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

pub fn mul_vec(a: &Mat3, v: Vec3) -> Vec3 {
    a.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

pub fn transpose(a: &Mat3) -> Mat3 {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn skew(k: Vec3) -> Mat3 {
    [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn max_diff(a: &Mat3, b: &Mat3) -> f64 {
        (0..9)
            .map(|k| (a[k / 3][k % 3] - b[k / 3][k % 3]).abs())
            .fold(0.0, f64::max)
    }

    fn unit(rng: &mut ChaCha8Rng) -> Vec3 {
        let v: Vec3 = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / n)
    }

    #[test]
    fn rpy_rebuilds_any_rotation_including_gimbal_lock() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let half_pi = std::f64::consts::FRAC_PI_2;
        for k in 0..2000 {
            let pitch = match k % 4 {
                0 => half_pi - rng.random_range(0.0..1e-7),
                1 => -half_pi,
                _ => rng.random_range(-3.2..3.2),
            };
            let rpy = [rng.random_range(-3.2..3.2), pitch, rng.random_range(-3.2..3.2)].map(Angle::radians);
            let r = Xform::from_rpy([0.0; 3], rpy).rot;
            let back = Xform::from_rpy([0.0; 3], rpy_of(&r)).rot;
            assert!(max_diff(&r, &back) < 2e-15, "{rpy:?}: {}", max_diff(&r, &back));
        }
    }

    #[test]
    fn quarter_turns_stay_exact() {
        let q = |n| Angle::pi_fraction(n, 2).unwrap();
        for rpy in [
            [q(1), q(0), q(-1)],
            [q(-1), q(1), q(0)],
            [q(2), q(1), q(1)],
            [q(0), q(0), q(2)],
        ] {
            let r = Xform::from_rpy([0.0; 3], rpy).rot;
            let back = rpy_of(&r);
            assert!(back.iter().all(Angle::is_exact), "{rpy:?} -> {back:?}");
            assert_eq!(Xform::from_rpy([0.0; 3], back).rot, r);
        }
    }

    #[test]
    fn z_to_takes_z_to_the_axis() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut axes = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        axes.extend((0..500).map(|_| unit(&mut rng)));
        axes.push([1e-9, 0.0, -1.0f64].map(|x| x / (1.0f64 + 1e-18).sqrt()));
        for a in axes {
            let r = z_to(a);
            let z = [r[0][2], r[1][2], r[2][2]];
            let err = (0..3).map(|i| (z[i] - a[i]).abs()).fold(0.0, f64::max);
            assert!(err < 1e-15, "{a:?}");
            let rrt = mul(&r, &transpose(&r));
            assert!(max_diff(&rrt, &IDENTITY) < 1e-15, "{a:?} not orthonormal");
            // A rotation about the axis is a rotation about z in the aligned frame.
            let q = Angle::radians(0.7);
            let lhs = mul(&about(a, q), &r);
            let rhs = mul(&r, &about([0.0, 0.0, 1.0], q));
            assert!(max_diff(&lhs, &rhs) < 1e-15, "{a:?}");
        }
    }

    #[test]
    fn combined_mass_matches_the_parallel_axis_theorem() {
        let point = |m: f64, x: f64| Mass {
            mass: m,
            com: [x, 0.0, 0.0],
            inertia: [[0.0; 3]; 3],
        };
        let both = Mass::combined(&[point(1.0, -1.0), point(3.0, 1.0)]).unwrap();
        assert_eq!(both.mass, 4.0);
        assert_eq!(both.com, [0.5, 0.0, 0.0]);
        // sum m d^2 about x = 0.5: 1 * 1.5^2 + 3 * 0.5^2 = 3.
        assert_eq!(both.inertia[1][1], 3.0);
        assert_eq!(both.inertia[2][2], 3.0);
        assert_eq!(both.inertia[0][0], 0.0);
        let one = point(2.0, 0.1);
        assert_eq!(Mass::combined(&[one]), Some(one));
    }
}
