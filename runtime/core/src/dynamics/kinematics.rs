//! Forward kinematics in base coordinates.
//!
//! For link k with parent frame (R_p, p_p) and joint frame (C, r):
//! R_k = R_p C Rz(q_k), p_k = p_p + R_p r. Its joint axis is the third column
//! z_k of R_k, and its motion vector at the base origin is
//! s_k = [p_k x z_k; z_k] (a unit rotation about the axis through p_k).
//! This is the paper's chain of eq. (5)-(13) evaluated in base coordinates.

use crate::model::{Frame, Model};
use crate::scalar::Scalar;
use crate::spatial::{Mat3, Vec3, add, column, cross, identity, mconst, mul_mm, mul_mv, mul_rz, vconst};

/// Pose and joint axis of one link, in base coordinates.
#[derive(Debug, Clone, Copy)]
pub struct LinkState<S> {
    /// Rotation of the link frame in the base frame.
    pub rotation: Mat3<S>,
    /// Origin of the link frame (a point of the joint axis), base frame.
    pub origin: Vec3<S>,
    /// Joint axis z_k.
    pub axis: Vec3<S>,
    /// `origin x axis`: the linear part of the joint's motion vector s_k.
    pub moment: Vec3<S>,
}

/// A pose (rotation and origin) in base coordinates.
#[derive(Debug, Clone, Copy)]
pub struct Pose<S> {
    pub rotation: Mat3<S>,
    pub origin: Vec3<S>,
}

impl<S: Scalar> LinkState<S> {
    /// The joint motion vector `[p x z; z]`.
    pub fn motion(&self) -> [Vec3<S>; 2] {
        [self.moment, self.axis]
    }

    fn placeholder() -> Self {
        let o = S::zero();
        LinkState {
            rotation: identity(),
            origin: [o; 3],
            axis: [o; 3],
            moment: [o; 3],
        }
    }
}

/// Poses of every link, for a configuration q.
#[derive(Debug, Clone)]
pub struct Kinematics<S> {
    pub links: Vec<LinkState<S>>,
}

impl<S: Scalar> Kinematics<S> {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        Kinematics {
            links: vec![LinkState::placeholder(); model.dof()],
        }
    }

    /// Evaluates every link pose at `q`.
    pub fn update(&mut self, model: &Model, q: &[S]) {
        debug_assert_eq!(q.len(), model.dof());
        for (k, link) in model.links.iter().enumerate() {
            let (pr, pp) = match link.parent {
                Some(p) => (self.links[p].rotation, self.links[p].origin),
                None => (identity(), [S::zero(); 3]),
            };
            let fixed = mul_mm(&pr, &mconst(link.joint.rotation));
            let rotation = mul_rz(&fixed, q[k].sin_cos());
            let origin = add(pp, mul_mv(&pr, vconst(link.joint.origin)));
            let axis = column(&rotation, 2);
            self.links[k] = LinkState {
                rotation,
                origin,
                axis,
                moment: cross(origin, axis),
            };
        }
    }

    /// Pose of a frame fixed in link `k`.
    pub fn frame_pose(&self, k: usize, frame: &Frame) -> Pose<S> {
        let l = &self.links[k];
        Pose {
            rotation: mul_mm(&l.rotation, &mconst(frame.rotation)),
            origin: add(l.origin, mul_mv(&l.rotation, vconst(frame.origin))),
        }
    }

    /// Pose of the tip of arm `a`.
    pub fn tip_pose(&self, model: &Model, a: usize) -> Pose<S> {
        let arm = &model.arms[a];
        self.frame_pose(arm.joints.end - 1, &arm.tip)
    }
}
