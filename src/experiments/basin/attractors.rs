//! How a basin tells its attractors apart (see the module documentation of [`super`]): each
//! cell's run reduced to a signature, the signatures clustered in row-major order, mirror
//! twins named, the periodic attractors of the pilot cells, and the clusters renumbered into
//! the result's attractors.

use super::cells::CellRun;
use super::{Attractor, Basin, BasinCell, BasinResult, BasinSpec, MAX_PERIOD, RECURRENCE_CYCLES};
use crate::analysis::regime::Regime;
use crate::analysis::Diagnosis;
use crate::experiments::Plan;
use crate::model::{State, PHI, PHI_DOT, X};
use crate::simulation::Ending;
use crate::work::Completeness;

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) enum Signature {
    Periodic {
        period: usize,
        points: Vec<State>,
    },
    NonPeriodic {
        regime: Regime,
        stats: [f64; 4],
    },
    /// Still on its way after every extension: not an attractor, one class for all such
    /// cells (their summary numbers say where the transient happens to be, not where it goes).
    Unsettled,
    Capsized,
    Diverged,
}

/// The smallest period `p ≤ MAX_PERIOD` with which the sections repeat within `tol`.
pub fn section_period(sections: &[State], tol: f64) -> Option<usize> {
    let n = sections.len();
    (1..=MAX_PERIOD.min(n / 2))
        .find(|&p| (p..n).all(|k| (sections[k] - sections[k - p]).amax() <= tol))
}

fn mirror(y: &State) -> State {
    let mut m = *y;
    m[PHI] = -m[PHI];
    m[PHI_DOT] = -m[PHI_DOT];
    m
}

impl Signature {
    pub(super) fn of(d: &Diagnosis, tol: f64) -> Self {
        match d.outcome.ending {
            Ending::Capsized { .. } => return Signature::Capsized,
            Ending::Diverged { .. } => return Signature::Diverged,
            _ => {}
        }
        let secs: Vec<State> = d.sections.iter().map(|s| s.state).collect();
        let n = secs.len();
        if let Some(p) = section_period(&secs, tol) {
            return Signature::Periodic {
                period: p,
                points: secs[n - p..].to_vec(),
            };
        }
        if d.classification.regime == Regime::Transient {
            return Signature::Unsettled;
        }
        let mean = |i: usize| secs.iter().map(|y| y[i]).sum::<f64>() / n.max(1) as f64;
        Signature::NonPeriodic {
            regime: d.classification.regime,
            stats: [d.a1, d.a2, mean(X), mean(PHI)],
        }
    }

    fn mirrored(&self) -> Self {
        match self {
            Signature::Periodic { period, points } => Signature::Periodic {
                period: *period,
                points: points.iter().map(mirror).collect(),
            },
            Signature::NonPeriodic { regime, stats } => Signature::NonPeriodic {
                regime: *regime,
                stats: [stats[0], stats[1], stats[2], -stats[3]],
            },
            other => other.clone(),
        }
    }

    pub(super) fn matches(&self, other: &Signature, tol: f64, rel: f64) -> bool {
        match (self, other) {
            (
                Signature::Periodic {
                    period: p,
                    points: a,
                },
                Signature::Periodic {
                    period: q,
                    points: b,
                },
            ) => {
                let covered = |a: &[State], b: &[State]| {
                    a.iter().all(|y| b.iter().any(|z| (y - z).amax() <= tol))
                };
                p == q && covered(a, b) && covered(b, a)
            }
            (
                Signature::NonPeriodic {
                    regime: r,
                    stats: s,
                },
                Signature::NonPeriodic {
                    regime: q,
                    stats: t,
                },
            ) => {
                let scale = s[0].max(s[1]).max(t[0]).max(t[1]).max(tol);
                r == q && s.iter().zip(t).all(|(a, b)| (a - b).abs() <= rel * scale)
            }
            (Signature::Unsettled, Signature::Unsettled) => true,
            (Signature::Capsized, Signature::Capsized) => true,
            (Signature::Diverged, Signature::Diverged) => true,
            _ => false,
        }
    }
}

struct Cluster {
    signature: Signature,
    mirror_of: Option<usize>,
    regime: Regime,
    period: Option<u32>,
    cells: usize,
    no_roll_cells: usize,
    sum_a1: f64,
    sum_a2: f64,
}

impl Cluster {
    fn mean_a1(&self) -> f64 {
        self.sum_a1 / self.cells.max(1) as f64
    }
    fn mean_a2(&self) -> f64 {
        self.sum_a2 / self.cells.max(1) as f64
    }
    fn no_roll(&self) -> bool {
        self.settled() && 2 * self.no_roll_cells > self.cells
    }
    fn settled(&self) -> bool {
        self.signature != Signature::Unsettled
    }
}

/// The attractors found so far, in the order they were found.
struct Clustering {
    clusters: Vec<Cluster>,
    tolerance: f64,
    relative_tolerance: f64,
}

