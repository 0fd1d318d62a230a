//! Turns blocks of simulated samples into Rerun columns.
//!
//! Every block becomes one `send_columns` call per entity (logging in columns is about 40×
//! faster than row by row, and gives smaller files). The layout the logger writes is the
//! recording's contract, documented in README.md and in [`crate::recording::paths`].
//!
//! A run with a ramp carries one more timeline on everything it logs over time: the drifting
//! parameter's, named after it and holding its value in millionths as the experiments'
//! recordings do, so that the viewer can show any view against the parameter. It also logs
//! the parameter itself (`series/<param>`) and the sections' x and φ as scalars
//! ([`paths::RAMP_X`], [`paths::RAMP_PHI`]): against that timeline, a dynamic bifurcation
//! diagram.

use super::paths;
use super::results::{parameter_tick, parameter_timeline};
use super::scene::{self, SceneScale};
use crate::analysis::live::{Event, Snapshot};
use crate::analysis::regime::Classification;
use crate::analysis::spectrum::Spectra;
use crate::model::{RampedPitchRoll, State, PHI, PHI_DOT, X, X_DOT};
use crate::sea::Sea;
use crate::simulation::Section;
use rerun::{RecordingStream, RecordingStreamResult, TimeColumn};

/// Name of the timeline carrying the model's time (one time unit = one second).
pub const TIME: &str = "t";
/// Name of the timeline carrying the integration step number.
pub const STEP: &str = "step";

/// Converts model time to the nanoseconds of the `t` timeline.
pub fn time_to_nanos(t: f64) -> i64 {
    (t * 1e9).round() as i64
}

/// Samples of one stretch of a run, in time order, as the simulation thread sends them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampleBlock {
    /// Step numbers of the samples.
    pub steps: Vec<u64>,
    /// Model times of the samples.
    pub times: Vec<f64>,
    /// States of the samples.
    pub states: Vec<State>,
    /// Stroboscopic sections passed in this stretch.
    pub sections: Vec<Section>,
    /// The live monitor's state at each of those sections.
    pub snapshots: Vec<Snapshot>,
    /// The running regime guess, at each section where it changed.
    pub regime_changes: Vec<(f64, Classification)>,
    /// What happened in this stretch (roll switched on, motion settled, capsize).
    pub events: Vec<Event>,
}

impl SampleBlock {
    /// An empty block with room for `capacity` samples.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            steps: Vec::with_capacity(capacity),
            times: Vec::with_capacity(capacity),
            states: Vec::with_capacity(capacity),
            ..Self::default()
        }
    }

    /// Appends a sample.
    pub fn push(&mut self, step: u64, t: f64, y: &State) {
        self.steps.push(step);
        self.times.push(t);
        self.states.push(*y);
    }

    /// `true` when the block holds nothing to log.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
            && self.sections.is_empty()
            && self.snapshots.is_empty()
            && self.regime_changes.is_empty()
            && self.events.is_empty()
    }
}

/// Logs the pitch–roll data model into a [`RecordingStream`].
pub struct Logger {
    rec: RecordingStream,
    scale: SceneScale,
    ramp: Option<RampedPitchRoll>,
    sea: Option<Sea>,
}

impl Logger {
    /// A logger writing to `rec`, drawing the 3D scene with `scale`.
    pub fn new(rec: RecordingStream, scale: SceneScale) -> Self {
        Self {
            rec,
            scale,
            ramp: None,
            sea: None,
        }
    }

    /// The logger of a run in the irregular sea `sea`: its force on pitch is logged beside
    /// the state, at every logged sample (computed here, on the logger's thread).
    pub fn with_sea(self, sea: Sea) -> Self {
        Self {
            sea: Some(sea),
            ..self
        }
    }

    /// The logger of a run whose system is `ramp`: everything logged over time also goes on
    /// the drifting parameter's timeline, with the parameter and the sections against it.
    pub fn with_ramp(self, ramp: RampedPitchRoll) -> Self {
        Self {
            ramp: Some(ramp),
            ..self
        }
    }

    /// `base` with, for a run with a ramp, the parameter's timeline at `times`.
    fn with_parameter(&self, mut base: Vec<TimeColumn>, times: &[f64]) -> Vec<TimeColumn> {
        if let Some(ramp) = &self.ramp {
            base.push(TimeColumn::new_sequence(
                parameter_timeline(ramp.ramp().param),
                times.iter().map(|&t| parameter_tick(ramp.value_at(t))),
            ));
        }
        base
    }

