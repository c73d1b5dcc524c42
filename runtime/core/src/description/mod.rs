//! Robot descriptions (`robots/*.yaml`, SPEC section 2): parsing, exact angles
//! and validation.
//!
//! A description is plain data: a free-flying base and any number of serial
//! arms of revolute joints, each joint turning about the local z axis of its
//! own frame. [`RobotDescription::from_file`] reads and validates one; every
//! error names the file, the field and, where the YAML parser gives it, the
//! line and column.

mod angle;
mod parse;
pub mod urdf;
mod validate;

pub use angle::Angle;
/// Why a robot description could not be read: the input error of every reader.
pub type DescriptionError = crate::input_error::InputError;

/// A validated robot description.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    /// `[a-z0-9_]+`; becomes a Rust module name in generated code.
    pub name: String,
    /// The free-flying base.
    pub base: RigidBody,
    /// The arms, in file order (at least one).
    pub arms: Vec<Arm>,
}

/// Mass properties of one rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// Mass, kg (> 0).
    pub mass: f64,
    /// Centre of mass in the body's own frame, m.
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, in the body's axes, kg m^2.
    pub inertia: Inertia,
}

/// The six independent elements of a symmetric inertia tensor (URDF order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    pub ixy: f64,
    pub ixz: f64,
    pub iyz: f64,
}

/// One serial arm mounted on the base.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    pub name: String,
    /// Links from the base outwards (at least one); link k is moved by joint k.
    pub links: Vec<Link>,
    /// End-effector (hand mount) frame in the last link's frame.
    pub tip: Placement,
}

/// One link and the revolute joint that carries it.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub name: String,
    /// Joint frame placement in the parent frame (the base frame for the first link).
    pub joint: Placement,
    /// Mass properties, in this link's frame.
    pub body: RigidBody,
}

/// A fixed frame placement: translation, then URDF roll-pitch-yaw rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Origin of the child frame in the parent frame, m.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
    pub rpy: [Angle; 3],
}

impl Inertia {
    /// The tensor as a symmetric matrix `[[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]`.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [
            [self.ixx, self.ixy, self.ixz],
            [self.ixy, self.iyy, self.iyz],
            [self.ixz, self.iyz, self.izz],
        ]
    }
}

impl Placement {
    /// The identity placement.
    pub const IDENTITY: Placement = Placement {
        xyz: [0.0; 3],
        rpy: [Angle::ZERO; 3],
    };

    /// Rotation matrix (row-major) of the child frame in the parent frame.
    /// Exact angles (multiples of pi/2) give exact zeros and ones.
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let (sr, cr) = self.rpy[0].sin_cos();
        let (sp, cp) = self.rpy[1].sin_cos();
        let (sy, cy) = self.rpy[2].sin_cos();
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    }
}

impl RobotDescription {
    /// Total number of joints over all arms.
    pub fn dof(&self) -> usize {
        self.arms.iter().map(|a| a.links.len()).sum()
    }

    /// Mass of the base and every link, kg.
    pub fn total_mass(&self) -> f64 {
        self.base.mass
            + self
                .arms
                .iter()
                .flat_map(|a| &a.links)
                .map(|l| l.body.mass)
                .sum::<f64>()
    }
}
