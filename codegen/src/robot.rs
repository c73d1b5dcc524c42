//! The generated functions of one robot.
//!
//! The runtime's algorithms run once over [`Sym`] into one graph, so every
//! function shares the kinematics nodes; each function then emits only what
//! its outputs reach. M is the recorded composite-rigid-body algorithm in
//! body coordinates ([`Crba`]: 818 flops for two 6-joint arms, against 1968
//! for the explicit model's base-frame composites, which the tests compare
//! it with). dM/dq_k is the symbolic derivative of that M (not the runtime's
//! analytic formula: the tests compare the two), one function per arm
//! because dM/dq_k of a joint of arm a depends only on arm a's joints. C is
//! the recorded recursive Newton-Euler bias, the cheapest route to the
//! explicit model's C. `forward_dynamics` and `stage` factor the recorded M
//! along the tree in the same graph, so M need not be stored between.
//!
//! The functions declared with a lane version are emitted a second time
//! from the same graph over `Lanes<N>` ([`Number::Lanes`]).

use proc_macro2::{Ident, Span, TokenStream};
use quote::quote;
use spacearm_core::dynamics::crba::Crba;
use spacearm_core::dynamics::jacobian::{tip_bias_acceleration, tip_jacobian};
use spacearm_core::dynamics::kinematics::Kinematics;
use spacearm_core::dynamics::rnea::Rnea;
use spacearm_core::dynamics::tree_factorization::{ROOT, factor_in_place, solve_in_place, velocity_parents};
use spacearm_core::{Model, Scalar};

use crate::declarations::declaration;
use crate::emit::{Emitted, Function, Number, OpCounts, StoreBlock, emit};
use crate::expr::{Graph, Id, Recording, Sym};

/// The recorded quantities of one robot, as graph nodes.
struct Recorded {
    graph: Graph,
    /// M, column-major.
    m: Vec<Id>,
    /// The L^T D L factors of M at `factor_pattern` (unrolled tree factorisation).
    factors: Vec<Id>,
    /// eta' = M^-1 (force - C), solved with `factors`.
    acc: Vec<Id>,
    /// dM/dq_k, column-major, per joint.
    dm: Vec<Vec<Id>>,
    /// C.
    c: Vec<Id>,
    /// Per arm: Jb (36, column-major), Jm (6 n_arm, column-major).
    jac: Vec<(Vec<Id>, Vec<Id>)>,
    /// Per arm: tip rotation (row-major 9) and origin (3).
    poses: Vec<(Vec<Id>, Vec<Id>)>,
    /// Per arm: Jdot eta (6).
    bias_acc: Vec<Vec<Id>>,
}

fn ids(v: &[Sym]) -> Vec<Id> {
    v.iter().map(|s| s.0).collect()
}

fn record(model: &Model) -> Recorded {
    let (n, nv) = (model.dof(), model.nv());
    let rec = Recording::start();
    let q: Vec<Sym> = (0..n as u32).map(|k| rec.var(k)).collect();
    let eta: Vec<Sym> = (0..nv as u32).map(|k| rec.var(n as u32 + k)).collect();
    let mut kin = Kinematics::new(model);
    kin.update(model, &q);
    let mut m = vec![Sym::zero(); nv * nv];
    Crba::new(model).mass_matrix(model, &q, &mut m);
    let parent = velocity_parents(model);
    let mut h = m.clone();
    factor_in_place(&parent, &mut h);
    let factors = factor_pattern(&parent).iter().map(|&i| h[i].0).collect();
    let m = ids(&m);
    let dm = (0..n as u32)
        .map(|k| rec.with_graph(|g| g.derivatives(&m, k)))
        .collect();
    let mut c = vec![Sym::zero(); nv];
    Rnea::new(model).bias(model, &q, &eta, &mut c);
    let mut acc: Vec<Sym> = c
        .iter()
        .enumerate()
        .map(|(i, ci)| rec.var((n + nv + i) as u32) - *ci)
        .collect();
    solve_in_place(&parent, &h, &mut acc);
    let mut jac = Vec::new();
    let mut poses = Vec::new();
    let mut bias_acc = Vec::new();
    for (a, arm) in model.arms.iter().enumerate() {
        let mut jb = vec![Sym::zero(); 36];
        let mut jm = vec![Sym::zero(); 6 * arm.joints.len()];
        tip_jacobian(model, &kin, a, &mut jb, &mut jm);
        jac.push((ids(&jb), ids(&jm)));
        let pose = kin.tip_pose(model, a);
        poses.push((ids(pose.rotation.as_flattened()), ids(&pose.origin)));
        bias_acc.push(ids(&tip_bias_acceleration(model, &kin, a, &eta)));
    }
    Recorded {
        graph: rec.finish(),
        m,
        factors,
        acc: ids(&acc),
        dm,
        c: ids(&c),
        jac,
        poses,
        bias_acc,
    }
}

