//! The ensemble engine: many runs of the model integrated side by side in SIMD lanes, each
//! ended as soon as its fate is known, its lane then taken by the next run.
//!
//! Every experiment is thousands of independent runs. The engine advances [`LANES`] of them in
//! lockstep, one RK4 step of all lanes at a time (`ensemble/kernel.rs`: structure-of-arrays lanes, a
//! vectorised `sin`/`cos`, AVX2 when the processor has it), and keeps for each run exactly what
//! [`Run::diagnose`] keeps: the amplitudes of the steady window, its stroboscopic sections, the
//! verdict on the motion. A lane becomes free when its run
//!
//! - reaches `t_end`;
//! - capsizes or diverges;
//! - **has converged on a periodic orbit** (when [`DiagnosticsOptions::early_stop`] is on, the
//!   default): its sections return to themselves after `p` forcing periods, contracting, with
//!   less than [`convergence::TOLERANCE`] left to go ([`convergence`] gives the test). The run
//!   then goes on for one more cycle of `p` periods, over which its amplitudes are measured at
//!   full step resolution; its steady window is that converged cycle, repeated over the
//!   sections the full-length window would have held (so that the classification, basin
//!   signatures and bifurcation points come out as they would).
//!
//! - **has reached an attractor already found**, when the job source knows some
//!   ([`recurrence`]: a basin with `--recurrence`): its sections have followed the
//!   attractor's cycle of points for a few cycles, contracting. Its diagnosis says which
//!   ([`Diagnosis::reached`]); its amplitudes are the source's to give.
//!
//! Runs that are chaotic, quasi-periodic or still drifting at `t_end` run to `t_end` and are
//! classified as by [`Run::diagnose`].
//!
//! **What a result depends on.** A lane's arithmetic involves only its own state, parameters
//! and time, with the same operations whatever the lane, its neighbours or the vector width,
//! so a run's diagnosis is the same bits whichever batch, lane or thread ran it: results do not
//! depend on the number of threads or of lanes. Against the plain path ([`Run::diagnose`], the
//! C library's `sin`/`cos`), the polynomial `sin`/`cos` differ by an ulp or two; the tests
//! measure what that does to a state at T = 100.
//!
//! **The largest Lyapunov exponent** ([`DiagnosticsOptions::lyapunov`]) is computed in lanes
//! too: each lane carries a tangent vector through the same RK4 step of the variational
//! equations, renormalised once per forcing period and on entering the steady window, as the
//! plain path's `TangentFlow` does (such runs go to `t_end`: the exponent is a window average).
//! The four-exponent spectrum and the frequency spectrum are not computed in lanes: with them,
//! runs go through [`Run::diagnose`] on rayon.

// Lane loops run over the lane index, which indexes several arrays at once: the form LLVM
// vectorises.
#![allow(clippy::needless_range_loop)]

pub(crate) mod convergence;
pub(crate) mod kernel;
pub(crate) mod recurrence;
mod window_harmonics;

use crate::analysis::{
    harmonics, regime, Diagnosis, DiagnosticsOptions, EarlyStop, ExponentConvergence,
};
use crate::model::lanes::{self, LaneModel, LaneStates};
use crate::model::State;
use crate::simulation::{Ending, Run, RunOutcome, Section, SectionCollector};
use crate::work::{Control, Progress};
use convergence::Convergence;
use pulp::{Scalar, Simd};
use rayon::prelude::*;
use recurrence::{KnownAttractors, Recurrence};

/// Runs advanced in lockstep by one engine: two AVX2 registers of `f64` per state component
/// (measured faster than one: the fused multiply-add chains need the independent work).
pub const LANES: usize = 8;

/// The fewest runs one thread is given at a time in lanes (its lanes full but for the last few
/// runs): a batch of runs spreads over `runs / CHUNK_RUNS` threads at most.
pub const CHUNK_RUNS: usize = 4 * LANES;

/// A lane's forcing phase is turned on from step to step (one rounding a step) and computed
/// afresh this often (in steps of its run), so that it stays within a few ulps.
const RESYNC_EVERY: f64 = 64.0;

/// How often (in lockstep steps) the engine looks at the stop flag.
const POLL_EVERY: u64 = 256;

/// Diagnoses every run, on the ensemble engine, in parallel on rayon's current pool; the
/// result is in the order of `runs`, `None` for runs a stop cut short or skipped.
///
/// Reports every run to `ctl.progress` when it finishes or is skipped. With the four-exponent
/// spectrum or the frequency spectrum asked for, every run goes through [`Run::diagnose`]
/// instead.
pub fn diagnose_all<M: LaneModel>(
    runs: &[Run<M>],
    opts: &DiagnosticsOptions,
    ctl: &Control,
) -> Vec<Option<Diagnosis>> {
    in_chunks(
        runs,
        opts,
        ctl,
        |chunk| Queue {
            runs: chunk,
            next: 0,
            results: vec![None; chunk.len()],
            progress: ctl.progress,
        },
        |queue| {
            // Runs a stop left unstarted are reported as done too.
            for _ in queue.next..queue.runs.len() {
                ctl.progress.point_done();
            }
            queue.results
        },
    )
}

/// Splits `items` into chunks, each driven to its end by a job source `make(chunk)` on one of
/// rayon's threads, and concatenates `collect(jobs)` of the chunks in order.
pub(crate) fn in_chunks<'a, T: Sync, J: Jobs, R: Send>(
    items: &'a [T],
    opts: &DiagnosticsOptions,
    ctl: &Control,
    make: impl Fn(&'a [T]) -> J + Sync,
    collect: impl Fn(J) -> Vec<R> + Sync,
) -> Vec<R> {
    let threads = rayon::current_num_threads().max(1);
    // In lanes: enough chunks for the threads to share the work evenly, each long enough that
    // its lanes stay full but for the last few runs. On the plain path: one item a task.
    let chunk = if needs_every_step(opts) {
        1
    } else {
        (items.len() / (4 * threads)).clamp(CHUNK_RUNS, 256)
    };
    items
        .par_chunks(chunk)
        .flat_map_iter(|chunk| {
            let mut jobs = make(chunk);
            drive(&mut jobs, opts, ctl);
            collect(jobs)
        })
        .collect()
}

/// Whether these options need a run's every step, which the lanes do not keep.
pub(crate) fn needs_every_step(opts: &DiagnosticsOptions) -> bool {
    opts.lyapunov_spectrum || opts.spectrum
}

/// A source of runs for the engine and a sink for their diagnoses: a queue of independent
/// runs, chains of runs each started from the previous one's result (continuation), runs
/// continued until they settle (basin cells). The source reports its points' progress.
pub(crate) trait Jobs {
    /// The model the runs integrate.
    type Model: LaneModel;
    /// The next run to start, with a key the engine hands back with its diagnosis; `None`
    /// when no run is ready (for now, or for good once no run is in flight).
    fn next(&mut self) -> Option<(usize, Run<Self::Model>)>;
    /// The diagnosis of the run started under `key`.
    fn finish(&mut self, key: usize, diagnosis: Diagnosis);
    /// The attractors a run is labelled with, and ended, as soon as it reaches one (none by
    /// default; honoured in lanes without the Lyapunov exponent, whose window average needs
    /// the whole run).
    fn known_attractors(&self) -> Option<&KnownAttractors> {
        None
    }
    /// Each stroboscopic section of the run started under `key`, in order, as it is reached
    /// (nothing by default: for the experiments that follow every section of every run, not
    /// only those of the steady window the diagnosis keeps).
    fn on_section(&mut self, _key: usize, _section: &Section) {}
}

/// A run's sections handed to its job source as the plain path reaches them.
struct SectionsTo<'a, J> {
    jobs: &'a mut J,
    key: usize,
}

impl<J: Jobs> crate::simulation::Observer for SectionsTo<'_, J> {
    fn on_section(&mut self, section: &Section) {
        self.jobs.on_section(self.key, section);
    }
}

/// Independent runs, diagnosed in order of the slice.
struct Queue<'a, M> {
    runs: &'a [Run<M>],
    next: usize,
    results: Vec<Option<Diagnosis>>,
    progress: &'a dyn Progress,
}

impl<M: LaneModel> Jobs for Queue<'_, M> {
    type Model = M;
    fn next(&mut self) -> Option<(usize, Run<M>)> {
        let run = *self.runs.get(self.next)?;
        self.next += 1;
        Some((self.next - 1, run))
    }
    fn finish(&mut self, key: usize, diagnosis: Diagnosis) {
        self.results[key] = Some(diagnosis);
        self.progress.point_done();
    }
}

/// Runs `jobs` to the end on this thread, [`LANES`] at a time, with the AVX2 build of the
/// loop when the processor has it — or, when the options need what the lanes do not compute
/// (the four-exponent spectrum, the frequency spectrum), one at a time through
/// [`Run::diagnose`]; so are runs integrated by another method than RK4. Once `ctl.stop` is
/// set, runs in flight are dropped (their keys never finish) and no run starts.
pub(crate) fn drive<J: Jobs>(jobs: &mut J, opts: &DiagnosticsOptions, ctl: &Control) {
    if needs_every_step(opts) {
        while !ctl.stopped() {
            let Some((key, run)) = jobs.next() else {
                return;
            };
            let d = run.diagnose(opts, &mut SectionsTo { jobs, key }, ctl.stop);
            if d.outcome.ending.is_interrupted() {
                return;
            }
            jobs.finish(key, d);
        }
        return;
    }
    let mut jobs = AdaptiveApart { jobs, opts, ctl };
    pulp::Arch::new().dispatch(Lanes {
        jobs: &mut jobs,
        opts,
        ctl,
    });
}

