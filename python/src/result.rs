//! An experiment's result held for Python: its tables as NumPy arrays (one per CSV column,
//! handed over without a copy), its JSON document and report, and its files written by the
//! library's own writers.

use crate::InvalidInput;
use numpy::{IntoPyArray, PyArray1};
use pitchroll::experiments::{
    check_files, write_document, write_figure, write_result_recording, write_tables,
    ExperimentResult, OutputKind, OutputsError,
};
use pitchroll::Table;
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// The result of an experiment, computed by the library (the pure-Python result classes wrap
/// it).
#[pyclass(module = "pitchroll._pitchroll", name = "NativeResult", frozen)]
pub struct NativeResult {
    kind: &'static str,
    spec: Option<String>,
    result: Box<dyn ExperimentResult>,
}

impl NativeResult {
    /// The result of an experiment of kind `kind` (the command's name) whose specification, as
    /// JSON, is `spec`.
    pub fn new(
        kind: &'static str,
        spec: Option<String>,
        result: Box<dyn ExperimentResult>,
    ) -> Self {
        Self { kind, spec, result }
    }
}

#[pymethods]
impl NativeResult {
    /// The experiment's kind: `sweep`, `basin`, …
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }

    /// The experiment's specification as JSON (what its parts and `--json` name it by), for
    /// the experiments that split into parts.
    #[getter]
    fn spec(&self) -> Option<&str> {
        self.spec.as_deref()
    }

    /// The figure's title: what is plotted, and the fixed parameters.
    #[getter]
    fn title(&self) -> String {
        self.result.title()
    }

    /// `(planned, present)`: the points planned and those the result holds.
    #[getter]
    fn completeness(&self) -> (usize, usize) {
        let c = self.result.completeness();
        (c.planned, c.present)
    }

    /// The lines the command line prints after the experiment, if any.
    fn report(&self) -> Option<String> {
        self.result.report()
    }

    /// The JSON document `--json` writes, as text, for the experiments that have one.
    fn json(&self) -> PyResult<Option<String>> {
        self.result
            .json()
            .map(|document| serde_json::to_string(&document))
            .transpose()
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// The tables, main one first: a list of `(companion, {column: array})`, `companion` being
    /// `None` for the main table. The columns are those of the CSV, each an array of the
    /// values written there, parsed back exactly: int64 where every field is a whole number,
    /// bool where each is true or false, float64 where each is a number (an empty field:
    /// NaN), else a list of str.
    fn tables<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let result = &*self.result;
        let columns: Vec<_> = py.detach(|| {
            result
                .tables()
                .into_iter()
                .map(|table| {
                    let header: Vec<String> = table.header.iter().map(|c| c.to_string()).collect();
                    (table.companion, header, into_columns(table))
                })
                .collect()
        });
        let tables = PyList::empty(py);
        for (companion, header, columns) in columns {
            let dict = PyDict::new(py);
            for (name, column) in header.into_iter().zip(columns) {
                dict.set_item(name, column.into_py(py)?)?;
            }
            tables.append((companion, dict))?;
        }
        Ok(tables)
    }

    /// Writes the files named — the CSV (and its companion tables beside it), the figure, the
    /// recording, the JSON document — exactly as the command line writes them for the same
    /// experiment; every file is checked before any is written, each written whole under its
    /// name or not at all. The paths written.
    #[pyo3(signature = (*, csv=None, png=None, rrd=None, json=None))]
    fn write(
        &self,
        py: Python<'_>,
        csv: Option<PathBuf>,
        png: Option<PathBuf>,
        rrd: Option<PathBuf>,
        json: Option<PathBuf>,
    ) -> PyResult<Vec<PathBuf>> {
        // Made once: a large result's document is costly.
        let document = match &json {
            Some(_) => Some(self.result.json().ok_or_else(|| {
                InvalidInput::new_err(format!(
                    "a {} result has no JSON document: write its csv, png or rrd",
                    self.kind
                ))
            })?),
            None => None,
        };
        let mut files = Vec::new();
        if let Some(csv) = &csv {
            files.push((OutputKind::Csv, csv.clone()));
            for table in self.result.tables().iter().filter_map(|t| t.companion) {
                files.push((
                    OutputKind::Companion(table),
                    pitchroll::companion_path(csv, table),
                ));
            }
        }
        files.extend(png.clone().map(|p| (OutputKind::Png, p)));
        files.extend(rrd.clone().map(|p| (OutputKind::Rrd, p)));
        files.extend(json.clone().map(|p| (OutputKind::Json, p)));
        let result = &*self.result;
        py.detach(|| {
            check_files(&files)?;
            let mut written = Vec::new();
            if let Some(csv) = &csv {
                written.extend(write_tables(result, csv)?);
            }
            if let Some(png) = png {
                write_figure(result, &png)?;
                written.push(png);
            }
            if let Some(rrd) = rrd {
                write_result_recording(result, &rrd)?;
                written.push(rrd);
            }
            if let (Some(json), Some(document)) = (json, document) {
                write_document(&document, &json)?;
                written.push(json);
            }
            Ok(written)
        })
        .map_err(|e: OutputsError| match e {
            OutputsError::NotPng(_) | OutputsError::Same { .. } => {
                InvalidInput::new_err(e.to_string())
            }
            e => PyOSError::new_err(pitchroll::error_chain(&e)),
        })
    }

    /// Everything the result holds, as bytes for pickling ([`pitchroll::experiments::Keep`]).
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyBytes> {
        let result = &*self.result;
        let bytes = py.detach(|| result.keep());
        pyo3::types::PyBytes::new(py, &bytes)
    }

    fn __repr__(&self) -> String {
        let (planned, present) = self.completeness();
        format!(
            "<pitchroll {} result: {present} of {planned} points — {}>",
            self.kind,
            self.result.title()
        )
    }
}

