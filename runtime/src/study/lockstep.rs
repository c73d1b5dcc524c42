//! The runs of a study in lockstep on SIMD lanes: each worker thread
//! advances N runs at once, and at every RK4 stage one lane `stage` call
//! (the generated dynamics over [`Lanes<N>`]) evaluates the dynamics of all
//! N, and the maps of its Jacobians run on lanes too: the tips' twists
//! J eta, the generalised force J^T w of the tip loads and the solve. At a
//! stage where controllers evaluate, the part of their law that depends
//! only on M and the Jacobians (Hb = L L^T, X = Hb^-1 Hbm, Jh* and its LU
//! factors: [`Reduction`]) runs on lanes, each lane's Jh* is copied into
//! its controller, which decides its singularity policy on it, and the
//! tips' Jdot eta are copied into the snapshots. A controller whose Jh* is
//! square and needs no damping leaves the rest of its law after the task
//! ([`tail`]: J^T Fh, Hb^-1 u, the solve, the torques) to the worker,
//! which evaluates those tails on lanes too; the others get their whole
//! reduction, M and the Jacobians, and finish alone. At a recorded stage
//! of a run whose sinks read no M ([`Simulation::set_sample_matrices`]),
//! the momentum's M eta rows come from lanes as well, so that M and the
//! Jacobians are copied into a run only where its own code reads them.
//! The robot's RK4 states (r0, the quaternion, q, eta, the impulse) are
//! integrated on lanes too (`study::lane_robot`): the stage points, the robot's
//! rates and each step's update, a run's base pose and eta handed to it
//! only at the stages that read them ([`Simulation::reads_base_point`]).
//! At a stage where a run's capture world is the contact of its closed
//! hands alone, the contact wrenches, their resultant and the target's
//! rates run on lanes as well (`study::lane_world`, [`crate::capture::rates`]),
//! handed to each run ([`Simulation::supply_environment`]).
//! Everything else of a run (the integration of the environment's states,
//! the hands' closing, scheduled loads, the task of the controller, jets,
//! sensors, events, the watchdog) runs per lane in scalar code, the code
//! of a run alone
//! ([`Simulation::begin_stage`], [`Simulation::end_stage`]). As lane i of
//! the lane stage is bit for bit the scalar stage on lane i, and the maps,
//! the rates, the reduction and the tail are the scalar ones ([`tip_map`],
//! [`rates`], [`Reduction`], [`tail`]) over lanes, every row is
//! bit-identical to the scalar path's.
//!
//! A run's wall time, for its watchdog, is its thread's over N
//! ([`Simulation::share_wall_clock`]), so that a wall-time limit means
//! about what it means for a run alone.
//!
//! Lanes do not wait for each other: each holds a run at its own stage. A
//! run that ends (finished, failed, panicked) gives its row and its lane
//! takes the next run of the study from a queue shared by the workers (lane
//! refill). A lane without a run (the queue is empty) evaluates a copy of
//! another lane's state, and its result is dropped.
//!
//! At the end of a study, a worker whose lanes have all finished while the
//! queue is empty waits for work instead of leaving its core idle: a worker
//! that still holds two runs or more hands half of them over, between two
//! of their stages (a run is self-contained, so where it is stepped does
//! not change its row). The study ends when every worker waits and no run
//! is left to hand over.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};

use spacearm_core::lanes::{LaneCount, LaneStage, Lanes, SupportedLaneCount, read_lane, write_lane};

use super::StudyError;
use super::execute::OnFinished;
use super::lane_robot::LaneRobot;
use super::lane_world::LaneWorld;
use super::outcome::{RunCapture, RunOutcome, checked, panic_failure, run_guarded};
use super::spec::Study;
use super::table::{Columns, Row};
use crate::control::reduction::Reduction;
use crate::control::tail::{self, TailInput, TailScratch};
use crate::dynamics::momentum::base_rows;
use crate::dynamics::tip_map::{self, InertialTip};
use crate::model::Model;
use crate::sim::{Progress, SimError, Simulation, rates};
use crate::snapshot::TipMotion;

/// A robot's lane `stage` function (the generated `LaneFunctions::stage`).
pub type LaneStageFn<const N: usize> = fn(&[Lanes<N>], &[Lanes<N>], &mut LaneStage<N>);

/// A robot's lane solve with the factors of M (the generated
/// `LaneFunctions::solve_mass_matrix`).
pub type LaneSolveFn<const N: usize> = fn(&[Lanes<N>], &mut [Lanes<N>]);

/// A robot's lane Jdot eta of every tip (the generated
/// `LaneFunctions::tip_bias_accelerations`).
pub type LaneTipBiasFn<const N: usize> = fn(&[Lanes<N>], &[Lanes<N>], &mut [[Lanes<N>; 6]]);

/// The generated lane functions a study in lockstep calls.
#[derive(Debug, Clone, Copy)]
pub struct LaneKernels<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The dynamics stage.
    pub stage: LaneStageFn<N>,
    /// eta' = M^-1 f with the stage's factors.
    pub solve: LaneSolveFn<N>,
    /// Jdot eta of every tip, at a stage where controllers evaluate.
    pub tip_bias: LaneTipBiasFn<N>,
}