/// A job source as the lanes see it: the lanes integrate by RK4 alone, so a run of another
/// method ([`crate::Method::Dop853`]) is diagnosed through [`Run::diagnose`] as soon as it
/// comes, on this thread, and only RK4 runs are handed on.
struct AdaptiveApart<'a, J> {
    jobs: &'a mut J,
    opts: &'a DiagnosticsOptions,
    ctl: &'a Control<'a>,
}

impl<J: Jobs> Jobs for AdaptiveApart<'_, J> {
    type Model = J::Model;
    fn next(&mut self) -> Option<(usize, Run<J::Model>)> {
        loop {
            let (key, run) = self.jobs.next()?;
            if run.spec().method == crate::Method::Rk4 {
                return Some((key, run));
            }
            let jobs = &mut *self.jobs;
            let d = run.diagnose(self.opts, &mut SectionsTo { jobs, key }, self.ctl.stop);
            if d.outcome.ending.is_interrupted() {
                return None;
            }
            self.jobs.finish(key, d);
        }
    }
    fn finish(&mut self, key: usize, diagnosis: Diagnosis) {
        self.jobs.finish(key, diagnosis);
    }
    fn known_attractors(&self) -> Option<&KnownAttractors> {
        self.jobs.known_attractors()
    }
    fn on_section(&mut self, key: usize, section: &Section) {
        self.jobs.on_section(key, section);
    }
}

/// Runs every run of `groups` (job sources of at most [`LANES`] runs each, all started at
/// once) in lockstep: the groups, split over rayon's current number of threads, are all
/// advanced past section `k` of `sections` (increasing), then `at(k, snapshots)` is called on
/// this thread with `snapshot(group, k)` of every group, in order; then on to the next `k`,
/// and after the last the runs go on to their ends. The same numbers as [`in_chunks`] (the
/// lanes' arithmetic does not depend on what else is in flight), time-major instead of
/// run-major: what a watcher of an ensemble's cloud needs. A thread waits once it is two
/// snapshots ahead of `at` (memory stays bounded whatever `at` costs). Once `ctl.stop` is set,
/// runs in flight are dropped (their keys never finish) and no more snapshots come. The
/// options must not need every step.
pub(crate) fn in_lockstep<J: Jobs + Send, P: Send>(
    groups: &mut [J],
    opts: &DiagnosticsOptions,
    ctl: &Control,
    sections: &[u64],
    snapshot: impl Fn(&J, u64) -> P + Sync,
    mut at: impl FnMut(u64, Vec<P>),
) {
    assert!(!needs_every_step(opts), "the lanes do not keep every step");
    let threads = rayon::current_num_threads().clamp(1, groups.len().max(1));
    let per_thread = groups.len().div_ceil(threads).max(1);
    std::thread::scope(|scope| {
        let receivers: Vec<_> = groups
            .chunks_mut(per_thread)
            .map(|part| {
                let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<P>>(1);
                let snapshot = &snapshot;
                scope.spawn(move || {
                    pulp::Arch::new().dispatch(InLockstep {
                        groups: part,
                        opts,
                        ctl,
                        sections,
                        snapshot,
                        tx,
                    })
                });
                rx
            })
            .collect();
        'sections: for &k in sections {
            if ctl.stopped() {
                break;
            }
            let mut all = Vec::new();
            for rx in &receivers {
                match rx.recv() {
                    Ok(part) => all.extend(part),
                    Err(_) => break 'sections,
                }
            }
            at(k, all);
        }
        // The workers finish their runs once the last snapshot is taken (or they stopped).
    });
}

/// The memory a run takes in flight in [`in_lockstep`]: its share of a batch of lanes, the
/// section it keeps (with `section_limit` 1) and its convergence test's history.
pub(crate) fn lockstep_bytes_per_run<M: LaneModel>() -> usize {
    std::mem::size_of::<Batch<pulp::Scalar, LANES, true, M>>().div_ceil(LANES)
        + std::mem::size_of::<Section>()
        + convergence::HISTORY * std::mem::size_of::<State>()
}

/// One thread's groups of [`in_lockstep`], in lanes built for the instruction set
/// [`pulp::Arch`] finds.
struct InLockstep<'a, J, F, P> {
    groups: &'a mut [J],
    opts: &'a DiagnosticsOptions,
    ctl: &'a Control<'a>,
    sections: &'a [u64],
    snapshot: &'a F,
    tx: std::sync::mpsc::SyncSender<Vec<P>>,
}

impl<J: Jobs, P, F: Fn(&J, u64) -> P> pulp::WithSimd for InLockstep<'_, J, F, P> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        if self.opts.lyapunov {
            self.advance::<S, true>(simd);
        } else {
            self.advance::<S, false>(simd);
        }
    }
}

impl<J: Jobs, P, F: Fn(&J, u64) -> P> InLockstep<'_, J, F, P> {
    #[inline(always)]
    fn advance<S: Simd, const TANGENT: bool>(self, simd: S) {
        let mut batches: Vec<Batch<S, LANES, TANGENT, J::Model>> = self
            .groups
            .iter_mut()
            .map(|group| {
                let mut batch = Batch::new(simd, *self.opts);
                batch.fill(group, self.ctl);
                batch
            })
            .collect();
        for &k in self.sections {
            for (batch, group) in batches.iter_mut().zip(self.groups.iter_mut()) {
                batch.advance_past(k, group, self.ctl);
            }
            if self.ctl.stopped() {
                return;
            }
            let snapshots = self.groups.iter().map(|g| (self.snapshot)(g, k)).collect();
            if self.tx.send(snapshots).is_err() {
                return;
            }
        }
        for (batch, group) in batches.iter_mut().zip(self.groups.iter_mut()) {
            batch.drive(group, self.ctl);
        }
    }
}

/// The lanes' loop, built for the instruction set [`pulp::Arch`] finds: with or without
/// tangent vectors, so that the plain model's carries none of the tangent flow's work.
struct Lanes<'a, J> {
    jobs: &'a mut J,
    opts: &'a DiagnosticsOptions,
    ctl: &'a Control<'a>,
}

impl<J: Jobs> pulp::WithSimd for Lanes<'_, J> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        if self.opts.lyapunov {
            Batch::<S, LANES, true, J::Model>::new(simd, *self.opts).drive(self.jobs, self.ctl);
        } else {
            Batch::<S, LANES, false, J::Model>::new(simd, *self.opts).drive(self.jobs, self.ctl);
        }
    }
}

/// Whether a step `h` is shorter than the run's `dt` (a run's last step may be): a step of
/// length `dt` to rounding (`t_next − t` differs from `dt` by an ulp of `t`) is not. Tested
/// where it is used rather than kept in an array: the measured loop is faster so.
#[inline(always)]
fn shortened(h: f64, dt: f64) -> bool {
    (h - dt).abs() > 1e-9 * dt
}

/// A mask's lanes as all-ones or all-zeros bits, to be or-ed across registers.
#[inline(always)]
fn mask_bits<S: Simd>(s: S, mask: S::m64s) -> S::u64s {
    s.select_u64s(mask, s.splat_u64s(u64::MAX), s.splat_u64s(0))
}

/// Whether any lane of bits from [`mask_bits`] is set.
#[inline(always)]
fn any_set<S: Simd>(s: S, bits: S::u64s) -> bool {
    s.first_true_m64s(s.equal_u64s(bits, s.splat_u64s(u64::MAX))) < S::F64_LANES
}

/// [`shortened`] on a register of lanes.
#[inline(always)]
fn shortened_mask<S: Simd>(s: S, h: S::f64s, dt: S::f64s) -> S::m64s {
    s.greater_than_f64s(
        s.abs_f64s(s.sub_f64s(h, dt)),
        s.mul_f64s(s.splat_f64s(1e-9), dt),
    )
}

/// What the engine keeps of the run in one lane, besides its vector state.
struct LaneRun<M> {
    key: usize,
    run: Run<M>,
    period: f64,
    /// The index of the next stroboscopic section.
    next_k: u64,
    sections: SectionCollector,
    convergence: Convergence,
    /// Set once the run has converged: the time of the section, and the period.
    converged: Option<(f64, usize)>,
    /// The sections after convergence (index, state): the converged cycle.
    cycle: Vec<(u64, State)>,
    /// Set when convergence came too late to save anything: the run goes to its end.
    stop_testing: bool,
    /// The run's sections against the job source's known attractors, and the attractor it
    /// reached.
    recurrence: Recurrence,
    reached: Option<usize>,
    /// With the Lyapunov exponent: Benettin's sums, as [`crate::analysis::lyapunov`] keeps them.
    exponent: Option<ExponentSums>,
    /// The steady window's whole roll cycles, as its first section's index and its forcing
    /// periods, and once the window is closed, the harmonics over them.
    harmonic_window: Option<(u64, u64)>,
    harmonics: Option<crate::analysis::Harmonics>,
}

