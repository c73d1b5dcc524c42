//! The classical fixed-step fourth-order Runge-Kutta method on flat state
//! vectors, with preallocated stage buffers:
//!
//! ```text
//! k1 = f(t, y)            k2 = f(t + h/2, y + h/2 k1)
//! k3 = f(t + h/2, y + h/2 k2)   k4 = f(t + h, y + h k3)
//! y(t + h) = y + h/6 (k1 + 2 k2 + 2 k3 + k4)
//! ```
//!
//! A step can be split: the caller evaluates k1 itself (the simulator does,
//! to sample the controller and log at the step's start from the same
//! evaluation) and [`Rk4::complete`] does the rest. A caller that evaluates
//! the stages itself (the simulator, to batch the dynamics of several runs
//! on SIMD lanes) walks them with [`Rk4::prepare`], [`Rk4::stage`] and
//! [`Rk4::finish`], the code [`Rk4::complete`] runs.

use std::ops::Range;

use super::rates;

/// A system y' = f(t, y).
pub trait OdeSystem {
    /// Why an evaluation failed.
    type Error;

    /// Writes f(t, y) into `dy`.
    fn rate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error>;
}

/// RK4 stage buffers for a state of fixed length.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Rk4 {
    /// Buffers for states of length `len`.
    pub fn new(len: usize) -> Self {
        Rk4 {
            k1: vec![0.0; len],
            k2: vec![0.0; len],
            k3: vec![0.0; len],
            k4: vec![0.0; len],
            stage: vec![0.0; len],
        }
    }

    /// Where the caller of [`Rk4::complete`] puts k1 = f(t, y).
    pub fn first_stage_mut(&mut self) -> &mut [f64] {
        &mut self.k1
    }

    /// One full step from (t, y).
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, y: &mut [f64]) -> Result<(), S::Error> {
        sys.rate(t, y, &mut self.k1)?;
        self.complete(sys, t, h, y)
    }

    /// Completes a step whose k1 is already in [`Rk4::first_stage_mut`].
    pub fn complete<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        y: &mut [f64],
    ) -> Result<(), S::Error> {
        for i in 1..Self::STAGES {
            self.prepare(i, h, y);
            let (point, rate) = self.stage(i, y);
            sys.rate(t + Self::offset(i, h), point, rate)?;
        }
        self.finish(h, y);
        Ok(())
    }

    /// Stages of a step.
    pub const STAGES: usize = 4;

    /// Time of stage `i` from the step's start: 0, h/2, h/2, h.
    pub fn offset(i: usize, h: f64) -> f64 {
        if i == Self::STAGES - 1 {
            h
        } else if i > 0 {
            0.5 * h
        } else {
            0.0
        }
    }

    /// Writes the state of stage `i` >= 1 (y + h/2 k1, y + h/2 k2, y + h k3)
    /// into the stage buffer; stage 0 is y itself.
    pub fn prepare(&mut self, i: usize, h: f64, y: &[f64]) {
        self.prepare_part(i, h, y, 0..y.len());
    }

    /// [`prepare`](Self::prepare) of the entries `part` alone (a caller in
    /// lockstep integrates the others).
    pub fn prepare_part(&mut self, i: usize, h: f64, y: &[f64], part: Range<usize>) {
        let (a, k) = match i {
            1 => (0.5 * h, &self.k1),
            2 => (0.5 * h, &self.k2),
            3 => (h, &self.k3),
            _ => return,
        };
        rates::axpy(&mut self.stage[part.clone()], &y[part.clone()], a, &k[part]);
    }

    /// The state of stage `i` (y for stage 0, else the prepared buffer) and
    /// where its rate k_(i+1) goes.
    pub fn stage<'a>(&'a mut self, i: usize, y: &'a [f64]) -> (&'a [f64], &'a mut [f64]) {
        let k = match i {
            0 => &mut self.k1,
            1 => &mut self.k2,
            2 => &mut self.k3,
            _ => &mut self.k4,
        };
        (if i == 0 { y } else { &self.stage }, k)
    }

    /// The state of stage `i` alone.
    pub fn point<'a>(&'a self, i: usize, y: &'a [f64]) -> &'a [f64] {
        if i == 0 { y } else { &self.stage }
    }

    /// y += h/6 (k1 + 2 k2 + 2 k3 + k4), once every stage's rate is in.
    pub fn finish(&mut self, h: f64, y: &mut [f64]) {
        self.finish_part(h, y, 0..y.len());
    }

    /// [`finish`](Self::finish) of the entries `part` alone.
    pub fn finish_part(&mut self, h: f64, y: &mut [f64], part: Range<usize>) {
        let k = [&self.k1, &self.k2, &self.k3, &self.k4].map(|k| &k[part.clone()]);
        rates::advance(&mut y[part], h / 6.0, k);
    }

    /// The stage rates k1..k4, to read and write (a caller in lockstep
    /// that integrates part of the state keeps its rates here when the run
    /// leaves its lanes).
    pub fn rates_mut(&mut self) -> [&mut [f64]; 4] {
        [&mut self.k1, &mut self.k2, &mut self.k3, &mut self.k4]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A harmonic oscillator x'' = -x.
    struct Oscillator;

    impl OdeSystem for Oscillator {
        type Error = ();
        fn rate(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), ()> {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        }
    }

    fn error_after_one_period(steps: usize) -> f64 {
        let h = 2.0 * std::f64::consts::PI / steps as f64;
        let mut y = [1.0, 0.0];
        let mut rk = Rk4::new(2);
        for i in 0..steps {
            rk.step(&mut Oscillator, i as f64 * h, h, &mut y).unwrap();
        }
        ((y[0] - 1.0).powi(2) + y[1].powi(2)).sqrt()
    }

    #[test]
    fn the_global_error_is_fourth_order() {
        let (e1, e2) = (error_after_one_period(100), error_after_one_period(200));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.1, "order {order}");
    }

    #[test]
    fn a_split_step_equals_a_full_step() {
        let (mut a, mut b) = ([0.3, -0.2], [0.3, -0.2]);
        let mut rk = Rk4::new(2);
        rk.step(&mut Oscillator, 0.0, 0.1, &mut a).unwrap();
        Oscillator.rate(0.0, &b, rk.first_stage_mut()).unwrap();
        rk.complete(&mut Oscillator, 0.0, 0.1, &mut b).unwrap();
        assert_eq!(a, b);
    }
}