/// The lane functions of a study at a lane count the build has.
#[derive(Debug, Clone, Copy)]
pub enum LaneDynamics {
    /// Four lanes.
    Four(LaneKernels<4>),
    /// Eight lanes.
    Eight(LaneKernels<8>),
}

impl LaneDynamics {
    /// The lane count.
    pub fn lanes(&self) -> usize {
        match self {
            LaneDynamics::Four(_) => 4,
            LaneDynamics::Eight(_) => 8,
        }
    }
}

/// The workers of a study in lockstep: `threads` threads of the lanes of `dynamics`.
#[derive(Debug, Clone, Copy)]
pub struct Lockstep {
    /// Worker threads.
    pub threads: usize,
    /// The lane functions (their lane count is the lanes per thread).
    pub dynamics: LaneDynamics,
}

/// A run driven stage by stage ([`RunCapture::stepped`]); `Send`, so that
/// a worker can hand it over to another between stages.
pub trait SteppedRun: Send {
    /// The run's simulation.
    fn simulation(&self) -> &Simulation;

    /// The run's simulation, to begin a stage and write its dynamics.
    fn simulation_mut(&mut self) -> &mut Simulation;

    /// Completes the current stage after [`Simulation::end_stage_force`]
    /// and the solve ([`Simulation::finish_stage`] with the run's sink).
    fn finish_stage(&mut self) -> Result<Progress, SimError>;

    /// The run's outcome, `stopped` by an error or not.
    fn finish(self: Box<Self>, stopped: Option<SimError>) -> RunOutcome;
}

/// Runs the runs `todo` of `study` like [`execute`](super::execute) (same
/// rows, any order), as many runs at a time on each of `workers.threads`
/// threads as `workers.stage` has lanes. The stage must be the lane form of
/// the stage of the backend `runner` runs on. Runs the runner cannot step
/// run alone (as with `execute`).
pub fn execute_in_lanes(
    study: &Study,
    seed: u64,
    runner: &dyn RunCapture,
    columns: &Columns,
    todo: &[usize],
    workers: Lockstep,
    finished: &OnFinished<'_>,
) -> Result<(), StudyError> {
    let Lockstep { threads, dynamics } = workers;
    let queue = Queue {
        study,
        seed,
        runner,
        columns,
        todo,
        next: AtomicUsize::new(0),
        finished,
        stopped: AtomicBool::new(false),
        handover: Handover::new(threads.max(1)),
    };
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|i| {
                let queue = &queue;
                std::thread::Builder::new()
                    .name(format!("study-{i}"))
                    .spawn_scoped(scope, move || match dynamics {
                        LaneDynamics::Four(f) => Worker::<4>::new(queue, f).run(),
                        LaneDynamics::Eight(f) => Worker::<8>::new(queue, f).run(),
                    })
                    .map_err(|e| StudyError::Other(format!("cannot start {threads} threads: {e}")))
            })
            .collect();
        workers.into_iter().try_for_each(|w| {
            w?.join()
                .unwrap_or_else(|_| Err(StudyError::Other("a study thread panicked".into())))
        })
    })
}

/// The study's runs still to start, shared by the workers.
struct Queue<'a> {
    study: &'a Study,
    seed: u64,
    runner: &'a dyn RunCapture,
    columns: &'a Columns,
    todo: &'a [usize],
    next: AtomicUsize,
    finished: &'a OnFinished<'a>,
    /// `finished` failed: no run starts any more.
    stopped: AtomicBool,
    /// Runs handed over by a busy worker to a waiting one.
    handover: Handover<Lane<'a>>,
}

impl<'a> Queue<'a> {
    /// The next run that can be stepped, finishing (as a scalar run) those
    /// that cannot; `None` when the study has no run left or has stopped
    /// (or when `finished` failed: the error is returned).
    fn next_stepped(&self) -> Result<Option<Lane<'a>>, StudyError> {
        loop {
            if self.stopped.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let Some(&k) = self.todo.get(self.next.fetch_add(1, Ordering::Relaxed)) else {
                return Ok(None);
            };
            let params = self.study.sample(self.seed, k);
            let started = catch_unwind(AssertUnwindSafe(|| self.runner.stepped(&params)));
            let outcome = match started {
                Ok(Some(Ok(run))) => return Ok(Some(Lane { params, run })),
                Ok(Some(Err(outcome))) => checked(outcome, &self.columns.metrics),
                Ok(None) => run_guarded(self.runner, &params, &self.columns.metrics),
                Err(payload) => panic_failure(&*payload),
            };
            self.finish(&params, outcome)?;
        }
    }

    /// Hands the run's row to `finished`; its error stops the study.
    fn finish(&self, params: &super::SampledParameters, outcome: RunOutcome) -> Result<(), StudyError> {
        let done = (self.finished)(&Row::new(self.columns, params, &outcome), outcome.history.as_ref());
        if done.is_err() {
            self.stopped.store(true, Ordering::Relaxed);
        }
        done
    }
}

/// Counts a worker that panicked as gone ([`Handover::leave`]) when it drops.
struct Leaving<'h, T>(&'h Handover<T>);

