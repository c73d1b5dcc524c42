//! The robot's states of the runs in lockstep (r0, the quaternion, q, eta
//! and the impulse), integrated on lanes: each lane's RK4 stage point, its
//! rates and its step's update are the scalar run's ([`crate::sim::rates`]
//! over [`Lanes<N>`]), each lane at its own stage. A run's states enter
//! the lanes when it takes a lane and go back into its [`Simulation`]
//! when it leaves (finished, failed, handed over), so that a run stays
//! self-contained.

use spacearm_core::lanes::{LaneCount, Lanes, SupportedLaneCount, as_arrays_mut, read_lane, write_lane};

use crate::sim::rates;
use crate::sim::{Simulation, StateLayout};

/// The robot's states, stage rates and stage point of N lanes, in the
/// layout of the state vector's robot part.
pub(super) struct LaneRobot<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    layout: StateLayout,
    y: Vec<Lanes<N>>,
    /// k1..k4.
    k: [Vec<Lanes<N>>; 4],
    /// The stage's state.
    point: Vec<Lanes<N>>,
    /// The stage of each lane's point, and its step (s).
    stage: [usize; N],
    step: [f64; N],
    /// One lane's eta, handed to its run.
    lane_eta: Vec<f64>,
}

impl<const N: usize> Default for LaneRobot<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn default() -> Self {
        LaneRobot {
            layout: StateLayout { n: 0, extra: 0 },
            y: Vec::new(),
            k: std::array::from_fn(|_| Vec::new()),
            point: Vec::new(),
            stage: [0; N],
            step: [0.0; N],
            lane_eta: Vec::new(),
        }
    }
}

