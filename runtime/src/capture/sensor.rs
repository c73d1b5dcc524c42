//! The hands' force/torque sensors: the contact wrench plus white Gaussian
//! noise, optionally through a first-order low-pass filter.
//!
//! At a controller sample k the sensor draws the noise n_k (held until the
//! next sample) and, with a filter of cut-off f_c, updates its output
//!
//! ```text
//! y_k = y_{k-1} + a (w_k + n_k - y_{k-1}),   a = 1 - exp(-2 pi f_c dt)
//! ```
//!
//! (the exact zero-order-hold discretisation of 1/(1 + s/(2 pi f_c)); y
//! starts at the first reading). The controller reads y_k, or w + n_k
//! without a filter (w the true wrench at the evaluation: in continuous
//! mode the noise is held between samples, the contact wrench is not).
//!
//! Why a filter: the impedance law cancels the measured wrench through the
//! arm (the -Jh*^T Fh of eq. 38), so sensor noise becomes a real torque on
//! the hand, whose own inertia about its roll axis is tiny (0.012 kg m^2 on
//! `two_arm_6dof`): 0.005 N m of white torque noise at 1 kHz shakes a
//! captured 100 kg target at about 0.05 deg/s, half the success threshold,
//! in sampled and continuous mode alike. A 100 Hz filter removes most of
//! it and leaves the grasp stable.
//!
//! The noise comes from a ChaCha8 generator seeded by the scenario
//! (`sensors.force.noise_seed`), normals by the ziggurat method
//! (`rand_distr::StandardNormal`: one 64-bit draw per number but for 1 %
//! of them, no logarithm or sine; a fifth of the cost of Box-Muller, which
//! took 6 % of a study's time), so a run is reproducible and
//! allocation-free. The crate's version is pinned and a test checks the
//! first draws value by value: a change of the stream is a change of
//! [`RANDOM_STREAMS`](crate::study::summary::RANDOM_STREAMS).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Noise levels and seed of the force/torque sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSpec {
    /// Standard deviation of each force component, N.
    pub force_noise_std: f64,
    /// Standard deviation of each torque component, N m.
    pub torque_noise_std: f64,
    /// Seed of the noise generator.
    pub noise_seed: u64,
    /// Cut-off of the first-order low-pass filter, Hz (`None`: no filter).
    pub filter_hz: Option<f64>,
}

impl Default for SensorSpec {
    fn default() -> Self {
        SensorSpec {
            force_noise_std: 0.0,
            torque_noise_std: 0.0,
            noise_seed: 0,
            filter_hz: None,
        }
    }
}

/// The sensors of every hand, with the noise of the current sample.
#[derive(Debug, Clone)]
pub struct ForceSensors {
    spec: SensorSpec,
    rng: ChaCha8Rng,
    noise: Vec<[f64; 6]>,
    /// The filter's output y, once it has started.
    filtered: Option<Vec<[f64; 6]>>,
}

impl ForceSensors {
    /// Sensors for `arms` hands.
    pub fn new(spec: SensorSpec, arms: usize) -> Self {
        ForceSensors {
            spec,
            rng: ChaCha8Rng::seed_from_u64(spec.noise_seed),
            noise: vec![[0.0; 6]; arms],
            filtered: spec.filter_hz.map(|_| Vec::with_capacity(arms)),
        }
    }

    /// A sample `dt` seconds after the previous one, of the true wrenches
    /// `wrenches`: new noise, and the filter advanced.
    pub fn sample(&mut self, dt: f64, wrenches: &[[f64; 6]]) {
        self.draw_noise();
        let (Some(y), Some(fc)) = (self.filtered.as_mut(), self.spec.filter_hz) else {
            return;
        };
        let a = 1.0 - (-std::f64::consts::TAU * fc * dt).exp();
        let noisy = wrenches.iter().zip(&self.noise);
        if y.is_empty() {
            y.extend(noisy.map(|(w, n)| std::array::from_fn(|i| w[i] + n[i])));
            return;
        }
        for (y, (w, n)) in y.iter_mut().zip(noisy) {
            for i in 0..6 {
                y[i] += a * (w[i] + n[i] - y[i]);
            }
        }
    }