impl<T> Drop for Leaving<'_, T> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.leave();
        }
    }
}

/// The runs a busy worker hands over to a waiting one at the end of a
/// study, and the workers waiting for them (generic over the run).
struct Handover<T> {
    threads: usize,
    state: Mutex<Handed<T>>,
    /// `state.waiting`, read without the lock at every round.
    waiting: AtomicUsize,
    /// Signalled when runs are handed over or the study is done.
    wake: Condvar,
}

/// Runs handed over and not yet taken; waiting and panicked workers.
struct Handed<T> {
    runs: Vec<T>,
    waiting: usize,
    gone: usize,
}

impl<T> Handover<T> {
    fn new(threads: usize) -> Self {
        Handover {
            threads,
            state: Mutex::new(Handed {
                runs: Vec::new(),
                waiting: 0,
                gone: 0,
            }),
            waiting: AtomicUsize::new(0),
            wake: Condvar::new(),
        }
    }

    /// The state, its lock taken (a worker that panicked holding it left it
    /// consistent: every change is one push, one split or one count).
    fn state(&self) -> std::sync::MutexGuard<'_, Handed<T>> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Whether a worker waits (a hint, without the lock).
    fn someone_waits(&self) -> bool {
        self.waiting.load(Ordering::Relaxed) > 0
    }

    /// Waits, with no run of its own, until runs are handed over (up to
    /// `free` of them are returned) or every worker waits or is gone
    /// (empty: the study is done).
    fn wait_for_runs(&self, free: usize) -> Vec<T> {
        let mut state = self.state();
        state.waiting += 1;
        loop {
            if !state.runs.is_empty() {
                state.waiting -= 1;
                self.waiting.store(state.waiting, Ordering::Relaxed);
                let keep = state.runs.len().saturating_sub(free);
                return state.runs.split_off(keep);
            }
            self.waiting.store(state.waiting, Ordering::Relaxed);
            if state.waiting + state.gone == self.threads {
                self.wake.notify_all();
                return Vec::new();
            }
            state = self.wake.wait(state).unwrap_or_else(PoisonError::into_inner);
        }
    }

    /// Takes half of `runs` (if it holds two or more) for a waiting worker,
    /// if one waits and no runs handed over are still to be taken.
    fn hand_over(&self, runs: &mut [Option<T>]) {
        let held = runs.iter().filter(|r| r.is_some()).count();
        if held < 2 {
            return;
        }
        let mut state = self.state();
        if state.waiting == 0 || !state.runs.is_empty() {
            return;
        }
        state
            .runs
            .extend(runs.iter_mut().rev().filter_map(Option::take).take(held / 2));
        self.wake.notify_one();
    }

    /// A worker that panicked: the others no longer wait for it.
    fn leave(&self) {
        self.state().gone += 1;
        self.wake.notify_all();
    }
}

/// A run in a lane.
struct Lane<'a> {
    params: super::SampledParameters,
    run: Box<dyn SteppedRun + 'a>,
}

/// One thread's N lanes.
struct Worker<'q, 'a, const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    queue: &'q Queue<'a>,
    kernels: LaneKernels<N>,
    lanes: [Option<Lane<'a>>; N],
    /// The robot's states of every lane, integrated on lanes.
    robot: LaneRobot<N>,
    /// The capture worlds of the lanes, evaluated on lanes.
    world: LaneWorld<N>,
    /// The lane stage's outputs.
    out: Option<LaneStage<N>>,
    /// The gathered generalised forces, solved in place.
    force: Vec<Lanes<N>>,
    /// The gathered tip loads (inertial components), 6 per arm.
    wrenches: Vec<Lanes<N>>,
    /// The joints of each arm.
    joints: Vec<std::ops::Range<usize>>,
    /// Each arm's tip twist J eta (6 per arm).
    twists: Vec<Lanes<N>>,
    /// The base pose of the stage points: r0, then R0 column-major.
    base_pose: [Lanes<N>; 12],
    /// Each tip in inertial space.
    tips: Vec<InertialTip<Lanes<N>>>,
    /// The controllers' reduction of M and the Jacobians on lanes (at the
    /// first stage that evaluates a controller that has one).
    reduction: Option<Reduction<Lanes<N>>>,
    /// Each tip's Jdot eta on lanes.
    tip_bias: Vec<[Lanes<N>; 6]>,
    /// The controllers' tails on lanes.
    tail: LaneTail<N>,
    /// The first error of `finished`; the worker then takes no new run.
    error: Option<StudyError>,
}

