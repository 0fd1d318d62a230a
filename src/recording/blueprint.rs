//! The viewer layout sent with every run: opening a recording shows the time series, both
//! phase portraits with a recent-trail window, the Poincaré points, the diagnostics and the 3D
//! scene, without any clicking. A run with a ramp adds its dynamic bifurcation diagram and
//! opens on the drifting parameter's timeline (when the parameter rises: see
//! [`send_run_layout`]).
//!
//! The layout is written as blueprint archetypes by hand rather than through
//! `rerun::blueprint::Blueprint`, because the recent-trail window of the phase portraits is a
//! per-view `VisibleTimeRanges` property, which that builder does not expose in 0.36.

use super::{paths, scene, APPLICATION_ID};
use crate::model::{Param, RampedPitchRoll};
use rerun::blueprint::components::{
    ColumnShare, ContainerKind, IncludedContent, LinkAxis, PanelState, PlayState, QueryExpression,
    RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::components::Name;
use rerun::datatypes::VisibleTimeRange;
use rerun::datatypes::{Float32, TimeInt, TimeRange, TimeRangeBoundary};
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg, StoreId};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PanelBlueprint, TimeAxis, TimePanelBlueprint, ViewBlueprint,
    ViewContents, ViewportBlueprint, VisibleTimeRanges,
};
use rerun::{RecordingStream, RecordingStreamResult};

/// What a view shows of time.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Window {
    /// The viewer's default (latest value at the time cursor, or the whole plot for series).
    Default,
    /// The last `trail` time units before the cursor.
    Trail(f64),
    /// Everything up to the cursor; a time series also zooms out to the whole timeline
    /// (an experiment's parameter range) instead of a window around the cursor.
    UpToCursor,
}

/// A node of the layout: a view or a container of nodes.
#[derive(Debug, Clone)]
enum Node {
    View {
        class: &'static str,
        name: String,
        origin: String,
        contents: Vec<String>,
        window: Window,
        /// For 3D views: the camera's position and the point it looks at.
        eye: Option<([f32; 3], [f32; 3])>,
    },
    Container {
        kind: ContainerKind,
        children: Vec<Node>,
        shares: Vec<f32>,
    },
}

fn view(class: &'static str, name: &str, origin: &str, window: Window) -> Node {
    Node::View {
        class,
        name: name.to_owned(),
        origin: origin.to_owned(),
        contents: vec!["+ $origin/**".to_owned()],
        window,
        eye: None,
    }
}

fn series(name: &str, entities: &[&str]) -> Node {
    Node::View {
        class: "TimeSeries",
        name: name.to_owned(),
        origin: "/".to_owned(),
        contents: entities.iter().map(|e| format!("+ /{e}")).collect(),
        window: Window::Default,
        eye: None,
    }
}

/// Scalars of `entities` against the time panel's timeline (an experiment's parameter, a
/// ramp's), everything up to the cursor, the axis zoomed out to the whole timeline.
fn diagram<E: AsRef<str>>(name: &str, entities: &[E]) -> Node {
    Node::View {
        class: "TimeSeries",
        name: name.to_owned(),
        origin: "/".to_owned(),
        contents: entities
            .iter()
            .map(|e| format!("+ /{}", e.as_ref()))
            .collect(),
        window: Window::UpToCursor,
        eye: None,
    }
}

fn container(kind: ContainerKind, children: Vec<Node>, shares: &[f32]) -> Node {
    Node::Container {
        kind,
        children,
        shares: shares.to_vec(),
    }
}