    /// New noise (nothing when both levels are zero).
    fn draw_noise(&mut self) {
        let (f, t) = (self.spec.force_noise_std, self.spec.torque_noise_std);
        if f == 0.0 && t == 0.0 {
            return;
        }
        for hand in self.noise.iter_mut() {
            for (i, n) in hand.iter_mut().enumerate() {
                let z: f64 = self.rng.sample(StandardNormal);
                *n = if i < 3 { f } else { t } * z;
            }
        }
    }

    /// What the controller reads, given the true wrenches in `measured`:
    /// the filter's output, or the wrenches plus the current noise.
    pub fn read(&self, measured: &mut [[f64; 6]]) {
        match &self.filtered {
            Some(y) if !y.is_empty() => measured.copy_from_slice(y),
            _ => {
                for (m, n) in measured.iter_mut().zip(&self.noise) {
                    m.iter_mut().zip(n).for_each(|(m, n)| *m += n);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_has_the_requested_spread_and_is_reproducible() {
        let spec = SensorSpec {
            force_noise_std: 0.5,
            torque_noise_std: 0.05,
            noise_seed: 7,
            filter_hz: None,
        };
        let (mut a, mut b) = (ForceSensors::new(spec, 2), ForceSensors::new(spec, 2));
        let (mut sum, mut sum2, n) = ([0.0; 2], [0.0; 2], 20000);
        let mut cross = 0.0;
        for _ in 0..n {
            a.sample(1e-3, &[[0.0; 6]; 2]);
            b.sample(1e-3, &[[0.0; 6]; 2]);
            let mut m = [[0.0; 6]; 2];
            a.read(&mut m);
            assert_eq!(a.noise, b.noise);
            cross += m[1][0] * m[1][1];
            for (k, i) in [(0, 1), (1, 4)] {
                sum[k] += m[1][i];
                sum2[k] += m[1][i] * m[1][i];
            }
        }
        for (k, std) in [(0, 0.5), (1, 0.05)] {
            let mean = sum[k] / n as f64;
            let s = (sum2[k] / n as f64 - mean * mean).sqrt();
            assert!(
                mean.abs() < 4.0 * std / (n as f64).sqrt() && (s / std - 1.0).abs() < 0.03,
                "{mean} {s}"
            );
        }
        // Consecutive numbers are uncorrelated.
        assert!((cross / n as f64).abs() < 4.0 * 0.25 / (n as f64).sqrt(), "{cross}");
    }

    /// The bits of [`the_noise_stream_is_the_pinned_one`]'s six numbers.
    const PINNED: [u64; 6] = [
        13828531185899078648,
        13832281233570148842,
        4606189041984632059,
        4600152823250281325,
        4599076101661603105,
        13827401813913198624,
    ];

    /// The first draws of seed 7, value by value: a new `rand_distr` or
    /// `rand_chacha` that changes them changes every noisy run's row, and
    /// must come with a new [`RANDOM_STREAMS`](crate::study::summary::RANDOM_STREAMS).
    #[test]
    fn the_noise_stream_is_the_pinned_one() {
        let spec = SensorSpec {
            force_noise_std: 1.0,
            torque_noise_std: 1.0,
            noise_seed: 7,
            filter_hz: None,
        };
        let mut s = ForceSensors::new(spec, 1);
        s.sample(1e-3, &[[0.0; 6]]);
        let bits = s.noise[0].map(f64::to_bits);
        assert_eq!(bits, PINNED, "{:?}", s.noise[0]);
    }

    /// The filter's step response is 1 - exp(-2 pi fc t) at the samples.
    #[test]
    fn the_filter_is_a_first_order_lag() {
        let spec = SensorSpec {
            filter_hz: Some(50.0),
            ..SensorSpec::default()
        };
        let mut s = ForceSensors::new(spec, 1);
        s.sample(1e-3, &[[0.0; 6]]);
        let step = [[1.0, 0.0, 0.0, 0.0, 0.0, 2.0]];
        for k in 1..=20 {
            s.sample(1e-3, &step);
            let mut m = step;
            s.read(&mut m);
            let want = 1.0 - (-std::f64::consts::TAU * 50.0 * k as f64 * 1e-3).exp();
            assert!((m[0][0] - want).abs() < 1e-12 && (m[0][5] - 2.0 * want).abs() < 1e-12);
        }
    }
}
