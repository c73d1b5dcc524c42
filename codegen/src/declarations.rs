//! What is generated for every robot, declared once: the name, parameters
//! and documentation of each function. The generator emits each function
//! from its declaration ([`crate::robot`]); `spacearm-generated`'s build
//! script emits its `Functions` table (one field per declaration, of the
//! function's type) and every robot's entry of it from the same list, so
//! the compiler checks that the emitted functions fit the table and that
//! the backend's `Dynamics` implementation uses fields that exist. A
//! declaration with [`Declaration::lanes`] is also emitted over
//! `Lanes<N>` (module `lanes` of each robot, table `LaneFunctions<N>`).

use proc_macro2::TokenStream;
use quote::quote;

/// One generated function.
#[derive(Debug, Clone, Copy)]
pub struct Declaration {
    /// The function's name and its field in `Functions`.
    pub name: &'static str,
    /// Its parameter list, with the names the generated body uses.
    pub params: &'static str,
    /// What it writes (its doc comment and the field's).
    pub doc: &'static str,
    /// One function per arm (`name_0`, `name_1`, ...), held as a slice.
    pub per_arm: bool,
    /// The parameter list of its lane version over `Lanes<N>` (the same
    /// names, each `f64` a `Lanes<N>`, structure of arrays), if it has one.
    pub lanes: Option<&'static str>,
}

/// Every generated function, in emission order.
pub const DECLARATIONS: &[Declaration] = &[
    Declaration {
        name: "mass_matrix",
        params: "q: &[f64], m: &mut [f64]",
        doc: "Writes M(q) (column-major, both triangles) into `m`.",
        per_arm: false,
        lanes: Some("q: &[spacearm_core::lanes::Lanes<N>], m: &mut [spacearm_core::lanes::Lanes<N>]"),
    },
    Declaration {
        name: "mass_matrix_derivatives",
        params: "q: &[f64], dm: &mut [spacearm_core::nalgebra::DMatrix<f64>]",
        doc: "Writes dM/dq_k for the joints of one arm into `dm` (one function per arm: dM/dq_k of a joint of arm a depends only on arm a's joints).",
        per_arm: true,
        lanes: None,
    },
    Declaration {
        name: "bias",
        params: "q: &[f64], eta: &[f64], c: &mut [f64]",
        doc: "Writes C(q, eta) into `c` (recursive Newton-Euler, equal to the explicit model's C).",
        per_arm: false,
        lanes: Some(
            "q: &[spacearm_core::lanes::Lanes<N>], eta: &[spacearm_core::lanes::Lanes<N>], c: &mut [spacearm_core::lanes::Lanes<N>]",
        ),
    },
    Declaration {
        name: "tip_jacobians",
        params: "q: &[f64], jac: &mut [spacearm_core::TipJacobian]",
        doc: "Writes Jb and Jm of every arm into `jac`.",
        per_arm: false,
        lanes: None,
    },
    Declaration {
        name: "tip_poses",
        params: "q: &[f64], poses: &mut [spacearm_core::dynamics::kinematics::Pose<f64>]",
        doc: "Writes the pose of every tip in the base frame into `poses`.",
        per_arm: false,
        lanes: None,
    },
    Declaration {
        name: "tip_bias_accelerations",
        params: "q: &[f64], eta: &[f64], acc: &mut [[f64; 6]]",
        doc: "Writes Jdot eta of every arm (base-frame components) into `acc`.",
        per_arm: false,
        lanes: Some(
            "q: &[spacearm_core::lanes::Lanes<N>], eta: &[spacearm_core::lanes::Lanes<N>], acc: &mut [[spacearm_core::lanes::Lanes<N>; 6]]",
        ),
    },
    Declaration {
        name: "stage",
        params: "q: &[f64], eta: &[f64], out: &mut spacearm_core::dynamics::StageOut<'_>",
        doc: "Writes M (both triangles), its tree factors (the layout of `TreeFactorization`), C, the tip Jacobians and the tip poses into `out`, sharing one evaluation of the kinematics.",
        per_arm: false,
        lanes: Some(
            "q: &[spacearm_core::lanes::Lanes<N>], eta: &[spacearm_core::lanes::Lanes<N>], out: &mut spacearm_core::lanes::LaneStage<N>",
        ),
    },
    Declaration {
        name: "forward_dynamics",
        params: "q: &[f64], eta: &[f64], force: &[f64], l: &mut [f64], acc: &mut [f64]",
        doc: "Writes the tree factors of M into `l` (the layout of `TreeFactorization`) and eta' = M^-1 (force - C) into `acc`, in one pass (M and C are never stored).",
        per_arm: false,
        lanes: Some(
            "q: &[spacearm_core::lanes::Lanes<N>], eta: &[spacearm_core::lanes::Lanes<N>], force: &[spacearm_core::lanes::Lanes<N>], l: &mut [spacearm_core::lanes::Lanes<N>], acc: &mut [spacearm_core::lanes::Lanes<N>]",
        ),
    },
    Declaration {
        name: "factor_mass_matrix",
        params: "m: &[f64], l: &mut [f64]",
        doc: "Writes the L^T D L factors of M along the kinematic tree into `l` (L below the diagonal, 1/D on it; the layout of `TreeFactorization`).",
        per_arm: false,
        lanes: Some("m: &[spacearm_core::lanes::Lanes<N>], l: &mut [spacearm_core::lanes::Lanes<N>]"),
    },
    Declaration {
        name: "solve_mass_matrix",
        params: "l: &[f64], x: &mut [f64]",
        doc: "Solves M x = b in place (`x` holds b on entry) with the factors of `factor_mass_matrix`.",
        per_arm: false,
        lanes: Some("l: &[spacearm_core::lanes::Lanes<N>], x: &mut [spacearm_core::lanes::Lanes<N>]"),
    },
];