impl Clustering {
    /// The cluster of a cell's run: the first whose signature matches, or a new one.
    fn label(&mut self, cell: &CellRun) -> usize {
        let (tol, rel) = (self.tolerance, self.relative_tolerance);
        let sig = &cell.signature;
        let found = self
            .clusters
            .iter()
            .position(|c| c.signature.matches(sig, tol, rel));
        let c = match found {
            Some(c) => c,
            None => {
                let mirrored = sig.mirrored();
                let mirror_of = self.clusters.iter().position(|c| {
                    c.mirror_of.is_none() && c.signature.matches(&mirrored, tol, rel)
                });
                self.clusters.push(Cluster {
                    signature: sig.clone(),
                    mirror_of,
                    regime: cell.regime,
                    period: cell.period,
                    cells: 0,
                    no_roll_cells: 0,
                    sum_a1: 0.0,
                    sum_a2: 0.0,
                });
                self.clusters.len() - 1
            }
        };
        let cluster = &mut self.clusters[c];
        cluster.cells += 1;
        cluster.no_roll_cells += usize::from(!cell.roll_excited);
        cluster.sum_a1 += cell.a1;
        cluster.sum_a2 += cell.a2;
        c
    }
}

/// The periodic attractors of a basin's pilot cells (see the module documentation), as the
/// engine labels cells with them and as such a cell's result is then given.
pub(super) struct PilotAttractors {
    pub(super) engine: crate::ensemble::recurrence::KnownAttractors,
    /// Per attractor, what a cell labelled with it gets: the signature, regime and period of
    /// the first pilot cell that reached it, the mean a1, a2 of the pilot cells that did, and
    /// roll excitation if most of them had it (the rules of the clustering).
    pub(super) references: Vec<CellRun>,
}

impl PilotAttractors {
    /// The distinct periodic attractors of `runs`, in their order.
    pub(super) fn of<'r>(runs: impl Iterator<Item = &'r CellRun>, spec: &BasinSpec) -> Self {
        let (tol, rel) = (spec.tolerance, spec.relative_tolerance);
        let mut references: Vec<CellRun> = Vec::new();
        // Per attractor: pilot cells, of them with roll excited, and the sums of a1, a2.
        let mut tallies: Vec<(usize, usize, f64, f64)> = Vec::new();
        for run in runs {
            if !matches!(run.signature, Signature::Periodic { .. }) {
                continue;
            }
            let found = references
                .iter()
                .position(|r| r.signature.matches(&run.signature, tol, rel));
            let a = found.unwrap_or_else(|| {
                references.push(CellRun {
                    signature: run.signature.clone(),
                    ..*run
                });
                tallies.push((0, 0, 0.0, 0.0));
                references.len() - 1
            });
            let t = &mut tallies[a];
            *t = (
                t.0 + 1,
                t.1 + usize::from(run.roll_excited),
                t.2 + run.a1,
                t.3 + run.a2,
            );
        }
        let mut cycles_of_points = Vec::new();
        for (r, &(n, excited, a1, a2)) in references.iter_mut().zip(&tallies) {
            r.a1 = a1 / n as f64;
            r.a2 = a2 / n as f64;
            r.roll_excited = 2 * excited > n;
            if let Signature::Periodic { points, .. } = &r.signature {
                cycles_of_points.push(points.clone());
            }
        }
        Self {
            engine: crate::ensemble::recurrence::KnownAttractors {
                cycles_of_points,
                radius: spec.tolerance,
                cycles: RECURRENCE_CYCLES,
            },
            references,
        }
    }
}

impl Basin {
    /// The basin from every cell's run, in row-major order (`None`: missing): the cells
    /// clustered in that order, the attractors renumbered.
    pub(crate) fn result(&self, runs: &mut dyn Iterator<Item = Option<CellRun>>) -> BasinResult {
        let spec = &self.spec;
        let planned = self.planned();
        let (us, vs) = (spec.u.values(), spec.v.values());
        let nu = us.len();
        let mut clustering = Clustering {
            clusters: Vec::new(),
            tolerance: spec.tolerance,
            relative_tolerance: spec.relative_tolerance,
        };
        let mut cells: Vec<BasinCell> = Vec::new();
        for (k, run) in runs.enumerate() {
            let Some(run) = run else { continue };
            let (i, j) = (k % nu, k / nu);
            cells.push(BasinCell {
                u: us[i],
                v: vs[j],
                i,
                j,
                attractor: clustering.label(&run),
                a2: run.a2,
                a1: run.a1,
                regime: run.regime,
                extensions: run.extensions,
                ended_at: run.ended_at,
                recognised: run.recognised,
            });
        }
        let clusters = clustering.clusters;

        // Renumber: no-roll first, then regime, period, a2.
        let rank = |r: Regime| match r {
            Regime::Periodic => 0,
            Regime::QuasiPeriodic => 1,
            Regime::Chaotic => 2,
            Regime::Transient => 3,
            Regime::Capsized => 4,
            Regime::Diverged => 5,
        };
        let mut order: Vec<usize> = (0..clusters.len()).collect();
        order.sort_by(|&a, &b| {
            let (ca, cb) = (&clusters[a], &clusters[b]);
            (!ca.settled())
                .cmp(&!cb.settled())
                .then((!ca.no_roll()).cmp(&!cb.no_roll()))
                .then(rank(ca.regime).cmp(&rank(cb.regime)))
                .then(ca.period.cmp(&cb.period))
                .then(ca.mean_a2().total_cmp(&cb.mean_a2()))
                .then(a.cmp(&b))
        });
        let mut new_id = vec![0; clusters.len()];
        for (id, &c) in order.iter().enumerate() {
            new_id[c] = id;
        }
        for cell in &mut cells {
            cell.attractor = new_id[cell.attractor];
        }
        let present = cells.len();
        let attractors = order
            .iter()
            .enumerate()
            .map(|(id, &c)| {
                attractor(
                    id,
                    &clusters[c],
                    clusters[c].mirror_of.map(|m| new_id[m]),
                    present,
                    spec.base.t_end * f64::from(1 + spec.max_extensions),
                )
            })
            .collect();
        BasinResult {
            spec: spec.clone(),
            cells,
            attractors,
            completeness: Completeness { planned, present },
        }
    }
}

