//! An experiment's points computed twice, by two integrators ([`Method`]: the paper's RK4 and
//! DOP853), side by side: how far their amplitudes a1, a2 differ, and which points change
//! their fate — the regime and period of a sweep's or a bifurcation diagram's run, the
//! attractor a basin's cell reaches. What `pitchroll verify` reports.
//!
//! A kind of result takes part by implementing [`Verifiable`]: its points in planned order,
//! each with where it lies, its amplitudes and its fate in words.

use crate::integrator::Method;
use crate::work::{columns, number, Table};
use std::fmt::Write as _;

/// One point of an experiment as a verification compares it.
#[derive(Debug, Clone, PartialEq)]
pub struct PointFate {
    /// Where it lies, in words (`omega2 = 0.51, IC A`, `cell (3, 7)`): the same for the same
    /// point of the two results.
    pub at: String,
    /// Its pitch amplitude.
    pub a1: f64,
    /// Its roll amplitude.
    pub a2: f64,
    /// What it comes to, in words comparable between the two results (`periodic, period 2`,
    /// `attractor 1: period-2, a2 = 0.2785, …`).
    pub fate: String,
}

/// A result whose points a verification compares (see the module documentation).
pub trait Verifiable {
    /// Its points, in planned order.
    fn fates(&self) -> Vec<PointFate>;

    /// The points of `other`, a result of the same experiment by another method, with their
    /// fates named in this result's terms (a basin's attractors matched to this one's); by
    /// default as `other` names them.
    fn fates_of(&self, other: &Self) -> Vec<PointFate>
    where
        Self: Sized,
    {
        other.fates()
    }
}

/// The two results' points do not correspond: a result is incomplete, or they are not of one
/// experiment.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the two results' points differ ({first} against {second} points, first difference at point {at}): they are not one experiment's, whole")]
pub struct PointsDiffer {
    /// Points of the first.
    pub first: usize,
    /// Points of the second.
    pub second: usize,
    /// The first point where they differ.
    pub at: usize,
}

/// An amplitude of a point, by name.
type Amplitude = (&'static str, fn(&PointFate) -> f64);

/// The two amplitudes compared.
const AMPLITUDES: [Amplitude; 2] = [("a1", |p| p.a1), ("a2", |p| p.a2)];

/// Every point by both methods (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Verification {
    /// The methods, the experiment's own first.
    pub methods: [Method; 2],
    /// Each point by the two methods.
    pub points: Vec<[PointFate; 2]>,
}

/// The largest difference of an amplitude between the two methods, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LargestDifference {
    /// `|first − second|`.
    pub difference: f64,
    /// The point's index.
    pub point: usize,
}

impl Verification {
    /// `first` (by `methods[0]`) and `second` (by `methods[1]`), point by point.
    pub fn between<R: Verifiable>(
        first: &R,
        second: &R,
        methods: [Method; 2],
    ) -> Result<Self, PointsDiffer> {
        let a = first.fates();
        let b = first.fates_of(second);
        let at = a.iter().zip(&b).position(|(p, q)| p.at != q.at);
        if a.len() != b.len() || at.is_some() {
            return Err(PointsDiffer {
                first: a.len(),
                second: b.len(),
                at: at.unwrap_or(a.len().min(b.len())),
            });
        }
        Ok(Self {
            methods,
            points: a.into_iter().zip(b).map(|(p, q)| [p, q]).collect(),
        })
    }

    /// The largest difference in a1 and in a2 (`None` without points with both finite).
    pub fn largest_differences(&self) -> [Option<LargestDifference>; 2] {
        AMPLITUDES.map(|(_, amplitude)| {
            self.points
                .iter()
                .enumerate()
                .filter_map(|(point, [p, q])| {
                    let difference = (amplitude(p) - amplitude(q)).abs();
                    difference
                        .is_finite()
                        .then_some(LargestDifference { difference, point })
                })
                .max_by(|x, y| x.difference.total_cmp(&y.difference))
        })
    }

    /// The points whose fate differs between the methods, by index.
    pub fn changed(&self) -> Vec<usize> {
        (0..self.points.len())
            .filter(|&i| self.points[i][0].fate != self.points[i][1].fate)
            .collect()
    }

