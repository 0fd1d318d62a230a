//! A streamed run's samples beyond the recording: kept in memory as columns ([`KeptRun`], what
//! the Python package hands over as arrays), or written to a CSV as they come ([`RunCsv`],
//! `pitchroll run --csv`). Both hear the run through [`BlockObserver`], on the logger's
//! thread, and write the same CSV: one row per logged sample, `t,x,xdot,phi,phidot`, and a
//! companion table of the stroboscopic sections beside it (`<stem>.sections.csv`:
//! `k,t,x,xdot,phi,phidot`). An interrupted run's tables end with a `# interrupted at t = …`
//! line: they hold every sample simulated until then.

use super::logger::SampleBlock;
use super::streaming::RunSummary;
use crate::analysis::live::{Event, Snapshot};
use crate::analysis::regime::Classification;
use crate::analysis::spectrum::Spectra;
use crate::model::{State, PHI, PHI_DOT, X, X_DOT};
use crate::output::{companion_path, AtomicFile, OutputError};
use crate::simulation::{Ending, Section};
use crate::work::number;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The companion table of a run's CSV that holds its sections.
pub const SECTIONS_TABLE: &str = "sections";

/// Hears each block of a streamed run as the logger's thread takes it, then the run's end.
/// Implemented by [`KeptRun`] (keeps everything), [`RunCsv`] (writes the tables) and `()`.
pub trait BlockObserver: Send {
    /// A block of samples and sections, in time order.
    fn on_block(&mut self, block: &SampleBlock);
    /// The run's end: its summary, and its spectra when they were computed.
    fn on_end(&mut self, _summary: &RunSummary, _spectra: Option<&Spectra>) {}
}

impl BlockObserver for () {
    fn on_block(&mut self, _block: &SampleBlock) {}
}

/// Everything a streamed run logs, kept: its samples as columns (one entry per logged step),
/// its sections, what the live monitor said, its summary and spectra. What the run's
/// recording shows can be recorded again from it ([`super::StreamedRun::replay`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KeptRun {
    /// The step number of each sample.
    pub step: Vec<u64>,
    /// Its model time.
    pub t: Vec<f64>,
    /// The pitch displacement x.
    pub x: Vec<f64>,
    /// The pitch velocity ẋ.
    pub xdot: Vec<f64>,
    /// The roll angle φ, in radians.
    pub phi: Vec<f64>,
    /// The roll rate φ̇.
    pub phidot: Vec<f64>,
    /// The stroboscopic sections, one per forcing period.
    pub sections: Vec<Section>,
    /// The live monitor's state at each section.
    pub snapshots: Vec<Snapshot>,
    /// The running regime guess, at each section where it changed.
    pub regime_changes: Vec<(f64, Classification)>,
    /// What happened (roll switched on, motion settled, capsize).
    pub events: Vec<Event>,
    /// How the run ended (known at its end).
    pub ending: Option<Ending>,
    /// The summary the recording shows, as markdown (known at the run's end).
    pub summary_markdown: String,
    /// The amplitude spectra, when computed.
    pub spectra: Option<Spectra>,
}

impl BlockObserver for KeptRun {
    fn on_block(&mut self, block: &SampleBlock) {
        self.step.extend_from_slice(&block.steps);
        self.t.extend_from_slice(&block.times);
        for (column, i) in [
            (&mut self.x, X),
            (&mut self.xdot, X_DOT),
            (&mut self.phi, PHI),
            (&mut self.phidot, PHI_DOT),
        ] {
            column.extend(block.states.iter().map(|y| y[i]));
        }
        self.sections.extend_from_slice(&block.sections);
        self.snapshots.extend_from_slice(&block.snapshots);
        self.regime_changes.extend_from_slice(&block.regime_changes);
        self.events.extend_from_slice(&block.events);
    }

    fn on_end(&mut self, summary: &RunSummary, spectra: Option<&Spectra>) {
        self.ending = Some(summary.ending);
        self.summary_markdown = summary.to_markdown();
        self.spectra = spectra.cloned();
    }
}

impl KeptRun {
    /// What keeping all of `run` costs: its samples (every `log_every`-th step, 48 bytes
    /// each) and its sections with the monitor's words on them (about 200 bytes a forcing
    /// period).
    pub fn estimate(run: &super::StreamedRun) -> crate::work::Estimate {
        let spec = run.spec();
        let steps = (spec.run.t_end / spec.run.dt).ceil();
        let samples = (steps / spec.log_every as f64).floor() + 2.0;
        let omega = match spec.ramp {
            Some(ramp) if ramp.param == crate::model::Param::Omega => {
                ramp.from.abs().max(ramp.to.abs())
            }
            _ => spec.run.params.omega.abs(),
        };
        let periods = spec.run.t_end * omega / std::f64::consts::TAU + 2.0;
        crate::work::Estimate {
            runs: 1,
            steps,
            bytes: samples * 48.0 + periods * 200.0,
        }
    }

    /// The number of samples kept.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// `true` when no sample was kept.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The state of sample `i`.
    pub fn state(&self, i: usize) -> State {
        State::new(self.x[i], self.xdot[i], self.phi[i], self.phidot[i])
    }