    /// The stream logged into.
    pub fn stream(&self) -> &RecordingStream {
        &self.rec
    }

    /// Logs the static part of the recording: the 3D scene's geometry and the series' styles.
    pub fn log_static_scene(&self) -> RecordingStreamResult<()> {
        self.log_geometry()?;
        let rec = &self.rec;
        let mut styles: Vec<(&str, &str, [u8; 3])> = vec![
            (paths::SERIES_X, "x (pitch)", [31, 119, 180]),
            (paths::SERIES_X_DOT, "ẋ", [120, 170, 220]),
            (paths::SERIES_PHI, "φ (roll, rad)", [214, 39, 40]),
            (paths::SERIES_PHI_DOT, "φ̇", [240, 140, 130]),
        ];
        if self.sea.is_some() {
            styles.push((paths::SERIES_FORCING, "f(t), force on pitch", [90, 160, 90]));
        }
        for (path, name, [r, g, b]) in styles {
            rec.log_static(
                path,
                &rerun::SeriesLines::new()
                    .with_names([name])
                    .with_colors([rerun::Color::from_rgb(r, g, b)]),
            )?;
        }
        rec.log_static(
            paths::PHASE_PITCH,
            &rerun::Points2D::update_fields()
                .with_radii([rerun::Radius::new_ui_points(1.5)])
                .with_colors([rerun::Color::from_rgb(31, 119, 180)]),
        )?;
        rec.log_static(
            paths::PHASE_ROLL,
            &rerun::Points2D::update_fields()
                .with_radii([rerun::Radius::new_ui_points(1.5)])
                .with_colors([rerun::Color::from_rgb(214, 39, 40)]),
        )?;
        for path in [paths::POINCARE_PITCH, paths::POINCARE_ROLL] {
            rec.log_static(
                path,
                &rerun::Points2D::update_fields()
                    .with_radii([rerun::Radius::new_ui_points(2.5)])
                    .with_colors([rerun::Color::from_rgb(255, 210, 60)]),
            )?;
        }
        if let Some(ramp) = &self.ramp {
            let param = ramp.ramp().param;
            rec.log_static(
                paths::parameter_series(param),
                &rerun::SeriesLines::new()
                    .with_names([format!("{} ({})", param.symbol(), param.meaning())])
                    .with_colors([rerun::Color::from_rgb(44, 160, 44)]),
            )?;
            for (path, name, [r, g, b]) in [
                (paths::RAMP_X, "x at the sections", [31, 119, 180]),
                (paths::RAMP_PHI, "φ at the sections", [214, 39, 40]),
            ] {
                rec.log_static(
                    path,
                    &rerun::SeriesPoints::new()
                        .with_names([name])
                        .with_colors([rerun::Color::from_rgb(r, g, b)])
                        .with_markers([rerun::components::MarkerShape::Circle])
                        .with_marker_sizes([1.5]),
                )?;
            }
        }
        Ok(())
    }

