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
use super::{Param, Params};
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
            ShipKeysError::Syntax(message) => ShipFileError::Syntax {
                path: path.to_owned(),
                message,
            },
            ShipKeysError::Invalid(source) => ShipFileError::Invalid {
                path: path.to_owned(),
                source,
            },
        })
    }

    /// The ship the TOML `text` describes.
    fn parse(text: &str) -> Result<Self, ShipKeysError> {
        let file: ShipFile =
            toml::from_str(text).map_err(|e| ShipKeysError::Syntax(e.to_string().trim().into()))?;
        Ok(Self::of_keys(file)?)
    }

    /// The ship a JSON object of the ship file's keys describes (what Python's `ship=` makes of
    /// a dict), checked as a file is.
    pub fn from_json(text: &str) -> Result<Self, ShipKeysError> {
        let file: ShipFile =
            serde_json::from_str(text).map_err(|e| ShipKeysError::Syntax(e.to_string()))?;
        Ok(Self::of_keys(file)?)
    }

    /// The parameters of a run of this ship from `params`: `c2` is the ship's `[damping]
    /// linear` when it gives one, and `c2_given` (c2 set beside the ship too) is then refused.
    pub fn params(&self, params: Params, c2_given: bool) -> Result<Params, C2SetTwice> {
        match self.linear_damping {
            None => Ok(params),
            Some(from_ship) if c2_given => Err(C2SetTwice {
                from_ship,
                given: params.c2,
            }),
            Some(c2) => Ok(params.with(Param::C2, c2)),
        }
    }

    /// The ship of the keys, checked.
    fn of_keys(file: ShipFile) -> Result<Self, ShipError> {
        let righting = righting(file.righting)?;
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
                return Err(ShipError::Damping { key, value });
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

/// Why a text (a ship file's TOML, or the same keys as JSON) describes no ship.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShipKeysError {
    /// Not the ship file's keys (an unknown key, a missing one, a value of the wrong type), in
    /// the parser's words.
    #[error("{0}")]
    Syntax(String),
    /// The keys are there, but their values make no ship.
    #[error(transparent)]
    Invalid(#[from] ShipError),
}

/// `c2` set twice: by a ship's `[damping] linear` and beside it.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("c2 = {given} and the ship's [damping] linear = {from_ship} both set c2: give one")]
pub struct C2SetTwice {
    /// The ship's `[damping] linear`.
    pub from_ship: f64,
    /// The `c2` given beside it.
    pub given: f64,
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

    /// A cubic ship with linear and quadratic roll damping.
    const CUBIC: &str = "name = \"cubic\"\nsource = \"a test\"\n[righting]\n\
                         polynomial = [1.0, -0.35]\n[damping]\nlinear = 0.004\nquadratic = 0.02\n";

    fn parsed(text: &str) -> Result<ShipDescription, String> {
        ShipDescription::parse(text).map_err(|e| e.to_string())
    }

    #[test]
    fn the_same_keys_as_json_make_the_same_ship_and_are_checked_alike() {
        let toml = parsed(CUBIC).unwrap();
        let json = ShipDescription::from_json(
            r#"{"name": "cubic", "source": "a test", "righting": {"polynomial": [1.0, -0.35]},
                "damping": {"linear": 0.004, "quadratic": 0.02}}"#,
        )
        .unwrap();
        assert_eq!(json, toml);
        for (text, needle) in [
            (
                r#"{"name": "x", "source": "s", "righting": {"polynomial": [1.0]}, "colour": 3}"#,
                "unknown field `colour`",
            ),
            (
                r#"{"name": "x", "source": "s", "righting": {"polynomial": [2.0]}}"#,
                "polynomial",
            ),
        ] {
            let e = ShipDescription::from_json(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{needle:?} not in {e}");
        }
    }

    #[test]
    fn a_ships_linear_damping_is_c2_and_refused_beside_another() {
        let damped = parsed(
            "name = \"d\"\nsource = \"s\"\n[righting]\npolynomial = [1.0]\n[damping]\nlinear = 0.004\n",
        )
        .unwrap();
        let p = Params::default();
        assert_eq!(damped.params(p, false), Ok(p.with(Param::C2, 0.004)));
        assert_eq!(
            damped.params(p.with(Param::C2, 0.01), true),
            Err(C2SetTwice {
                from_ship: 0.004,
                given: 0.01
            })
        );
        let plain =
            parsed("name = \"p\"\nsource = \"s\"\n[righting]\npolynomial = [1.0]\n").unwrap();
        let given = p.with(Param::C2, 0.01);
        assert_eq!(plain.params(given, true), Ok(given));
        // Capsize at the first angle of vanishing stability: g = φ − φ³/3 vanishes at √3.
        let soft = parsed(
            "name = \"s\"\nsource = \"s\"\n[righting]\npolynomial = [1.0, -0.3333333333333333]\n",
        )
        .unwrap();
        assert!((soft.ship.capsize_angle() - 3f64.sqrt()).abs() < 1e-9);
        assert_eq!(plain.ship.capsize_angle(), std::f64::consts::PI);
    }

    #[test]
    fn a_polynomial_ship_with_damping_reads_as_written() {
        let ship = parsed(CUBIC).unwrap();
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
