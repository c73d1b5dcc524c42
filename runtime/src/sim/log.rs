//! Per-step output: a [`Sink`] receives one [`Sample`] every `decimation`
//! steps. [`Recorder`] keeps the samples in one preallocated buffer; `()` is
//! the sink that keeps nothing (Monte-Carlo runs that only need the outcome).

use std::ops::Range;

use nalgebra::Vector3;

use super::loads::{Environment, ExternalLoads};
use super::state::{StateLayout, StateView};
use crate::control::singularity::MIN_TRACKING_TOLERANCE;
use crate::control::{JointController, TipDeviation};
use crate::dynamics::momentum::Momentum;
use crate::snapshot::Snapshot;

/// The simulation at one logged instant.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Time, s.
    pub t: f64,
    /// The state.
    pub state: StateView<'a>,
    /// The robot evaluated at this state.
    pub snapshot: &'a Snapshot,
    /// Joint torques commanded by the controller (held until the next sample).
    pub tau: &'a [f64],
    /// External loads from the environment.
    pub loads: &'a ExternalLoads,
    /// The base actuator wrench Fb (base frame, base origin).
    pub base_actuator: &'a [f64; 6],
    /// Each tip's deviation from its impedance reference.
    pub deviations: &'a [TipDeviation],
    /// The joint controller at its last evaluation, if any.
    pub controller: Option<&'a dyn JointController>,
    /// Momentum of the robot, inertial components (angular about the inertial origin).
    pub momentum: Momentum,
    /// The environment (its states are in `state`).
    pub environment: &'a dyn Environment,
}

impl Sample<'_> {
    /// Smallest singular value of Jh* at the controller's last evaluation
    /// (computed on demand).
    pub fn min_singular_value(&self) -> Option<f64> {
        self.controller.and_then(|c| c.min_singular_value())
    }

    /// The smaller of `running` and this sample's sigma_min(Jh*), for a
    /// running minimum: the exact value is computed only if the controller's
    /// lower bound says it could lower `running` by more than
    /// [`MIN_TRACKING_TOLERANCE`] (relative).
    pub fn min_singular_value_below(&self, running: Option<f64>) -> Option<f64> {
        let candidate = match running {
            Some(m) => match self.controller.and_then(|c| c.min_singular_value_bound()) {
                Some(bound) if bound >= m * (1.0 - MIN_TRACKING_TOLERANCE) => None,
                _ => self.min_singular_value(),
            },
            None => self.min_singular_value(),
        };
        match (running, candidate.filter(|v| v.is_finite())) {
            (Some(m), Some(v)) => Some(m.min(v)),
            (m, v) => m.or(v),
        }
    }
}

/// Where samples go.
pub trait Sink {
    /// Takes one sample.
    fn record(&mut self, sample: &Sample<'_>);
}

impl Sink for () {
    fn record(&mut self, _sample: &Sample<'_>) {}
}

impl<S: Sink + ?Sized> Sink for &mut S {
    fn record(&mut self, sample: &Sample<'_>) {
        (**self).record(sample);
    }
}

/// A sink or none.
impl<S: Sink> Sink for Option<S> {
    fn record(&mut self, sample: &Sample<'_>) {
        if let Some(s) = self {
            s.record(sample);
        }
    }
}

/// Column ranges of a [`Recorder`] row.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowLayout {
    /// The state layout.
    pub state: StateLayout,
    /// Number of arms.
    pub arms: usize,
}

impl RowLayout {
    fn y(&self) -> Range<usize> {
        1..1 + self.state.len()
    }
    fn tau(&self) -> Range<usize> {
        let s = self.y().end;
        s..s + self.state.n
    }
    fn tips(&self) -> Range<usize> {
        let s = self.tau().end;
        s..s + 6 * self.arms
    }
    fn base(&self) -> Range<usize> {
        let s = self.tips().end;
        s..s + 6
    }
    fn actuator(&self) -> Range<usize> {
        let s = self.base().end;
        s..s + 6
    }
    fn deviations(&self) -> Range<usize> {
        let s = self.actuator().end;
        s..s + 6 * self.arms
    }
    fn sigma(&self) -> usize {
        self.deviations().end
    }
    fn momentum(&self) -> Range<usize> {
        let s = self.sigma() + 1;
        s..s + 6
    }
    /// Values per row.
    pub fn width(&self) -> usize {
        self.momentum().end
    }
}

/// Samples kept in memory, one flat row each; the buffer is reserved up
/// front (up to [`Recorder::MAX_RESERVED`] rows) so that recording does not
/// allocate.
#[derive(Debug, Clone)]
pub struct Recorder {
    layout: RowLayout,
    data: Vec<f64>,
}

impl Recorder {
    /// The most rows reserved up front; a longer log grows as it goes.
    pub const MAX_RESERVED: usize = 1 << 20;