/// The layout of a `pitchroll run` recording. `trail` is the length, in model time units, of
/// the recent history the phase portraits show behind the time cursor; `exponent` says whether
/// the run computes the running Lyapunov exponent (its tab then comes first); with a `ramp`,
/// the dynamic bifurcation diagram heads the right-hand column and the drifting parameter has
/// a tab of its own; in a `sea`, which has no sections, its forcing takes the Poincaré
/// sections' place.
fn run_layout(trail: f64, exponent: bool, ramp: Option<&RampedPitchRoll>, sea: bool) -> Node {
    use ContainerKind::{Horizontal, Vertical};
    let param = ramp.map(|r| r.ramp().param);
    // Where the sections are: the forcing's phase θ = 2πk, which a drifting Ω drifts.
    let sections = match param {
        Some(Param::Omega) => "θ = 2πk",
        _ => "t = k·2π/Ω",
    };
    let left = container(
        Vertical,
        vec![
            series("Pitch x(t), ẋ(t)", &[paths::SERIES_X, paths::SERIES_X_DOT]),
            series(
                "Roll φ(t), φ̇(t) [rad]",
                &[paths::SERIES_PHI, paths::SERIES_PHI_DOT],
            ),
            diagnostics(exponent, param, sea),
        ],
        &[1.0, 1.0, 0.8],
    );
    let (phase, poincare, bottom) = (phase_portraits(trail), poincare(sections), scene_and_text());
    let right = match param {
        // An irregular sea has no period, so no sections to show: its forcing in their place.
        None if sea => container(
            Vertical,
            vec![
                phase,
                series(
                    "Forcing f(t) on pitch (the irregular sea)",
                    &[paths::SERIES_FORCING],
                ),
                bottom,
            ],
            &[1.0, 1.0, 1.2],
        ),
        None => container(Vertical, vec![phase, poincare, bottom], &[1.0, 1.0, 1.2]),
        Some(param) => {
            let drift = container(
                Horizontal,
                vec![
                    diagram(
                        &format!(
                            "x at {sections} against {}",
                            super::results::parameter_timeline(param)
                        ),
                        &[paths::RAMP_X],
                    ),
                    diagram(
                        &format!(
                            "φ at {sections} against {}",
                            super::results::parameter_timeline(param)
                        ),
                        &[paths::RAMP_PHI],
                    ),
                ],
                &[],
            );
            container(
                Vertical,
                vec![drift, phase, poincare, bottom],
                &[1.5, 0.9, 0.9, 1.1],
            )
        }
    };
    container(Horizontal, vec![left, right], &[1.0, 1.6])
}

/// The tabs of a run's diagnostics: the running exponent first (when computed), the section
/// step and recent amplitudes (not in a sea, which has no sections), the spectra, and a
/// drifting parameter against time.
fn diagnostics(exponent: bool, param: Option<Param>, sea: bool) -> Node {
    let mut tabs = Vec::with_capacity(5);
    if exponent {
        tabs.push(series(
            "Largest Lyapunov exponent (running; over the recent sections)",
            &[paths::LYAPUNOV, paths::LYAPUNOV_RECENT],
        ));
    }
    if !sea {
        tabs.push(series(
            "Section step, recent amplitudes",
            &[
                paths::SECTION_STEP,
                paths::ROLL_AMPLITUDE,
                paths::PITCH_AMPLITUDE,
            ],
        ));
    }
    tabs.extend([
        view(
            "BarChart",
            "Spectrum of x",
            paths::SPECTRUM_X,
            Window::Default,
        ),
        view(
            "BarChart",
            "Spectrum of φ",
            paths::SPECTRUM_PHI,
            Window::Default,
        ),
    ]);
    if let Some(param) = param {
        tabs.push(series(
            &format!("Drifting {param}(t)"),
            &[&paths::parameter_series(param)],
        ));
    }
    container(ContainerKind::Tabs, tabs, &[])
}

/// Both phase portraits, with the recent `trail` behind the cursor.
fn phase_portraits(trail: f64) -> Node {
    container(
        ContainerKind::Horizontal,
        vec![
            view(
                "2D",
                "Pitch phase portrait (x, ẋ)",
                paths::PHASE_PITCH,
                Window::Trail(trail),
            ),
            view(
                "2D",
                "Roll phase portrait (φ, φ̇)",
                paths::PHASE_ROLL,
                Window::Trail(trail),
            ),
        ],
        &[],
    )
}

/// Both Poincaré sections, taken at `sections`, everything up to the cursor.
fn poincare(sections: &str) -> Node {
    container(
        ContainerKind::Horizontal,
        vec![
            view(
                "2D",
                &format!("Poincaré section, pitch (x, ẋ) at {sections}"),
                paths::POINCARE_PITCH,
                Window::UpToCursor,
            ),
            view(
                "2D",
                &format!("Poincaré section, roll (φ, φ̇) at {sections}"),
                paths::POINCARE_ROLL,
                Window::UpToCursor,
            ),
        ],
        &[],
    )
}

/// The 3D ship and pendulum beside the events and the summary.
fn scene_and_text() -> Node {
    container(
        ContainerKind::Horizontal,
        vec![
            Node::View {
                class: "3D",
                name: "Ship and pendulum".to_owned(),
                origin: scene::paths::WORLD.to_owned(),
                contents: vec!["+ $origin/**".to_owned()],
                window: Window::Default,
                eye: Some(([2.4, -4.6, 2.0], [0.0, -0.9, 0.5])),
            },
            container(
                ContainerKind::Tabs,
                vec![
                    view("TextLog", "Events", paths::EVENTS, Window::UpToCursor),
                    view("TextDocument", "Summary", paths::SUMMARY, Window::Default),
                ],
                &[],
            ),
        ],
        &[1.6, 1.0],
    )
}

/// A timeline of a layout, and how many of its ticks one unit of model time spans: 10⁹ for
/// `t` (nanoseconds), the drift in millionths per unit for a ramped parameter's (negative when
/// the parameter falls: its timeline then runs against time).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Clock<'a> {
    timeline: &'a str,
    ticks_per_unit: f64,
}

