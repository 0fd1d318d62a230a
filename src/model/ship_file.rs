//! Ship files: a ship's righting curve and roll damping in TOML, as `--ship FILE.toml` and
//! Python's `ship=` take them.
//!
//! ```toml
//! name = "A trawler"            # free text, shown in titles
//! source = "…"                  # where the data come from
//! [righting]
//! polynomial = [1.0, -0.35]     # g(φ) = φ − 0.35 φ³ (odd powers φ, φ³, φ⁵, …; the first is 1)
//! # or, instead of the polynomial, a table (its slope at 0 must agree with gm within 5 %):
//! # gm = 1.20                   # metres
//! # heel_deg = [0, 5, 10, …]    # increasing from 0
//! # gz_m = [0.0, 0.105, 0.21, …] # metres
//! [damping]                     # optional, as is each key
//! linear = 0.005                # c2 (then the c2 flag or keyword is refused beside the ship)
//! quadratic = 0.02              # c2q, of φ̇·|φ̇|
//! cubic = 0.0                   # c2c, of φ̇³
//! ```
//!
//! Every key is checked: an unknown key, a table not increasing in heel, `g'(0) ≤ 0`, too few
//! rows, or both a polynomial and a table are refused, naming the key or row.

use super::righting::{GzTable, GzTableData, RightingArm, RightingError};
use super::ship::ShipSpec;
use std::path::{Path, PathBuf};

/// A ship file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ShipFileError {
    /// The file cannot be read.
    #[error("ship file {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not TOML of the ship file's keys (an unknown key, a missing one, a value of
    /// the wrong type), with where in the file.
    #[error("ship file {}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The TOML parser's words, with the line.
        message: String,
    },
    /// The keys are there, but their values make no ship.
    #[error("ship file {}: {source}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: ShipError,
    },
}

/// What makes a ship's description unusable, whether from a file or built in code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShipError {
    /// The righting curve is given twice or not at all.
    #[error("[righting] must give either polynomial or a table (gm, heel_deg, gz_m), not {0}")]
    RightingForm(&'static str),
    /// A table lacks one of its three keys.
    #[error("[righting] gives a table without {0}: a table needs gm, heel_deg and gz_m")]
    TableKey(&'static str),
    /// The righting curve is unusable.
    #[error(transparent)]
    Righting(#[from] RightingError),
    /// A damping coefficient is negative or not finite.
    #[error("damping.{key} = {value} must be a finite number >= 0")]
    Damping {
        /// `linear`, `quadratic` or `cubic`.
        key: &'static str,
        /// The value given.
        value: f64,
    },
}

/// The keys of a ship file, as written.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ShipFile {
    name: String,
    source: String,
    righting: RightingKeys,
    #[serde(default)]
    damping: DampingKeys,
}

/// The `[righting]` table of a ship file.
#[derive(Debug, Clone, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RightingKeys {
    polynomial: Option<Vec<f64>>,
    gm: Option<f64>,
    heel_deg: Option<Vec<f64>>,
    gz_m: Option<Vec<f64>>,
}

/// The `[damping]` table of a ship file.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct DampingKeys {
    linear: Option<f64>,
    #[serde(default)]
    quadratic: f64,
    #[serde(default)]
    cubic: f64,
}

/// A ship as its file describes it: the model's description, and the linear roll damping `c2`
/// if the file gives it (it is then the model's `c2`, and a `c2` given beside the file is
/// refused).
#[derive(Debug, Clone, PartialEq)]
pub struct ShipDescription {
    /// The ship.
    pub ship: ShipSpec,
    /// `damping.linear`, the model's `c2`, when the file gives it.
    pub linear_damping: Option<f64>,
}

impl ShipDescription {
    /// Reads and checks the ship file at `path`.
    pub fn read(path: &Path) -> Result<Self, ShipFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| ShipFileError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&text).map_err(|e| match e {
            ParseError::Syntax(message) => ShipFileError::Syntax {
                path: path.to_owned(),
                message,
            },
            ParseError::Invalid(source) => ShipFileError::Invalid {
                path: path.to_owned(),
                source,
            },
        })
    }

    /// The ship the TOML `text` describes.
    fn parse(text: &str) -> Result<Self, ParseError> {
        let file: ShipFile =
            toml::from_str(text).map_err(|e| ParseError::Syntax(e.to_string().trim().into()))?;
        let righting = righting(file.righting).map_err(ParseError::Invalid)?;
        let DampingKeys {
            linear,
            quadratic,
            cubic,
        } = file.damping;
        for (key, value) in [
            ("linear", linear.unwrap_or(0.0)),
            ("quadratic", quadratic),
            ("cubic", cubic),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ParseError::Invalid(ShipError::Damping { key, value }));
            }
        }
        Ok(Self {
            ship: ShipSpec {
                name: file.name,
                source: file.source,
                righting,
                quadratic_damping: quadratic,
                cubic_damping: cubic,
            },
            linear_damping: linear,
        })
    }
}

/// Why a text is no ship file.
enum ParseError {
    Syntax(String),
    Invalid(ShipError),
}