    /// The samples again as blocks of at most `size` samples, the first carrying every
    /// section and every word of the live monitor (a block's parts are logged each on its own
    /// timeline: how they are split into blocks does not change what is recorded).
    pub fn blocks(&self, size: usize) -> impl Iterator<Item = SampleBlock> + '_ {
        let size = size.max(1);
        let starts = (0..self.len().max(1)).step_by(size);
        starts.enumerate().map(move |(n, start)| {
            let end = (start + size).min(self.len());
            let mut block = SampleBlock::with_capacity(end - start);
            for i in start..end {
                block.push(self.step[i], self.t[i], &self.state(i));
            }
            if n == 0 {
                block.sections.clone_from(&self.sections);
                block.snapshots.clone_from(&self.snapshots);
                block.regime_changes.clone_from(&self.regime_changes);
                block.events.clone_from(&self.events);
            }
            block
        })
    }

    /// Writes the tables `pitchroll run --csv` writes for this run: `path` and its sections
    /// beside it; the paths written.
    pub fn write_csv(&self, path: &Path) -> Result<Vec<PathBuf>, OutputError> {
        let mut csv = RunCsv::create(path)?;
        for i in 0..self.len() {
            csv.sample(self.t[i], &self.state(i));
        }
        for section in &self.sections {
            csv.section(section);
        }
        if let Some(ending) = self.ending {
            csv.end(ending);
        }
        csv.finish()
    }
}

/// One table being written, under its temporary name until it is finished.
struct TableFile {
    file: AtomicFile,
    /// The first write that failed: nothing more is written, and the table is not finished.
    failed: Option<io::Error>,
}

impl TableFile {
    fn create(path: &Path, header: &str) -> Result<Self, OutputError> {
        let mut table = TableFile {
            file: AtomicFile::create(path)?,
            failed: None,
        };
        table.line(format_args!("{header}"));
        Ok(table)
    }

    fn line(&mut self, line: std::fmt::Arguments<'_>) {
        if self.failed.is_none() {
            if let Err(e) = writeln!(self.file, "{line}") {
                self.failed = Some(e);
            }
        }
    }

    /// Gives the table its final name; a table whose writing failed keeps its `.partial` name
    /// (what it holds can be salvaged) and is an error naming the file.
    fn finish(self) -> Result<PathBuf, OutputError> {
        let path = self.file.path().to_owned();
        match self.failed {
            None => self.file.commit().map(|()| path),
            Some(source) => {
                let partial = self.file.keep_partial();
                Err(OutputError::new(
                    &path,
                    io::Error::new(
                        source.kind(),
                        format!("{source} (what was written is in {})", partial.display()),
                    ),
                ))
            }
        }
    }
}

/// A run's samples and sections written to CSV as the run goes (`pitchroll run --csv`): memory
/// does not grow with the run. Both files are created when it is made, so an unusable path is
/// refused before the run starts; they get their final names from [`RunCsv::finish`].
pub struct RunCsv {
    samples: TableFile,
    sections: TableFile,
}

impl RunCsv {
    /// Starts writing the samples to `path` and the sections beside it.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        Ok(Self {
            samples: TableFile::create(path, "t,x,xdot,phi,phidot")?,
            sections: TableFile::create(
                &companion_path(path, SECTIONS_TABLE),
                "k,t,x,xdot,phi,phidot",
            )?,
        })
    }

    fn sample(&mut self, t: f64, y: &State) {
        self.samples.line(format_args!(
            "{},{},{},{},{}",
            number(t),
            number(y[X]),
            number(y[X_DOT]),
            number(y[PHI]),
            number(y[PHI_DOT])
        ));
    }

    fn section(&mut self, s: &Section) {
        let y = &s.state;
        self.sections.line(format_args!(
            "{},{},{},{},{},{}",
            s.k,
            number(s.t),
            number(y[X]),
            number(y[X_DOT]),
            number(y[PHI]),
            number(y[PHI_DOT])
        ));
    }

    /// Marks an interrupted run's tables as ending where the run stopped.
    fn end(&mut self, ending: Ending) {
        if let Ending::Interrupted { t } = ending {
            for table in [&mut self.samples, &mut self.sections] {
                table.line(format_args!(
                    "# interrupted at t = {}: the run ends here",
                    number(t)
                ));
            }
        }
    }

    /// Gives both tables their final names; the paths written, or the first table that could
    /// not be written whole (kept under its `.partial` name).
    pub fn finish(self) -> Result<Vec<PathBuf>, OutputError> {
        let samples = self.samples.finish();
        let sections = self.sections.finish();
        Ok(vec![samples?, sections?])
    }
}

impl BlockObserver for RunCsv {
    fn on_block(&mut self, block: &SampleBlock) {
        for (&t, y) in block.times.iter().zip(&block.states) {
            self.sample(t, y);
        }
        for section in &block.sections {
            self.section(section);
        }
    }

    fn on_end(&mut self, summary: &RunSummary, _spectra: Option<&Spectra>) {
        self.end(summary.ending);
    }
}