/// Deterministic ids for the layout's views and containers.
struct Ids(u128);

impl Ids {
    fn next(&mut self) -> uuid::Uuid {
        self.0 += 1;
        uuid::Uuid::from_u128(0x7069_7463_6872_6f6c_0000_0000_0000_0000 | self.0)
    }
}

/// The range of `clock`'s timeline that `window` shows.
fn time_range(window: Window, clock: Clock) -> Option<TimeRange> {
    let now = TimeRangeBoundary::CursorRelative(TimeInt(0));
    let forwards = clock.ticks_per_unit >= 0.0;
    // The end of the range in the past of model time: before the cursor on a timeline that
    // runs with time, after it on one that runs against it.
    let past = match window {
        Window::Default => return None,
        Window::Trail(trail) => {
            let ticks = (trail * clock.ticks_per_unit.abs()).round() as i64;
            TimeRangeBoundary::CursorRelative(TimeInt(if forwards { -ticks } else { ticks }))
        }
        Window::UpToCursor => TimeRangeBoundary::Infinite,
    };
    Some(if forwards {
        TimeRange {
            start: past,
            end: now,
        }
    } else {
        TimeRange {
            start: now,
            end: past,
        }
    })
}

/// Logs `node` into the blueprint stream, its views' time windows on each of `clocks`;
/// returns its blueprint entity path and its id.
fn log_node(
    bp: &RecordingStream,
    node: &Node,
    ids: &mut Ids,
    clocks: &[Clock],
) -> RecordingStreamResult<(String, uuid::Uuid)> {
    match node {
        Node::View {
            class,
            name,
            origin,
            contents,
            window,
            eye,
        } => {
            let id = ids.next();
            let path = format!("view/{id}");
            if let Some((position, target)) = eye {
                bp.log(
                    format!("{path}/EyeControls3D"),
                    &EyeControls3D::new()
                        .with_position(*position)
                        .with_look_target(*target)
                        .with_eye_up([0.0, 0.0, 1.0]),
                )?;
            }
            bp.log(
                format!("{path}/ViewContents"),
                &ViewContents::new(contents.iter().map(|q| QueryExpression(q.clone().into()))),
            )?;
            bp.log(
                path.as_str(),
                &ViewBlueprint::new(ViewClass((*class).into()))
                    .with_display_name(Name(name.clone().into()))
                    .with_space_origin(origin.as_str()),
            )?;
            let ranges: Vec<_> = clocks
                .iter()
                .filter_map(|&clock| {
                    time_range(*window, clock).map(|range| {
                        rerun::blueprint::components::VisibleTimeRange(VisibleTimeRange {
                            timeline: clock.timeline.into(),
                            range,
                        })
                    })
                })
                .collect();
            if !ranges.is_empty() {
                bp.log(
                    format!("{path}/VisibleTimeRanges"),
                    &VisibleTimeRanges::new(ranges),
                )?;
            }
            if *class == "TimeSeries" && *window == Window::UpToCursor {
                bp.log(
                    format!("{path}/TimeAxis"),
                    &TimeAxis::new()
                        .with_link(LinkAxis::Independent)
                        .with_view_range(rerun::blueprint::components::TimeRange(
                            TimeRange::EVERYTHING,
                        )),
                )?;
            }
            Ok((path, id))
        }
        Node::Container {
            kind,
            children,
            shares,
        } => {
            let id = ids.next();
            let path = format!("container/{id}");
            let mut child_paths = Vec::with_capacity(children.len());
            for child in children {
                child_paths.push(IncludedContent(log_node(bp, child, ids, clocks)?.0.into()));
            }
            let mut arch = ContainerBlueprint::new(*kind).with_contents(child_paths);
            if !shares.is_empty() {
                arch = match kind {
                    ContainerKind::Vertical => {
                        arch.with_row_shares(shares.iter().map(|&s| RowShare(Float32(s))))
                    }
                    _ => arch.with_col_shares(shares.iter().map(|&s| ColumnShare(Float32(s)))),
                };
            }
            bp.log(path.as_str(), &arch)?;
            Ok((path, id))
        }
    }
}