impl<'q, 'a, const N: usize> Worker<'q, 'a, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn new(queue: &'q Queue<'a>, kernels: LaneKernels<N>) -> Self {
        Worker {
            queue,
            kernels,
            lanes: std::array::from_fn(|_| None),
            robot: LaneRobot::default(),
            world: LaneWorld::default(),
            out: None,
            force: Vec::new(),
            wrenches: Vec::new(),
            joints: Vec::new(),
            twists: Vec::new(),
            base_pose: [Lanes::splat(0.0); 12],
            tips: Vec::new(),
            reduction: None,
            tip_bias: Vec::new(),
            tail: LaneTail::default(),
            error: None,
        }
    }

    /// Runs lanes until the queue is empty and every lane has finished. An
    /// error of `finished` stops the study, as in `execute`: no run starts
    /// after it, the runs under way end and are written, and the first
    /// error is returned.
    fn run(mut self) -> Result<(), StudyError> {
        let _leaving = Leaving(&self.queue.handover);
        loop {
            self.refill();
            if self.lanes.iter().all(Option::is_none) {
                let runs = self.queue.handover.wait_for_runs(N);
                if runs.is_empty() {
                    return self.error.map_or(Ok(()), Err);
                }
                self.place(runs);
                continue;
            }
            if self.queue.handover.someone_waits() {
                self.hand_over();
            }
            self.round();
        }
    }

    /// Puts `runs` (handed over) into empty lanes.
    fn place(&mut self, runs: Vec<Lane<'a>>) {
        for mut run in runs {
            let i = self.lanes.iter().position(Option::is_none);
            let i = i.expect("no more runs than empty lanes");
            self.robot.load(i, run.run.simulation_mut());
            self.world.forget(i);
            self.lanes[i] = Some(run);
        }
    }

    /// Hands half of the runs over to a waiting worker, their robot states
    /// written back into them.
    fn hand_over(&mut self) {
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let Some(lane) = lane {
                self.robot.store(i, lane.run.simulation_mut());
            }
        }
        self.queue.handover.hand_over(&mut self.lanes);
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let Some(lane) = lane {
                self.robot.load(i, lane.run.simulation_mut());
                self.world.forget(i);
            }
        }
    }

    /// Ends the run of lane `i` (its robot states written back unless it
    /// panicked), keeping the first error of `finished`.
    fn end(&mut self, i: usize, stop: Stop) {
        if let (false, Some(lane)) = (matches!(stop, Stop::Panic(_)), self.lanes[i].as_mut()) {
            self.robot.store(i, lane.run.simulation_mut());
        }
        let done = end_lane(self.queue, &mut self.lanes[i], stop);
        self.keep(done);
    }

    /// Keeps the first error of `finished`.
    fn keep(&mut self, done: Result<(), StudyError>) {
        if let Err(e) = done {
            self.error.get_or_insert(e);
        }
    }

    /// Gives every empty lane the study's next run, if any.
    fn refill(&mut self) {
        for i in 0..N {
            if self.lanes[i].is_none() {
                let next = self.queue.next_stepped();
                let next = next.unwrap_or_else(|e| {
                    self.keep(Err(e));
                    None
                });
                self.lanes[i] = next.map(|mut lane| {
                    let sim = lane.run.simulation_mut();
                    sim.share_wall_clock(N);
                    self.robot.load(i, sim);
                    self.world.forget(i);
                    lane
                });
            }
        }
    }

    /// One stage of every lane: each begins its stage, the stage points
    /// are formed on lanes, one lane stage call evaluates the dynamics of
    /// all, each computes its generalised force, one lane solve gives the
    /// accelerations of all and the robot's rates follow on lanes, each
    /// ends its stage, and the lanes at a step's end update their states.
    fn round(&mut self) {
        self.each_lane(|run| run.simulation_mut().begin_stage().map(|()| Progress::Running));
        if !self.begin_points() {
            return;
        }
        let (stage, out) = (self.kernels.stage, self.out.as_mut().expect("gathered"));
        let (q, eta) = (self.robot.q(), self.robot.eta());
        if let Err(payload) = catch_unwind(AssertUnwindSafe(|| stage(q, eta, out))) {
            return self.end_all(&*payload);
        }
        if let Err(payload) = catch_unwind(AssertUnwindSafe(|| {
            self.supply_reductions();
            self.supply_base_momentum();
        })) {
            return self.end_all(&*payload);
        }
        self.scatter();
        if let Err(payload) = catch_unwind(AssertUnwindSafe(|| {
            self.supply_tip_bias();
            self.supply_worlds();
        })) {
            return self.end_all(&*payload);
        }
        self.each_lane(|run| run.simulation_mut().end_stage_force().map(|()| Progress::Running));
        self.finish_tails();
        if let Err(payload) = catch_unwind(AssertUnwindSafe(|| self.solve())) {
            return self.end_all(&*payload);
        }
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let Some(lane) = lane.as_mut().filter(|l| l.run.simulation().records()) {
                self.robot.store_state(i, lane.run.simulation_mut());
            }
        }
        let last: [bool; N] = std::array::from_fn(|i| self.lanes[i].is_some() && self.robot.stage(i) == 3);
        self.each_lane(|run| run.finish_stage());
        self.finish_steps(last);
    }

    /// The robot's step update of the lanes that ended their step's `last`
    /// stage and still run; a lane whose states are no longer finite ends
    /// as the scalar step would end it.
    fn finish_steps(&mut self, last: [bool; N]) {
        let done = (0..N)
            .filter(|&i| last[i] && self.lanes[i].is_some())
            .map(|i| 1 << i)
            .sum();
        if done == 0 {
            return;
        }
        let finite = self.robot.finish(done);
        for i in (0..N).filter(|&i| done & (1 << i) != 0 && !finite[i]) {
            let t = self.lanes[i].as_ref().expect("running").run.simulation().time();
            self.end(i, Stop::Error(SimError::NonFinite { t }));
        }
    }

    /// Ends every lane's run as failed by `payload`, a panic of a lane call
    /// (which all of them shared).
    fn end_all(&mut self, payload: &(dyn std::any::Any + Send)) {
        for i in 0..N {
            if self.lanes[i].is_some() {
                self.end(i, Stop::Panic(panic_failure(payload)));
            }
        }
    }

    /// `step` on the run of every lane (errors and panics caught), ending
    /// the runs it finishes or stops.
    fn each_lane(&mut self, step: impl Fn(&mut (dyn SteppedRun + 'a)) -> Result<Progress, SimError>) {
        for i in 0..N {
            let Some(lane) = self.lanes[i].as_mut() else { continue };
            match guarded(|| step(&mut *lane.run)) {
                Ok(Progress::Running) => {}
                Ok(Progress::Finished) => self.end(i, Stop::Finished),
                Err(stop) => self.end(i, stop),
            }
        }
    }

    /// The controllers' reduction (Hb = L L^T, X, Jh* and its factors) of
    /// every lane whose controller evaluates at this stage, on lanes from
    /// the lane stage, each lane's copied into its controller. A controller
    /// of another task layout than the first computes its own. Not inlined,
    /// so that a profile counts it as control law (`tools/step_breakdown.sh`).
    #[inline(never)]
    fn supply_reductions(&mut self) {
        let mut due = [false; N];
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            let Some(lane) = lane else { continue };
            let Some(scalar) = lane.run.simulation_mut().stage_controller().and_then(|c| c.reduction()) else {
                continue;
            };
            let lanes = self.reduction.get_or_insert_with(|| Reduction::like(scalar));
            due[i] = lanes.same_layout(scalar);
        }
        if !due.contains(&true) {
            return;
        }
        let (out, lanes) = (
            self.out.as_ref().expect("gathered"),
            self.reduction.as_mut().expect("made"),
        );
        lanes.compute(&out.m, out.jacobians.iter().map(|j| (&j.base[..], &j.joints[..])));
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let (true, Some(lane)) = (due[i], lane) {
                let controller = lane.run.simulation_mut().stage_controller().expect("due");
                controller.supply_reduction(lanes, i);
            }
        }
    }

    /// The first six rows of M eta on lanes for every lane whose recorded
    /// stage takes them instead of M ([`Simulation::takes_base_momentum`]).
    fn supply_base_momentum(&mut self) {
        let due = self
            .lanes
            .each_ref()
            .map(|l| l.as_ref().is_some_and(|l| l.run.simulation().takes_base_momentum()));
        if !due.contains(&true) {
            return;
        }
        let out = self.out.as_ref().expect("gathered");
        let rows = base_rows(&out.m, self.robot.eta(), Lanes::splat(-0.0));
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let (true, Some(lane)) = (due[i], lane) {
                lane.run.simulation_mut().supply_base_momentum(&rows.map(|v| v.lane(i)));
            }
        }
    }

    /// Each tip's Jdot eta on lanes for every lane whose controller
    /// evaluates at this stage, each lane's copied into its snapshot.
    fn supply_tip_bias(&mut self) {
        let due = self.lanes.each_mut().map(|l| {
            l.as_mut()
                .is_some_and(|l| l.run.simulation_mut().stage_controller().is_some())
        });
        if !due.contains(&true) {
            return;
        }
        (self.kernels.tip_bias)(self.robot.q(), self.robot.eta(), &mut self.tip_bias);
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let (true, Some(lane)) = (due[i], lane) {
                let dst = lane.run.simulation_mut().supply_tip_bias();
                for (d, s) in dst.iter_mut().zip(&self.tip_bias) {
                    *d = s.map(|v| v.lane(i));
                }
            }
        }
    }

    /// The capture world's stage of every lane whose world is the contact
    /// of its closed hands alone, on lanes ([`LaneWorld`]), each lane's
    /// handed to its run.
    fn supply_worlds(&mut self) {
        let mut due = 0;
        for (i, lane) in self.lanes.iter().enumerate() {
            if lane.as_ref().is_some_and(|l| self.world.take(i, l.run.simulation())) {
                due |= 1 << i;
            }
        }
        if due == 0 {
            return;
        }
        self.world.evaluate(due, &self.tips);
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let (true, Some(lane)) = (due & (1 << i) != 0, lane) {
                self.world.supply(i, lane.run.simulation_mut());
            }
        }
    }

    /// The tails that controllers left to the study (Jh* square, no
    /// damping: [`Simulation::pending_tail`]), on lanes with the lane
    /// stage and reduction; each lane's torques handed back
    /// ([`Simulation::finish_tail`]), a lane whose torques fail ended.
    fn finish_tails(&mut self) {
        let pending = self
            .lanes
            .each_ref()
            .map(|l| l.as_ref().is_some_and(|l| l.run.simulation().pending_tail().is_some()));
        let Some(first) = pending.iter().position(|&p| p) else {
            return;
        };
        if let Err(payload) = catch_unwind(AssertUnwindSafe(|| self.tail_on_lanes(&pending, first))) {
            return self.end_all(&*payload);
        }
        for (i, _) in pending.iter().enumerate().filter(|(_, p)| **p) {
            read_lane(&self.tail.tau, i, &mut self.tail.lane_tau);
            let (lane, tau) = (self.lanes[i].as_mut().expect("pending"), &self.tail.lane_tau);
            if let Err(stop) = guarded(|| lane.run.simulation_mut().finish_tail(tau)) {
                self.end(i, stop);
            }
        }
    }

    /// The tail ([`tail`]) of the lanes `pending` (a lane without one
    /// evaluates a copy of lane `first`'s inputs) into `self.tail.tau`. Not
    /// inlined, so that a profile counts it as control law
    /// (`tools/step_breakdown.sh`).
    #[inline(never)]
    fn tail_on_lanes(&mut self, pending: &[bool; N], first: usize) {
        let reduction = self.reduction.as_ref().expect("supplied with the tails");
        let t = &mut self.tail;
        t.size(reduction, self.joints.len());
        for i in 0..N {
            let lane = self.lanes[if pending[i] { i } else { first }].as_ref();
            let (pending, fb) = lane.expect("a run").run.simulation().pending_tail().expect("pending");
            write_lane(&mut t.rhs, i, pending.rhs);
            for (lanes, w) in t.tip_wrenches.iter_mut().zip(pending.tip_wrenches) {
                write_lane(lanes, i, w);
            }
            write_lane(&mut t.base_wrench, i, fb);
        }
        let out = self.out.as_ref().expect("gathered");
        let input = TailInput {
            m: &out.m,
            c: &out.c,
            base_wrench: &t.base_wrench,
            tip_wrenches: &t.tip_wrenches,
        };
        let jacobian = |a: usize| (&out.jacobians[a].base[..], &out.jacobians[a].joints[..]);
        tail::reduce_task(reduction, &input, jacobian, &mut t.rhs, &mut t.scratch);
        tail::solve_square(reduction, &t.rhs, &mut t.scratch);
        tail::torques(reduction, &input, &t.scratch, &mut t.tau);
    }

    /// eta' = M^-1 (f - C + J^T w) of every lane with a run: C and the tip
    /// loads' J^T w on lanes, then one lane solve with the lane stage's
    /// factors; then the robot's rates (with the impulse's from f's base
    /// part, Fb + F_env, and the tip loads) into each lane's stage rate.
    fn solve(&mut self) {
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            if let Some(lane) = lane {
                let sim = lane.run.simulation_mut();
                for (lanes, w) in self.wrenches.chunks_exact_mut(6).zip(sim.stage_tip_loads()) {
                    write_lane(lanes, i, w);
                }
                write_lane(&mut self.force, i, sim.stage_force());
            }
        }
        let out = self.out.as_ref().expect("gathered");
        let base_wrench: [Lanes<N>; 6] = self.force[..6].try_into().expect("6 base entries");
        for (f, c) in self.force.iter_mut().zip(&out.c) {
            *f = *f - *c;
        }
        let rotation = self.base_rotation();
        let (base, rest) = self.force.split_at_mut(6);
        for ((jac, w), joints) in out
            .jacobians
            .iter()
            .zip(self.wrenches.chunks_exact(6))
            .zip(&self.joints)
        {
            let w = tip_map::to_base(&rotation, w.try_into().expect("6 per arm"));
            tip_map::add_transpose_mul(&jac.base, &jac.joints, &w, base, &mut rest[joints.clone()]);
        }
        (self.kernels.solve)(&out.factors, &mut self.force);
        let r0 = self.base_pose[..3].try_into().expect("r0");
        let loads = self.wrenches.chunks_exact(6).map(|w| w.try_into().expect("6 per arm"));
        let tips = self.tips.iter().map(|t| &t.position).zip(loads);
        let impulse = rates::impulse(&rotation, r0, &base_wrench, tips);
        self.robot.set_rates(&self.force, &impulse);
    }

    /// The gathered base attitudes R0 (column-major).
    fn base_rotation(&self) -> [[Lanes<N>; 3]; 3] {
        std::array::from_fn(|c| std::array::from_fn(|i| self.base_pose[3 + 3 * c + i]))
    }

    /// The stage points of the lanes with a run on lanes (a lane whose
    /// point is not finite ends as the scalar stage would end it; a lane
    /// without a run takes a copy of the first that has one), each handed
    /// to its run where the run reads it ([`Simulation::reads_base_point`],
    /// [`Simulation::begin_robot_point`]), and their base pose (R0 from the
    /// quaternion as the runs compute it); `false` if no lane has a run.
    fn begin_points(&mut self) -> bool {
        let stages = self
            .lanes
            .each_ref()
            .map(|l| l.as_ref().map(|l| l.run.simulation().stage_index()));
        self.robot.prepare(stages);
        let finite = self.robot.point_finite();
        for i in (0..N).filter(|&i| stages[i].is_some() && !finite[i]) {
            let t = self.lanes[i].as_ref().expect("a run").run.simulation().stage_time();
            self.end(i, Stop::Error(SimError::NonFinite { t }));
        }
        let Some(first) = self.lanes.iter().position(Option::is_some) else {
            return false;
        };
        if self.out.is_none() {
            let model: &Model = self.lanes[first].as_ref().expect("a run").run.simulation().model();
            self.out = Some(LaneStage::for_model(model));
            self.force = vec![Lanes::splat(0.0); model.nv()];
            self.wrenches = vec![Lanes::splat(0.0); 6 * model.arms.len()];
            self.joints = model.arms.iter().map(|a| a.joints.clone()).collect();
            self.twists = vec![Lanes::splat(0.0); 6 * model.arms.len()];
            self.tip_bias = vec![[Lanes::splat(0.0); 6]; model.arms.len()];
        }
        for i in 0..N {
            let Some(lane) = self.lanes[i].as_mut() else {
                self.robot.copy_point(first, i);
                continue;
            };
            let sim = lane.run.simulation_mut();
            if sim.reads_base_point() {
                self.robot.hand_point(i, sim);
            }
        }
        self.base_pose[..3].copy_from_slice(&self.robot.r0());
        let rotation = rates::rotation(&self.robot.quaternion());
        self.base_pose[3..].copy_from_slice(rotation.as_flattened());
        true
    }
}