    /// The comparison as a table: each point, its amplitudes by both methods and their
    /// differences, its fates, and whether it changed.
    pub fn table(&self) -> Table<'_> {
        Table {
            companion: None,
            header: columns(&[
                "point",
                "a1_first",
                "a1_second",
                "a1_difference",
                "a2_first",
                "a2_second",
                "a2_difference",
                "fate_first",
                "fate_second",
                "changed",
            ]),
            rows: Box::new(self.points.iter().map(|[p, q]| {
                vec![
                    p.at.clone(),
                    number(p.a1),
                    number(q.a1),
                    number((p.a1 - q.a1).abs()),
                    number(p.a2),
                    number(q.a2),
                    number((p.a2 - q.a2).abs()),
                    p.fate.clone(),
                    q.fate.clone(),
                    (p.fate != q.fate).to_string(),
                ]
            })),
        }
    }

    /// What a user reads first: the methods, the largest differences and where, the points
    /// that changed (the first ten of them named).
    pub fn summary(&self) -> String {
        let [first, second] = &self.methods;
        let mut text = format!(
            "{} points by {first} (first) and by {second} (second)\n",
            self.points.len()
        );
        for ((name, amplitude), largest) in AMPLITUDES.iter().zip(self.largest_differences()) {
            match largest {
                Some(LargestDifference { difference, point }) => {
                    let [p, q] = &self.points[point];
                    let _ = writeln!(
                        text,
                        "largest |Δ{name}| = {difference:.3e} at {} ({} against {})",
                        p.at,
                        number(amplitude(p)),
                        number(amplitude(q)),
                    );
                }
                None => {
                    let _ = writeln!(text, "largest |Δ{name}|: no point with both finite");
                }
            }
        }
        let changed = self.changed();
        let _ = writeln!(
            text,
            "{} of {} points change their fate",
            changed.len(),
            self.points.len()
        );
        for &i in changed.iter().take(10) {
            let [p, q] = &self.points[i];
            let _ = writeln!(text, "  {}: {} → {}", p.at, p.fate, q.fate);
        }
        if changed.len() > 10 {
            let _ = writeln!(text, "  … and {} more (see the table)", changed.len() - 10);
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Points(Vec<PointFate>);

    impl Verifiable for Points {
        fn fates(&self) -> Vec<PointFate> {
            self.0.clone()
        }
    }

    fn point(at: &str, a1: f64, a2: f64, fate: &str) -> PointFate {
        PointFate {
            at: at.into(),
            a1,
            a2,
            fate: fate.into(),
        }
    }

    #[test]
    fn it_finds_the_largest_differences_and_the_changed_fates() {
        let first = Points(vec![
            point("p0", 0.1, 0.2, "periodic, period 2"),
            point("p1", 0.3, 0.0, "periodic, period 1"),
            point("p2", 0.5, 0.4, "chaotic"),
        ]);
        let second = Points(vec![
            point("p0", 0.1 + 1e-9, 0.2, "periodic, period 2"),
            point("p1", 0.3, 0.0 + 3e-8, "periodic, period 1"),
            point("p2", 0.45, 0.4, "periodic, period 4"),
        ]);
        let v = Verification::between(&first, &second, [Method::Rk4, Method::dop853()]).unwrap();
        let [a1, a2] = v.largest_differences();
        assert_eq!(a1.unwrap().point, 2);
        assert!((a1.unwrap().difference - 0.05).abs() < 1e-12);
        assert_eq!(a2.unwrap().point, 1);
        assert_eq!(v.changed(), vec![2]);
        let summary = v.summary();
        assert!(summary.contains("1 of 3 points change"), "{summary}");
        assert!(
            summary.contains("p2: chaotic → periodic, period 4"),
            "{summary}"
        );
        let rows: Vec<Vec<String>> = v.table().rows.collect();
        assert_eq!(rows[2][9], "true");
        assert_eq!(rows[0][9], "false");
    }

    #[test]
    fn points_that_do_not_correspond_are_refused() {
        let first = Points(vec![point("p0", 0.1, 0.2, "x"), point("p1", 0.1, 0.2, "x")]);
        let second = Points(vec![point("p0", 0.1, 0.2, "x")]);
        assert!(Verification::between(&first, &second, [Method::Rk4, Method::Rk4]).is_err());
        let shifted = Points(vec![point("p0", 0.1, 0.2, "x"), point("p2", 0.1, 0.2, "x")]);
        let e = Verification::between(&first, &shifted, [Method::Rk4, Method::Rk4]).unwrap_err();
        assert_eq!(e.at, 1);
    }
}