/// The log stretch of a lane's tangent vector, summed at each renormalisation over the run and
/// over the steady window, as `TangentFlow` does on the plain path: renormalised once per
/// forcing period (every `round(2π/(Ω·dt))` steps) and on entering the window, lengths in the
/// energy norm `(ω1, 1, ω2, 1)`.
#[derive(Debug, Clone, Copy)]
struct ExponentSums {
    weights: [f64; 4],
    steps_per_renormalisation: f64,
    window_began: Option<f64>,
    log_growth_run: f64,
    log_growth_window: f64,
    /// The middle of the steady window, and the time and window sum at the first
    /// renormalisation past it (as `TangentFlow` keeps them).
    window_middle: f64,
    at_middle: Option<(f64, f64)>,
}

/// `L` lanes: the runs in them and their state as vectors, stepped with the instruction set `S`.
struct Batch<S: Simd, const L: usize, const TANGENT: bool, M: LaneModel> {
    simd: S,
    opts: DiagnosticsOptions,
    lanes: [Option<LaneRun<M>>; L],
    params: M::Lanes<L>,
    /// Each lane's forcing frequency Ω.
    omega: [f64; L],
    y: LaneStates<L>,
    t: [f64; L],
    /// Steps taken, as a float (exact below 2⁵³).
    n: [f64; L],
    dt: [f64; L],
    /// The forcing's turns over a step `dt` of each lane's run.
    turns: kernel::Turns<L>,
    /// `sin` and `cos` of the forcing phase `Ω t` at each lane's time: turned on step by step,
    /// and computed afresh every [`RESYNC_EVERY`] steps of the lane's run and after a shortened
    /// step.
    forcing_sin: [f64; L],
    forcing_cos: [f64; L],
    /// Steps to the next fresh computation of the forcing phase.
    resync_in: [f64; L],
    /// With the Lyapunov exponent: each lane's tangent vector, and the steps to its next
    /// renormalisation (+∞ without).
    v: LaneStates<L>,
    renormalise_in: [f64; L],
    t_end: [f64; L],
    /// The lane's run ends after this many steps.
    n_end: [f64; L],
    next_section: [f64; L],
    capsize: [f64; L],
    /// The steady window's start while the run has not reached it, then +∞: the first step
    /// at or after it restarts the amplitudes.
    window_pending: [f64; L],
    /// Largest |x| and |φ| over the whole run until it reaches the steady window, over the
    /// window from then on (over the converged cycle after an early stop).
    a1: [f64; L],
    a2: [f64; L],
    /// The harmonic sums of the lanes inside their windows.
    window_sums: window_harmonics::WindowSums<L>,
}

impl<S: Simd, const L: usize, const TANGENT: bool, M: LaneModel> Batch<S, L, TANGENT, M> {
    fn new(simd: S, opts: DiagnosticsOptions) -> Self {
        Self {
            simd,
            opts,
            lanes: std::array::from_fn(|_| None),
            params: M::Lanes::default(),
            omega: [crate::model::Params::default().omega; L],
            y: [[0.0; L]; 4],
            t: [0.0; L],
            n: [0.0; L],
            dt: [0.0; L],
            turns: kernel::Turns::of(simd, &[crate::model::Params::default().omega; L], &[0.0; L]),
            forcing_sin: [0.0; L],
            forcing_cos: [1.0; L],
            resync_in: [RESYNC_EVERY; L],
            v: [[0.0; L]; 4],
            renormalise_in: [f64::INFINITY; L],
            t_end: [0.0; L],
            n_end: [f64::INFINITY; L],
            next_section: [f64::INFINITY; L],
            capsize: [f64::INFINITY; L],
            window_pending: [f64::INFINITY; L],
            a1: [0.0; L],
            a2: [0.0; L],
            window_sums: window_harmonics::WindowSums::default(),
        }
    }

    /// Fills free lanes from `jobs`; `false` when every lane is free and nothing is ready.
    fn fill<J: Jobs<Model = M>>(&mut self, jobs: &mut J, ctl: &Control) -> bool {
        let mut busy = false;
        for lane in 0..L {
            if self.lanes[lane].is_none() && !ctl.stopped() {
                if let Some((key, run)) = jobs.next() {
                    self.start(lane, key, run, jobs);
                }
            }
            busy |= self.lanes[lane].is_some();
        }
        busy
    }

    #[inline(always)]
    fn drive<J: Jobs<Model = M>>(&mut self, jobs: &mut J, ctl: &Control) {
        let mut since_poll = 0;
        while self.fill(jobs, ctl) {
            // Step until some lane finishes.
            loop {
                since_poll += 1;
                if since_poll == POLL_EVERY {
                    since_poll = 0;
                    if ctl.stopped() {
                        self.lanes = std::array::from_fn(|_| None);
                        return;
                    }
                }
                if self.step(jobs) {
                    break;
                }
            }
        }
    }

    /// Steps the lanes (filled once, never refilled) until each run in them has passed its
    /// section `k` or finished; `false` once none is left (all finished, or stopped).
    #[inline(always)]
    fn advance_past<J: Jobs<Model = M>>(&mut self, k: u64, jobs: &mut J, ctl: &Control) -> bool {
        let mut since_poll = 0;
        loop {
            let behind = self.lanes.iter().flatten().any(|lane| lane.next_k <= k);
            if !behind {
                return self.lanes.iter().any(Option::is_some);
            }
            since_poll += 1;
            if since_poll == POLL_EVERY {
                since_poll = 0;
                if ctl.stopped() {
                    self.lanes = std::array::from_fn(|_| None);
                    return false;
                }
            }
            self.step(jobs);
        }
    }

    /// Puts `run` into `lane` at its initial state.
    fn start<J: Jobs<Model = M>>(&mut self, lane: usize, key: usize, run: Run<M>, jobs: &mut J) {
        let spec = run.spec();
        let y0 = run.initial();
        run.system().set_lane(&mut self.params, lane);
        let omega = run.params().omega;
        self.omega[lane] = omega;
        for c in 0..4 {
            self.y[c][lane] = y0[c];
        }
        let period = run.params().forcing_period();
        let window_start = run.steady_start();
        self.t[lane] = 0.0;
        self.n[lane] = 0.0;
        self.dt[lane] = spec.dt;
        self.turns
            .set_lane(lane, &kernel::Turns::of(Scalar, &[omega], &[spec.dt]), 0);
        let (sin_f, cos_f) = kernel::forcing_phase(Scalar, &[omega], &[0.0]);
        self.forcing_sin[lane] = sin_f[0];
        self.forcing_cos[lane] = cos_f[0];
        self.resync_in[lane] = RESYNC_EVERY;
        self.t_end[lane] = spec.t_end;
        self.n_end[lane] = run.steps() as f64;
        self.next_section[lane] = period;
        self.capsize[lane] = spec.capsize_angle;
        // The initial state is step 0 of the run, in the window when the window is the whole
        // run.
        self.window_pending[lane] = if 0.0 >= window_start {
            f64::INFINITY
        } else {
            window_start
        };
        self.a1[lane] = y0[crate::model::X].abs();
        self.a2[lane] = y0[crate::model::PHI].abs();
        let mut lane_run = LaneRun {
            key,
            run,
            period,
            next_k: 1,
            sections: SectionCollector::new(window_start, self.opts.section_limit),
            convergence: Convergence::default(),
            converged: None,
            cycle: Vec::new(),
            stop_testing: false,
            recurrence: Recurrence::default(),
            reached: None,
            exponent: None,
            harmonic_window: harmonics::HarmonicSums::window_periods(
                run.params().omega,
                window_start,
                spec.t_end,
            ),
            harmonics: None,
        };
        self.window_sums.clear(lane);
        self.renormalise_in[lane] = f64::INFINITY;
        if TANGENT {
            let p = run.params();
            let weights = [p.omega1, 1.0, p.omega2, 1.0];
            let steps_per_renormalisation = (period / spec.dt).round().max(1.0);
            for c in 0..4 {
                self.v[c][lane] = 0.5 / weights[c];
            }
            self.renormalise_in[lane] = steps_per_renormalisation;
            lane_run.exponent = Some(ExponentSums {
                weights,
                steps_per_renormalisation,
                window_began: (window_start <= 0.0).then_some(0.0),
                log_growth_run: 0.0,
                log_growth_window: 0.0,
                window_middle: 0.5 * (window_start.max(0.0) + spec.t_end),
                at_middle: None,
            });
        }
        let initial = Section {
            k: 0,
            t: 0.0,
            state: y0,
            running_exponent: None,
            log_stretch: TANGENT.then_some(0.0),
        };
        crate::simulation::Observer::on_section(&mut lane_run.sections, &initial);
        jobs.on_section(lane_run.key, &initial);
        lane_run.convergence.push(y0);
        self.lanes[lane] = Some(lane_run);
        // A capsized initial state ends the run at once, as in the plain path.
        if y0[crate::model::PHI].abs() > spec.capsize_angle {
            self.finish(lane, Ending::Capsized { t: 0.0 }, 0.0, y0, jobs);
        }
    }