fn attractor(
    id: usize,
    cl: &Cluster,
    mirror_of: Option<usize>,
    present: usize,
    longest: f64,
) -> Attractor {
    let (a1, a2) = (cl.mean_a1(), cl.mean_a2());
    let section_points = match &cl.signature {
        Signature::Periodic { points, .. } => points.clone(),
        _ => Vec::new(),
    };
    let kind = match (&cl.signature, cl.regime) {
        (Signature::Capsized, _) => "capsized".to_string(),
        (Signature::Diverged, _) => "diverged".to_string(),
        (Signature::Periodic { period, .. }, _) => format!("period-{period}"),
        (_, r) => r.to_string(),
    };
    let mut description = if !cl.settled() {
        format!("not settled by t = {longest} (transient), mean a2 = {a2:.4}, a1 = {a1:.4}")
    } else if cl.no_roll() {
        format!("no roll (a2 = 0), {kind}, a1 = {a1:.4}")
    } else {
        format!("{kind}, a2 = {a2:.4}, a1 = {a1:.4}")
    };
    if let Some(m) = mirror_of {
        description.push_str(&format!(", mirror (φ → −φ) of #{m}"));
    }
    Attractor {
        id,
        description,
        regime: cl.regime,
        period: match &cl.signature {
            Signature::Periodic { period, .. } => Some(*period as u32),
            _ => cl.period,
        },
        a1,
        a2,
        no_roll: cl.no_roll(),
        settled: cl.settled(),
        mirror_of,
        cells: cl.cells,
        fraction: cl.cells as f64 / present.max(1) as f64,
        section_points,
    }
}

#[cfg(test)]
mod signature_tests {
    use super::*;

    fn periodic(points: &[[f64; 4]]) -> Signature {
        Signature::Periodic {
            period: points.len(),
            points: points.iter().map(|p| State::from(*p)).collect(),
        }
    }

    #[test]
    fn period_two_orbit_matches_in_either_phase() {
        let a = periodic(&[[0.15, 0.06, 0.27, 0.016], [0.15, 0.06, -0.27, -0.016]]);
        let b = periodic(&[
            [0.1502, 0.06, -0.2705, -0.016],
            [0.1501, 0.06, 0.2702, 0.016],
        ]);
        assert!(a.matches(&b, 0.01, 0.1));
        // A period-2 roll orbit is its own mirror image.
        assert!(a.matches(&a.mirrored(), 0.01, 0.1));
        // A different orbit does not match.
        let c = periodic(&[[-0.05, 0.003, 0.0, 0.0]]);
        assert!(!a.matches(&c, 0.01, 0.1));
    }

    #[test]
    fn asymmetric_orbits_have_distinct_mirror_twins() {
        let a = periodic(&[[0.1, 0.0, 0.3, 0.05]]);
        let m = periodic(&[[0.1, 0.0, -0.3, -0.05]]);
        assert!(!a.matches(&m, 0.01, 0.1));
        assert!(a.mirrored().matches(&m, 0.01, 0.1));
        let chaos = Signature::NonPeriodic {
            regime: Regime::Chaotic,
            stats: [0.3, 0.8, 0.01, 0.2],
        };
        let twin = Signature::NonPeriodic {
            regime: Regime::Chaotic,
            stats: [0.31, 0.79, 0.012, -0.21],
        };
        assert!(!chaos.matches(&twin, 0.01, 0.1));
        assert!(chaos.mirrored().matches(&twin, 0.01, 0.1));
    }

    #[test]
    fn section_period_finds_the_smallest() {
        let s: Vec<State> = (0..20)
            .map(|k| State::new(0.1, 0.0, if k % 2 == 0 { 0.2 } else { -0.2 }, 0.0))
            .collect();
        assert_eq!(section_period(&s, 1e-3), Some(2));
        let q: Vec<State> = (0..40)
            .map(|k| State::new((k as f64 * 0.7).sin(), 0.0, 0.0, 0.0))
            .collect();
        assert_eq!(section_period(&q, 1e-3), None);
    }
}