    /// Logs the 3D scene's geometry: the hull, the water, the pendulum's support, spring and
    /// bob.
    fn log_geometry(&self) -> RecordingStreamResult<()> {
        let rec = &self.rec;
        rec.log_static(
            scene::paths::WORLD,
            &rerun::ViewCoordinates::RIGHT_HAND_Z_UP(),
        )?;
        let hull = scene::hull_mesh();
        rec.log_static(
            scene::paths::HULL,
            &rerun::Mesh3D::new(hull.positions)
                .with_triangle_indices(hull.triangles.iter().map(|t| (t[0], t[1], t[2])))
                .with_vertex_colors(
                    hull.colors
                        .iter()
                        .map(|c| rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])),
                ),
        )?;
        let water = scene::water_mesh(3.0);
        rec.log_static(
            scene::paths::WATER,
            &rerun::Mesh3D::new(water.positions)
                .with_triangle_indices(water.triangles.iter().map(|t| (t[0], t[1], t[2])))
                .with_vertex_colors(
                    water
                        .colors
                        .iter()
                        .map(|c| rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])),
                ),
        )?;
        rec.log_static(
            scene::paths::PENDULUM,
            &rerun::Transform3D::from_translation(scene::PIVOT),
        )?;
        rec.log_static(
            format!("{}/support", scene::paths::PENDULUM),
            &rerun::LineStrips3D::new(scene::support_lines())
                .with_radii([0.015])
                .with_colors([rerun::Color::from_rgb(90, 90, 90)]),
        )?;
        rec.log_static(
            scene::paths::SPRING,
            &rerun::LineStrips3D::new([scene::coil(14, 0.06)])
                .with_radii([0.008])
                .with_colors([rerun::Color::from_rgb(200, 160, 40)]),
        )?;
        rec.log_static(
            scene::paths::BOB,
            &rerun::Ellipsoids3D::from_radii([0.12])
                .with_colors([rerun::Color::from_rgb(30, 90, 200)])
                .with_fill_mode(rerun::FillMode::Solid),
        )?;
        Ok(())
    }

    /// Logs one block: the four series, both phase portraits, the 3D pose and the sections.
    pub fn log_block(&self, block: &SampleBlock) -> RecordingStreamResult<()> {
        if !block.steps.is_empty() {
            self.log_samples(block)?;
        }
        if !block.sections.is_empty() {
            self.log_sections(&block.sections)?;
        }
        if !block.snapshots.is_empty() {
            self.log_snapshots(&block.snapshots)?;
        }
        let texts = block
            .regime_changes
            .iter()
            .map(|(t, c)| (*t, describe_guess(c), rerun::TextLogLevel::DEBUG));
        self.log_texts(paths::REGIME_GUESS, texts)?;
        let events = block
            .events
            .iter()
            .map(|e| describe_event(e, self.ramp.as_ref()));
        self.log_texts(paths::EVENTS, events)?;
        Ok(())
    }

    fn log_snapshots(&self, snapshots: &[Snapshot]) -> RecordingStreamResult<()> {
        let rec = &self.rec;
        let times: Vec<f64> = snapshots.iter().map(|s| s.t).collect();
        let timelines = self.with_parameter(
            vec![
                TimeColumn::new_duration_nanos(TIME, times.iter().map(|&t| time_to_nanos(t))),
                TimeColumn::new_sequence(
                    paths::PERIOD_TIMELINE,
                    snapshots.iter().map(|s| s.k as i64),
                ),
            ],
            &times,
        );
        for (path, values) in [
            (
                paths::SECTION_STEP,
                snapshots.iter().map(|s| s.section_step).collect::<Vec<_>>(),
            ),
            (
                paths::ROLL_AMPLITUDE,
                snapshots.iter().map(|s| s.roll_amplitude).collect(),
            ),
            (
                paths::PITCH_AMPLITUDE,
                snapshots.iter().map(|s| s.pitch_amplitude).collect(),
            ),
        ] {
            rec.send_columns(
                path,
                timelines.clone(),
                rerun::Scalars::new(values).columns_of_unit_batches()?,
            )?;
        }
        for (path, pick) in [
            (
                paths::LYAPUNOV,
                (|s: &Snapshot| s.exponent) as fn(&Snapshot) -> Option<f64>,
            ),
            (paths::LYAPUNOV_RECENT, |s: &Snapshot| {
                s.recent_exponent.map(|c| c.value())
            }),
        ] {
            self.log_exponent(rec, snapshots, path, pick)?;
        }
        Ok(())
    }

    /// Logs `pick` of each snapshot that has it at `path`, on `t`, the period count and the
    /// drifting parameter.
    fn log_exponent(
        &self,
        rec: &RecordingStream,
        snapshots: &[Snapshot],
        path: &str,
        pick: fn(&Snapshot) -> Option<f64>,
    ) -> RecordingStreamResult<()> {
        let with_exponent: Vec<(&Snapshot, f64)> = snapshots
            .iter()
            .filter_map(|s| pick(s).map(|e| (s, e)))
            .collect();
        if !with_exponent.is_empty() {
            let times: Vec<f64> = with_exponent.iter().map(|(s, _)| s.t).collect();
            rec.send_columns(
                path,
                self.with_parameter(
                    vec![
                        TimeColumn::new_duration_nanos(
                            TIME,
                            times.iter().map(|&t| time_to_nanos(t)),
                        ),
                        TimeColumn::new_sequence(
                            paths::PERIOD_TIMELINE,
                            with_exponent.iter().map(|(s, _)| s.k as i64),
                        ),
                    ],
                    &times,
                ),
                rerun::Scalars::new(with_exponent.iter().map(|(_, e)| *e))
                    .columns_of_unit_batches()?,
            )?;
        }
        Ok(())
    }

    fn log_texts(
        &self,
        path: &str,
        texts: impl Iterator<Item = (f64, String, &'static str)>,
    ) -> RecordingStreamResult<()> {
        let (mut times, mut bodies, mut levels) = (Vec::new(), Vec::new(), Vec::new());
        for (t, text, level) in texts {
            times.push(t);
            bodies.push(text);
            levels.push(level);
        }
        if times.is_empty() {
            return Ok(());
        }
        self.rec.send_columns(
            path,
            self.with_parameter(
                vec![TimeColumn::new_duration_nanos(
                    TIME,
                    times.iter().map(|&t| time_to_nanos(t)),
                )],
                &times,
            ),
            rerun::TextLog::update_fields()
                .with_many_text(bodies)
                .with_many_level(levels)
                .columns_of_unit_batches()?,
        )
    }

    /// Logs the amplitude spectra of x and φ over the steady window, as bar charts over
    /// angular frequency (static: they describe the whole window).
    pub fn log_spectra(&self, spectra: &Spectra) -> RecordingStreamResult<()> {
        for (path, amplitudes, [r, g, b]) in [
            (paths::SPECTRUM_X, &spectra.x, [31, 119, 180]),
            (paths::SPECTRUM_PHI, &spectra.phi, [214, 39, 40]),
        ] {
            self.rec.log_static(
                path,
                &rerun::BarChart::new(amplitudes.as_slice())
                    .with_abscissa(spectra.omega.as_slice())
                    .with_color(rerun::Color::from_rgb(r, g, b)),
            )?;
        }
        Ok(())
    }

    fn timelines(&self, steps: &[u64], times: &[f64]) -> Vec<TimeColumn> {
        self.with_parameter(
            vec![
                TimeColumn::new_duration_nanos(TIME, times.iter().map(|&t| time_to_nanos(t))),
                TimeColumn::new_sequence(STEP, steps.iter().map(|&s| s as i64)),
            ],
            times,
        )
    }

    fn log_samples(&self, block: &SampleBlock) -> RecordingStreamResult<()> {
        let rec = &self.rec;
        let states = &block.states;
        let timelines = self.timelines(&block.steps, &block.times);
        if let Some(ramp) = &self.ramp {
            rec.send_columns(
                paths::parameter_series(ramp.ramp().param),
                timelines.clone(),
                rerun::Scalars::new(block.times.iter().map(|&t| ramp.value_at(t)))
                    .columns_of_unit_batches()?,
            )?;
        }
        if let Some(sea) = &self.sea {
            rec.send_columns(
                paths::SERIES_FORCING,
                timelines.clone(),
                rerun::Scalars::new(block.times.iter().map(|&t| sea.pitch(t)))
                    .columns_of_unit_batches()?,
            )?;
        }
        let component = |i: usize| states.iter().map(move |y| y[i]);
        for (path, index) in [
            (paths::SERIES_X, X),
            (paths::SERIES_X_DOT, X_DOT),
            (paths::SERIES_PHI, PHI),
            (paths::SERIES_PHI_DOT, PHI_DOT),
        ] {
            rec.send_columns(
                path,
                timelines.clone(),
                rerun::Scalars::new(component(index)).columns_of_unit_batches()?,
            )?;
        }
        let plane = |a: usize, b: usize| {
            states
                .iter()
                .map(move |y| rerun::Position2D::new(y[a] as f32, y[b] as f32))
        };
        rec.send_columns(
            paths::PHASE_PITCH,
            timelines.clone(),
            rerun::Points2D::update_fields()
                .with_positions(plane(X, X_DOT))
                .columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            paths::PHASE_ROLL,
            timelines.clone(),
            rerun::Points2D::update_fields()
                .with_positions(plane(PHI, PHI_DOT))
                .columns_of_unit_batches()?,
        )?;
        let poses: Vec<scene::Pose> = states.iter().map(|y| self.scale.pose(y)).collect();
        rec.send_columns(
            scene::paths::SHIP,
            timelines.clone(),
            rerun::Transform3D::update_fields()
                .with_many_quaternion(poses.iter().map(|p| rerun::Quaternion::from_xyzw(p.ship)))
                .columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            scene::paths::ARM,
            timelines.clone(),
            rerun::Transform3D::update_fields()
                .with_many_rotation_axis_angle(poses.iter().map(|p| {
                    rerun::RotationAxisAngle::new(
                        [1.0, 0.0, 0.0],
                        rerun::Angle::from_radians(p.arm_angle),
                    )
                }))
                .columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            scene::paths::SPRING,
            timelines.clone(),
            rerun::Transform3D::update_fields()
                .with_many_scale(
                    poses
                        .iter()
                        .map(|p| rerun::Scale3D::from([1.0, 1.0, p.spring_length])),
                )
                .columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            scene::paths::BOB,
            timelines,
            rerun::Transform3D::update_fields()
                .with_many_translation(
                    poses
                        .iter()
                        .map(|p| rerun::Vec3D::new(0.0, 0.0, -p.spring_length)),
                )
                .columns_of_unit_batches()?,
        )?;
        Ok(())
    }

    fn log_sections(&self, sections: &[Section]) -> RecordingStreamResult<()> {
        let rec = &self.rec;
        let steps: Vec<u64> = sections.iter().map(|s| s.k).collect();
        let times: Vec<f64> = sections.iter().map(|s| s.t).collect();
        let timelines = self.with_parameter(
            vec![
                TimeColumn::new_duration_nanos(TIME, times.iter().map(|&t| time_to_nanos(t))),
                TimeColumn::new_sequence(paths::PERIOD_TIMELINE, steps.iter().map(|&k| k as i64)),
            ],
            &times,
        );
        if self.ramp.is_some() {
            for (path, index) in [(paths::RAMP_X, X), (paths::RAMP_PHI, PHI)] {
                rec.send_columns(
                    path,
                    timelines.clone(),
                    rerun::Scalars::new(sections.iter().map(|s| s.state[index]))
                        .columns_of_unit_batches()?,
                )?;
            }
        }
        for (path, a, b) in [
            (paths::POINCARE_PITCH, X, X_DOT),
            (paths::POINCARE_ROLL, PHI, PHI_DOT),
        ] {
            rec.send_columns(
                path,
                timelines.clone(),
                rerun::Points2D::update_fields()
                    .with_positions(
                        sections
                            .iter()
                            .map(|s| rerun::Position2D::new(s.state[a] as f32, s.state[b] as f32)),
                    )
                    .columns_of_unit_batches()?,
            )?;
        }
        Ok(())
    }

    /// Logs the run's summary as a markdown document at [`paths::SUMMARY`].
    pub fn log_summary(&self, markdown: &str) -> RecordingStreamResult<()> {
        self.rec.log_static(
            paths::SUMMARY,
            &rerun::TextDocument::new(markdown).with_media_type(rerun::MediaType::markdown()),
        )
    }
}