    /// One lockstep step of every lane; `true` when some lane finished.
    ///
    /// The engine's hot loop, kept as one function on purpose: its passes over the lanes'
    /// arrays (step lengths, the RK4 stages, the forcing phase, the branch-free checks) are
    /// written a whole register at a time so that each pass's vector loads take what the one
    /// before stored (that ordering is worth 2 ms of 25 in `ensemble_64_runs_1_thread`,
    /// BENCHMARKS.md "Where the time goes"), and in one body the compiler schedules them
    /// together. The scalar pass at its end runs only when a lane has fired.
    #[inline(always)]
    fn step<J: Jobs<Model = M>>(&mut self, jobs: &mut J) -> bool {
        // The lanes' bookkeeping, a register at a time (whole-register loads and stores: the
        // next step's loads then take what this one stored without waiting).
        let s = self.simd;
        let ld = lanes::load::<S, L>;
        let st = lanes::store::<S, L>;
        let registers = lanes::registers::<S, L>();
        let mut t_next = [0.0; L];
        let mut h = [0.0; L];
        let mut section_due = s.splat_u64s(0);
        let mut shortened_any = s.splat_u64s(0);
        for j in 0..registers {
            let dt = ld(&self.dt, j);
            let next = s.min_f64s(
                s.mul_f64s(s.add_f64s(ld(&self.n, j), s.splat_f64s(1.0)), dt),
                ld(&self.t_end, j),
            );
            let step = s.sub_f64s(next, ld(&self.t, j));
            st(&mut t_next, j, next);
            st(&mut h, j, step);
            let due = s.less_than_or_equal_f64s(ld(&self.next_section, j), next);
            section_due = s.or_u64s(section_due, mask_bits(s, due));
            let short = shortened_mask(s, step, dt);
            shortened_any = s.or_u64s(shortened_any, mask_bits(s, short));
        }
        let regular = !any_set(s, shortened_any);
        if any_set(s, section_due) {
            self.sections(&t_next, jobs);
        }
        let y_before = self.y;
        let t_before = self.t;
        // Steps of length dt take their run's turns; a shortened step (a run's last) takes
        // turns of its own, lane by lane, so that no lane's numbers depend on another's.
        let forcing = (&self.forcing_sin, &self.forcing_cos);
        let own_turns;
        let turns = if regular {
            &self.turns
        } else {
            let mut turns = self.turns;
            let own = kernel::Turns::of(self.simd, &self.omega, &h);
            for i in 0..L {
                if shortened(h[i], self.dt[i]) {
                    turns.set_lane(i, &own, i);
                }
            }
            own_turns = turns;
            &own_turns
        };
        let tangent = if TANGENT { Some(&mut self.v) } else { None };
        kernel::rk4::<S, L, M>(
            self.simd,
            &self.params,
            &mut self.y,
            forcing,
            &h,
            turns,
            tangent,
        );
        // The forcing phase at the step's end: turned on, or afresh where due.
        let mut resync_due = s.splat_u64s(0);
        for j in 0..registers {
            let (sin, cos) = lanes::rotated(
                s,
                (ld(&self.forcing_sin, j), ld(&self.forcing_cos, j)),
                (ld(&turns.full.0, j), ld(&turns.full.1, j)),
            );
            st(&mut self.forcing_sin, j, sin);
            st(&mut self.forcing_cos, j, cos);
            let resync_in = s.sub_f64s(ld(&self.resync_in, j), s.splat_f64s(1.0));
            st(&mut self.resync_in, j, resync_in);
            let due = s.less_than_or_equal_f64s(resync_in, s.splat_f64s(0.0));
            resync_due = s.or_u64s(resync_due, mask_bits(s, due));
        }
        if !regular || any_set(s, resync_due) {
            let (fresh_sin, fresh_cos) = kernel::forcing_phase(self.simd, &self.omega, &t_next);
            for i in 0..L {
                if shortened(h[i], self.dt[i]) || self.resync_in[i] <= 0.0 {
                    self.forcing_sin[i] = fresh_sin[i];
                    self.forcing_cos[i] = fresh_cos[i];
                    self.resync_in[i] = RESYNC_EVERY;
                }
            }
        }
        // Inside the steady windows: the harmonics' trapezoids of the step.
        if self.window_sums.any_open() {
            let resync_in = &self.resync_in;
            let fresh = |i: usize| resync_in[i] == RESYNC_EVERY;
            let resynced = !regular || any_set(s, resync_due);
            self.window_sums.step(
                &t_next,
                &self.y,
                (&self.forcing_sin, &self.forcing_cos),
                (&turns.half.0, &turns.half.1),
                resynced.then_some(&fresh as &dyn Fn(usize) -> bool),
                &self.omega,
            );
        }
        // Branch-free checks of every lane (the scalar pass below runs only when one fires).
        let mut fired_any = s.splat_u64s(0);
        for j in 0..registers {
            let t = ld(&t_next, j);
            let n = s.add_f64s(ld(&self.n, j), s.splat_f64s(1.0));
            st(&mut self.t, j, t);
            st(&mut self.n, j, n);
            let (x, xd) = (ld(&self.y[0], j), ld(&self.y[1], j));
            let (phi, phid) = (ld(&self.y[2], j), ld(&self.y[3], j));
            // `sum · 0` is 0 unless a component is infinite or NaN (or they overflow); such a
            // state, or one with 1 + x ≤ 0, leaves the amplitudes alone.
            let sum = s.add_f64s(s.add_f64s(x, xd), s.add_f64s(phi, phid));
            let finite = s.equal_f64s(s.mul_f64s(sum, s.splat_f64s(0.0)), s.splat_f64s(0.0));
            let spring = s.greater_than_f64s(s.add_f64s(s.splat_f64s(1.0), x), s.splat_f64s(0.0));
            let valid = s.and_m64s(finite, spring);
            let zero = s.splat_f64s(0.0);
            let ax = s.select_f64s(valid, s.abs_f64s(x), zero);
            let aphi = s.select_f64s(valid, s.abs_f64s(phi), zero);
            let (a1, a2) = (ld(&self.a1, j), ld(&self.a2, j));
            st(&mut self.a1, j, s.max_f64s(ax, a1));
            st(&mut self.a2, j, s.max_f64s(aphi, a2));
            let mut fired = s.or_m64s(
                s.or_m64s(
                    s.not_m64s(valid),
                    s.greater_than_f64s(aphi, ld(&self.capsize, j)),
                ),
                s.or_m64s(
                    s.greater_than_or_equal_f64s(n, ld(&self.n_end, j)),
                    s.greater_than_or_equal_f64s(t, ld(&self.window_pending, j)),
                ),
            );
            if TANGENT {
                let due = s.sub_f64s(ld(&self.renormalise_in, j), s.splat_f64s(1.0));
                st(&mut self.renormalise_in, j, due);
                fired = s.or_m64s(fired, s.less_than_or_equal_f64s(due, zero));
            }
            fired_any = s.or_u64s(fired_any, mask_bits(s, fired));
        }
        if !any_set(s, fired_any) {
            return false;
        }
        let mut finished = false;
        for lane in 0..L {
            if self.lanes[lane].is_none() {
                continue;
            }
            if TANGENT {
                self.renormalise_if_due(lane);
            }
            let y = self.state(lane);
            let finite = y.iter().all(|v| v.is_finite());
            let valid = finite && 1.0 + y[crate::model::X] > 0.0;
            if valid && self.t[lane] >= self.window_pending[lane] {
                // The first step of the steady window: the amplitudes start again from it.
                self.window_pending[lane] = f64::INFINITY;
                self.a1[lane] = y[crate::model::X].abs();
                self.a2[lane] = y[crate::model::PHI].abs();
            }
            let ending = if !finite {
                Some(Ending::Diverged {
                    t: t_before[lane],
                    why: crate::simulation::Divergence::NonFinite,
                })
            } else if !valid {
                Some(Ending::Diverged {
                    t: t_before[lane],
                    why: crate::simulation::Divergence::SpringCollapsed,
                })
            } else if y[crate::model::PHI].abs() > self.capsize[lane] {
                Some(Ending::Capsized { t: self.t[lane] })
            } else if self.n[lane] >= self.n_end[lane] {
                Some(Ending::Completed)
            } else {
                None
            };
            let Some(ending) = ending else { continue };
            let (steps, last) = match ending {
                Ending::Diverged { .. } => {
                    let before = std::array::from_fn(|c| y_before[c][lane]);
                    (self.n[lane] - 1.0, State::from(before))
                }
                _ => (self.n[lane], y),
            };
            self.finish(lane, ending, steps, last, jobs);
            finished = true;
        }
        finished
    }

    /// The tangent vector of `lane` in energy-norm coordinates, and its length.
    fn weighted_tangent(&self, lane: usize, weights: &[f64; 4]) -> ([f64; 4], f64) {
        let u: [f64; 4] = std::array::from_fn(|c| self.v[c][lane] * weights[c]);
        let length = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        (u, length)
    }