    /// A recorder with room for `rows` samples (at most [`Self::MAX_RESERVED`]).
    pub fn new(state: StateLayout, arms: usize, rows: usize) -> Self {
        let layout = RowLayout { state, arms };
        let data = Vec::with_capacity(rows.min(Self::MAX_RESERVED) * layout.width());
        Recorder { layout, data }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.data.len() / self.layout.width()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Sample `i`.
    pub fn row(&self, i: usize) -> Row<'_> {
        let w = self.layout.width();
        Row {
            layout: &self.layout,
            data: &self.data[i * w..(i + 1) * w],
        }
    }

    /// All samples in time order.
    pub fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        (0..self.len()).map(|i| self.row(i))
    }
}

impl Sink for Recorder {
    fn record(&mut self, s: &Sample<'_>) {
        self.data.push(s.t);
        self.data.extend_from_slice(s.state.as_slice());
        self.data.extend(s.tau.iter().zip(&s.loads.joints).map(|(c, l)| c + l));
        for w in &s.loads.tips {
            self.data.extend_from_slice(w);
        }
        self.data.extend_from_slice(&s.loads.base);
        self.data.extend_from_slice(s.base_actuator);
        for d in s.deviations {
            self.data.extend_from_slice(&d.coordinates());
        }
        self.data.push(s.min_singular_value().unwrap_or(f64::NAN));
        self.data.extend_from_slice(s.momentum.linear.as_slice());
        self.data.extend_from_slice(s.momentum.angular.as_slice());
    }
}

/// One recorded sample.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    layout: &'a RowLayout,
    data: &'a [f64],
}

impl<'a> Row<'a> {
    /// Time, s.
    pub fn t(&self) -> f64 {
        self.data[0]
    }
    /// The state.
    pub fn state(&self) -> StateView<'a> {
        StateView::new(self.layout.state, &self.data[self.layout.y()])
    }
    /// Joint torques applied: the controller's plus the open-loop joint loads.
    pub fn tau(&self) -> &'a [f64] {
        &self.data[self.layout.tau()]
    }
    /// The external wrench `[f; n]` on tip `arm` (inertial).
    pub fn tip_wrench(&self, arm: usize) -> &'a [f64] {
        &self.data[self.layout.tips()][6 * arm..6 * arm + 6]
    }
    /// The external base wrench (base frame).
    pub fn base_load(&self) -> &'a [f64] {
        &self.data[self.layout.base()]
    }
    /// The base actuator wrench Fb (base frame).
    pub fn base_actuator(&self) -> &'a [f64] {
        &self.data[self.layout.actuator()]
    }
    /// Tip `arm`'s deviation [x - x_ref; phi] (inertial).
    pub fn deviation(&self, arm: usize) -> &'a [f64] {
        &self.data[self.layout.deviations()][6 * arm..6 * arm + 6]
    }
    /// Smallest singular value of Jh* (NaN without a controller).
    pub fn min_singular_value(&self) -> f64 {
        self.data[self.layout.sigma()]
    }
    /// Momentum of the robot, inertial.
    pub fn momentum(&self) -> Momentum {
        let m = &self.data[self.layout.momentum()];
        Momentum {
            linear: Vector3::new(m[0], m[1], m[2]),
            angular: Vector3::new(m[3], m[4], m[5]),
        }
    }
}
