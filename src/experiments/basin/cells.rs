//! How a basin's cells run: on the ensemble engine, block by block, a cell that ends unsettled
//! run on from its last section; with recurrence, the pilot cells first, and the others ended
//! as soon as they reach one of the pilots' attractors.

use super::attractors::{PilotAttractors, Signature};
use super::{section_period, Basin, PILOT_CELLS};
use crate::analysis::regime::Regime;
use crate::analysis::Diagnosis;
use crate::model::lanes::LaneModel;
use crate::model::State;
use crate::simulation::{Ending, Run, WithModel};
use crate::work::{Control, Progress};

/// What a basin keeps of one cell's run until it is clustered: its signature (see the module
/// documentation), amplitudes, regime and integrated time. The unit of a sharded basin.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CellRun {
    pub(super) signature: Signature,
    pub(super) ended_at: f64,
    pub(super) a1: f64,
    pub(super) a2: f64,
    pub(super) regime: Regime,
    pub(super) period: Option<u32>,
    pub(super) roll_excited: bool,
    pub(super) extensions: u32,
    pub(super) recognised: bool,
}

/// The cells a basin with recurrence runs first (see the module documentation): every
/// `stride`-th cell along both axes, about [`PILOT_CELLS`] of them, row-major indices in
/// increasing order.
pub(super) fn pilot_cells(nu: usize, nv: usize) -> Vec<usize> {
    let stride = (((nu * nv) as f64 / PILOT_CELLS as f64).sqrt().ceil() as usize).max(1);
    let offset = stride / 2;
    let mut cells = Vec::new();
    for j in (offset.min(nv - 1)..nv).step_by(stride) {
        for i in (offset.min(nu - 1)..nu).step_by(stride) {
            cells.push(j * nu + i);
        }
    }
    cells
}

/// Whether a run is to be continued for another `t_end`: it completed, and its steady sections
/// do not repeat within `settle_tol`.
fn unsettled(d: &Diagnosis, settle_tol: f64) -> Option<State> {
    let secs: Vec<State> = d.sections.iter().map(|s| s.state).collect();
    match (d.outcome.ending, d.sections.last()) {
        (Ending::Completed, Some(last)) if section_period(&secs, settle_tol).is_none() => {
            Some(last.state)
        }
        _ => None,
    }
}

/// A chunk of cells as the ensemble engine's job source: each cell's run, then the
/// continuations of those that end unsettled (before any new cell, so that cells finish soon);
/// runs of the model `model` makes of the paper model's.
struct Cells<'a, M, F> {
    basin: &'a Basin,
    model: F,
    /// Row-major indices of the cells.
    cells: &'a [usize],
    grid: (&'a [f64], &'a [f64]),
    /// Cells started so far.
    next: usize,
    /// Continuations waiting for a lane: the cell's position in the chunk, and its run.
    continued: Vec<(usize, Run<M>)>,
    extensions: Vec<u32>,
    results: Vec<Option<CellRun>>,
    progress: &'a dyn Progress,
    /// With [`BasinSpec::recurrence`], outside the pilot cells: the pilot cells' attractors.
    known: Option<&'a PilotAttractors>,
}

impl<M: LaneModel, F: Fn(&Run) -> Run<M>> crate::ensemble::Jobs for Cells<'_, M, F> {
    type Model = M;
    fn next(&mut self) -> Option<(usize, Run<M>)> {
        if let Some(continued) = self.continued.pop() {
            return Some(continued);
        }
        let k = *self.cells.get(self.next)?;
        self.next += 1;
        let (us, vs) = self.grid;
        let run = self.basin.run_at(us[k % us.len()], vs[k / us.len()]);
        Some((self.next - 1, (self.model)(&run)))
    }

    fn finish(&mut self, key: usize, d: Diagnosis) {
        let spec = &self.basin.spec;
        if let (Some(a), Some(known)) = (d.reached, self.known) {
            let extensions = self.extensions[key];
            let reference = &known.references[a];
            self.results[key] = Some(CellRun {
                signature: reference.signature.clone(),
                ended_at: f64::from(extensions) * spec.base.t_end + d.outcome.t_last,
                extensions,
                recognised: true,
                ..*reference
            });
            self.progress.point_done();
            return;
        }
        if self.extensions[key] < spec.max_extensions {
            if let Some(last) = unsettled(&d, spec.tolerance / 10.0) {
                self.extensions[key] += 1;
                let run = self.basin.run.starting_at(last);
                self.continued.push((key, (self.model)(&run)));
                return;
            }
        }
        let extensions = self.extensions[key];
        self.results[key] = Some(CellRun {
            signature: Signature::of(&d, spec.tolerance),
            ended_at: f64::from(extensions) * spec.base.t_end + d.outcome.t_last,
            a1: d.a1,
            a2: d.a2,
            regime: d.classification.regime,
            period: d.classification.period,
            roll_excited: d.classification.roll_excited,
            extensions,
            recognised: false,
        });
        self.progress.point_done();
    }

    fn known_attractors(&self) -> Option<&crate::ensemble::recurrence::KnownAttractors> {
        self.known.map(|k| &k.engine)
    }
}

