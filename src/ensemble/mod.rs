//! The ensemble engine: many runs of the model integrated side by side in SIMD lanes, each
//! ended as soon as its fate is known, its lane then taken by the next run.
//!
//! Every experiment is thousands of independent runs. The engine advances [`LANES`] of them in
//! lockstep, one RK4 step of all lanes at a time ([`kernel`]: structure-of-arrays lanes, a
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
//! The diagnostics that need every step of a run — the Lyapunov exponents and the spectrum —
//! are not computed in lanes: with them, runs go through [`Run::diagnose`] on rayon.

pub mod convergence;
pub(crate) mod kernel;

use crate::analysis::{regime, Diagnosis, DiagnosticsOptions, EarlyStop};
use crate::experiments::Control;
use crate::model::State;
use crate::simulation::{Ending, Run, RunOutcome, Section, SectionCollector};
use convergence::Convergence;
use kernel::{LaneParams, LaneStates};
use rayon::prelude::*;

/// Runs advanced in lockstep by one engine: two AVX2 registers of `f64` per state component
/// (measured faster than one: the fused multiply-add chains need the independent work).
pub const LANES: usize = 8;

/// How often (in lockstep steps) the engine looks at the stop flag.
const POLL_EVERY: u64 = 256;

/// Diagnoses every run, on the ensemble engine, in parallel on rayon's current pool; the
/// result is in the order of `runs`, `None` for runs a stop cut short or skipped.
///
/// Reports every run to `ctl.progress` when it finishes or is skipped. With the Lyapunov
/// exponent or the spectrum asked for, every run goes through [`Run::diagnose`] instead.
pub fn diagnose_all(
    runs: &[Run],
    opts: &DiagnosticsOptions,
    ctl: &Control,
) -> Vec<Option<Diagnosis>> {
    if needs_every_step(opts) {
        return runs
            .par_iter()
            .map(|run| crate::experiments::run_point(run, opts, ctl))
            .collect();
    }
    let threads = rayon::current_num_threads().max(1);
    // Enough chunks for the threads to share the work evenly, each long enough that its
    // lanes stay full but for the last few runs.
    let chunk = (runs.len() / (4 * threads)).clamp(4 * LANES, 256);
    runs.par_chunks(chunk)
        .flat_map_iter(|chunk| {
            let mut queue = Queue {
                runs: chunk,
                next: 0,
                results: vec![None; chunk.len()],
            };
            drive(&mut queue, opts, ctl);
            for _ in queue.next..chunk.len() {
                ctl.progress.point_done();
            }
            queue.results
        })
        .collect()
}

/// Whether these options need a run's every step, which the lanes do not keep.
pub(crate) fn needs_every_step(opts: &DiagnosticsOptions) -> bool {
    opts.lyapunov || opts.lyapunov_spectrum || opts.spectrum
}

/// A source of runs for the engine and a sink for their diagnoses: a queue of independent
/// runs, or chains of runs each started from the previous one's result (continuation).
pub(crate) trait Jobs {
    /// The next run to start, with a key the engine hands back with its diagnosis; `None`
    /// when no run is ready (for now, or for good once no run is in flight).
    fn next(&mut self) -> Option<(usize, Run)>;
    /// The diagnosis of the run started under `key`.
    fn finish(&mut self, key: usize, diagnosis: Diagnosis);
}

/// Independent runs, diagnosed in order of the slice.
struct Queue<'a> {
    runs: &'a [Run],
    next: usize,
    results: Vec<Option<Diagnosis>>,
}

impl Jobs for Queue<'_> {
    fn next(&mut self) -> Option<(usize, Run)> {
        let run = *self.runs.get(self.next)?;
        self.next += 1;
        Some((self.next - 1, run))
    }
    fn finish(&mut self, key: usize, diagnosis: Diagnosis) {
        self.results[key] = Some(diagnosis);
    }
}