/// Sends the layout of a `pitchroll run` recording to `rec`, made active and default.
/// `exponent`: whether the run computes the running Lyapunov exponent; `ramp`: the run's
/// system when a parameter drifts; `sea`: whether an irregular sea drives it.
///
/// The time panel shows `t`, or, when a ramped parameter rises, the parameter's timeline, so
/// that the time series and the dynamic bifurcation diagram are drawn against it as the
/// viewer follows the newest data (a falling parameter's newest data is at its timeline's
/// low end, which the viewer does not follow: its run opens on `t`). The phase portraits'
/// trail and the views up to the cursor are set on both timelines.
pub fn send_run_layout(
    rec: &RecordingStream,
    trail: f64,
    exponent: bool,
    ramp: Option<&RampedPitchRoll>,
    sea: bool,
) -> RecordingStreamResult<()> {
    let time = Clock {
        timeline: super::logger::TIME,
        ticks_per_unit: 1e9,
    };
    let mut clocks = vec![time];
    if let Some(ramp) = ramp {
        clocks.push(Clock {
            timeline: super::results::parameter_timeline(ramp.ramp().param).as_str(),
            ticks_per_unit: ramp.rate() * 1e6,
        });
    }
    let shown = match clocks.get(1) {
        Some(parameter) if parameter.ticks_per_unit > 0.0 => parameter.timeline,
        _ => time.timeline,
    };
    send_layout(rec, &run_layout(trail, exponent, ramp, sea), &clocks, shown)
}

/// A view of an experiment's recording.
#[derive(Debug, Clone, PartialEq)]
pub enum ExperimentView {
    /// Scalars of these entities plotted against the experiment's timeline.
    Series {
        /// The view's title.
        name: String,
        /// The entities shown (their paths, with `/**` for subtrees).
        entities: Vec<String>,
    },
    /// A 2D view of an image (a basin map) or of points (a chaotic saddle).
    Spatial2D {
        /// The view's title.
        name: String,
        /// The image's entity.
        origin: String,
    },
    /// A 3D view of points (an ensemble's cloud in state space).
    Spatial3D {
        /// The view's title.
        name: String,
        /// The points' entity.
        origin: String,
    },
    /// A markdown document.
    Document {
        /// The view's title.
        name: String,
        /// The document's entity.
        origin: String,
    },
}

/// The layout of an experiment's recording: views side by side above the summary, on one
/// timeline.
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentLayout {
    /// The timeline the time panel shows (the swept parameter's, or `t`).
    pub timeline: String,
    /// The views, left to right.
    pub views: Vec<ExperimentView>,
}

/// Sends the layout of an experiment's recording: its views side by side above the summary,
/// on its timeline, showing all the data up to the cursor (which follows the newest data).
pub fn send_experiment_layout(
    rec: &RecordingStream,
    layout: &ExperimentLayout,
) -> RecordingStreamResult<()> {
    let timeline = layout.timeline.as_str();
    let nodes = layout
        .views
        .iter()
        .map(|v| match v {
            ExperimentView::Series { name, entities } => diagram(name, entities),
            ExperimentView::Spatial2D { name, origin } => view("2D", name, origin, Window::Default),
            ExperimentView::Spatial3D { name, origin } => view("3D", name, origin, Window::Default),
            ExperimentView::Document { name, origin } => {
                view("TextDocument", name, origin, Window::Default)
            }
        })
        .collect();
    let root = container(
        ContainerKind::Vertical,
        vec![
            container(ContainerKind::Horizontal, nodes, &[]),
            view("TextDocument", "Summary", paths::SUMMARY, Window::Default),
        ],
        &[4.0, 1.0],
    );
    let clock = Clock {
        timeline,
        ticks_per_unit: 1.0,
    };
    send_layout(rec, &root, &[clock], timeline)
}

/// Sends `root` as the viewport, its views' time windows on `clocks`, with the time panel on
/// `shown` following the newest data (live, the view keeps up; replayed, it opens at the end),
/// the side panels collapsed.
fn send_layout(
    rec: &RecordingStream,
    root: &Node,
    clocks: &[Clock],
    shown: &str,
) -> RecordingStreamResult<()> {
    let (bp, storage) = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(rerun::external::re_log_types::RecordingId::random())
        .blueprint()
        .memory()?;
    bp.set_time_sequence("blueprint", 0);
    let mut ids = Ids(0);
    let (_, root_id) = log_node(&bp, root, &mut ids, clocks)?;
    bp.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(root_id.into()))
            .with_auto_layout(false)
            .with_auto_views(false),
    )?;
    bp.log(
        "time_panel",
        &TimePanelBlueprint::new()
            .with_timeline(TimelineName(shown.into()))
            .with_play_state(PlayState::Following),
    )?;
    for panel in ["blueprint_panel", "selection_panel"] {
        bp.log(
            panel,
            &PanelBlueprint::new().with_state(PanelState::Collapsed),
        )?;
    }
    bp.flush_blocking().ok();
    let msgs: Vec<LogMsg> = storage.take();
    let blueprint_id: Option<StoreId> = msgs.first().map(|m| m.store_id().clone());
    if let Some(blueprint_id) = blueprint_id {
        rec.send_blueprint(
            msgs,
            BlueprintActivationCommand {
                blueprint_id,
                make_active: true,
                make_default: true,
            },
        );
    }
    Ok(())
}