impl<const N: usize> LaneRobot<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Takes the robot's states of `sim` into lane `i`; the run leaves
    /// them to the lanes ([`Simulation::set_robot_outside`]).
    pub(super) fn load(&mut self, i: usize, sim: &mut Simulation) {
        let n = sim.layout().n;
        if self.layout.n != n || self.y.is_empty() {
            self.layout = StateLayout { n, extra: 0 };
            let zeros = vec![Lanes::splat(0.0); self.layout.len()];
            (self.y, self.point) = (zeros.clone(), zeros.clone());
            self.k = std::array::from_fn(|_| zeros.clone());
            self.lane_eta = vec![0.0; n + 6];
        }
        let states = sim.robot_states();
        write_lane(&mut self.y, i, states.y);
        for (k, rates) in self.k.iter_mut().zip(&states.rates) {
            write_lane(k, i, rates);
        }
        sim.set_robot_outside(true);
    }

    /// Hands lane `i`'s robot states back to `sim`, which integrates them again.
    pub(super) fn store(&self, i: usize, sim: &mut Simulation) {
        let states = sim.robot_states();
        read_lane(&self.y, i, states.y);
        for (k, rates) in self.k.iter().zip(states.rates) {
            read_lane(k, i, rates);
        }
        sim.set_robot_outside(false);
    }

    /// Writes lane `i`'s y into `sim` (for a recorded stage's sample).
    pub(super) fn store_state(&self, i: usize, sim: &mut Simulation) {
        read_lane(&self.y, i, sim.robot_states().y);
    }

    /// The stage point of every lane from its stage and step
    /// ([`Simulation::stage_index`]; y at stage 0, y + h/2 k1, y + h/2 k2,
    /// y + h k3), as the scalar RK4 prepares it; a lane without a run
    /// (`None`) keeps its point.
    pub(super) fn prepare(&mut self, stages: [Option<(usize, f64)>; N]) {
        let mut a = [0.0; N];
        for (l, stage) in stages.iter().enumerate() {
            let Some((s, h)) = *stage else { continue };
            a[l] = if s == 3 { h } else { 0.5 * h };
            (self.stage[l], self.step[l]) = (s, h);
        }
        let masks = stage_masks(&self.stage, &stages.map(|s| s.is_some()));
        let a = Lanes::new(a);
        put(&mut self.point, masks[0], &self.y);
        for (k, &mask) in self.k.iter().zip(&masks[1..]) {
            if mask != 0 {
                for ((p, y), k) in self.point.iter_mut().zip(&self.y).zip(k) {
                    *p = Lanes::select(mask, rates::staged(*y, a, *k), *p);
                }
            }
        }
    }

    /// The stage of lane `i`'s point.
    pub(super) fn stage(&self, i: usize) -> usize {
        self.stage[i]
    }

    /// Copies lane `from`'s point into lane `to` (a lane without a run).
    pub(super) fn copy_point(&mut self, from: usize, to: usize) {
        for values in as_arrays_mut(&mut self.point) {
            values[to] = values[from];
        }
    }

    /// Per lane, whether every value of the stage point is finite.
    pub(super) fn point_finite(&self) -> [bool; N] {
        finite(&self.point)
    }

    /// q of the stage points.
    pub(super) fn q(&self) -> &[Lanes<N>] {
        &self.point[self.layout.q()]
    }

    /// eta of the stage points.
    pub(super) fn eta(&self) -> &[Lanes<N>] {
        &self.point[self.layout.eta()]
    }

    /// r0 of the stage points.
    pub(super) fn r0(&self) -> [Lanes<N>; 3] {
        self.point[StateLayout::R0].try_into().expect("3 entries")
    }

    /// The quaternions (w, x, y, z) of the stage points.
    pub(super) fn quaternion(&self) -> [Lanes<N>; 4] {
        self.point[StateLayout::QUAT].try_into().expect("4 entries")
    }

    /// Hands lane `i`'s base pose (r0, the quaternion) and eta at its
    /// stage point to `sim` ([`Simulation::begin_robot_point`]).
    pub(super) fn hand_point(&mut self, i: usize, sim: &mut Simulation) {
        let (mut r0, mut quat) = ([0.0; 3], [0.0; 4]);
        read_lane(&self.point[StateLayout::R0], i, &mut r0);
        read_lane(&self.point[StateLayout::QUAT], i, &mut quat);
        read_lane(&self.point[self.layout.eta()], i, &mut self.lane_eta);
        sim.begin_robot_point(&r0, &quat, &self.lane_eta);
    }

    /// The robot's rates at every lane's stage point from eta' and the
    /// impulse's rate, into the k of each lane's stage.
    pub(super) fn set_rates(&mut self, eta_dot: &[Lanes<N>], impulse: &[Lanes<N>; 6]) {
        let layout = self.layout;
        let quat = self.point[StateLayout::QUAT].try_into().expect("4 entries");
        let eta = &self.point[layout.eta()];
        let (r_dot, quat_dot) = rates::base_pose(quat, eta[..6].try_into().expect("6 entries"));
        let masks = stage_masks(&self.stage, &[true; N]);
        for (k, &mask) in self.k.iter_mut().zip(&masks) {
            put(&mut k[StateLayout::R0], mask, &r_dot);
            put(&mut k[StateLayout::QUAT], mask, &quat_dot);
            put(&mut k[layout.q()], mask, &eta[6..]);
            put(&mut k[layout.eta()], mask, eta_dot);
            put(&mut k[layout.impulse()], mask, impulse);
        }
    }

    /// The step's update y += h/6 (k1 + 2 k2 + 2 k3 + k4) and the
    /// quaternion's normalisation, of the lanes `done` (bit `l`: lane `l`
    /// ended its step's last stage); per lane, whether y is finite.
    pub(super) fn finish(&mut self, done: u32) -> [bool; N] {
        let w = Lanes::new(self.step.map(|h| h / 6.0));
        let [k1, k2, k3, k4] = &self.k;
        for (y, ((k1, k2), (k3, k4))) in self.y.iter_mut().zip(k1.iter().zip(k2).zip(k3.iter().zip(k4))) {
            *y = Lanes::select(done, rates::advanced(*y, w, [*k1, *k2, *k3, *k4]), *y);
        }
        let quat = rates::normalized(self.y[StateLayout::QUAT].try_into().expect("4 entries"));
        put(&mut self.y[StateLayout::QUAT], done, &quat);
        finite(&self.y)
    }
}

/// Bit `l` of mask `s`: lane `l` is `running` at stage `s`.
fn stage_masks<const N: usize>(stage: &[usize; N], running: &[bool; N]) -> [u32; 4] {
    let mut masks = [0; 4];
    for l in (0..N).filter(|&l| running[l]) {
        masks[stage[l]] |= 1 << l;
    }
    masks
}

/// `dst` = `src` in the lanes of `mask`.
#[inline(always)]
fn put<const N: usize>(dst: &mut [Lanes<N>], mask: u32, src: &[Lanes<N>])
where
    LaneCount<N>: SupportedLaneCount,
{
    if mask == (1 << N) - 1 {
        dst.copy_from_slice(src);
    } else if mask != 0 {
        for (d, s) in dst.iter_mut().zip(src) {
            *d = Lanes::select(mask, *s, *d);
        }
    }
}

/// Per lane, whether every value is finite (x 0 is 0 exactly for finite x,
/// NaN otherwise).
fn finite<const N: usize>(values: &[Lanes<N>]) -> [bool; N]
where
    LaneCount<N>: SupportedLaneCount,
{
    let zero = Lanes::splat(0.0);
    let sum = values.iter().fold(zero, |s, &x| s + x * zero);
    sum.to_array().map(|s| s == 0.0)
}