/// Runs `jobs` to the end on this thread, [`LANES`] at a time, with the AVX2 build of the
/// loop when the processor has it. Once `ctl.stop` is set, runs in flight are dropped (their
/// keys never finish) and no run starts. Every finished run is reported to `ctl.progress`.
pub(crate) fn drive<J: Jobs>(jobs: &mut J, opts: &DiagnosticsOptions, ctl: &Control) {
    #[cfg(target_arch = "x86_64")]
    if kernel::has_avx2() {
        // SAFETY: the processor has AVX2, checked just above.
        unsafe { drive_avx2(jobs, opts, ctl) };
        return;
    }
    Batch::<LANES>::new(*opts).drive(jobs, ctl);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn drive_avx2<J: Jobs>(jobs: &mut J, opts: &DiagnosticsOptions, ctl: &Control) {
    Batch::<LANES>::new(*opts).drive(jobs, ctl);
}

/// What the engine keeps of the run in one lane, besides its vector state.
struct LaneRun {
    key: usize,
    run: Run,
    period: f64,
    /// The index of the next stroboscopic section.
    next_k: u64,
    sections: SectionCollector,
    convergence: Convergence,
    /// Set once the run has converged: the section index and time, and the period.
    converged: Option<(u64, f64, usize)>,
    /// The sections after convergence (index, state): the converged cycle.
    cycle: Vec<(u64, State)>,
    /// Set when convergence came too late to save anything: the run goes to its end.
    stop_testing: bool,
}

/// `L` lanes: the runs in them and their state as vectors.
struct Batch<const L: usize> {
    opts: DiagnosticsOptions,
    lanes: [Option<LaneRun>; L],
    params: LaneParams<L>,
    y: LaneStates<L>,
    t: [f64; L],
    /// Steps taken, as a float (exact below 2⁵³).
    n: [f64; L],
    dt: [f64; L],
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
}

impl<const L: usize> Batch<L> {
    fn new(opts: DiagnosticsOptions) -> Self {
        Self {
            opts,
            lanes: std::array::from_fn(|_| None),
            params: LaneParams::default(),
            y: [[0.0; L]; 4],
            t: [0.0; L],
            n: [0.0; L],
            dt: [0.0; L],
            t_end: [0.0; L],
            n_end: [f64::INFINITY; L],
            next_section: [f64::INFINITY; L],
            capsize: [f64::INFINITY; L],
            window_pending: [f64::INFINITY; L],
            a1: [0.0; L],
            a2: [0.0; L],
        }
    }

    /// Fills free lanes from `jobs`; `false` when every lane is free and nothing is ready.
    fn fill<J: Jobs>(&mut self, jobs: &mut J, ctl: &Control) -> bool {
        let mut busy = false;
        for lane in 0..L {
            if self.lanes[lane].is_none() && !ctl.stopped() {
                if let Some((key, run)) = jobs.next() {
                    self.start(lane, key, run, jobs, ctl);
                }
            }
            busy |= self.lanes[lane].is_some();
        }
        busy
    }

    #[inline(always)]
    fn drive<J: Jobs>(&mut self, jobs: &mut J, ctl: &Control) {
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
                if self.step(jobs, ctl) {
                    break;
                }
            }
        }
    }

    /// Puts `run` into `lane` at its initial state.
    fn start<J: Jobs>(&mut self, lane: usize, key: usize, run: Run, jobs: &mut J, ctl: &Control) {
        let spec = run.spec();
        let y0 = run.initial();
        self.params.set(lane, run.params());
        for c in 0..4 {
            self.y[c][lane] = y0[c];
        }
        let period = run.params().forcing_period();
        let window_start = run.steady_start();
        self.t[lane] = 0.0;
        self.n[lane] = 0.0;
        self.dt[lane] = spec.dt;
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
        };
        let initial = Section {
            k: 0,
            t: 0.0,
            state: y0,
            running_exponent: None,
        };
        crate::simulation::Observer::on_section(&mut lane_run.sections, &initial);
        lane_run.convergence.push(y0);
        self.lanes[lane] = Some(lane_run);
        // A capsized initial state ends the run at once, as in the plain path.
        if y0[crate::model::PHI].abs() > spec.capsize_angle {
            self.finish(lane, Ending::Capsized { t: 0.0 }, 0.0, y0, jobs, ctl);
        }
    }

    /// One lockstep step of every lane; `true` when some lane finished.
    #[inline(always)]
    fn step<J: Jobs>(&mut self, jobs: &mut J, ctl: &Control) -> bool {
        let mut t_next = [0.0; L];
        let mut h = [0.0; L];
        let mut section_due = false;
        for i in 0..L {
            t_next[i] = ((self.n[i] + 1.0) * self.dt[i]).min(self.t_end[i]);
            h[i] = t_next[i] - self.t[i];
            section_due |= self.next_section[i] <= t_next[i];
        }
        if section_due {
            self.sections(&t_next);
        }
        let y_before = self.y;
        let t_before = self.t;
        kernel::rk4(&self.params, &mut self.y, &self.t, &h);
        // Branch-free checks of every lane (the scalar pass below runs only when one fires).
        let mut attention = 0u64;
        for i in 0..L {
            self.t[i] = t_next[i];
            self.n[i] += 1.0;
            let (x, phi) = (self.y[0][i], self.y[2][i]);
            let sum = (self.y[0][i] + self.y[1][i]) + (self.y[2][i] + self.y[3][i]);
            // `sum · 0` is 0 unless a component is infinite or NaN (or they overflow); then
            // the amplitudes take 0 or NaN, which `max` ignores.
            let keep = (sum * 0.0 + 1.0) * f64::from(u8::from(1.0 + x > 0.0));
            let ax = x.abs() * keep;
            let aphi = phi.abs() * keep;
            self.a1[i] = self.a1[i].max(ax);
            self.a2[i] = self.a2[i].max(aphi);
            let fired = !(keep == 1.0)
                | (aphi > self.capsize[i])
                | (self.n[i] >= self.n_end[i])
                | (self.t[i] >= self.window_pending[i]);
            attention |= u64::from(fired);
        }
        let attention = attention != 0;
        if !attention {
            return false;
        }
        let mut finished = false;
        for lane in 0..L {
            if self.lanes[lane].is_none() {
                continue;
            }
            let y = self.state(lane);
            let valid = y.iter().all(|v| v.is_finite()) && 1.0 + y[crate::model::X] > 0.0;
            if valid && self.t[lane] >= self.window_pending[lane] {
                // The first step of the steady window: the amplitudes start again from it.
                self.window_pending[lane] = f64::INFINITY;
                self.a1[lane] = y[crate::model::X].abs();
                self.a2[lane] = y[crate::model::PHI].abs();
            }
            let ending = if !y.iter().all(|v| v.is_finite()) {
                Some(Ending::Diverged {
                    t: t_before[lane],
                    why: "the state became non-finite",
                })
            } else if 1.0 + y[crate::model::X] <= 0.0 {
                Some(Ending::Diverged {
                    t: t_before[lane],
                    why: "the spring length 1 + x reached zero",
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
            self.finish(lane, ending, steps, last, jobs, ctl);
            finished = true;
        }
        finished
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
    #[cold]
    fn sections(&mut self, t_next: &[f64; L]) {
        for lane in 0..L {
            while self.next_section[lane] <= t_next[lane] {
                let Some(lane_run) = self.lanes[lane].as_mut() else {
                    break;
                };
                let t_k = self.next_section[lane];
                let k = lane_run.next_k;
                let mut params = LaneParams::<1>::default();
                params.set(0, lane_run.run.params());
                let mut y: LaneStates<1> = std::array::from_fn(|c| [self.y[c][lane]]);
                kernel::rk4(&params, &mut y, &[self.t[lane]], &[t_k - self.t[lane]]);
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
                let section = Section {
                    k,
                    t: t_k,
                    state,
                    running_exponent: None,
                };
                crate::simulation::Observer::on_section(&mut lane_run.sections, &section);
                if lane_run.converged.is_some() {
                    lane_run.cycle.push((k, state));
                    continue;
                }
                if !self.opts.early_stop || lane_run.stop_testing {
                    continue;
                }
                if let Some(p) = lane_run.convergence.push(state) {
                    // Converged: measure one more cycle of p periods at full resolution, then
                    // end (one step beyond the cycle's last section, so that it is recorded),
                    // unless the run ends first anyway.
                    let cycle_end = (k + p as u64) as f64 * lane_run.period;
                    let steps = (cycle_end / self.dt[lane]).ceil() + 1.0;
                    if steps < self.n_end[lane] {
                        lane_run.converged = Some((k, t_k, p));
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
    fn finish<J: Jobs>(
        &mut self,
        lane: usize,
        ending: Ending,
        steps: f64,
        last_state: State,
        jobs: &mut J,
        ctl: &Control,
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
            (Some((_, converged_at, p)), Ending::Completed) => {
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
        let (sections, early_stop) =
            converged.unwrap_or_else(|| (lane_run.sections.into_sections(), None));
        let classification = regime::classify(&ending, &sections, a1, a2, None);
        jobs.finish(
            lane_run.key,
            Diagnosis {
                outcome,
                a1,
                a2,
                sections,
                classification,
                lyapunov: None,
                lyapunov_spectrum: None,
                frequencies: None,
                spectra: None,
                early_stop,
            },
        );
        ctl.progress.point_done();
        // The idle lane: parked where it cannot trigger anything.
        self.n_end[lane] = f64::INFINITY;
        self.next_section[lane] = f64::INFINITY;
        self.capsize[lane] = f64::INFINITY;
        self.window_pending[lane] = f64::INFINITY;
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
fn converged_window(lane_run: &LaneRun, p: usize, limit: usize) -> Option<Vec<Section>> {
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
            }
        })
        .collect();
    Some(window)
}
