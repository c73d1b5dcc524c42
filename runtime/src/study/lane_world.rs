//! The capture worlds of a worker's lanes evaluated on lanes: at every
//! stage where a lane's world is the contact of its closed hands alone
//! ([`CaptureWorld::contact_alone`]), the study evaluates the contact
//! wrenches, their resultant, the target's rates and the contact impulse's
//! rate of all those lanes at once ([`crate::capture::rates`], the scalar
//! run's arithmetic over [`Lanes<N>`]) and hands each run its tip loads
//! and its environment's rates ([`Simulation::supply_environment`]). Each
//! lane's handles, latches, gains and target body are gathered when a run
//! enters the lane and again after a stage its run evaluated alone (where
//! a hand may have closed); the target's stage point at every stage.

use std::any::Any;

use spacearm_core::lanes::{LaneCount, Lanes, SupportedLaneCount, read_lane, write_lane};
use spacearm_core::spatial::{Mat3, Vec3};

use crate::capture::rates::{self, Body, ClosedHand, Gains, Resultant, TargetPoint, Tip};
use crate::capture::{CaptureWorld, sequence, target};
use crate::dynamics::tip_map::InertialTip;
use crate::sim::Simulation;

/// One arm's hand on every lane.
#[derive(Debug, Clone, Copy)]
struct LaneHand<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Bit i: the hand of lane i is closed.
    closed: u32,
    handle_position: Vec3<Lanes<N>>,
    handle_rotation: Mat3<Lanes<N>>,
    latch_position: Vec3<Lanes<N>>,
    latch_rotation: Mat3<Lanes<N>>,
    /// The stage's load on the tip (zero where the hand is open).
    load: [Lanes<N>; 6],
}

impl<const N: usize> Default for LaneHand<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn default() -> Self {
        let zero = Lanes::splat(0.0);
        LaneHand {
            closed: 0,
            handle_position: [zero; 3],
            handle_rotation: [[zero; 3]; 3],
            latch_position: [zero; 3],
            latch_rotation: [[zero; 3]; 3],
            load: [zero; 6],
        }
    }
}

/// The capture worlds of N lanes.
#[derive(Debug, Clone)]
pub struct LaneWorld<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Bit i: lane i's hands, gains and body are to be gathered again.
    stale: u32,
    hands: Vec<LaneHand<N>>,
    gains: Gains<Lanes<N>>,
    mass: Lanes<N>,
    inertia: Mat3<Lanes<N>>,
    inertia_inv: Mat3<Lanes<N>>,
    /// The target's stage point.
    states: [Lanes<N>; target::STATES],
    /// The environment's rates: the target's, then the contact impulse's.
    rates: [Lanes<N>; sequence::STATES],
}

impl<const N: usize> Default for LaneWorld<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn default() -> Self {
        let zero = Lanes::splat(0.0);
        LaneWorld {
            stale: u32::MAX,
            hands: Vec::new(),
            gains: [zero; 4],
            mass: zero,
            inertia: [[zero; 3]; 3],
            inertia_inv: [[zero; 3]; 3],
            states: [zero; target::STATES],
            rates: [zero; sequence::STATES],
        }
    }
}

/// The run's capture world, if its environment is one.
fn capture_world(sim: &Simulation) -> Option<&CaptureWorld> {
    (sim.environment() as &dyn Any).downcast_ref::<CaptureWorld>()
}