/// The righting curve of the `[righting]` keys.
fn righting(keys: RightingKeys) -> Result<RightingArm, ShipError> {
    let RightingKeys {
        polynomial,
        gm,
        heel_deg,
        gz_m,
    } = keys;
    let table_keys = gm.is_some() || heel_deg.is_some() || gz_m.is_some();
    match (polynomial, table_keys) {
        (Some(_), true) => Err(ShipError::RightingForm("both")),
        (None, false) => Err(ShipError::RightingForm("neither")),
        (Some(coefficients), false) => Ok(RightingArm::polynomial(coefficients)?),
        (None, true) => {
            let gm = gm.ok_or(ShipError::TableKey("gm"))?;
            let heel_deg = heel_deg.ok_or(ShipError::TableKey("heel_deg"))?;
            let gz_m = gz_m.ok_or(ShipError::TableKey("gz_m"))?;
            Ok(RightingArm::Table(GzTable::new(GzTableData {
                gm,
                heel_deg,
                gz_m,
            })?))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(text: &str) -> Result<ShipDescription, String> {
        ShipDescription::parse(text).map_err(|e| match e {
            ParseError::Syntax(m) => m,
            ParseError::Invalid(e) => e.to_string(),
        })
    }

    #[test]
    fn a_polynomial_ship_with_damping_reads_as_written() {
        let ship = parsed(
            "name = \"cubic\"\nsource = \"a test\"\n[righting]\npolynomial = [1.0, -0.35]\n\
             [damping]\nlinear = 0.004\nquadratic = 0.02\n",
        )
        .unwrap();
        assert_eq!(ship.linear_damping, Some(0.004));
        assert_eq!(ship.ship.quadratic_damping, 0.02);
        assert_eq!(ship.ship.cubic_damping, 0.0);
        assert_eq!(ship.ship.name, "cubic");
        assert_eq!(
            ship.ship.righting,
            RightingArm::Polynomial(vec![1.0, -0.35])
        );
        // No [damping]: nothing nonlinear, c2 from the model's parameters.
        let plain =
            parsed("name = \"p\"\nsource = \"s\"\n[righting]\npolynomial = [1.0]\n").unwrap();
        assert_eq!(plain.linear_damping, None);
        assert_eq!(
            (plain.ship.quadratic_damping, plain.ship.cubic_damping),
            (0.0, 0.0)
        );
    }

    #[test]
    fn a_table_ship_reads_and_is_checked() {
        let ship = parsed(
            "name = \"t\"\nsource = \"s\"\n[righting]\ngm = 1.0\n\
             heel_deg = [0, 10, 20, 30, 40]\ngz_m = [0.0, 0.174, 0.34, 0.48, 0.55]\n",
        )
        .unwrap();
        let RightingArm::Table(table) = &ship.ship.righting else {
            panic!("{:?}", ship.ship.righting)
        };
        assert_eq!(table.rows(), 5);
    }

    #[test]
    fn a_bad_file_is_refused_naming_the_key_or_row() {
        let head = "name = \"x\"\nsource = \"s\"\n";
        for (text, needle) in [
            (
                format!("{head}colour = 3\n[righting]\npolynomial = [1.0]\n"),
                "colour",
            ),
            (
                format!("{head}[righting]\npolynomial = [1.0]\nslope = 2\n"),
                "slope",
            ),
            (
                format!("{head}[righting]\npolynomial = [1.0]\n[damping]\nlinar = 0.1\n"),
                "linar",
            ),
            (
                format!("{head}[righting]\npolynomial = [1.0]\ngm = 1.0\n"),
                "not both",
            ),
            (format!("{head}[righting]\n"), "not neither"),
            (
                format!("{head}[righting]\ngm = 1.0\nheel_deg = [0, 10, 20, 30]\n"),
                "without gz_m",
            ),
            (
                format!(
                    "{head}[righting]\ngm = 1.0\nheel_deg = [0, 10, 5, 30]\n\
                     gz_m = [0, 0.17, 0.1, 0.4]\n"
                ),
                "row 2 (heel 5°",
            ),
            (
                format!(
                    "{head}[righting]\ngm = 1.0\nheel_deg = [0, 10, 20]\ngz_m = [0, 0.17, 0.3]\n"
                ),
                "at least 4",
            ),
            (
                format!("{head}[righting]\npolynomial = [0.5, 0.1]\n"),
                "must start with 1",
            ),
            (
                format!(
                    "{head}[righting]\ngm = 1.0\nheel_deg = [0, 10, 20, 30]\n\
                     gz_m = [0, -0.17, -0.3, -0.4]\n"
                ),
                "unstable",
            ),
            (
                format!("{head}[righting]\npolynomial = [1.0]\n[damping]\nquadratic = -0.1\n"),
                "damping.quadratic = -0.1",
            ),
            (
                "name = \"x\"\n[righting]\npolynomial = [1.0]\n".to_owned(),
                "source",
            ),
        ] {
            let e = parsed(&text).unwrap_err();
            assert!(e.contains(needle), "{needle:?} not in {e:?} for\n{text}");
        }
    }
}