fn describe_guess(c: &Classification) -> String {
    let roll = if c.roll_excited {
        "roll on"
    } else {
        "roll off"
    };
    format!(
        "running verdict: {} ({roll})",
        c.regime.with_period(c.period)
    )
}

/// The event's time, text and level; with a ramp, the text ends with the drifting
/// parameter's value then (`… (f1 = 0.004123)`).
fn describe_event(event: &Event, ramp: Option<&RampedPitchRoll>) -> (f64, String, &'static str) {
    let level = match event {
        Event::RollSwitchedOn { .. } => rerun::TextLogLevel::WARN,
        Event::RollSwitchedOff { .. } | Event::Settled { .. } => rerun::TextLogLevel::INFO,
        Event::Capsized { .. } => rerun::TextLogLevel::ERROR,
    };
    let t = event.t();
    let text = match ramp {
        Some(ramp) => format!("{event} ({})", parameter_value(ramp, t)),
        None => event.to_string(),
    };
    (t, text, level)
}

/// `f1 = 0.004123`: the drifting parameter's value at `t`, to the millionths its timeline
/// counts.
pub fn parameter_value(ramp: &RampedPitchRoll, t: f64) -> String {
    format!("{} = {:.6}", ramp.ramp().param, ramp.value_at(t))
}