impl<const N: usize> LaneWorld<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Lane `i` holds another run: its world is gathered at its next stage.
    pub fn forget(&mut self, i: usize) {
        self.stale |= 1 << i;
    }

    /// Takes lane `i`'s stage (after `sim`'s [`Simulation::begin_stage`])
    /// if its world is the contact alone, gathering its target's stage
    /// point (and its hands, gains and body where they are stale);
    /// `false` if the run evaluates its environment itself.
    pub fn take(&mut self, i: usize, sim: &Simulation) -> bool {
        let Some(world) = capture_world(sim) else {
            return false;
        };
        if !world.contact_alone(sim.stage_index().0 == 0) {
            self.forget(i);
            return false;
        }
        if self.stale & (1 << i) != 0 {
            self.gather(i, world);
            self.stale &= !(1 << i);
        }
        write_lane(&mut self.states, i, &sim.environment_point()[..target::STATES]);
        true
    }

    /// Lane `i`'s hands, gains and target body.
    fn gather(&mut self, i: usize, world: &CaptureWorld) {
        let arms = world.handles().len();
        if self.hands.len() != arms {
            self.hands = vec![LaneHand::default(); arms];
        }
        for (a, hand) in self.hands.iter_mut().enumerate() {
            hand.closed &= !(1 << i);
            let Some((handle, latch)) = world.closed_hand(a) else {
                continue;
            };
            hand.closed |= 1 << i;
            write_lane(&mut hand.handle_position, i, handle.position.as_slice());
            write_lane(hand.handle_rotation.as_flattened_mut(), i, handle.rotation.as_slice());
            write_lane(&mut hand.latch_position, i, latch.position.as_slice());
            write_lane(hand.latch_rotation.as_flattened_mut(), i, latch.rotation.as_slice());
        }
        write_lane(&mut self.gains, i, &world.contact().gains());
        let body = world.body().view();
        self.mass.set_lane(i, *body.mass);
        write_lane(self.inertia.as_flattened_mut(), i, body.inertia.as_flattened());
        write_lane(self.inertia_inv.as_flattened_mut(), i, body.inertia_inv.as_flattened());
    }

    /// The contact and the target's rates of the lanes `due` (bit i: lane
    /// i was taken at this stage), with their tips `tips` in inertial
    /// space. Lanes outside `due` compute what their stale values give,
    /// which no run reads.
    pub fn evaluate(&mut self, due: u32, tips: &[InertialTip<Lanes<N>>]) {
        let s = TargetPoint::read(&self.states);
        let mut resultant = Resultant::zero();
        let zero = Lanes::splat(0.0);
        for (hand, tip) in self.hands.iter_mut().zip(tips) {
            let closed = hand.closed & due;
            if closed == 0 {
                hand.load = [zero; 6];
                continue;
            }
            let closed_hand = ClosedHand {
                handle_position: &hand.handle_position,
                handle_rotation: &hand.handle_rotation,
                latch_position: &hand.latch_position,
                latch_rotation: &hand.latch_rotation,
            };
            let tip_view = Tip {
                position: &tip.position,
                rotation: &tip.rotation,
                velocity: &tip.velocity,
                angular_velocity: &tip.angular_velocity,
            };
            let w = rates::wrench(&s, &closed_hand, &self.gains, &tip_view);
            let mut added = resultant;
            added.add(&s, &tip.position, &w);
            resultant = select(closed, &added, &resultant);
            hand.load = w.map(|x| Lanes::select(closed, zero + x, zero));
        }
        let body = Body {
            mass: &self.mass,
            inertia: &self.inertia,
            inertia_inv: &self.inertia_inv,
        };
        let (target_rates, impulse) = self.rates.split_at_mut(target::STATES);
        rates::target_rates(&body, &s, &resultant.force, &resultant.torque, target_rates);
        impulse.copy_from_slice(&resultant.impulse);
    }

    /// Hands lane `i`'s tip loads and environment rates of the last
    /// [`evaluate`](Self::evaluate) to its run.
    pub fn supply(&self, i: usize, sim: &mut Simulation) {
        let (tips, rates) = sim.supply_environment();
        for (dst, hand) in tips.iter_mut().zip(&self.hands) {
            read_lane(&hand.load, i, dst);
        }
        read_lane(&self.rates, i, rates);
    }
}

/// `a` on the lanes of `mask`, else `b`.
fn select<const N: usize>(mask: u32, a: &Resultant<Lanes<N>>, b: &Resultant<Lanes<N>>) -> Resultant<Lanes<N>>
where
    LaneCount<N>: SupportedLaneCount,
{
    let pick = |a: &[Lanes<N>], b: &[Lanes<N>], out: &mut [Lanes<N>]| {
        for ((o, a), b) in out.iter_mut().zip(a).zip(b) {
            *o = Lanes::select(mask, *a, *b);
        }
    };
    let mut out = *b;
    pick(&a.force, &b.force, &mut out.force);
    pick(&a.torque, &b.torque, &mut out.torque);
    pick(&a.impulse, &b.impulse, &mut out.impulse);
    out
}
