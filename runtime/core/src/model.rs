//! The immutable kinematic and inertial model built once from a description.
//!
//! Links of all arms are stored flat, in joint order: link `k` is moved by
//! joint `k` (`q[k]`). Each link knows its parent (`None` for a link mounted
//! on the base). Algorithms read a [`Model`] and never change it.

use std::ops::Range;

use crate::description::{Placement, RigidBody, RobotDescription};
use crate::spatial::{BodyInertia, Mat3, Vec3};

/// A fixed frame placement, evaluated: rotation (row-major) and origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    pub rotation: Mat3<f64>,
    pub origin: Vec3<f64>,
}

/// One link of an arm, with the joint that carries it.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkModel {
    pub name: String,
    /// Index of the parent link, `None` for the first link of an arm (parent = base).
    pub parent: Option<usize>,
    /// Joint frame in the parent frame; link frame = joint frame x Rz(q).
    pub joint: Frame,
    /// Mass properties about the link frame origin, link axes.
    pub inertia: BodyInertia<f64>,
}

/// One arm: a range of links (and joints) and its tip frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmModel {
    pub name: String,
    /// Indices of the arm's links, equal to the indices of its joints in `q`.
    pub joints: Range<usize>,
    /// Tip frame in the last link's frame.
    pub tip: Frame,
}

/// The model of a robot: base, links and arms.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub name: String,
    /// Base mass properties about the base frame origin.
    pub base: BodyInertia<f64>,
    pub links: Vec<LinkModel>,
    pub arms: Vec<ArmModel>,
}

impl Frame {
    /// Evaluates a placement (exact angles stay exact).
    pub fn from_placement(p: &Placement) -> Self {
        Frame {
            rotation: p.rotation(),
            origin: p.xyz,
        }
    }
}

impl BodyInertia<f64> {
    /// Mass properties of a body about its own frame origin.
    pub fn from_rigid_body(b: &RigidBody) -> Self {
        let m = b.mass;
        let c = b.com;
        let i = b.inertia;
        let c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        BodyInertia {
            mass: m,
            h: [m * c[0], m * c[1], m * c[2]],
            i: [
                i.ixx + m * (c2 - c[0] * c[0]),
                i.iyy + m * (c2 - c[1] * c[1]),
                i.izz + m * (c2 - c[2] * c[2]),
                i.ixy - m * c[0] * c[1],
                i.ixz - m * c[0] * c[2],
                i.iyz - m * c[1] * c[2],
            ],
        }
    }
}

impl Model {
    /// Builds the model of a validated description.
    pub fn new(d: &RobotDescription) -> Self {
        let mut links = Vec::with_capacity(d.dof());
        let mut arms = Vec::with_capacity(d.arms.len());
        for arm in &d.arms {
            let start = links.len();
            for (k, l) in arm.links.iter().enumerate() {
                links.push(LinkModel {
                    name: l.name.clone(),
                    parent: (k > 0).then(|| links.len() - 1),
                    joint: Frame::from_placement(&l.joint),
                    inertia: BodyInertia::from_rigid_body(&l.body),
                });
            }
            arms.push(ArmModel {
                name: arm.name.clone(),
                joints: start..links.len(),
                tip: Frame::from_placement(&arm.tip),
            });
        }
        Model {
            name: d.name.clone(),
            base: BodyInertia::from_rigid_body(&d.base),
            links,
            arms,
        }
    }

    /// Number of joints, n.
    pub fn dof(&self) -> usize {
        self.links.len()
    }

    /// Size of eta: 6 + n.
    pub fn nv(&self) -> usize {
        6 + self.links.len()
    }

    /// Index of the arm that joint `k` belongs to.
    pub fn arm_of(&self, k: usize) -> usize {
        self.arms
            .iter()
            .position(|a| a.joints.contains(&k))
            .expect("joint index in range")
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.base.mass + self.links.iter().map(|l| l.inertia.mass).sum::<f64>()
    }
}