impl<const N: usize> Worker<'_, '_, N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Writes each lane of the lane stage into its run's snapshot, one lane
    /// after the other: what the run reads at its stage (the tips' motion,
    /// J eta and the tips in inertial space evaluated on lanes; M, C, the
    /// Jacobians and the base-frame tip poses only where
    /// [`Simulation::reads_matrices`]; not the factors, which
    /// only the lane solve reads, but whether M is positive definite).
    fn scatter(&mut self) {
        let lanes = self.out.as_ref().expect("gathered");
        let definite = lanes.positive_definite();
        for ((twist, jac), joints) in self.twists.chunks_exact_mut(6).zip(&lanes.jacobians).zip(&self.joints) {
            let eta = self.robot.eta();
            let qd = &eta[6 + joints.start..6 + joints.end];
            twist.copy_from_slice(&tip_map::twist(&jac.base, &jac.joints, &eta[..6], qd));
        }
        let (r0, rotation) = (self.base_pose[..3].try_into().expect("r0"), self.base_rotation());
        self.tips.clear();
        for (pose, twist) in lanes.tip_poses.iter().zip(self.twists.chunks_exact(6)) {
            let twist = twist.try_into().expect("6 per arm");
            self.tips.push(tip_map::inertial(r0, &rotation, pose, twist));
        }
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            let Some(lane) = lane else { continue };
            let sim = lane.run.simulation_mut();
            let reads = sim.reads_matrices();
            let tips = sim.set_lane_stage(definite[i]);
            for ((dst, tip), twist) in tips.iter_mut().zip(&self.tips).zip(self.twists.chunks_exact(6)) {
                read_tip(tip, twist, i, dst);
            }
            let out = sim.stage_out();
            if reads {
                read_lane(&lanes.m, i, out.m.as_mut_slice());
                for (dst, l) in out.jacobians.iter_mut().zip(&lanes.jacobians) {
                    read_lane(&l.base, i, dst.base.as_mut_slice());
                    read_lane(&l.joints, i, dst.joints.as_mut_slice());
                }
                for (dst, l) in out.tip_poses.iter_mut().zip(&lanes.tip_poses) {
                    read_lane(l.rotation.as_flattened(), i, dst.rotation.as_flattened_mut());
                    read_lane(&l.origin, i, &mut dst.origin);
                }
                read_lane(&lanes.c, i, out.c.as_mut_slice());
            }
        }
    }
}

