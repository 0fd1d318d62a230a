//! CSV output of the experiments.
//!
//! Columns, exactly:
//!
//! - sweep: `value,ic,a1,a2,regime,period,lyapunov` (the `lyapunov` column only when the sweep
//!   computed it; `period` is empty for non-periodic motion);
//! - basin: `u,v,attractor,a2,regime`, plus an attractor table (see [`write_attractors_csv`]):
//!   `id,description,regime,period,a1,a2,no_roll,mirror_of,cells,fraction`;
//! - bifurcation: `value,x,phi`;
//! - time series: `t,x,xdot,phi,phidot`.
//!
//! Numbers are written in Rust's shortest round-trip form (exponent notation below 1e-4). Every file is written to a
//! temporary file beside the target (`.<name>.tmp-<pid>`) and renamed onto it only once
//! complete, so a file at the target path is never half-written. **An incomplete experiment**
//! (stopped by Ctrl-C) still gets its file, whose first line is then a comment
//! `# incomplete: 37 of 120 points`; a complete experiment's file has no comment line. Read
//! them with a comment character `#` (pandas: `comment="#"`).

use super::basin::BasinResult;
use super::bifurcation::BifurcationResult;
use super::sweep::SweepResult;
use super::timeseries::TimeSeries;
use super::{Completeness, ExperimentError};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

fn io_err(path: &Path, source: std::io::Error) -> ExperimentError {
    ExperimentError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn csv_err(path: &Path, source: csv::Error) -> ExperimentError {
    ExperimentError::Csv {
        path: path.display().to_string(),
        source,
    }
}

/// Writes `path` through a temporary file and a rename. `body` writes the CSV records.
pub fn write_atomically(
    path: &Path,
    completeness: Completeness,
    body: impl FnOnce(&mut csv::Writer<&mut BufWriter<File>>) -> Result<(), csv::Error>,
) -> Result<(), ExperimentError> {
    crate::recording::ensure_regular_file(path).map_err(|e| io_err(path, e))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io_err(path, std::io::Error::other("not a file path")))?
        .to_string_lossy()
        .into_owned();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let file = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        let mut buf = BufWriter::new(file);
        if !completeness.is_complete() {
            writeln!(
                buf,
                "# incomplete: {} of {} points",
                completeness.present, completeness.planned
            )
            .map_err(|e| io_err(&tmp, e))?;
        }
        {
            let mut w = csv::Writer::from_writer(&mut buf);
            body(&mut w).map_err(|e| csv_err(path, e))?;
            w.flush().map_err(|e| io_err(&tmp, e))?;
        }
        let file = buf.into_inner().map_err(|e| io_err(&tmp, e.into_error()))?;
        file.sync_all().map_err(|e| io_err(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Shortest round-trip form; exponent notation for very small or large magnitudes (so that
/// 1.2e-6 is not written as 0.0000012).
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// Writes a sweep: `value,ic,a1,a2,regime,period[,lyapunov]`.
pub fn write_sweep_csv(path: &Path, r: &SweepResult) -> Result<(), ExperimentError> {
    let lyap = r.spec.diagnostics.lyapunov || r.spec.diagnostics.lyapunov_spectrum;
    write_atomically(path, r.completeness, |w| {
        let mut header = vec!["value", "ic", "a1", "a2", "regime", "period"];
        if lyap {
            header.push("lyapunov");
        }
        w.write_record(&header)?;
        for row in &r.rows {
            let mut rec = vec![
                num(row.value),
                row.ic.clone(),
                num(row.a1),
                num(row.a2),
                row.regime.to_string(),
                opt(row.period),
            ];
            if lyap {
                rec.push(opt(row.lyapunov));
            }
            w.write_record(&rec)?;
        }
        Ok(())
    })
}

/// Writes a basin grid: `u,v,attractor,a2,regime`.
pub fn write_basin_csv(path: &Path, r: &BasinResult) -> Result<(), ExperimentError> {
    write_atomically(path, r.completeness, |w| {
        w.write_record(["u", "v", "attractor", "a2", "regime"])?;
        for c in &r.cells {
            w.write_record([
                num(c.u),
                num(c.v),
                c.attractor.to_string(),
                num(c.a2),
                c.regime.to_string(),
            ])?;
        }
        Ok(())
    })
}

/// Writes a basin's attractor table:
/// `id,description,regime,period,a1,a2,no_roll,mirror_of,cells,fraction`.
pub fn write_attractors_csv(path: &Path, r: &BasinResult) -> Result<(), ExperimentError> {
    write_atomically(path, r.completeness, |w| {
        w.write_record([
            "id",
            "description",
            "regime",
            "period",
            "a1",
            "a2",
            "no_roll",
            "mirror_of",
            "cells",
            "fraction",
        ])?;
        for a in &r.attractors {
            w.write_record([
                a.id.to_string(),
                a.description.clone(),
                a.regime.to_string(),
                opt(a.period),
                num(a.a1),
                num(a.a2),
                a.no_roll.to_string(),
                opt(a.mirror_of),
                a.cells.to_string(),
                num(a.fraction),
            ])?;
        }
        Ok(())
    })
}

/// Writes a bifurcation diagram: `value,x,phi`, one row per stroboscopic point.
pub fn write_bifurcation_csv(path: &Path, r: &BifurcationResult) -> Result<(), ExperimentError> {
    write_atomically(path, r.completeness, |w| {
        w.write_record(["value", "x", "phi"])?;
        for (v, x, p) in r.rows() {
            w.write_record([num(v), num(x), num(p)])?;
        }
        Ok(())
    })
}

/// Writes a time series: `t,x,xdot,phi,phidot`.
pub fn write_timeseries_csv(path: &Path, r: &TimeSeries) -> Result<(), ExperimentError> {
    write_atomically(path, r.completeness, |w| {
        w.write_record(["t", "x", "xdot", "phi", "phidot"])?;
        for (t, y) in r.t.iter().zip(&r.states) {
            w.write_record([num(*t), num(y[0]), num(y[1]), num(y[2]), num(y[3])])?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_round_trip_compactly() {
        for v in [
            0.0,
            0.45,
            -0.2785,
            1.2082203589828588e-6,
            3000.0,
            1e-300,
            -7.5e20,
        ] {
            let s = num(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(num(0.45), "0.45");
        assert_eq!(num(1.5e-6), "1.5e-6");
    }
}
