//! Drawing the parameters of one run.
//!
//! Run k of a study with seed S depends on (S, k) only: every parameter
//! draws from its own ChaCha8 generator, seeded with
//! splitmix64(splitmix64(S) ^ k) and set to the stream FNV-1a(parameter
//! name). So rows are bit-identical whatever the thread count, the shard or
//! the order the runs finish in, and adding, removing or changing one
//! parameter leaves the draws of the others unchanged (common random
//! numbers across variants of a study). The run's own seed (for sensor
//! noise and the like, written at `seed_path`) comes from the stream `run_seed`.
//!
//! Uniform numbers are the top 53 bits of one 64-bit output; normals are
//! Box-Muller (truncation by rejection). Both are written out here rather
//! than taken from a distributions crate, so that the draws stay the same
//! across dependency versions. (The sensor noise, a dozen normals per
//! step, takes the faster ziggurat of `rand_distr` instead, with the
//! crate's version pinned and its first draws checked value by value:
//! [`crate::capture::sensor`].)

use std::f64::consts::TAU;

use nalgebra::Vector3;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_yaml::Value;

use super::document::Edit;
use super::spec::{Apply, Distribution, Parameter, Study};

/// Most tries of the truncated normal (its bounds hold at least 0.1% of the mass).
const MAX_REJECTIONS: usize = 1_000_000;

/// The splitmix64 finaliser: a bijection of u64 that mixes all bits.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// 64-bit FNV-1a.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The generator of stream `stream` of run `run` of seed `seed`.
pub fn run_rng(seed: u64, run: usize, stream: &str) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(splitmix64(splitmix64(seed) ^ run as u64));
    rng.set_stream(fnv1a(stream.as_bytes()));
    rng
}

/// Uniform on [0, 1).
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Standard normal (Box-Muller, cosine branch).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - unit(rng);
    let u2 = unit(rng);
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// Two unit vectors completing `a` to an orthonormal basis.
fn perpendiculars(a: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if a.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u = a.cross(&helper).normalize();
    (u, a.cross(&u))
}

/// One draw: the values of the parameter's columns.
fn draw(d: &Distribution, rng: &mut ChaCha8Rng) -> Vec<f64> {
    match d {
        Distribution::Fixed(x) => vec![*x],
        Distribution::Uniform { min, max } => vec![(min + (max - min) * unit(rng)).min(*max)],
        Distribution::LogUniform { min, max } => {
            let (a, b) = (min.ln(), max.ln());
            vec![(a + (b - a) * unit(rng)).exp().clamp(*min, *max)]
        }
        Distribution::Normal { mean, std, min, max } => {
            let mut x = mean + std * standard_normal(rng);
            for _ in 0..MAX_REJECTIONS {
                if (*min..=*max).contains(&x) {
                    break;
                }
                x = mean + std * standard_normal(rng);
            }
            vec![x.clamp(*min, *max)]
        }
        Distribution::Choice(values) => {
            let i = ((unit(rng) * values.len() as f64) as usize).min(values.len() - 1);
            vec![values[i]]
        }
        Distribution::Cone { axis, max_angle } => {
            let cos = 1.0 - unit(rng) * (1.0 - max_angle.cos());
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            let phi = TAU * unit(rng);
            let (u, v) = perpendiculars(axis);
            let dir = (axis * cos + (u * phi.cos() + v * phi.sin()) * sin).normalize();
            vec![cos.clamp(-1.0, 1.0).acos().to_degrees(), dir.x, dir.y, dir.z]
        }
    }
}

/// The scenario change of one parameter's draw.
fn edit(p: &Parameter, values: &[f64]) -> Edit {
    let path = p.path.clone();
    match (&p.distribution, p.apply) {
        (Distribution::Cone { .. }, _) => Edit::SetList(path, values[1..].to_vec()),
        (_, Apply::Set) => Edit::Set(path, values[0]),
        (_, Apply::Scale) => Edit::Scale(path, values[0]),
        (_, Apply::Add) => Edit::Add(path, values[0]),
    }
}

/// The parameters of one run: its `runs.csv` columns (name, value), in the
/// study's order, and the scenario changes they stand for.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledParameters {
    run: usize,
    seed: u64,
    run_seed: u64,
    values: Vec<(String, f64)>,
    edits: Vec<Edit>,
    seed_edit: Option<Edit>,
}

impl SampledParameters {
    /// Parameters given directly (no scenario changes): for runners that
    /// read `values` themselves, and for tests.
    pub fn from_values(run: usize, seed: u64, values: Vec<(String, f64)>) -> Self {
        SampledParameters {
            run,
            seed,
            run_seed: run_rng(seed, run, "run_seed").next_u64(),
            values,
            edits: Vec::new(),
            seed_edit: None,
        }
    }

    /// The run index.
    pub fn run(&self) -> usize {
        self.run
    }

    /// The study's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The run's own seed, for randomness inside the run (sensor noise).
    pub fn run_seed(&self) -> u64 {
        self.run_seed
    }

    /// (column, value) pairs in the study's order.
    pub fn values(&self) -> &[(String, f64)] {
        &self.values
    }

    /// The value of column `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }

    /// One scenario change per parameter, in the study's order.
    pub fn edits(&self) -> &[Edit] {
        &self.edits
    }

    /// Applies the run's changes (and its seed, if the study has a
    /// `seed_path`) to a scenario tree.
    pub fn apply(&self, scenario: &mut Value) -> Result<(), String> {
        self.edits
            .iter()
            .chain(&self.seed_edit)
            .try_for_each(|e| e.apply(scenario))
    }
}

