//! A sea's components as CSV, to replay a realisation exactly.
//!
//! One row per component, `realisation,i,omega,amplitude,phase`: the realisation's number,
//! the component's index from 0, and its frequency Ωᵢ, amplitude aᵢ and phase εᵢ (radians),
//! each number in its shortest form that reads back to the same bits. A realisation's rows
//! are together and in order of i; a file may hold several realisations. Lines starting with
//! `#` are comments.

use super::realisation::Component;
use crate::output::{write_csv, OutputError};
use crate::work::{columns, number, Completeness, Table};
use std::io;
use std::path::{Path, PathBuf};

/// The header of a components file.
pub const COMPONENTS_HEADER: [&str; 5] = ["realisation", "i", "omega", "amplitude", "phase"];

/// Writes realisations' components to `path` atomically: each `(realisation, components)`
/// in the order given.
pub fn save_components<'a>(
    path: &Path,
    realisations: impl IntoIterator<Item = (u64, &'a [Component])> + 'a,
) -> Result<(), OutputError> {
    let rows = realisations.into_iter().flat_map(|(r, components)| {
        components.iter().enumerate().map(move |(i, c)| {
            vec![
                r.to_string(),
                i.to_string(),
                number(c.omega),
                number(c.amplitude),
                number(c.phase),
            ]
        })
    });
    let table = Table {
        companion: None,
        header: columns(&COMPONENTS_HEADER),
        rows: Box::new(rows),
    };
    write_csv(path, Completeness::NONE, table)
}

/// A components file that cannot be read.
#[derive(Debug, thiserror::Error)]
#[error("cannot read the components file {}", path.display())]
pub struct ComponentsFileError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    #[source]
    pub problem: ComponentsProblem,
}