/// The inputs, scratch and torques of the controllers' tails on lanes.
struct LaneTail<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// b, then r.
    rhs: Vec<Lanes<N>>,
    /// Fh_b of each arm.
    tip_wrenches: Vec<[Lanes<N>; 6]>,
    /// Fb.
    base_wrench: [Lanes<N>; 6],
    scratch: TailScratch<Lanes<N>>,
    tau: Vec<Lanes<N>>,
    /// One lane's torques.
    lane_tau: Vec<f64>,
}

impl<const N: usize> Default for LaneTail<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    fn default() -> Self {
        LaneTail {
            rhs: Vec::new(),
            tip_wrenches: Vec::new(),
            base_wrench: [Lanes::splat(0.0); 6],
            scratch: TailScratch::new(0),
            tau: Vec::new(),
            lane_tau: Vec::new(),
        }
    }
}

impl<const N: usize> LaneTail<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Buffers for the task layout of `reduction` and `arms` arms.
    fn size(&mut self, reduction: &Reduction<Lanes<N>>, arms: usize) {
        let (k, n) = (reduction.task_rows(), reduction.joint_count());
        if self.rhs.len() != k || self.tau.len() != n {
            self.rhs = vec![Lanes::splat(0.0); k];
            self.tip_wrenches = vec![[Lanes::splat(0.0); 6]; arms];
            self.scratch = TailScratch::new(n);
            self.tau = vec![Lanes::splat(0.0); n];
            self.lane_tau = vec![0.0; n];
        }
    }
}