impl Study {
    /// The parameters of run `run` of seed `seed`.
    pub fn sample(&self, seed: u64, run: usize) -> SampledParameters {
        let mut values = Vec::new();
        let mut edits = Vec::new();
        for p in &self.parameters {
            let drawn = draw(&p.distribution, &mut run_rng(seed, run, &p.name));
            edits.push(edit(p, &drawn));
            values.extend(p.columns().into_iter().zip(drawn));
        }
        let run_seed = run_rng(seed, run, "run_seed").next_u64();
        SampledParameters {
            run,
            seed,
            run_seed,
            values,
            edits,
            seed_edit: self.seed_path.clone().map(|p| Edit::SetInteger(p, run_seed)),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    fn study(parameters: &str) -> Study {
        let text = format!(
            "name: s\nx: 1.0\nv: [0, 0, 1]\nm: [1.0, 2.0]\nstudy:\n  seed_path: noise.seed\n  parameters:\n{parameters}"
        );
        Study::from_text(&text, "s.yaml", Path::new(".")).unwrap()
    }

    fn column(s: &Study, name: &str, runs: usize) -> Vec<f64> {
        (0..runs).map(|k| s.sample(7, k).get(name).unwrap()).collect()
    }

    fn mean_std(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        (m, (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
    }

    #[test]
    fn runs_depend_on_seed_and_index_only() {
        let s = study("    x: {uniform: {min: 0, max: 1}}\n");
        assert_eq!(s.sample(1, 5), s.sample(1, 5));
        assert_ne!(s.sample(1, 5).get("x"), s.sample(1, 6).get("x"));
        assert_ne!(s.sample(1, 5).get("x"), s.sample(2, 5).get("x"));
        assert_ne!(s.sample(1, 0).get("x"), s.sample(0, 1).get("x"));
    }

    #[test]
    fn other_parameters_do_not_change_a_draw() {
        let a = study("    x: {uniform: {min: 0, max: 1}}\n");
        let b = study("    m: {apply: scale, normal: {mean: 1, std: 0.1}}\n    x: {uniform: {min: 0, max: 1}}\n");
        assert_eq!(column(&a, "x", 20), column(&b, "x", 20));
    }

    #[test]
    fn draws_follow_their_distributions() {
        let s = study(
            "    x: {uniform: {min: 2, max: 4}}\n    y: {log_uniform: {min: 0.01, max: 100}}\n    z: {normal: {mean: 1, std: 2}}\n    w: {normal: {mean: 0, std: 1, min: -0.5, max: 2}}\n    c: [1, 2, 3]\n",
        );
        let n = 20_000;
        let x = column(&s, "x", n);
        assert!(x.iter().all(|v| (2.0..4.0).contains(v)));
        let (m, sd) = mean_std(&x);
        assert!(
            (m - 3.0).abs() < 0.02 && (sd - 2.0 / 12f64.sqrt()).abs() < 0.01,
            "{m} {sd}"
        );
        let y: Vec<f64> = column(&s, "y", n).iter().map(|v| v.log10()).collect();
        let (m, _) = mean_std(&y);
        assert!(m.abs() < 0.05 && y.iter().all(|v| (-2.0..=2.0).contains(v)), "{m}");
        let (m, sd) = mean_std(&column(&s, "z", n));
        assert!((m - 1.0).abs() < 0.05 && (sd - 2.0).abs() < 0.05, "{m} {sd}");
        let w = column(&s, "w", n);
        assert!(w.iter().all(|v| (-0.5..=2.0).contains(v)));
        let c = column(&s, "c", 3000);
        for v in [1.0, 2.0, 3.0] {
            let share = c.iter().filter(|x| **x == v).count() as f64 / 3000.0;
            assert!((share - 1.0 / 3.0).abs() < 0.04, "{v}: {share}");
        }
    }

    #[test]
    fn cone_directions_are_unit_and_uniform_on_the_cap() {
        let s = study("    v: {cone: {axis: [1, 1, 0], max_angle_deg: 30}}\n");
        let axis = Vector3::new(1.0, 1.0, 0.0).normalize();
        let n = 20_000;
        let mut cos_sum = 0.0;
        for k in 0..n {
            let p = s.sample(3, k);
            let d = Vector3::new(p.get("v[0]").unwrap(), p.get("v[1]").unwrap(), p.get("v[2]").unwrap());
            assert!((d.norm() - 1.0).abs() < 1e-12);
            let angle = d.dot(&axis).clamp(-1.0, 1.0).acos().to_degrees();
            assert!(angle <= 30.0 + 1e-9);
            assert!((angle - p.get("v:angle_deg").unwrap()).abs() < 1e-6);
            cos_sum += d.dot(&axis);
        }
        // Uniform on the cap: cos is uniform on [cos 30deg, 1].
        let want = 0.5 * (1.0 + 30f64.to_radians().cos());
        assert!((cos_sum / n as f64 - want).abs() < 1e-3);
    }

    #[test]
    fn draws_are_applied_to_the_scenario() {
        let s = study(
            "    x: {apply: scale, fixed: 3}\n    m: {apply: add, fixed: 0.5}\n    v: {cone: {axis: [0, 0, 1], max_angle_deg: 0}}\n",
        );
        let p = s.sample(0, 4);
        let text = s.scenario_text(&p).unwrap();
        let v: Value = serde_yaml::from_str(&text).unwrap();
        assert_eq!(v["x"].as_u64(), Some(3));
        assert_eq!(v["m"], serde_yaml::from_str::<Value>("[1.5, 2.5]").unwrap());
        assert_eq!(v["v"], serde_yaml::from_str::<Value>("[0, 0, 1]").unwrap());
        assert_eq!(v["noise"]["seed"].as_u64(), Some(p.run_seed()));
        assert!(v.get("study").is_none());
    }
}