/// What is wrong with a components file.
#[derive(Debug, thiserror::Error)]
pub enum ComponentsProblem {
    /// It cannot be read.
    #[error(transparent)]
    Io(#[from] io::Error),
    /// It is not well-formed CSV (a row of the wrong length, say).
    #[error(transparent)]
    Csv(#[from] csv::Error),
    /// Its first line is not [`COMPONENTS_HEADER`].
    #[error("its first line is {found:?}, not the header realisation,i,omega,amplitude,phase")]
    Header {
        /// The first line found (empty for an empty file).
        found: String,
    },
    /// A row's field is not what it must be.
    #[error("line {line}: {field} = {value:?}: {allowed}")]
    Row {
        /// The line of the file (the header is line 1).
        line: u64,
        /// The field.
        field: &'static str,
        /// Its text.
        value: String,
        /// What is allowed, in words.
        allowed: String,
    },
    /// It has a header and no components.
    #[error("it holds no components")]
    Empty,
    /// The realisation asked for is not in it.
    #[error("it holds no realisation {0}")]
    NoRealisation(u64),
}

/// Reads every realisation of a components file, in the order of the file.
pub fn load_components(path: &Path) -> Result<Vec<(u64, Vec<Component>)>, ComponentsFileError> {
    let error = |problem| ComponentsFileError {
        path: path.to_owned(),
        problem,
    };
    let file = std::fs::File::open(path).map_err(|e| error(e.into()))?;
    read_components(io::BufReader::new(file)).map_err(error)
}

/// Reads realisation `r` of a components file.
pub fn load_realisation(path: &Path, r: u64) -> Result<Vec<Component>, ComponentsFileError> {
    load_components(path)?
        .into_iter()
        .find(|(realisation, _)| *realisation == r)
        .map(|(_, components)| components)
        .ok_or_else(|| ComponentsFileError {
            path: path.to_owned(),
            problem: ComponentsProblem::NoRealisation(r),
        })
}

/// Reads every realisation of components from CSV (as [`load_components`] does a file):
/// the header first, each realisation's rows together and in order of i from 0, every
/// frequency finite > 0, every amplitude finite ≥ 0, every phase finite.
pub fn read_components(
    reader: impl io::Read,
) -> Result<Vec<(u64, Vec<Component>)>, ComponentsProblem> {
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(reader);
    let mut records = csv.records();
    match records.next().transpose()? {
        Some(header) if header.iter().eq(COMPONENTS_HEADER) => {}
        found => {
            return Err(ComponentsProblem::Header {
                found: found
                    .map(|h| h.iter().collect::<Vec<_>>().join(","))
                    .unwrap_or_default(),
            })
        }
    }
    let mut realisations: Vec<(u64, Vec<Component>)> = Vec::new();
    for record in records {
        let record = record?;
        let line = record.position().map_or(0, |p| p.line());
        let bad = |field: &'static str, value: &str, allowed: String| ComponentsProblem::Row {
            line,
            field,
            value: value.to_owned(),
            allowed,
        };
        let field = |k: usize| record.get(k).unwrap_or_default();
        let realisation: u64 = field(0).parse().map_err(|_| {
            bad(
                "realisation",
                field(0),
                "must be a whole number >= 0".into(),
            )
        })?;
        let i: usize = field(1)
            .parse()
            .map_err(|_| bad("i", field(1), "must be a whole number >= 0".into()))?;
        let float =
            |k: usize, name: &'static str, ok: fn(f64) -> bool, allowed: &str| match field(k)
                .parse::<f64>()
            {
                Ok(v) if v.is_finite() && ok(v) => Ok(v),
                _ => Err(bad(name, field(k), allowed.into())),
            };
        let component = Component {
            omega: float(2, "omega", |v| v > 0.0, "must be a finite number > 0")?,
            amplitude: float(3, "amplitude", |v| v >= 0.0, "must be a finite number >= 0")?,
            phase: float(4, "phase", |_| true, "must be a finite number")?,
        };
        let continues = matches!(realisations.last(), Some((r, _)) if *r == realisation);
        if !continues && realisations.iter().any(|(r, _)| *r == realisation) {
            return Err(bad(
                "realisation",
                field(0),
                format!("realisation {realisation} was given earlier: each realisation's rows must be together"),
            ));
        }
        if !continues {
            realisations.push((realisation, Vec::new()));
        }
        let components = &mut realisations.last_mut().expect("just pushed").1;
        if i != components.len() {
            return Err(bad(
                "i",
                field(1),
                format!(
                    "must be {} (a realisation's components are numbered 0, 1, 2, … in order)",
                    components.len()
                ),
            ));
        }
        components.push(component);
    }
    if realisations.is_empty() {
        return Err(ComponentsProblem::Empty);
    }
    Ok(realisations)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sea::{Jonswap, SeaSpec};

    #[test]
    fn saved_components_load_bit_for_bit() {
        let state = SeaSpec::new(Jonswap::standard(0.013, 1.07).unwrap())
            .validate()
            .unwrap();
        let seas = Vec::from([0, 3, 1].map(|r| (r, state.realisation(r))));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("components.csv");
        save_components(&path, seas.iter().map(|(r, s)| (*r, s.components()))).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("realisation,i,omega,amplitude,phase\n0,0,"),
            "{text}"
        );
        let loaded = load_components(&path).unwrap();
        assert_eq!(loaded.len(), 3);
        for ((r, sea), (r2, components)) in seas.iter().zip(&loaded) {
            assert_eq!(r, r2);
            assert_eq!(components.len(), 200);
            for (a, b) in sea.components().iter().zip(components) {
                assert_eq!(a.omega.to_bits(), b.omega.to_bits());
                assert_eq!(a.amplitude.to_bits(), b.amplitude.to_bits());
                assert_eq!(a.phase.to_bits(), b.phase.to_bits());
            }
        }
        assert_eq!(load_realisation(&path, 3).unwrap(), seas[1].1.components());
        let err = load_realisation(&path, 2).unwrap_err();
        assert!(
            crate::work::error_chain(&err).ends_with("components.csv: it holds no realisation 2"),
            "{}",
            crate::work::error_chain(&err)
        );
        // Tiny and huge numbers too.
        let odd = [Component {
            omega: 1e-300,
            amplitude: 0.0,
            phase: -7.5e20,
        }];
        save_components(&path, [(u64::MAX, &odd[..])]).unwrap();
        assert_eq!(
            load_components(&path).unwrap(),
            vec![(u64::MAX, odd.to_vec())]
        );
    }