/// Ends the run in `lane` (its row) and frees the lane.
fn end_lane(queue: &Queue<'_>, lane: &mut Option<Lane<'_>>, stop: Stop) -> Result<(), StudyError> {
    let Lane { params, run } = lane.take().expect("a run in the lane");
    let outcome = match stop {
        Stop::Finished => catch_unwind(AssertUnwindSafe(|| run.finish(None))),
        Stop::Error(e) => catch_unwind(AssertUnwindSafe(|| run.finish(Some(e)))),
        Stop::Panic(outcome) => Ok(outcome),
    }
    .unwrap_or_else(|payload| panic_failure(&*payload));
    queue.finish(&params, checked(outcome, &queue.columns.metrics))
}

/// How a lane's run stopped.
enum Stop {
    Finished,
    Error(SimError),
    /// A panic, as the failed outcome the scalar path gives.
    Panic(RunOutcome),
}

/// `f` with its error and any panic as a [`Stop`].
fn guarded<T>(f: impl FnOnce() -> Result<T, SimError>) -> Result<T, Stop> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(Stop::Error),
        Err(payload) => Err(Stop::Panic(panic_failure(&*payload))),
    }
}

/// Lane `i` of a tip in inertial space and of its twist `twist`.
fn read_tip<const N: usize>(tip: &InertialTip<Lanes<N>>, twist: &[Lanes<N>], i: usize, dst: &mut TipMotion)
where
    LaneCount<N>: SupportedLaneCount,
{
    read_lane(&tip.position, i, dst.position.as_mut_slice());
    read_lane(tip.rotation.as_flattened(), i, dst.rotation.as_mut_slice());
    read_lane(&tip.velocity, i, dst.velocity.as_mut_slice());
    read_lane(&tip.angular_velocity, i, dst.angular_velocity.as_mut_slice());
    read_lane(twist, i, dst.twist_base.as_mut_slice());
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, mpsc};
    use std::time::Duration;

    use super::*;

    /// `f` on its own thread; its result, or a failure if it takes more
    /// than a few seconds (a worker that would wait for ever).
    fn within_seconds<R: Send + 'static>(f: impl FnOnce() -> R + Send + 'static) -> mpsc::Receiver<R> {
        let (send, receive) = mpsc::channel();
        std::thread::spawn(move || send.send(f()));
        receive
    }

    fn until_someone_waits(handover: &Handover<usize>) {
        while !handover.someone_waits() {
            std::thread::yield_now();
        }
    }

    #[test]
    fn a_waiting_worker_gets_half_of_the_runs_of_a_busy_one() {
        let handover = Arc::new(Handover::new(2));
        for (held, handed) in [
            (vec![Some(1), Some(2), Some(3), None], vec![3]),
            (vec![Some(1); 4], vec![1, 1]),
        ] {
            let waiter = Arc::clone(&handover);
            let got = within_seconds(move || waiter.wait_for_runs(4));
            until_someone_waits(&handover);
            let mut runs = held.clone();
            handover.hand_over(&mut runs);
            let got = got.recv_timeout(Duration::from_secs(10)).expect("the waiter got runs");
            assert_eq!(got, handed);
            assert_eq!(runs.iter().flatten().count() + got.len(), held.iter().flatten().count());
        }
    }

    #[test]
    fn nothing_is_handed_over_to_nobody_or_while_runs_wait_to_be_taken() {
        let handover = Handover::new(2);
        let mut runs = vec![Some(1), Some(2)];
        handover.hand_over(&mut runs);
        assert_eq!(runs, [Some(1), Some(2)], "no worker waits");
        let mut one = vec![Some(7), None];
        handover.state().waiting = 1;
        handover.hand_over(&mut one);
        assert_eq!(one, [Some(7), None], "a single run is kept");
        handover.hand_over(&mut runs);
        assert_eq!(
            (runs.as_slice(), handover.state().runs.clone()),
            ([Some(1), None].as_slice(), vec![2])
        );
        let mut more = vec![Some(3), Some(4)];
        handover.hand_over(&mut more);
        assert_eq!(more, [Some(3), Some(4)], "a run handed over is still to be taken");
    }

    #[test]
    fn the_study_ends_when_every_worker_waits_or_panicked() {
        let handover = Arc::new(Handover::<usize>::new(3));
        let first = Arc::clone(&handover);
        let first = within_seconds(move || first.wait_for_runs(4));
        let panicking = Arc::clone(&handover);
        let panicked = std::thread::spawn(move || {
            let _leaving = Leaving(&*panicking);
            panic!("a worker that panics");
        });
        assert!(panicked.join().is_err());
        let last = Arc::clone(&handover);
        let last = within_seconds(move || last.wait_for_runs(4));
        for done in [first, last] {
            assert_eq!(
                done.recv_timeout(Duration::from_secs(10))
                    .expect("no worker waits for ever"),
                Vec::<usize>::new()
            );
        }
    }
}