/// One column of a table, typed by what its fields hold.
enum Column {
    /// No field yet, or only empty ones (this many).
    Empty(usize),
    /// Whole numbers.
    Ints(Vec<i64>),
    /// Numbers, NaN for an empty field.
    Floats(Vec<f64>),
    /// `true` or `false`.
    Bools(Vec<bool>),
    /// Anything else, as written.
    Text(Vec<String>),
}

impl Column {
    /// Adds one field, widening the column's type when the field needs it.
    fn push(&mut self, field: String) {
        loop {
            match self {
                Column::Empty(n) if field.is_empty() => {
                    *n += 1;
                    return;
                }
                Column::Empty(n) => {
                    let n = *n;
                    *self = if n > 0 && field.parse::<f64>().is_ok() {
                        Column::Floats(vec![f64::NAN; n])
                    } else if n > 0 {
                        Column::Text(vec![String::new(); n])
                    } else if field.parse::<i64>().is_ok() {
                        Column::Ints(Vec::new())
                    } else if field.parse::<f64>().is_ok() {
                        Column::Floats(Vec::new())
                    } else if field == "true" || field == "false" {
                        Column::Bools(Vec::new())
                    } else {
                        Column::Text(Vec::new())
                    };
                }
                Column::Ints(values) => match field.parse::<i64>() {
                    Ok(v) => return values.push(v),
                    Err(_) => {
                        *self = if field.is_empty() || field.parse::<f64>().is_ok() {
                            Column::Floats(values.iter().map(|&v| v as f64).collect())
                        } else {
                            Column::Text(values.iter().map(i64::to_string).collect())
                        }
                    }
                },
                Column::Floats(values) if field.is_empty() => return values.push(f64::NAN),
                Column::Floats(values) => match field.parse::<f64>() {
                    Ok(v) => return values.push(v),
                    Err(_) => {
                        *self = Column::Text(
                            values
                                .iter()
                                .map(|&v| {
                                    if v.is_nan() {
                                        String::new()
                                    } else {
                                        pitchroll::number(v)
                                    }
                                })
                                .collect(),
                        )
                    }
                },
                Column::Bools(values) => match field.as_str() {
                    "true" => return values.push(true),
                    "false" => return values.push(false),
                    _ => *self = Column::Text(values.iter().map(bool::to_string).collect()),
                },
                Column::Text(values) => return values.push(field),
            }
        }
    }

    /// The column for Python: a NumPy array over the column's own memory, or a list of str.
    fn into_py(self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(match self {
            Column::Empty(n) => PyArray1::from_vec(py, vec![f64::NAN; n])
                .into_any()
                .unbind(),
            Column::Ints(v) => v.into_pyarray(py).into_any().unbind(),
            Column::Floats(v) => v.into_pyarray(py).into_any().unbind(),
            Column::Bools(v) => v.into_pyarray(py).into_any().unbind(),
            Column::Text(v) => PyList::new(py, v)?.into_any().unbind(),
        })
    }
}

/// A table's rows, column by column.
fn into_columns(table: Table<'_>) -> Vec<Column> {
    let mut columns: Vec<Column> = table.header.iter().map(|_| Column::Empty(0)).collect();
    for row in table.rows {
        for (column, field) in columns.iter_mut().zip(row) {
            column.push(field);
        }
    }
    columns
}