    /// Renormalises the tangent vector of `lane` when its run has entered the steady window
    /// or a forcing period has passed since the last time (the plain path's rule).
    fn renormalise_if_due(&mut self, lane: usize) {
        let t = self.t[lane];
        let Some((sums, window_start)) = self.lanes[lane]
            .as_ref()
            .and_then(|l| Some((l.exponent?, l.run.steady_start())))
        else {
            return;
        };
        let entering = sums.window_began.is_none() && t >= window_start;
        if !(entering || self.renormalise_in[lane] <= 0.0) {
            return;
        }
        let (u, length) = self.weighted_tangent(lane, &sums.weights);
        for c in 0..4 {
            self.v[c][lane] = u[c] / length / sums.weights[c];
        }
        let log = length.ln();
        self.renormalise_in[lane] = sums.steps_per_renormalisation;
        let sums = self.lanes[lane]
            .as_mut()
            .and_then(|l| l.exponent.as_mut())
            .expect("checked above");
        sums.log_growth_run += log;
        sums.log_growth_window += log;
        if entering {
            // What grew before the window counts for the run only.
            sums.log_growth_window = 0.0;
            sums.window_began = Some(t);
        } else if sums.window_began.is_some() && sums.at_middle.is_none() && t >= sums.window_middle
        {
            sums.at_middle = Some((t, sums.log_growth_window));
        }
    }

    /// How far `lane`'s window estimate can be trusted, once past the window's middle.
    fn convergence(&self, lane: usize, sums: &ExponentSums) -> Option<ExponentConvergence> {
        let (_, length) = self.weighted_tangent(lane, &sums.weights);
        ExponentConvergence::from_sums(
            sums.window_began?,
            sums.at_middle?,
            self.t[lane],
            sums.log_growth_window + length.ln(),
        )
    }

    /// The largest Lyapunov exponent of `lane` now: over the steady window once it has
    /// begun, over the run so far before (`None` at `t = 0` or when not finite).
    fn exponent(&self, lane: usize, sums: &ExponentSums) -> Option<f64> {
        let t = self.t[lane];
        let (_, length) = self.weighted_tangent(lane, &sums.weights);
        let (sum, elapsed) = match sums.window_began {
            Some(began) if t > began => (sums.log_growth_window, t - began),
            _ if t > 0.0 => (sums.log_growth_run, t),
            _ => return None,
        };
        let e = (sum + length.ln()) / elapsed;
        e.is_finite().then_some(e)
    }

    /// The log of the growth of `lane`'s tangent vector since `t = 0`, as
    /// [`crate::simulation::Flow::log_stretch`] on the plain path.
    fn log_stretch(&self, lane: usize) -> Option<f64> {
        let sums = self.lanes[lane].as_ref()?.exponent?;
        let (_, length) = self.weighted_tangent(lane, &sums.weights);
        let stretch = sums.log_growth_run + length.ln();
        stretch.is_finite().then_some(stretch)
    }

    fn state(&self, lane: usize) -> State {
        State::new(
            self.y[0][lane],
            self.y[1][lane],
            self.y[2][lane],
            self.y[3][lane],
        )
    }

    /// The sections that fall inside the coming step of each lane, each landed on exactly by
    /// a partial step from the step's start (the same arithmetic, in a one-lane kernel).
    /// Inlined, so that the one-lane kernel is compiled with the batch's target features (a
    /// separate function would compute its fused multiply-adds in software).
    #[inline(always)]
    fn sections<J: Jobs<Model = M>>(&mut self, t_next: &[f64; L], jobs: &mut J) {
        for lane in 0..L {
            let log_stretch = if TANGENT && self.next_section[lane] <= t_next[lane] {
                self.log_stretch(lane)
            } else {
                None
            };
            while self.next_section[lane] <= t_next[lane] {
                let Some(lane_run) = self.lanes[lane].as_mut() else {
                    break;
                };
                let t_k = self.next_section[lane];
                let k = lane_run.next_k;
                let mut params = M::Lanes::<1>::default();
                lane_run.run.system().set_lane(&mut params, 0);
                let mut y: LaneStates<1> = std::array::from_fn(|c| [self.y[c][lane]]);
                let h = [t_k - self.t[lane]];
                let forcing = (&[self.forcing_sin[lane]], &[self.forcing_cos[lane]]);
                let omega = [self.omega[lane]];
                kernel::rk4::<Scalar, 1, M>(
                    Scalar,
                    &params,
                    &mut y,
                    forcing,
                    &h,
                    &kernel::Turns::of(Scalar, &omega, &h),
                    None,
                );
                let state = State::new(y[0][0], y[1][0], y[2][0], y[3][0]);
                lane_run.next_k += 1;
                let next = lane_run.next_k as f64 * lane_run.period;
                self.next_section[lane] = if next <= self.t_end[lane] {
                    next
                } else {
                    f64::INFINITY
                };
                if !state.iter().all(|v| v.is_finite()) {
                    continue;
                }
                if let Some((first, periods)) = lane_run.harmonic_window {
                    let omega = self.omega[lane];
                    if k == first {
                        self.window_sums
                            .open(lane, omega, t_k, &state, self.t[lane]);
                    } else if k == first + periods {
                        lane_run.harmonics =
                            self.window_sums.close(lane, omega, t_k, &state, periods);
                    } else {
                        self.window_sums.section(lane, omega, t_k, &state);
                    }
                }
                let section = Section {
                    k,
                    t: t_k,
                    state,
                    running_exponent: None,
                    log_stretch,
                };
                crate::simulation::Observer::on_section(&mut lane_run.sections, &section);
                jobs.on_section(lane_run.key, &section);
                if lane_run.converged.is_some() {
                    lane_run.cycle.push((k, state));
                    continue;
                }
                let known = jobs.known_attractors();
                if let Some(known) = known.filter(|_| !TANGENT && lane_run.reached.is_none()) {
                    if let Some(attractor) = lane_run.recurrence.push(&state, known) {
                        // Reached: the run ends with the step now coming.
                        lane_run.reached = Some(attractor);
                        self.n_end[lane] = self.n_end[lane].min(self.n[lane] + 1.0);
                        continue;
                    }
                }
                // The exponent is an average over the whole window: no early stop with it.
                if !self.opts.early_stop || TANGENT || lane_run.stop_testing {
                    continue;
                }
                if let Some(p) = lane_run.convergence.push(state) {
                    // Converged: measure one more cycle of p periods at full resolution, then
                    // end (one step beyond the cycle's last section, so that it is recorded),
                    // unless the run ends first anyway.
                    let cycle_end = (k + p as u64) as f64 * lane_run.period;
                    let steps = (cycle_end / self.dt[lane]).ceil() + 1.0;
                    if steps < self.n_end[lane] {
                        lane_run.converged = Some((t_k, p));
                        self.n_end[lane] = steps;
                        self.window_pending[lane] = f64::INFINITY;
                        self.a1[lane] = 0.0;
                        self.a2[lane] = 0.0;
                    } else {
                        lane_run.stop_testing = true;
                    }
                }
            }
        }
    }

    /// Ends the run in `lane`: its diagnosis goes to `jobs`, the lane is free.
    #[cold]
    fn finish<J: Jobs<Model = M>>(
        &mut self,
        lane: usize,
        ending: Ending,
        steps: f64,
        last_state: State,
        jobs: &mut J,
    ) {
        let Some(lane_run) = self.lanes[lane].take() else {
            return;
        };
        let t_last = match ending {
            Ending::Diverged { t, .. } => t,
            _ => self.t[lane],
        };
        let outcome = RunOutcome {
            ending,
            steps: steps as u64,
            t_last,
            last_state,
        };
        let (a1, a2) = (self.a1[lane], self.a2[lane]);
        let converged = match (lane_run.converged, ending) {
            (Some((converged_at, p)), Ending::Completed) => {
                converged_window(&lane_run, p, self.opts.section_limit).map(|sections| {
                    let stop = EarlyStop {
                        converged_at,
                        period: p as u32,
                        t: t_last,
                    };
                    (sections, Some(stop))
                })
            }
            _ => None,
        };
        // A converged run's harmonics are its orbit's, over one cycle from its first section;
        // another's, those its window's sums closed on.
        self.window_sums.clear(lane);
        let cycle_harmonics = converged.as_ref().and_then(|(_, stop)| {
            let (_, first) = *lane_run.cycle.first()?;
            let period = stop.map_or(1, |s| s.period);
            let run = &lane_run.run;
            Some(harmonics::of_cycle(
                run.system(),
                &first,
                period,
                run.spec().dt,
            ))
        });
        let harmonics = cycle_harmonics.or(lane_run.harmonics);
        let (sections, early_stop) =
            converged.unwrap_or_else(|| (lane_run.sections.into_sections(), None));
        let lyapunov = lane_run
            .exponent
            .as_ref()
            .and_then(|sums| self.exponent(lane, sums));
        let lyapunov_convergence = lane_run
            .exponent
            .as_ref()
            .and_then(|sums| self.convergence(lane, sums));
        let classification = regime::classify(&ending, &sections, a1, a2, lyapunov);
        jobs.finish(
            lane_run.key,
            Diagnosis {
                outcome,
                a1,
                a2,
                sections,
                classification,
                lyapunov,
                lyapunov_convergence,
                lyapunov_spectrum: None,
                frequencies: None,
                spectra: None,
                harmonics,
                early_stop,
                reached: lane_run.reached.filter(|_| ending == Ending::Completed),
            },
        );
        // The idle lane: parked where it cannot trigger anything.
        self.n_end[lane] = f64::INFINITY;
        self.next_section[lane] = f64::INFINITY;
        self.capsize[lane] = f64::INFINITY;
        self.window_pending[lane] = f64::INFINITY;
        self.renormalise_in[lane] = f64::INFINITY;
        self.dt[lane] = 0.0;
        self.t_end[lane] = 0.0;
        self.t[lane] = 0.0;
        self.n[lane] = 0.0;
        for c in 0..4 {
            self.y[c][lane] = 0.0;
        }
    }
}