/// [`Basin::run_block`] with the model as a type.
struct RunBlock<'a> {
    basin: &'a Basin,
    indices: &'a [usize],
    grid: (&'a [f64], &'a [f64]),
    known: Option<&'a PilotAttractors>,
    ctl: &'a Control<'a>,
}

impl WithModel for RunBlock<'_> {
    type Output = Vec<Option<CellRun>>;

    fn with_model<M: LaneModel>(
        self,
        model: impl Fn(&Run) -> Run<M> + Copy + Send + Sync,
    ) -> Self::Output {
        let RunBlock {
            basin,
            indices,
            grid,
            known,
            ctl,
        } = self;
        crate::ensemble::in_chunks(
            indices,
            &basin.spec.diagnostics,
            ctl,
            |cells| Cells {
                basin,
                model,
                cells,
                grid,
                next: 0,
                continued: Vec::new(),
                extensions: vec![0; cells.len()],
                results: (0..cells.len()).map(|_| None).collect(),
                progress: ctl.progress,
                known,
            },
            |cells| {
                // Cells a stop cut short or left unstarted are reported as done too.
                for _ in cells.results.iter().filter(|r| r.is_none()) {
                    ctl.progress.point_done();
                }
                cells.results
            },
        )
    }
}

impl Basin {
    /// Runs the cells `block` (row-major indices) on the ensemble engine, a cell whose run
    /// ends unsettled continued from its last section (see the module documentation) in the
    /// next free lane, up to `max_extensions` times.
    fn run_block(
        &self,
        indices: &[usize],
        grid: (&[f64], &[f64]),
        known: Option<&PilotAttractors>,
        ctl: &Control,
    ) -> Vec<Option<CellRun>> {
        self.model.dispatch(RunBlock {
            basin: self,
            indices,
            grid,
            known,
            ctl,
        })
    }

    /// Runs the cells `cells` (increasing row-major indices), block by block as the iterator
    /// is consumed; with recurrence, every pilot cell first (those not among `cells` too:
    /// their attractors label the others). Announces the runs to `ctl.progress` if
    /// `announce`.
    pub(crate) fn cell_runs<'a>(
        &'a self,
        cells: Vec<usize>,
        ctl: &'a Control<'a>,
        announce: bool,
    ) -> impl Iterator<Item = Option<CellRun>> + 'a {
        let spec = &self.spec;
        let (us, vs) = (spec.u.values(), spec.v.values());
        // With recurrence, the pilot cells first, at full length: their periodic attractors
        // label the other cells.
        let pilot = if spec.recurrence {
            pilot_cells(us.len(), vs.len())
        } else {
            Vec::new()
        };
        if announce {
            let others = pilot
                .iter()
                .filter(|k| cells.binary_search(k).is_err())
                .count();
            ctl.progress.add_planned((cells.len() + others) as u64);
        }
        let mut pilot_runs = self.run_block(&pilot, (&us, &vs), None, ctl);
        let known = spec
            .recurrence
            .then(|| PilotAttractors::of(pilot_runs.iter().flatten(), spec));
        let block = ctl.block;
        let blocks = (0..cells.len()).step_by(block);
        blocks.flat_map(move |start| {
            let block = &cells[start..(start + block).min(cells.len())];
            let others: Vec<usize> = block
                .iter()
                .copied()
                .filter(|k| pilot.binary_search(k).is_err())
                .collect();
            let mut runs = self
                .run_block(&others, (&us, &vs), known.as_ref(), ctl)
                .into_iter();
            block
                .iter()
                .map(|k| match pilot.binary_search(k) {
                    Ok(p) => pilot_runs[p].take(),
                    Err(_) => runs.next().flatten(),
                })
                .collect::<Vec<_>>()
        })
    }
}