/// The function of [`DECLARATIONS`](crate::declarations::DECLARATIONS)
/// called `name` (for arm `a`, described as `which`, if it is one per arm)
/// over `number`, with its checks and outputs.
fn declared(
    name: &str,
    arm: Option<(usize, &str)>,
    number: Number,
    checks: TokenStream,
    outputs: Vec<StoreBlock>,
) -> Function {
    let d = declaration(name);
    let (name, doc) = match arm {
        Some((a, which)) => (format!("{name}_{a}"), format!("{} This one: {which}.", d.doc)),
        None => (name.to_string(), d.doc.to_string()),
    };
    let params = match number {
        Number::F64 => d.params(),
        Number::Lanes => d
            .lane_params()
            .expect("only functions declared with lanes are emitted over lanes"),
    };
    Function {
        name: ident(&name),
        doc,
        number,
        params,
        checks,
        outputs,
    }
}

/// The numbers a declared function is emitted over: `f64`, and lanes if it
/// declares a lane version.
fn numbers(name: &str) -> impl Iterator<Item = Number> {
    let lanes = declaration(name).lanes.is_some();
    [Number::F64].into_iter().chain(lanes.then_some(Number::Lanes))
}

fn ident(s: &str) -> Ident {
    Ident::new(s, Span::call_site())
}

