//! Labelling a run with an attractor already found, as soon as its stroboscopic sections reach
//! it: the recurrence idea of Attractors.jl (`AttractorsViaRecurrences`), on the sections of the
//! runs in the engine's lanes.
//!
//! An experiment that has found periodic attractors (a basin's pilot cells) hands their cycles
//! of section points to the engine as [`KnownAttractors`]. A run whose sections then follow
//! one of those cycles — each section within [`KnownAttractors::radius`] (max-norm over x, ẋ,
//! φ, φ̇) of the cycle's next point — for [`KnownAttractors::cycles`] whole cycles in a row,
//! ending closer to the cycle than it began (contracting onto it), is labelled with that
//! attractor and ended there. A run that leaves the neighbourhood starts counting again.
//!
//! What the label does not give is the run's own amplitudes: they are the attractor's, not
//! those the run would have measured over its last tenth of `t_end` still on its way in (at
//! the paper's damping a run is 10⁻³–10⁻² from its orbit at T = 3000). So labelling is an
//! option of the experiments whose answer is the label (basins), never the default.

use crate::model::State;

/// Periodic attractors with which the engine labels the runs that reach them.
#[derive(Debug, Clone, PartialEq)]
pub struct KnownAttractors {
    /// Each attractor's cycle of stroboscopic points, one per forcing period, in the order the
    /// motion visits them.
    pub cycles_of_points: Vec<Vec<State>>,
    /// The max-norm distance from a cycle's point within which a section is at that point.
    pub radius: f64,
    /// How many whole cycles in a row a run's sections must follow an attractor's points.
    pub cycles: usize,
}

/// Where a run's sections stand against the known attractors: the attractor they are
/// following, the point they should come to next, how many sections in a row have followed
/// it, and the distance at the first of them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Recurrence {
    following: Option<Following>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Following {
    attractor: usize,
    next_point: usize,
    returns: usize,
    first_distance: f64,
}

impl Recurrence {
    /// Takes the run's next section; `Some(attractor)` once the run has followed that
    /// attractor's cycle long enough, contracting (see the module documentation).
    pub fn push(&mut self, section: &State, known: &KnownAttractors) -> Option<usize> {
        if let Some(f) = &mut self.following {
            let points = &known.cycles_of_points[f.attractor];
            let d = (section - points[f.next_point]).amax();
            if d <= known.radius {
                f.returns += 1;
                f.next_point = (f.next_point + 1) % points.len();
                let enough = f.returns > known.cycles * points.len();
                return (enough && d < f.first_distance).then_some(f.attractor);
            }
            self.following = None;
        }
        // Not following any: the first point of the first attractor the section is at.
        for (attractor, points) in known.cycles_of_points.iter().enumerate() {
            for (i, point) in points.iter().enumerate() {
                let d = (section - point).amax();
                if d <= known.radius {
                    self.following = Some(Following {
                        attractor,
                        next_point: (i + 1) % points.len(),
                        returns: 1,
                        first_distance: d,
                    });
                    return None;
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn known() -> KnownAttractors {
        KnownAttractors {
            cycles_of_points: vec![
                vec![State::new(0.1, 0.0, 0.0, 0.0)],
                vec![
                    State::new(0.2, 0.0, 0.3, 0.0),
                    State::new(0.2, 0.0, -0.3, 0.0),
                ],
            ],
            radius: 0.01,
            cycles: 3,
        }
    }

    /// The sections of a run contracting onto the period-2 cycle, starting `d0` away.
    fn approaching(d0: f64, rate: f64, n: usize) -> Vec<State> {
        (0..n)
            .map(|k| {
                let phi = if k % 2 == 0 { 0.3 } else { -0.3 };
                State::new(0.2 + d0 * rate.powi(k as i32), 0.0, phi, 0.0)
            })
            .collect()
    }

    fn first_label(sections: &[State]) -> Option<(usize, usize)> {
        let mut r = Recurrence::default();
        let known = known();
        sections
            .iter()
            .enumerate()
            .find_map(|(k, s)| r.push(s, &known).map(|a| (k, a)))
    }

    #[test]
    fn a_contracting_run_is_labelled_after_the_cycles_asked_for() {
        // In the neighbourhood from the first section: labelled at the section after three
        // whole cycles (six sections) of the period-2 attractor.
        assert_eq!(first_label(&approaching(0.009, 0.9, 40)), Some((6, 1)));
        // Outside it for the first sections (0.05·0.9^k > 0.01 for k < 16).
        assert_eq!(first_label(&approaching(0.05, 0.9, 40)), Some((22, 1)));
    }

    #[test]
    fn a_run_that_does_not_contract_or_follow_the_cycle_is_not_labelled() {
        // Staying at the same distance: never closer than at its first return.
        assert_eq!(first_label(&approaching(0.005, 1.0, 40)), None);
        // Near the period-2 points but in the wrong order (the same point every period).
        let stuck: Vec<State> = (0..40)
            .map(|k| State::new(0.2 + 0.005 * 0.9f64.powi(k), 0.0, 0.3, 0.0))
            .collect();
        assert_eq!(first_label(&stuck), None);
        // A run that leaves the neighbourhood starts counting again.
        let mut sections = approaching(0.009, 0.9, 4);
        sections.push(State::new(0.5, 0.0, 0.0, 0.0));
        sections.extend(approaching(0.009, 0.9, 40));
        assert_eq!(first_label(&sections), Some((5 + 6, 1)));
    }

    #[test]
    fn a_period_one_attractor_is_labelled_too() {
        let sections: Vec<State> = (0..10)
            .map(|k| State::new(0.1 + 0.008 * 0.5f64.powi(k), 0.0, 0.0, 0.0))
            .collect();
        assert_eq!(first_label(&sections), Some((3, 0)));
    }
}