/// The declaration called `name`.
pub fn declaration(name: &str) -> &'static Declaration {
    DECLARATIONS
        .iter()
        .find(|d| d.name == name)
        .unwrap_or_else(|| panic!("`{name}` is not in DECLARATIONS"))
}

impl Declaration {
    /// The parameter list as tokens.
    pub fn params(&self) -> TokenStream {
        self.params.parse().expect("declared parameters are Rust")
    }

    /// The parameter list of the lane version, if there is one.
    pub fn lane_params(&self) -> Option<TokenStream> {
        self.lanes
            .map(|p| p.parse().expect("declared lane parameters are Rust"))
    }

    /// The type of the `Functions` field: `fn(types)`, or a slice of them
    /// for a function per arm.
    pub fn field_type(&self) -> TokenStream {
        let f = fn_type(self.params);
        if self.per_arm { quote!(&'static [#f]) } else { f }
    }

    /// The type of the `LaneFunctions<N>` field, if there is a lane version.
    pub fn lane_field_type(&self) -> Option<TokenStream> {
        self.lanes.map(fn_type)
    }

    /// The names of the functions emitted for a robot of `arms` arms.
    pub fn function_names(&self, arms: usize) -> Vec<String> {
        if self.per_arm {
            (0..arms).map(|a| format!("{}_{a}", self.name)).collect()
        } else {
            vec![self.name.to_string()]
        }
    }
}

/// `fn(types)` of a parameter list.
fn fn_type(params: &str) -> TokenStream {
    let item: syn::ItemFn = syn::parse_str(&format!("fn f({params}) {{}}")).expect("declared parameters are Rust");
    let types = item.sig.inputs.iter().map(|arg| match arg {
        syn::FnArg::Typed(t) => &t.ty,
        syn::FnArg::Receiver(_) => unreachable!("generated functions take no self"),
    });
    quote!(fn(#(#types),*))
}