/// The steady window of a run that converged on an orbit of period `p`: the sections the
/// full-length window would hold (its last `limit`), each the state of the converged cycle at
/// the same phase. `None` if the cycle is not complete.
fn converged_window<M>(lane_run: &LaneRun<M>, p: usize, limit: usize) -> Option<Vec<Section>> {
    let run = &lane_run.run;
    let period = lane_run.period;
    let p = p as u64;
    if lane_run.cycle.len() < p as usize {
        return None;
    }
    let t_end = run.spec().t_end;
    let window_start = run.steady_start();
    // The section indices of the full-length window, as the plain path compares times.
    let mut last = (t_end / period).floor() as u64;
    while last > 0 && last as f64 * period > t_end {
        last -= 1;
    }
    while (last + 1) as f64 * period <= t_end {
        last += 1;
    }
    let mut first = (window_start / period).ceil() as u64;
    while first > 0 && (first - 1) as f64 * period >= window_start {
        first -= 1;
    }
    while (first as f64 * period) < window_start {
        first += 1;
    }
    if first > last {
        return Some(Vec::new());
    }
    let count = (last - first + 1).min(limit.max(1) as u64);
    let window = (last + 1 - count..=last)
        .map(|j| {
            let state = lane_run
                .cycle
                .iter()
                .find(|(k, _)| k % p == j % p)
                .map_or(lane_run.cycle[0].1, |&(_, state)| state);
            Section {
                k: j,
                t: j as f64 * period,
                state,
                running_exponent: None,
                log_stretch: None,
            }
        })
        .collect();
    Some(window)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::regime::Regime;
    use crate::model::{Params, IC_A, IC_B};
    use crate::simulation::RunSpec;

    fn run(omega2: f64, f1: f64, ic: [f64; 4], t_end: f64) -> Run {
        RunSpec {
            t_end,
            ..RunSpec::paper(
                Params {
                    omega2,
                    f1,
                    ..Params::default()
                },
                State::from(ic),
            )
        }
        .validate()
        .unwrap()
    }

    fn full_length() -> DiagnosticsOptions {
        DiagnosticsOptions {
            early_stop: false,
            ..DiagnosticsOptions::default()
        }
    }

    /// Runs `runs` through a batch of `L` lanes stepped one lane at a time ([`Scalar`]),
    /// without the run-time dispatch to AVX2.
    fn scalar<const L: usize, M: LaneModel>(
        runs: &[Run<M>],
        opts: &DiagnosticsOptions,
    ) -> Vec<Option<Diagnosis>> {
        let mut queue = Queue {
            runs,
            next: 0,
            results: vec![None; runs.len()],
            progress: &crate::work::NoProgress,
        };
        if opts.lyapunov {
            Batch::<Scalar, L, true, M>::new(Scalar, *opts).drive(&mut queue, &Control::default());
        } else {
            Batch::<Scalar, L, false, M>::new(Scalar, *opts).drive(&mut queue, &Control::default());
        }
        queue.results
    }

    fn bits(d: &Diagnosis) -> Vec<u64> {
        let mut out = vec![d.a1.to_bits(), d.a2.to_bits(), d.outcome.t_last.to_bits()];
        out.extend(d.outcome.last_state.iter().map(|v| v.to_bits()));
        out.extend(
            d.sections
                .iter()
                .flat_map(|s| s.state.iter().map(|v| v.to_bits())),
        );
        out
    }

    #[test]
    fn a_lane_agrees_with_the_plain_path_on_periodic_runs_at_t_100() {
        // Periodic motions of fig 1a and fig 3, with and without roll, and a long-period one.
        let cases = [
            run(0.51, 0.004, IC_A, 100.0),
            run(0.46, 0.004, IC_A, 100.0),
            run(0.46, 0.004, IC_B, 100.0),
            run(0.54, 0.008, IC_A, 100.0),
            run(0.58, 0.02, IC_B, 100.0),
        ];
        let lanes = diagnose_all(&cases, &full_length(), &Control::default());
        let mut worst: f64 = 0.0;
        for (run, lane) in cases.iter().zip(&lanes) {
            let plain = run.diagnose(&full_length(), &mut (), None);
            let lane = lane.as_ref().unwrap();
            assert_eq!(lane.outcome.steps, plain.outcome.steps);
            assert_eq!(lane.outcome.t_last, plain.outcome.t_last);
            assert_eq!(lane.sections.len(), plain.sections.len());
            let scale = plain.outcome.last_state.amax();
            let relative = (lane.outcome.last_state - plain.outcome.last_state).amax() / scale;
            worst = worst.max(relative);
            assert_eq!(lane.classification, plain.classification);
        }
        eprintln!("lanes against the plain path, state at T = 100: {worst:e} relative");
        assert!(
            worst < 1e-12,
            "lanes and plain path differ by {worst:e} relative"
        );
    }

    /// The largest difference, relative to the state's size, between the lanes' and the plain
    /// path's last states of `runs`, after checking that both took the same steps, ended
    /// alike, kept as many sections and classified the run alike.
    fn lanes_against_plain<M: LaneModel>(runs: &[Run<M>], opts: &DiagnosticsOptions) -> f64 {
        let lanes = diagnose_all(runs, opts, &Control::default());
        let mut worst: f64 = 0.0;
        for (run, lane) in runs.iter().zip(&lanes) {
            let plain = run.diagnose(opts, &mut (), None);
            let lane = lane.as_ref().unwrap();
            assert_eq!(lane.outcome.steps, plain.outcome.steps);
            assert_eq!(lane.outcome.ending, plain.outcome.ending);
            assert_eq!(lane.sections.len(), plain.sections.len());
            assert_eq!(lane.classification, plain.classification);
            let scale = plain.outcome.last_state.amax();
            worst = worst.max((lane.outcome.last_state - plain.outcome.last_state).amax() / scale);
            if let (Some(a), Some(b)) = (lane.lyapunov, plain.lyapunov) {
                assert!((a - b).abs() <= 1e-9, "exponents {a} and {b}");
            }
        }
        worst
    }

    #[test]
    fn ships_in_lanes_follow_their_plain_path() {
        // The four test ships (polynomial and table curves, nonlinear damping) side by side
        // in the lanes, on periodic runs to T = 600 with and without roll, and with the
        // exponent (the tangent lanes): the plain path's numbers to rounding.
        let ships = crate::model::ship::test_ships();
        let runs: Vec<_> = ships
            .iter()
            .flat_map(|&ship| {
                [
                    run(0.46, 0.004, IC_A, 600.0).with_ship(ship),
                    run(0.51, 0.004, IC_B, 600.0).with_ship(ship),
                ]
            })
            .collect();
        let worst = lanes_against_plain(&runs, &full_length());
        assert!(
            worst < 1e-12,
            "ships' lanes {worst:e} from their plain path"
        );
        let with_exponent = DiagnosticsOptions {
            lyapunov: true,
            ..full_length()
        };
        let worst = lanes_against_plain(&runs, &with_exponent);
        assert!(
            worst < 1e-12,
            "ships' tangent lanes {worst:e} from their plain path"
        );
    }

    #[test]
    fn the_pendulum_as_a_ship_in_lanes_is_the_papers_model_to_rounding() {
        // g = sin without nonlinear damping: the paper's equations, but the ship's lanes take
        // sin φ from the C library lane by lane where the pendulum's take the lanes' own sine
        // (within two ulps of it): the runs agree to rounding, not bit for bit.
        let pendulum = crate::model::ship::ShipSpec::pendulum().interned();
        let runs = [
            run(0.46, 0.004, IC_A, 600.0),
            run(0.51, 0.004, IC_B, 600.0),
            run(0.54, 0.008, IC_A, 600.0),
        ];
        let ships: Vec<_> = runs.iter().map(|r| r.with_ship(pendulum)).collect();
        let papers = diagnose_all(&runs, &full_length(), &Control::default());
        let theirs = diagnose_all(&ships, &full_length(), &Control::default());
        for (paper, ship) in papers.iter().zip(&theirs) {
            let (paper, ship) = (paper.as_ref().unwrap(), ship.as_ref().unwrap());
            assert_eq!(paper.classification, ship.classification);
            assert!((paper.a1 - ship.a1).abs() <= 1e-12 * paper.a1);
            assert!((paper.a2 - ship.a2).abs() <= 1e-12 * paper.a2.max(1e-3));
            let apart = (paper.outcome.last_state - ship.outcome.last_state).amax();
            assert!(apart <= 1e-12, "last states {apart:e} apart");
        }
    }

    #[test]
    fn the_lanes_harmonics_are_the_plain_paths_for_runs_taken_to_their_end() {
        // Periodic runs at full length, a chaotic one, the same with the exponent (the
        // tangent lanes), and in one-lane batches: the window's sums agree with the plain
        // path's to rounding.
        let cases = [
            run(0.51, 0.004, IC_A, 300.0),
            run(0.46, 0.004, IC_B, 300.0),
            run(0.58, 0.02, IC_B, 300.0),
            run(0.42, 0.03, IC_A, 300.0),
        ];
        let with_exponent = DiagnosticsOptions {
            lyapunov: true,
            ..full_length()
        };
        for opts in [full_length(), with_exponent] {
            let lanes = diagnose_all(&cases, &opts, &Control::default());
            let one_lane = scalar::<1, _>(&cases, &opts);
            for ((run, lane), single) in cases.iter().zip(&lanes).zip(&one_lane) {
                let plain = run.diagnose(&opts, &mut (), None).harmonics.unwrap();
                for h in [lane, single] {
                    let h = h.as_ref().unwrap().harmonics.expect("harmonics in lanes");
                    assert_eq!(h.periods, plain.periods);
                    for (a, b) in [
                        (h.pitch, plain.pitch),
                        (h.roll, plain.roll),
                        (h.pitch_mean, plain.pitch_mean),
                    ] {
                        assert!(
                            (a - b).abs() < 1e-9 * plain.pitch.max(plain.roll),
                            "{:?}: {h:?} against {plain:?}",
                            run.params()
                        );
                    }
                }
            }
        }
        // A run that capsizes before its window closes has none, as on the plain path.
        let capsizing = [RunSpec {
            initial: State::new(0.0, 0.0, 1.5, 2.0),
            ..*run(0.51, 0.004, IC_A, 300.0).spec()
        }
        .validate()
        .unwrap()];
        let lane = &diagnose_all(&capsizing, &full_length(), &Control::default())[0];
        assert!(lane.as_ref().unwrap().harmonics.is_none());
    }

    #[test]
    fn results_do_not_depend_on_lane_neighbours_vector_width_or_order() {
        let mut runs: Vec<Run> = (0..13)
            .map(|i| {
                run(
                    0.44 + 0.01 * i as f64,
                    0.008,
                    if i % 2 == 0 { IC_A } else { IC_B },
                    300.0,
                )
            })
            .collect();
        // Among them: a capsizing run, so that lanes are refilled at different times; a
        // spinning one whose stage angle steps (0.125 rad) take the fresh sin/cos; one whose last
        // step is shortened (t_end not a multiple of dt), which takes turns of its own.
        for (initial, t_end) in [
            (State::new(0.0, 0.0, 1.5, 2.0), 300.0),
            (State::new(0.0, 0.0, 0.0, 25.0), 300.0),
            (State::from(IC_A), 299.995),
        ] {
            runs.insert(
                3,
                RunSpec {
                    initial,
                    t_end,
                    ..*runs[0].spec()
                }
                .validate()
                .unwrap(),
            );
        }
        let opts = DiagnosticsOptions::default();
        let reference: Vec<Vec<u64>> = diagnose_all(&runs, &opts, &Control::default())
            .iter()
            .map(|d| bits(d.as_ref().unwrap()))
            .collect();
        let check = |got: Vec<Option<Diagnosis>>, order: &[usize], what: &str| {
            for (d, &i) in got.iter().zip(order) {
                assert_eq!(bits(d.as_ref().unwrap()), reference[i], "{what}: run {i}");
            }
        };
        let identity: Vec<usize> = (0..runs.len()).collect();
        check(
            scalar::<LANES, _>(&runs, &opts),
            &identity,
            "scalar instructions",
        );
        check(scalar::<1, _>(&runs, &opts), &identity, "one lane");
        check(scalar::<3, _>(&runs, &opts), &identity, "three lanes");
        let reversed: Vec<usize> = identity.iter().rev().copied().collect();
        let shuffled: Vec<Run> = reversed.iter().map(|&i| runs[i]).collect();
        check(
            diagnose_all(&shuffled, &opts, &Control::default()),
            &reversed,
            "reversed",
        );
    }

    #[test]
    fn capsize_and_divergence_end_a_lane_as_they_end_the_plain_run() {
        let base = run(0.51, 0.004, IC_A, 100.0);
        let capsizing = RunSpec {
            initial: State::new(0.0, 0.0, 1.5, 2.0),
            params: Params {
                c1: 0.0,
                c2: 0.0,
                ..Params::default()
            },
            ..*base.spec()
        }
        .validate()
        .unwrap();
        // A spring pulled far beyond its length: 1 + x reaches zero.
        let collapsing = RunSpec {
            initial: State::new(-0.9, -3.0, 0.0, 0.0),
            ..*base.spec()
        }
        .validate()
        .unwrap();
        let runs = [capsizing, base, collapsing];
        let lanes = diagnose_all(&runs, &full_length(), &Control::default());
        for (run, lane) in runs.iter().zip(&lanes) {
            let plain = run.diagnose(&full_length(), &mut (), None);
            let lane = lane.as_ref().unwrap();
            assert_eq!(
                std::mem::discriminant(&lane.outcome.ending),
                std::mem::discriminant(&plain.outcome.ending)
            );
            assert_eq!(
                lane.outcome.steps, plain.outcome.steps,
                "{:?}",
                plain.outcome
            );
            assert_eq!(lane.classification.regime, plain.classification.regime);
            assert!((lane.a2 - plain.a2).abs() < 1e-9 && (lane.a1 - plain.a1).abs() < 1e-9);
        }
        assert!(matches!(
            lanes[0].as_ref().unwrap().outcome.ending,
            Ending::Capsized { .. }
        ));
        assert!(matches!(
            lanes[2].as_ref().unwrap().outcome.ending,
            Ending::Diverged { .. }
        ));
    }

    #[test]
    fn an_early_stop_agrees_with_the_full_length_run() {
        // Damping ten times the paper's: runs converge long before T = 3000. Roll at Ω/2
        // (period 2) and the no-roll response (period 1).
        let damped = |omega2: f64, f1: f64, ic: [f64; 4]| {
            let r = run(omega2, f1, ic, 3000.0);
            RunSpec {
                params: Params {
                    c1: 0.05,
                    c2: 0.05,
                    ..*r.params()
                },
                ..*r.spec()
            }
            .validate()
            .unwrap()
        };
        let runs = [
            damped(0.51, 0.02, IC_A),
            damped(0.60, 0.004, IC_B),
            damped(0.47, 0.02, IC_A),
        ];
        let early = diagnose_all(&runs, &DiagnosticsOptions::default(), &Control::default());
        let full = diagnose_all(&runs, &full_length(), &Control::default());
        let mut periods = Vec::new();
        for (e, f) in early.iter().zip(&full) {
            let (e, f) = (e.as_ref().unwrap(), f.as_ref().unwrap());
            let stop = e.early_stop.expect("converges early");
            assert!(stop.t < 1500.0, "{stop:?}");
            assert!(e.outcome.steps < f.outcome.steps / 2);
            assert!(f.early_stop.is_none());
            assert!(
                (e.a1 - f.a1).abs() < 1e-4 && (e.a2 - f.a2).abs() < 1e-4,
                "{e:?} {f:?}"
            );
            assert_eq!(e.classification, f.classification);
            assert_eq!(e.classification.regime, Regime::Periodic);
            assert_eq!(e.sections.len(), f.sections.len());
            assert_eq!(e.sections.last().unwrap().k, f.sections.last().unwrap().k);
            periods.push(stop.period);
        }
        assert!(periods.contains(&1) && periods.contains(&2), "{periods:?}");
    }

    #[test]
    fn the_lanes_largest_exponent_agrees_with_the_plain_tangent_flow() {
        let opts = DiagnosticsOptions {
            lyapunov: true,
            ..DiagnosticsOptions::default()
        };
        // Fig 3 (periodic, λ < 0), fig 5 (chaotic, λ > 0), fig 4, the no-roll response, and a
        // capsize.
        let capsizing = RunSpec {
            initial: State::new(0.0, 0.0, 1.5, 2.0),
            ..*run(0.51, 0.004, IC_A, 3000.0).spec()
        }
        .validate()
        .unwrap();
        let runs = [
            run(0.51, 0.004, IC_A, 3000.0),
            run(0.47, 0.02, IC_A, 3000.0),
            run(0.54, 0.008, IC_A, 3000.0),
            run(0.46, 0.004, IC_B, 3000.0),
            capsizing,
        ];
        let lanes = diagnose_all(&runs, &opts, &Control::default());
        for (i, (run, lane)) in runs.iter().zip(&lanes).enumerate() {
            let plain = run.diagnose(&opts, &mut (), None);
            let lane = lane.as_ref().unwrap();
            assert!(lane.early_stop.is_none());
            assert_eq!(lane.classification, plain.classification, "run {i}");
            let (l, p) = (lane.lyapunov.unwrap(), plain.lyapunov.unwrap());
            eprintln!("run {i}: exponent {l:e} in lanes, {p:e} on the plain path");
            if plain.classification.regime == Regime::Chaotic {
                // The trajectories part after ~10⁻¹⁴ grows: the same chaos, another estimate.
                assert!(l > 0.0 && (l - p).abs() < 0.3 * p, "run {i}: {l} vs {p}");
            } else {
                // Measured: within 1.5e-16.
                assert!((l - p).abs() < 1e-14, "run {i}: {l} vs {p}");
            }
        }
        assert!(lanes[0].as_ref().unwrap().lyapunov.unwrap() < -1e-3);
        assert!(lanes[1].as_ref().unwrap().lyapunov.unwrap() > 1e-3);
    }

    /// Every section's log stretch, by run.
    struct Stretches<'a> {
        runs: &'a [Run],
        next: usize,
        stretches: Vec<Vec<(f64, Option<f64>)>>,
    }

    impl Jobs for Stretches<'_> {
        type Model = crate::model::PitchRoll;
        fn next(&mut self) -> Option<(usize, Run)> {
            let run = *self.runs.get(self.next)?;
            self.next += 1;
            Some((self.next - 1, run))
        }

        fn on_section(&mut self, key: usize, section: &Section) {
            self.stretches[key].push((section.t, section.log_stretch));
        }

        fn finish(&mut self, _key: usize, _diagnosis: Diagnosis) {}
    }

    #[test]
    fn the_lanes_log_stretches_at_the_sections_are_the_plain_paths() {
        // A periodic run (the stretch falls at the orbit's Floquet rate) and a chaotic one
        // (it grows until the trajectories part, after which the two are the same chaos).
        let runs = [run(0.51, 0.004, IC_A, 600.0), run(0.47, 0.02, IC_A, 600.0)];
        let opts = DiagnosticsOptions {
            lyapunov: true,
            ..full_length()
        };
        let mut lanes = Stretches {
            runs: &runs,
            next: 0,
            stretches: vec![Vec::new(); runs.len()],
        };
        drive(&mut lanes, &opts, &Control::default());
        for (i, run) in runs.iter().enumerate() {
            let mut plain = Vec::new();
            let mut observer = |_: u64, _: f64, _: &State| {};
            let mut sections = SectionsOf(&mut plain);
            run.diagnose(&opts, &mut (&mut observer, &mut sections), None);
            let lane = &lanes.stretches[i];
            assert_eq!(lane.len(), plain.len(), "run {i}");
            assert_eq!(lane[0], (0.0, Some(0.0)));
            // The chaotic run compared while the trajectories are still one (t < 240).
            let compared = if i == 0 { lane.len() } else { 40 };
            for (l, p) in lane.iter().zip(&plain).take(compared) {
                assert_eq!(l.0, p.0);
                let (l, p) = (l.1.unwrap(), p.1.unwrap());
                assert!(
                    (l - p).abs() < 1e-9 * (1.0 + p.abs()),
                    "run {i}: {l} vs {p}"
                );
            }
        }
        // With no tangent vector there is no stretch.
        let mut plain = Vec::new();
        runs[0].diagnose(&full_length(), &mut SectionsOf(&mut plain), None);
        assert!(plain.iter().all(|(_, s)| s.is_none()));
    }

    /// Collects a plain run's section times and log stretches.
    struct SectionsOf<'a>(&'a mut Vec<(f64, Option<f64>)>);

    impl crate::simulation::Observer for SectionsOf<'_> {
        fn on_section(&mut self, section: &Section) {
            self.0.push((section.t, section.log_stretch));
        }
    }

    #[test]
    fn every_job_source_gets_the_diagnostics_the_lanes_do_not_compute() {
        // The four-exponent spectrum is computed on the plain path: `drive` itself falls back
        // to it, so a job source driven directly (as a basin's cells are) gets it too.
        let opts = DiagnosticsOptions {
            lyapunov: true,
            lyapunov_spectrum: true,
            ..full_length()
        };
        let runs = [run(0.51, 0.004, IC_A, 600.0), run(0.47, 0.02, IC_A, 600.0)];
        let mut queue = Queue {
            runs: &runs,
            next: 0,
            results: vec![None; runs.len()],
            progress: &crate::work::NoProgress,
        };
        drive(&mut queue, &opts, &Control::default());
        for (run, d) in runs.iter().zip(&queue.results) {
            let plain = run.diagnose(&opts, &mut (), None);
            let d = d.as_ref().unwrap();
            assert_eq!(d.lyapunov_spectrum, plain.lyapunov_spectrum);
            assert!(d.lyapunov_spectrum.is_some());
        }
    }

    #[test]
    fn chaos_runs_to_the_end() {
        let chaotic = run(0.47, 0.02, IC_A, 3000.0);
        let d = diagnose_all(
            &[chaotic],
            &DiagnosticsOptions::default(),
            &Control::default(),
        );
        let d = d[0].as_ref().unwrap();
        assert!(d.early_stop.is_none());
        assert_eq!(d.outcome.steps, chaotic.steps());
        assert_eq!(d.classification.regime, Regime::Chaotic);
    }

    #[test]
    fn a_stop_drops_the_runs_in_flight() {
        let runs: Vec<Run> = (0..20).map(|_| run(0.51, 0.004, IC_A, 3000.0)).collect();
        let stop = std::sync::atomic::AtomicBool::new(true);
        let got = diagnose_all(&runs, &DiagnosticsOptions::default(), &Control::new(&stop));
        assert!(got.iter().all(Option::is_none));
    }

    #[test]
    fn off_the_papers_values_the_lanes_agree_with_the_plain_path() {
        // ω1 ≠ 1, c1 ≠ c2, f2 ≠ 0 (crate::model::OFF_PAPER and neighbours), with the largest
        // exponent: the lanes' states, harmonics, exponent and log stretch (in the energy
        // norm, whose weights are ω1 and ω2) against the plain path's, as at the paper's
        // values.
        use crate::model::OFF_PAPER;
        let opts = DiagnosticsOptions {
            lyapunov: true,
            ..full_length()
        };
        let at = |params: Params, ic: [f64; 4]| {
            RunSpec {
                t_end: 300.0,
                ..RunSpec::paper(params, State::from(ic))
            }
            .validate()
            .unwrap()
        };
        let runs = [
            at(OFF_PAPER, IC_A),
            at(OFF_PAPER, IC_B),
            at(
                Params {
                    omega1: 0.8,
                    omega2: 0.41,
                    omega: 0.83,
                    c1: 0.002,
                    c2: 0.011,
                    f2: 0.02,
                    ..OFF_PAPER
                },
                IC_A,
            ),
            at(
                Params {
                    omega1: 1.5,
                    omega2: 0.7,
                    omega: 1.45,
                    f1: 0.01,
                    ..OFF_PAPER
                },
                IC_B,
            ),
        ];
        let mut lanes = Stretches {
            runs: &runs,
            next: 0,
            stretches: vec![Vec::new(); runs.len()],
        };
        drive(&mut lanes, &opts, &Control::default());
        let diagnosed = diagnose_all(&runs, &opts, &Control::default());
        for (i, (run, lane)) in runs.iter().zip(&diagnosed).enumerate() {
            let mut stretches = Vec::new();
            let plain = run.diagnose(&opts, &mut SectionsOf(&mut stretches), None);
            let lane = lane.as_ref().unwrap();
            assert_eq!(lane.outcome.steps, plain.outcome.steps, "run {i}");
            let scale = plain.outcome.last_state.amax();
            assert!(
                (lane.outcome.last_state - plain.outcome.last_state).amax() < 1e-10 * scale,
                "run {i}: {:?} against {:?}",
                lane.outcome.last_state,
                plain.outcome.last_state
            );
            assert_eq!(lane.classification, plain.classification, "run {i}");
            let (h, ph) = (lane.harmonics.unwrap(), plain.harmonics.unwrap());
            for (a, b) in [
                (h.pitch, ph.pitch),
                (h.roll, ph.roll),
                (h.pitch_mean, ph.pitch_mean),
            ] {
                assert!(
                    (a - b).abs() < 1e-9 * ph.pitch.max(ph.roll),
                    "run {i}: {h:?} against {ph:?}"
                );
            }
            let (l, p) = (lane.lyapunov.unwrap(), plain.lyapunov.unwrap());
            assert!((l - p).abs() < 1e-9, "run {i}: exponent {l} against {p}");
            assert_eq!(lanes.stretches[i].len(), stretches.len(), "run {i}");
            for (l, p) in lanes.stretches[i].iter().zip(&stretches) {
                assert_eq!(l.0, p.0);
                let (l, p) = (l.1.unwrap(), p.1.unwrap());
                assert!(
                    (l - p).abs() < 1e-9 * (1.0 + p.abs()),
                    "run {i}: {l} vs {p}"
                );
            }
        }
    }
}