fn index(i: usize) -> TokenStream {
    let lit = proc_macro2::Literal::usize_unsuffixed(i);
    quote!(#lit)
}

/// How a symmetric matrix's structural zeros are written.
#[derive(Clone, Copy, PartialEq)]
enum Zeros {
    /// One store each (for a mostly non-zero matrix such as M).
    Stored,
    /// Skipped: the caller zeroes the whole matrix first (for a mostly zero
    /// matrix such as dM/dq_k).
    Filled,
}

/// Stores of a symmetric column-major matrix from its upper triangle.
fn symmetric_stores(graph: &Graph, nv: usize, ids: &[Id], zeros: Zeros) -> Vec<(TokenStream, Id)> {
    let mut stores = Vec::new();
    for j in 0..nv {
        for i in 0..=j {
            let id = ids[i + j * nv];
            if zeros == Zeros::Filled && graph.constant_value(id) == Some(0.0) {
                continue;
            }
            let (a, b) = (index(i + j * nv), index(j + i * nv));
            stores.push((quote!([#a]), id));
            if i != j {
                stores.push((quote!([#b]), id));
            }
        }
    }
    stores
}

/// Stores of a dense slice.
fn dense_stores(ids: &[Id]) -> Vec<(TokenStream, Id)> {
    ids.iter()
        .enumerate()
        .map(|(i, id)| {
            let i = index(i);
            (quote!([#i]), *id)
        })
        .collect()
}

/// `let [name0, name1, ..] = &mut container[..]` for a slice whose length
/// `n` is checked above: each element a `&mut` of its own, so that the
/// stores into all of them can be bound at once.
fn split(container: &TokenStream, name: &str, n: usize) -> (TokenStream, Vec<Ident>) {
    let names: Vec<Ident> = (0..n).map(|i| ident(&format!("{name}{i}"))).collect();
    let split = quote!(let [#(#names),*] = &mut #container[..] else { unreachable!("the length is checked above") };);
    (split, names)
}

/// Indices `k + i nv` of the entries the tree factorisation reads and
/// writes: the diagonal and (k, i) for every ancestor i of k.
fn factor_pattern(parent: &[usize]) -> Vec<usize> {
    let nv = parent.len();
    let mut idx = Vec::new();
    for k in 0..nv {
        idx.push(k + k * nv);
        let mut i = parent[k];
        while i != ROOT {
            idx.push(k + i * nv);
            i = parent[i];
        }
    }
    idx
}

/// The unrolled L^T D L factorisation of M along the tree, and its solve,
/// over every number they are declared for.
fn factorization_functions(model: &Model) -> Vec<GeneratedFunction> {
    let parent = velocity_parents(model);
    let nv = parent.len();
    let pattern = factor_pattern(&parent);
    let rec = Recording::start();
    let mut h = vec![Sym::zero(); nv * nv];
    for &i in &pattern {
        h[i] = rec.var(i as u32);
    }
    factor_in_place(&parent, &mut h);
    let factors: Vec<Id> = pattern.iter().map(|&i| h[i].0).collect();
    let l: Vec<Sym> = (0..nv * nv).map(|i| rec.var(i as u32)).collect();
    let mut x: Vec<Sym> = (0..nv).map(|i| rec.var((nv * nv + i) as u32)).collect();
    solve_in_place(&parent, &l, &mut x);
    let graph = rec.finish();
    let nn = index(nv * nv);
    let nvt = index(nv);
    let from_m = |k: u32| {
        let i = index(k as usize);
        quote!(m[#i])
    };
    let from_l = move |k: u32| {
        let k = k as usize;
        if k < nv * nv {
            let i = index(k);
            quote!(l[#i])
        } else {
            let i = index(k - nv * nv);
            quote!(b[#i])
        }
    };
    let stores = |ids: &[Id], at: &[usize]| -> Vec<(TokenStream, Id)> {
        ids.iter()
            .zip(at)
            .map(|(id, &i)| {
                let i = index(i);
                (quote!([#i]), *id)
            })
            .collect()
    };
    let factor = |number| {
        declared(
            "factor_mass_matrix",
            None,
            number,
            quote!(assert_eq!(m.len(), #nn); assert_eq!(l.len(), #nn);),
            vec![StoreBlock::slice(quote!(l), nv * nv, stores(&factors, &pattern))],
        )
    };
    let x_ids: Vec<Id> = x.iter().map(|s| s.0).collect();
    let solve = |number: Number| {
        let ty = number.ty();
        declared(
            "solve_mass_matrix",
            None,
            number,
            quote!(assert_eq!(l.len(), #nn); let b: [#ty; #nvt] = (&*x).try_into().expect("x has nv values");),
            vec![StoreBlock::slice(
                quote!(x),
                nv,
                stores(&x_ids, &(0..nv).collect::<Vec<_>>()),
            )],
        )
    };
    let mut out = Vec::new();
    for (name, make, var) in [
        ("factor_mass_matrix", &factor as MakeFn, &from_m as VarFn),
        ("solve_mass_matrix", &solve as MakeFn, &from_l as VarFn),
    ] {
        for number in numbers(name) {
            out.push(GeneratedFunction::emit(&graph, &make(number), var));
        }
    }
    out
}

/// Builds a declared function over a number.
type MakeFn<'a> = &'a dyn Fn(Number) -> Function;

type VarFn<'a> = &'a dyn Fn(u32) -> TokenStream;

/// One generated function with its name and operation counts.
pub struct GeneratedFunction {
    pub name: String,
    pub number: Number,
    pub ops: OpCounts,
    pub tokens: TokenStream,
}

impl GeneratedFunction {
    fn emit(graph: &Graph, f: &Function, var: VarFn) -> Self {
        let Emitted { tokens, ops } = emit(graph, f, var);
        GeneratedFunction {
            name: f.name.to_string(),
            number: f.number,
            ops,
            tokens,
        }
    }
}

/// Every generated function of `model`, in declaration order, each over
/// `f64` and, if it has a lane version, then over lanes.
pub fn functions(model: &Model) -> Vec<GeneratedFunction> {
    let r = record(model);
    let n = model.dof();
    let nv = model.nv();
    let var = move |k: u32| {
        let k = k as usize;
        if k < n {
            let i = index(k);
            quote!(q[#i])
        } else if k < n + nv {
            let i = index(k - n);
            quote!(eta[#i])
        } else {
            let i = index(k - n - nv);
            quote!(force[#i])
        }
    };
    let nq = index(n);
    let nvt = index(nv);
    let nn = index(nv * nv);
    let q_check = quote!(assert_eq!(q.len(), #nq, "q has {} joints", #nq););
    let eta_check = quote!(assert_eq!(eta.len(), #nvt, "eta has 6 + {} values", #nq););
    let mut out = Vec::new();
    let mut push = |name: &str, make: MakeFn| {
        for number in numbers(name) {
            out.push(GeneratedFunction::emit(&r.graph, &make(number), &var));
        }
    };
    push("mass_matrix", &|number| {
        declared(
            "mass_matrix",
            None,
            number,
            quote!(#q_check assert_eq!(m.len(), #nn);),
            vec![StoreBlock::slice(
                quote!(m),
                nv * nv,
                symmetric_stores(&r.graph, nv, &r.m, Zeros::Stored),
            )],
        )
    });
    for (a, arm) in model.arms.iter().enumerate() {
        let (split_dm, dm) = split(&quote!(dm), "dm", arm.joints.len());
        let blocks = || {
            arm.joints
                .clone()
                .zip(&dm)
                .map(|(k, dm)| StoreBlock {
                    zeroed: true,
                    ..StoreBlock::slice(
                        quote!(#dm.as_mut_slice()),
                        nv * nv,
                        symmetric_stores(&r.graph, nv, &r.dm[k], Zeros::Filled),
                    )
                })
                .collect()
        };
        let count = index(arm.joints.len());
        let which = format!("arm `{}`: q[{}..{}]", arm.name, arm.joints.start, arm.joints.end);
        push("mass_matrix_derivatives", &|number| {
            declared(
                "mass_matrix_derivatives",
                Some((a, &which)),
                number,
                quote!(#q_check assert_eq!(dm.len(), #count); #split_dm),
                blocks(),
            )
        });
    }
    push("bias", &|number| {
        declared(
            "bias",
            None,
            number,
            quote!(#q_check #eta_check assert_eq!(c.len(), #nvt);),
            vec![StoreBlock::slice(quote!(c), nv, dense_stores(&r.c))],
        )
    });
    let arms = index(model.arms.len());
    let (split_jac, jac) = split(&quote!(jac), "jac", model.arms.len());
    push("tip_jacobians", &|number| {
        declared(
            "tip_jacobians",
            None,
            number,
            quote!(#q_check assert_eq!(jac.len(), #arms); #split_jac),
            jacobian_blocks(&r, &jac),
        )
    });
    let (split_poses, poses) = split(&quote!(poses), "pose", model.arms.len());
    push("tip_poses", &|number| {
        declared(
            "tip_poses",
            None,
            number,
            quote!(#q_check assert_eq!(poses.len(), #arms); #split_poses),
            pose_blocks(&r, &poses),
        )
    });
    let (split_acc, acc) = split(&quote!(acc), "acc", model.arms.len());
    let acc_blocks = || {
        r.bias_acc
            .iter()
            .zip(&acc)
            .map(|(ids, acc)| StoreBlock::place(quote!(#acc), dense_stores(ids)))
            .collect()
    };
    push("tip_bias_accelerations", &|number| {
        declared(
            "tip_bias_accelerations",
            None,
            number,
            quote!(#q_check #eta_check assert_eq!(acc.len(), #arms); #split_acc),
            acc_blocks(),
        )
    });
    push("stage", &|number| {
        stage_function(model, &r, number, &q_check, &eta_check)
    });
    let pattern = factor_pattern(&velocity_parents(model));
    push("forward_dynamics", &|number| {
        declared(
            "forward_dynamics",
            None,
            number,
            quote!(#q_check #eta_check assert_eq!(force.len(), #nvt); assert_eq!(acc.len(), #nvt);),
            vec![
                factor_block(&r, &pattern, quote!(l), nv * nv),
                StoreBlock::slice(quote!(acc), nv, dense_stores(&r.acc)),
            ],
        )
    });
    out.extend(factorization_functions(model));
    out
}

/// The fused stage function: M, its factors, C, the tip Jacobians and the
/// tip poses in one pass over the shared graph (one sin/cos call, the
/// kinematics once). Its output is a `StageOut` over `f64` and a
/// `LaneStage` over lanes, which spell the factor buffer differently.
fn stage_function(
    model: &Model,
    r: &Recorded,
    number: Number,
    q_check: &TokenStream,
    eta_check: &TokenStream,
) -> Function {
    let nv = model.nv();
    let arms = index(model.arms.len());
    let pattern = factor_pattern(&velocity_parents(model));
    let factors = match number {
        Number::F64 => quote!(out.factors.factors_mut()),
        Number::Lanes => quote!(out.factors.as_mut_slice()),
    };
    let mut outputs = vec![
        StoreBlock::slice(
            quote!(out.m.as_mut_slice()),
            nv * nv,
            symmetric_stores(&r.graph, nv, &r.m, Zeros::Stored),
        ),
        factor_block(r, &pattern, factors, nv * nv),
        StoreBlock::slice(quote!(out.c.as_mut_slice()), nv, dense_stores(&r.c)),
    ];
    let (split_jac, jac) = split(&quote!(out.jacobians), "jac", model.arms.len());
    let (split_poses, poses) = split(&quote!(out.tip_poses), "pose", model.arms.len());
    outputs.extend(jacobian_blocks(r, &jac));
    outputs.extend(pose_blocks(r, &poses));
    declared(
        "stage",
        None,
        number,
        quote!(
            #q_check #eta_check
            assert_eq!(out.jacobians.len(), #arms); assert_eq!(out.tip_poses.len(), #arms);
            #split_jac #split_poses
        ),
        outputs,
    )
}

/// Stores of the tree factors at `pattern` into the slice `target` of
/// `len` values.
fn factor_block(r: &Recorded, pattern: &[usize], target: TokenStream, len: usize) -> StoreBlock {
    let stores = r
        .factors
        .iter()
        .zip(pattern)
        .map(|(id, &i)| {
            let i = index(i);
            (quote!([#i]), *id)
        })
        .collect();
    StoreBlock::slice(target, len, stores)
}

/// Stores of Jb and Jm of every arm into its `TipJacobian`, `jac[a]`.
fn jacobian_blocks(r: &Recorded, jac: &[Ident]) -> Vec<StoreBlock> {
    r.jac
        .iter()
        .zip(jac)
        .flat_map(|((jb, jm), jac)| {
            [
                StoreBlock::slice(quote!(#jac.base.as_mut_slice()), jb.len(), dense_stores(jb)),
                StoreBlock::slice(quote!(#jac.joints.as_mut_slice()), jm.len(), dense_stores(jm)),
            ]
        })
        .collect()
}

/// Stores of every tip pose into its `Pose`, `poses[a]`.
fn pose_blocks(r: &Recorded, poses: &[Ident]) -> Vec<StoreBlock> {
    r.poses
        .iter()
        .zip(poses)
        .map(|((rot, origin), pose)| {
            let mut stores = Vec::new();
            for (i, id) in rot.iter().enumerate() {
                let (row, col) = (index(i / 3), index(i % 3));
                stores.push((quote!(.rotation[#row][#col]), *id));
            }
            for (i, id) in origin.iter().enumerate() {
                let i = index(i);
                stores.push((quote!(.origin[#i]), *id));
            }
            StoreBlock::place(quote!(#pose), stores)
        })
        .collect()
}