    #[test]
    fn bad_rows_are_refused_by_line_and_field() {
        let header = "realisation,i,omega,amplitude,phase\n";
        let good = "0,0,1.0,0.1,0.5\n";
        let cases = [
            (
                "0,0,x,0.1,0.5\n",
                "line 2: omega = \"x\": must be a finite number > 0",
            ),
            ("0,0,0,0.1,0.5\n", "line 2: omega = \"0\":"),
            ("0,0,-1,0.1,0.5\n", "line 2: omega = \"-1\":"),
            ("0,0,inf,0.1,0.5\n", "line 2: omega = \"inf\":"),
            (
                "0,0,1,-0.1,0.5\n",
                "line 2: amplitude = \"-0.1\": must be a finite number >= 0",
            ),
            ("0,0,1,NaN,0.5\n", "line 2: amplitude = \"NaN\":"),
            (
                "0,0,1,0.1,nan\n",
                "line 2: phase = \"nan\": must be a finite number",
            ),
            (
                "-1,0,1,0.1,0.5\n",
                "line 2: realisation = \"-1\": must be a whole number",
            ),
            (
                "0,a,1,0.1,0.5\n",
                "line 2: i = \"a\": must be a whole number",
            ),
            ("0,1,1,0.1,0.5\n", "line 2: i = \"1\": must be 0"),
        ];
        for (row, message) in cases {
            let err = read_components(format!("{header}{row}").as_bytes()).unwrap_err();
            assert!(err.to_string().starts_with(message), "{row}: {err}");
        }
        let later = [
            (
                format!("{good}0,0,1,0.1,0.5\n"),
                "line 3: i = \"0\": must be 1",
            ),
            (
                format!("{good}0,2,1,0.1,0.5\n"),
                "line 3: i = \"2\": must be 1",
            ),
            (
                format!("# a note\n{good}1,0,1,0.1,0.5\n0,1,1,0.1,0.5\n"),
                "line 5: realisation = \"0\": realisation 0 was given earlier",
            ),
        ];
        for (rows, message) in later {
            let err = read_components(format!("{header}{rows}").as_bytes()).unwrap_err();
            assert!(err.to_string().starts_with(message), "{rows}: {err}");
        }
        for (text, message) in [
            ("", "its first line is \"\", not the header"),
            (
                "0,0,1.0,0.1,0.5\n",
                "its first line is \"0,0,1.0,0.1,0.5\", not the header",
            ),
            ("realisation,i,omega,amplitude\n", "its first line is"),
            (header, "it holds no components"),
        ] {
            let err = read_components(text.as_bytes()).unwrap_err();
            assert!(err.to_string().starts_with(message), "{text:?}: {err}");
        }
        // A short row is not CSV of the header's width.
        assert!(matches!(
            read_components(format!("{header}0,0,1\n").as_bytes()),
            Err(ComponentsProblem::Csv(_))
        ));
        let read = read_components(format!("{header}{good}0,1,2,0,-3\n7,0,1,0.1,0.5\n").as_bytes())
            .unwrap();
        assert_eq!(read.len(), 2);
        assert_eq!(
            read[0].1[1],
            Component {
                omega: 2.0,
                amplitude: 0.0,
                phase: -3.0
            }
        );
        assert_eq!(read[1].0, 7);
        let missing = load_components(Path::new("/nonexistent/components.csv")).unwrap_err();
        assert!(matches!(missing.problem, ComponentsProblem::Io(_)));
    }
}
