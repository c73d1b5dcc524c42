use spacearm_core::nalgebra::{DMatrix, DVector};
use spacearm_core::{Dynamics, ForwardDynamics, Model, RobotDescription, TipJacobian};
use spacearm_generated::GeneratedDynamics;
use std::hint::black_box;
use std::time::Instant;

fn time(name: &str, mut f: impl FnMut(usize)) {
    if let Ok(only) = std::env::var("ONLY") {
        if only != name {
            return;
        }
        for i in 0..20_000_000 {
            f(i);
        }
        println!("{name} 2e7 calls");
        return;
    }
    let mut best = f64::MAX;
    for _ in 0..300 {
        let t = Instant::now();
        for i in 0..200 {
            f(i);
        }
        best = best.min(t.elapsed().as_secs_f64() / 200.0);
    }
    println!("{name:28} {:8.1} ns", best * 1e9);
}

fn main() {
    let path = std::env::args().nth(1).unwrap_or("robots/two_arm_6dof.yaml".into());
    let desc = RobotDescription::from_file(std::path::Path::new(&path)).unwrap();
    let model = Model::new(&desc);
    let (n, nv) = (model.dof(), model.nv());
    let mut g = GeneratedDynamics::new(&desc).unwrap();
    let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..8)
        .map(|s| {
            (
                (0..n).map(|k| ((s * 13 + k * 7) as f64 * 0.31).sin()).collect(),
                (0..nv).map(|k| ((s * 11 + k * 5) as f64 * 0.23).cos()).collect(),
                (0..nv).map(|k| ((s * 3 + k * 2) as f64 * 0.43).cos()).collect(),
            )
        })
        .collect();
    let mut m = DMatrix::zeros(nv, nv);
    let mut c = DVector::zeros(nv);
    let mut dm = vec![DMatrix::zeros(nv, nv); n];
    let mut jac = TipJacobian::for_model(&model);
    let mut fd = ForwardDynamics::for_model(&model);
    let mut acc = DVector::zeros(nv);
    time("mass_matrix", |i| {
        g.mass_matrix(black_box(&states[i % 8].0), &mut m);
        black_box(&mut m);
    });
    time("mass_matrix_derivatives", |i| {
        g.mass_matrix_derivatives(black_box(&states[i % 8].0), &mut dm);
        black_box(&mut dm);
    });
    time("bias", |i| {
        let s = &states[i % 8];
        g.bias(black_box(&s.0), black_box(&s.1), &mut c);
        black_box(&mut c);
    });
    time("tip_jacobians", |i| {
        g.tip_jacobians(black_box(&states[i % 8].0), &mut jac);
        black_box(&mut jac);
    });
    time("forward_dynamics", |i| {
        let s = &states[i % 8];
        fd.accelerations(&mut g, black_box(&s.0), black_box(&s.1), black_box(&s.2), &mut acc);
        black_box(&mut acc);
    });
    time("forward_in_parts", |i| {
        let s = &states[i % 8];
        fd.accelerations_in_parts(
            &mut g,
            black_box(&s.0),
            black_box(&s.1),
            black_box(&s.2),
            acc.as_mut_slice(),
        );
        black_box(&mut acc);
    });
    let mut factors = spacearm_core::dynamics::TreeFactorization::for_model(&model);
    let mut poses = vec![
        spacearm_core::dynamics::kinematics::Pose {
            rotation: [[0.0; 3]; 3],
            origin: [0.0; 3]
        };
        model.arms.len()
    ];
    time("stage", |i| {
        let s = &states[i % 8];
        let mut out = spacearm_core::dynamics::StageOut {
            m: &mut m,
            factors: &mut factors,
            c: &mut c,
            jacobians: &mut jac,
            tip_poses: &mut poses,
        };
        black_box(g.stage(black_box(&s.0), black_box(&s.1), &mut out));
    });
    time("stage_in_parts", |i| {
        let s = &states[i % 8];
        let mut out = spacearm_core::dynamics::StageOut {
            m: &mut m,
            factors: &mut factors,
            c: &mut c,
            jacobians: &mut jac,
            tip_poses: &mut poses,
        };
        black_box(spacearm_core::dynamics::stage_in_parts(
            &mut g,
            black_box(&s.0),
            black_box(&s.1),
            &mut out,
        ));
    });
    let mut x = vec![0.0; nv];
    time("solve_mass_matrix", |i| {
        x.copy_from_slice(&states[i % 8].2);
        g.solve_mass_matrix(fd.factors(), black_box(&mut x));
        black_box(&mut x);
    });
    let q: [f64; 12] = std::array::from_fn(|k| k as f64 * 0.3);
    time("sin_cos x12", |i| {
        black_box(spacearm_core::trig::sin_cos(black_box(q.map(|x| x + i as f64))));
    });
}
