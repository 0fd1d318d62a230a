//! Recording and streaming to Rerun: where a run's data goes, how it is laid out, and how a
//! recording is read back.
//!
//! A run opens a [`RecordingStream`] on the sinks the user named ([`Sinks`]): an `.rrd` file,
//! a running viewer or server (`--connect`), a viewer started for the purpose (`--spawn`), or a
//! gRPC server hosted by the process itself (`--serve`). The [`Logger`] writes the layout of
//! [`paths`]; [`send_run_layout`] arranges the viewer; [`inspect`] reads a file back. Each
//! experiment's result records itself ([`Record`]) with the toolkit of experiment recordings:
//! [`write_recording`], the live summaries, the parameters' timelines, labelled maps.

pub(crate) mod blueprint;
mod inspect;
pub(crate) mod logger;
pub(crate) mod results;
mod rrd_file;
mod salvage;
mod samples;
pub(crate) mod scene;
mod served;
mod streaming;
mod viewer;

pub use blueprint::{send_run_layout, ExperimentLayout, ExperimentView};
pub use inspect::{
    inspect, read_series, rows_logged, segmentation_images, text_documents, EntityStats,
    InspectError, Inspection, Logged, RecordedSeries,
};
pub use logger::{time_to_nanos, Logger, SampleBlock, STEP, TIME};
pub use results::{
    completeness_status, log_running, log_summary, parameter_tick, parameter_timeline,
    write_recording, Record, CELLS, MAX_LABELLED_CELLS,
};
pub use salvage::{salvage, SalvageError, Salvaged};
pub use samples::{BlockObserver, KeptRun, RunCsv, SECTIONS_TABLE};
pub use scene::SceneScale;
pub use served::ServedHistory;
pub use streaming::{
    RampEvent, RampReport, RunSummary, SeaReport, StreamError, StreamSetting, StreamSpec,
    StreamedRun, BLOCK_SAMPLES, BLOCK_SECTIONS, CHANNEL_BLOCKS, MIN_REALTIME,
};
pub use viewer::{ViewerHealth, ViewerReport, CONNECT_TIMEOUT, FLUSH_TIMEOUT, STALL_TIMEOUT};

use crate::output::{AtomicFile, OutputError};
use rerun::external::re_log_encoding::EncodeError;
use rerun::sink::LogSink;
use rerun::RecordingStream;
use served::ServedSink;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;
use viewer::ViewerSink;

/// Entity paths of a recording: the contract that users query (see README.md).
pub mod paths {
    /// Pitch displacement x (scalar, every logged step).
    pub const SERIES_X: &str = "series/x";
    /// Pitch velocity ẋ (scalar, every logged step).
    pub const SERIES_X_DOT: &str = "series/x_dot";
    /// Roll angle φ in radians (scalar, every logged step).
    pub const SERIES_PHI: &str = "series/phi";
    /// Roll rate φ̇ (scalar, every logged step).
    pub const SERIES_PHI_DOT: &str = "series/phi_dot";
    /// The force on pitch of an irregular sea, f(t) (scalar, every logged step of a run in a
    /// sea).
    pub const SERIES_FORCING: &str = "series/forcing";
    /// Pitch phase portrait: the point (x, ẋ) at every logged step.
    pub const PHASE_PITCH: &str = "phase/pitch";
    /// Roll phase portrait: the point (φ, φ̇) at every logged step.
    pub const PHASE_ROLL: &str = "phase/roll";
    /// Stroboscopic (Poincaré) points (x, ẋ) at t = k·2π/Ω.
    pub const POINCARE_PITCH: &str = "poincare/pitch";
    /// Stroboscopic (Poincaré) points (φ, φ̇) at t = k·2π/Ω.
    pub const POINCARE_ROLL: &str = "poincare/roll";
    /// The run's parameters and results, as a markdown document.
    pub const SUMMARY: &str = "summary";
    /// Running estimate of the largest Lyapunov exponent, once per forcing period.
    pub const LYAPUNOV: &str = "diagnostics/lyapunov";
    /// The largest Lyapunov exponent over the monitor's recent sections alone, once per forcing
    /// period.
    pub const LYAPUNOV_RECENT: &str = "diagnostics/lyapunov_recent";
    /// Distance between successive stroboscopic points, once per forcing period.
    pub const SECTION_STEP: &str = "diagnostics/section_step";
    /// Largest |φ| over the recent forcing periods.
    pub const ROLL_AMPLITUDE: &str = "diagnostics/roll_amplitude";
    /// Largest |x| over the recent forcing periods.
    pub const PITCH_AMPLITUDE: &str = "diagnostics/pitch_amplitude";
    /// Text log of what happens: roll switches on or off, the motion settles, capsize.
    pub const EVENTS: &str = "events";
    /// Text log of the running regime guess, each time it changes.
    pub const REGIME_GUESS: &str = "events/regime";
    /// Amplitude spectrum of x over the steady window (bar chart over angular frequency).
    pub const SPECTRUM_X: &str = "spectrum/x";
    /// Amplitude spectrum of φ over the steady window (bar chart over angular frequency).
    pub const SPECTRUM_PHI: &str = "spectrum/phi";
    /// Timeline counting forcing periods k on the stroboscopic entities.
    pub const PERIOD_TIMELINE: &str = "period";
    /// The four series, in state order (x, ẋ, φ, φ̇).
    pub const SERIES: [&str; 4] = [SERIES_X, SERIES_X_DOT, SERIES_PHI, SERIES_PHI_DOT];
    /// With a ramp: x at each stroboscopic section (scalar), for the dynamic bifurcation
    /// diagram against the drifting parameter's timeline.
    pub const RAMP_X: &str = "poincare/ramp/x";
    /// With a ramp: φ at each stroboscopic section (scalar), for the dynamic bifurcation
    /// diagram against the drifting parameter's timeline.
    pub const RAMP_PHI: &str = "poincare/ramp/phi";

    /// With a ramp: the drifting parameter's value (scalar, every logged step), `series/f1`.
    pub fn parameter_series(param: crate::model::Param) -> String {
        format!("series/{param}")
    }
}

/// The application id under which pitchroll's recordings appear in the viewer.
pub const APPLICATION_ID: &str = "pitchroll";

/// The address of a viewer or server that `--connect` streams to when no URL is given.
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Where a run's recording goes. Several sinks can be combined.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sinks {
    /// Write an `.rrd` file here.
    pub rrd: Option<PathBuf>,
    /// Stream to a running viewer or server at this `rerun+http://…/proxy` URL.
    pub connect: Option<String>,
    /// Start a local `rerun` viewer on 127.0.0.1 at this port and stream to it.
    pub spawn: Option<u16>,
    /// Host a gRPC server on 127.0.0.1 at this port (0: any free port), for viewers to
    /// connect to.
    pub serve: Option<u16>,
    /// Host Rerun's web viewer over HTTP on 127.0.0.1 at this port (0: any free port), opening
    /// the `serve` server's stream (which it needs).
    pub web: Option<u16>,
    /// Where `serve` and `web` listen (127.0.0.1 by default).
    pub listen: Listen,
    /// The most history the `serve` server keeps for viewers that join late (`None`:
    /// [`DEFAULT_SERVE_MEMORY_LIMIT`] bytes); past it, it drops the oldest data.
    pub serve_memory_limit: Option<rerun::MemoryLimit>,
}

/// The bytes of history a served stream keeps for viewers that join late unless told:
/// Rerun's default, 1 GiB.
pub const DEFAULT_SERVE_MEMORY_LIMIT: u64 = 1024 * 1024 * 1024;

impl Sinks {
    /// `true` when it names no file and no viewer: nothing to record into.
    pub fn is_empty(&self) -> bool {
        self.rrd.is_none()
            && self.connect.is_none()
            && self.spawn.is_none()
            && self.serve.is_none()
            && self.web.is_none()
    }
}

/// Where the process's servers (`serve`, `web`) listen, and the host viewers reach them by.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Listen {
    /// The address bound: 127.0.0.1 (this machine only) unless told otherwise.
    pub address: std::net::IpAddr,
    /// How the URLs printed name this machine: the address, or for an unspecified one
    /// (`0.0.0.0`, `::`) its host name.
    pub host: String,
}

impl Default for Listen {
    fn default() -> Self {
        Self {
            address: std::net::Ipv4Addr::LOCALHOST.into(),
            host: "127.0.0.1".to_owned(),
        }
    }
}

impl Listen {
    /// The address to check a server on once it listens: the loopback for an unspecified one.
    fn reachable(&self) -> String {
        if self.address.is_unspecified() {
            "127.0.0.1".to_owned()
        } else {
            self.address.to_string()
        }
    }

    /// `http://HOST:PORT`-ready host: an IPv6 address in brackets.
    fn url_host(&self) -> String {
        match self.host.parse::<std::net::IpAddr>() {
            Ok(std::net::IpAddr::V6(_)) => format!("[{}]", self.host),
            _ => self.host.clone(),
        }
    }
}

/// Something that stops a recording from being opened or finished.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The output file cannot be created.
    #[error("cannot write the recording {}", path.display())]
    Unwritable {
        /// The path asked for.
        path: PathBuf,
        /// Why not.
        #[source]
        source: OutputError,
    },
    /// The output file could not be written completely.
    #[error(
        "the recording {} could not be written completely; what was written is kept in {}",
        path.display(),
        partial.display()
    )]
    Incomplete {
        /// The path asked for.
        path: PathBuf,
        /// Where the incomplete data is.
        partial: PathBuf,
        /// Why.
        #[source]
        source: EncodeError,
    },
    /// The file's header could not be written.
    #[error("cannot write the recording {}", path.display())]
    Header {
        /// The path asked for.
        path: PathBuf,
        /// Why.
        #[source]
        source: EncodeError,
    },
    /// The `--connect` URL is not a Rerun proxy URL.
    #[error("invalid --connect URL {url:?}: {why} (expected e.g. {DEFAULT_CONNECT_URL})")]
    BadUrl {
        /// The URL given.
        url: String,
        /// Why it was refused.
        why: String,
    },
    /// Nothing accepts connections at the `--connect` URL.
    #[error(
        "no Rerun viewer or server at {url}: start one first — `rerun` (a viewer; it listens on \
         127.0.0.1:9876) or `rerun --serve-grpc` (headless) — or use --spawn to start a viewer"
    )]
    NoViewer {
        /// The URL given.
        url: String,
    },
    /// Something accepts connections at the URL, but does not talk to a Rerun client.
    #[error("something listens at {url}, but it did not answer as a Rerun viewer or server")]
    NotRerun {
        /// The URL given.
        url: String,
    },
    /// No `rerun` viewer could be started.
    #[error("--spawn could not start the Rerun viewer\nInstall it with: pip install rerun-sdk==0.36.3 (it provides the `rerun` command), or use --rrd and open the file elsewhere")]
    Spawn(#[source] rerun::SpawnError),
    /// The viewer was started but does not accept connections.
    #[error(
        "--spawn started the Rerun viewer, but it does not accept connections on 127.0.0.1:{port}"
    )]
    SpawnedNotListening {
        /// Its port.
        port: u16,
    },
    /// The `--serve` port cannot be bound.
    #[error("--serve cannot listen on {address}:{port}; choose another with --serve-port")]
    Serve {
        /// The address asked for.
        address: std::net::IpAddr,
        /// The port asked for.
        port: u16,
        /// Why not.
        #[source]
        source: std::io::Error,
    },
    /// The `--web` port cannot be bound.
    #[error("--web cannot listen on {address}:{port}; choose another with --web-port")]
    Web {
        /// The address asked for.
        address: std::net::IpAddr,
        /// The port asked for.
        port: u16,
        /// Why not.
        #[source]
        source: std::io::Error,
    },
    /// A recording to serve cannot be read.
    #[error("cannot read the recording {}: {why}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// Why not.
        why: String,
    },
    /// `--web` asked of a build without the web viewer.
    #[error("this pitchroll was built without the web viewer (the `web` feature): rebuild with default features, or watch with --serve and a native viewer")]
    NoWebViewer,
    /// The Rerun SDK refused an operation.
    #[error("rerun")]
    Rerun(#[from] rerun::RecordingStreamError),
}

/// An open recording: the stream, and what must be done to finish it.
pub struct Recording {
    /// The stream to log into.
    pub stream: RecordingStream,
    /// The `.rrd` file being written: its final path and its writer.
    file: Option<(PathBuf, rrd_file::RrdFileWriter)>,
    /// The URL viewers connect to, when the process hosts a server.
    pub served_url: Option<String>,
    /// What the process's server has held for viewers that join late, when it hosts one.
    pub served: Option<Arc<ServedHistory>>,
    /// The page a browser opens to watch the stream, when the process hosts the web viewer.
    pub web: Option<WebViewer>,
    /// What opening the sinks found worth telling the user (a viewer already running, …).
    pub notices: Vec<String>,
    viewers: Vec<Arc<ViewerHealth>>,
}

/// Rerun's web viewer hosted by the process: the page that shows the served stream.
pub struct WebViewer {
    /// The page to open: the viewer, told to connect to the served stream.
    pub url: String,
    /// The web viewer's port.
    pub port: u16,
    /// The served stream's port.
    pub stream_port: u16,
    /// Whether it listens on the loopback only (reached from elsewhere through `ssh -L`).
    pub local: bool,
    #[cfg(feature = "web")]
    _server: re_web_viewer_server::WebViewerServer,
}

/// Rerun's web viewer on `listen` at `port` (0: a free one), opening the stream served there
/// at `stream_port`.
#[cfg(feature = "web")]
fn web_viewer(listen: &Listen, port: u16, stream_port: u16) -> Result<WebViewer, RecordingError> {
    let address = listen.address;
    let web_err = |port, source| RecordingError::Web {
        address,
        port,
        source,
    };
    // Bind once ourselves, to report a port in use by its number and to find a free one for 0.
    let port = std::net::TcpListener::bind((address, port))
        .and_then(|l| l.local_addr())
        .map_err(|source| web_err(port, source))?
        .port();
    let server = re_web_viewer_server::WebViewerServer::new(
        &address.to_string(),
        re_web_viewer_server::WebViewerServerPort(port),
    )
    .map_err(|e| web_err(port, std::io::Error::other(e.to_string())))?;
    let host = listen.url_host();
    Ok(WebViewer {
        url: format!("http://{host}:{port}/?url=rerun%2Bhttp://{host}:{stream_port}/proxy"),
        port,
        stream_port,
        local: address.is_loopback(),
        _server: server,
    })
}

#[cfg(not(feature = "web"))]
fn web_viewer(
    _listen: &Listen,
    _port: u16,
    _stream_port: u16,
) -> Result<WebViewer, RecordingError> {
    Err(RecordingError::NoWebViewer)
}

/// A recording file served to viewers ([`serve_file`]): as long as it is kept, its stream is
/// served (and shown by the web viewer, if asked for).
pub struct ServedFile {
    /// The URL viewers connect to.
    pub url: String,
    /// The web viewer showing it, if asked for.
    pub web: Option<WebViewer>,
    /// The messages served.
    pub messages: usize,
    _server: ServedSink,
}

/// Serves the recording `path` as it is — its messages, blueprint included — from a gRPC
/// server on `listen` at `port` (0: a free one), and with `web_port`, Rerun's web viewer showing
/// it. The file is checked to be a recording before anything is served. Every viewer joins
/// after the whole file was sent, so the server keeps all of it (in memory, about the file's
/// size): each is given the whole recording.
pub fn serve_file(
    path: &Path,
    listen: &Listen,
    port: u16,
    web_port: Option<u16>,
) -> Result<ServedFile, RecordingError> {
    use rerun::external::re_log_encoding::DecoderApp;
    let unreadable = |why: String| RecordingError::Unreadable {
        path: path.to_owned(),
        why,
    };
    let open = || {
        std::fs::File::open(path)
            .map(std::io::BufReader::new)
            .map_err(|e| unreadable(e.to_string()))
    };
    // A first message read before any server starts: not a recording is refused up front.
    let mut check = DecoderApp::decode_lazy(open()?);
    match check.next() {
        Some(Ok(_)) => {}
        Some(Err(e)) => return Err(unreadable(e.to_string())),
        None => {
            return Err(unreadable(
                "no message in it: not a Rerun recording".to_owned(),
            ))
        }
    }
    let (server, url, port) = server(listen, port, rerun::MemoryLimit::UNLIMITED)?;
    let web = web_port.map(|w| web_viewer(listen, w, port)).transpose()?;
    let mut messages = 0;
    for msg in DecoderApp::decode_lazy(open()?) {
        let msg = msg.map_err(|e| unreadable(e.to_string()))?;
        server.send(msg);
        messages += 1;
    }
    Ok(ServedFile {
        url,
        web,
        messages,
        _server: server,
    })
}

/// How finishing a recording went.
#[derive(Debug)]
pub struct Finished {
    /// The file's fate: `Ok` when it was written whole and has its final name (or when there
    /// is no file).
    pub file: Result<(), RecordingError>,
    /// What each viewer got.
    pub viewers: Vec<ViewerReport>,
    /// Viewers found gone only at the end, one warning each (those found gone during the
    /// run were reported by then), and the served stream's history, when its server dropped
    /// some of it.
    pub warnings: Vec<String>,
}

impl Finished {
    /// The file's fate alone.
    pub fn into_result(self) -> Result<(), RecordingError> {
        self.file
    }
}

/// A viewer streamed to over gRPC: its sink, and its health for the owner.
fn viewer(url: &str) -> Result<(ViewerSink, Arc<ViewerHealth>), RecordingError> {
    let uri = parse_proxy_url(url)?;
    let (host, port) = viewer::host_and_port(&uri);
    if !viewer::accepts_connections(&host, port, viewer::CONNECT_TIMEOUT) {
        return Err(RecordingError::NoViewer {
            url: url.to_owned(),
        });
    }
    let (sink, health) = ViewerSink::new(uri, url);
    if !health.wait_connected(Duration::from_secs(5)) {
        return Err(RecordingError::NotRerun {
            url: url.to_owned(),
        });
    }
    Ok((sink, health))
}

/// A gRPC server on `listen` at `port` (0: a free one) keeping at most `limit` of history for
/// viewers that join late; its sink, URL and port.
fn server(
    listen: &Listen,
    port: u16,
    limit: rerun::MemoryLimit,
) -> Result<(ServedSink, String, u16), RecordingError> {
    let address = listen.address;
    let serve_err = |port, source| RecordingError::Serve {
        address,
        port,
        source,
    };
    // Bind once ourselves, to report a port in use (the server thread would only log it) and
    // to find a free port for 0.
    let port = std::net::TcpListener::bind((address, port))
        .and_then(|l| l.local_addr())
        .map_err(|source| serve_err(port, source))?
        .port();
    let options = rerun::ServerOptions {
        memory_limit: limit,
        ..rerun::ServerOptions::default()
    };
    let sink = rerun::grpc_server::GrpcServerSink::new(&address.to_string(), port, options)
        .map_err(|e| {
            serve_err(
                port,
                std::io::Error::new(std::io::ErrorKind::InvalidInput, e),
            )
        })?;
    let deadline = std::time::Instant::now() + Duration::from_secs(5);
    while !viewer::accepts_connections(&listen.reachable(), port, Duration::from_millis(200)) {
        if std::time::Instant::now() >= deadline {
            return Err(serve_err(
                port,
                std::io::Error::other("the server did not start listening"),
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let url = format!("rerun+http://{}:{port}/proxy", listen.url_host());
    Ok((ServedSink::new(sink, limit), url, port))
}

/// The bytes Rerun's batcher may hold at most between the logging and the sinks: half of it
/// waiting to be batched, half batched and waiting for the sinks (and the stream's commands
/// as much again as a half). Rerun's default, 100 MiB, let a run that outpaces its file hold
/// 300 MB; with this, a sink that falls behind slows the run down instead.
pub const BATCHER_BYTES: u64 = 4 * 1024 * 1024;

/// The batcher's configuration: Rerun's default for a stream with several sinks (the one
/// `set_sinks` would take), with Rerun's environment variables (`RERUN_FLUSH_TICK_SECS`, …)
/// applied as Rerun applies them, holding at most [`BATCHER_BYTES`].
fn batcher_config() -> rerun::log::ChunkBatcherConfig {
    use rerun::log::ChunkBatcherConfig;
    let config = ChunkBatcherConfig::DEFAULT
        .apply_env()
        .unwrap_or(ChunkBatcherConfig::DEFAULT);
    ChunkBatcherConfig {
        max_bytes_in_flight: BATCHER_BYTES,
        ..config
    }
}

impl Recording {
    /// Opens the sinks. A file is written under a temporary name and renamed by
    /// [`Recording::finish`], so that a half-written file is never passed off as whole.
    ///
    /// Everything is checked before the file is created: a `--connect` URL where nothing
    /// listens, a viewer that cannot be started, a port that cannot be served are refused
    /// here and leave no file behind.
    pub fn open(sinks: &Sinks, recording_name: &str) -> Result<Self, RecordingError> {
        let mut parts: Vec<Box<dyn LogSink>> = Vec::new();
        let mut viewers = Vec::new();
        let mut notices = Vec::new();
        if let Some(url) = &sinks.connect {
            let (sink, health) = viewer(url)?;
            parts.push(Box::new(sink));
            viewers.push(health);
        }
        if let Some(port) = sinks.spawn {
            if viewer::accepts_connections("127.0.0.1", port, Duration::from_millis(500)) {
                notices.push(format!(
                    "something already listens on 127.0.0.1:{port}, so no new viewer is started: \
                     streaming to it (a viewer from an earlier --spawn, presumably; to start a \
                     new one, close it or choose another --spawn-port)"
                ));
            } else {
                let opts = rerun::SpawnOptions {
                    port,
                    wait_for_bind: true,
                    extra_args: vec!["--bind=127.0.0.1".to_owned()],
                    ..rerun::SpawnOptions::default()
                };
                let spawned = rerun::spawn(&opts).map_err(RecordingError::Spawn)?;
                if !viewer::accepts_connections("127.0.0.1", spawned.port, Duration::from_secs(1)) {
                    return Err(RecordingError::SpawnedNotListening { port: spawned.port });
                }
            }
            let (sink, health) = viewer(&format!("rerun+http://127.0.0.1:{port}/proxy"))?;
            parts.push(Box::new(sink));
            viewers.push(health);
        }
        let mut served_url = None;
        let mut served = None;
        let mut web = None;
        if let Some(port) = sinks.serve.or(sinks.web.map(|_| 0)) {
            let limit = sinks
                .serve_memory_limit
                .unwrap_or(rerun::MemoryLimit::from_bytes(DEFAULT_SERVE_MEMORY_LIMIT));
            let (sink, url, port) = server(&sinks.listen, port, limit)?;
            served = Some(sink.history());
            parts.push(Box::new(sink));
            served_url = Some(url);
            if let Some(web_port) = sinks.web {
                web = Some(web_viewer(&sinks.listen, web_port, port)?);
            }
        }
        // The file last, so that an earlier failure leaves no file behind.
        let mut file = None;
        if let Some(path) = &sinks.rrd {
            let atomic = AtomicFile::create(path).map_err(|source| RecordingError::Unwritable {
                path: path.clone(),
                source,
            })?;
            let (sink, writer) =
                rrd_file::start(atomic).map_err(|source| RecordingError::Header {
                    path: path.clone(),
                    source,
                })?;
            parts.push(Box::new(sink));
            file = Some((path.clone(), writer));
        }
        let stream = rerun::RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_name(recording_name)
            .batcher_config(batcher_config())
            .set_sinks(parts)?;
        Ok(Self {
            stream,
            file,
            served_url,
            served,
            web,
            notices,
            viewers,
        })
    }

    /// The final path of the `.rrd` file, if one is written.
    pub fn file_path(&self) -> Option<&Path> {
        self.file.as_ref().map(|(path, _)| path.as_path())
    }

    /// The viewers streamed to, for the logger to check on.
    pub fn viewers(&self) -> &[Arc<ViewerHealth>] {
        &self.viewers
    }

    /// Gives up on the recording: the viewers get what was sent, the file is removed (it never
    /// gets its final name). Returns once it is gone.
    pub fn discard(self) {
        let Self { stream, file, .. } = self;
        drop(stream);
        if let Some((_, writer)) = file {
            drop(writer.join().file);
        }
    }

    /// Flushes everything to every sink and gives the file its final name.
    ///
    /// The file is written by its own thread whatever the other sinks do; a viewer is waited
    /// for at most [`viewer::FLUSH_TIMEOUT`] and never blocks the rest. When the file could not
    /// be written completely it keeps its `.partial` name and its result is an error naming
    /// the file and the cause.
    pub fn finish(self) -> Finished {
        // One deadline for the viewers, whatever their number and whichever wait runs out.
        let deadline = std::time::Instant::now() + viewer::FLUSH_TIMEOUT;
        // Errors of the file are the file writer's to report, below; a viewer's are in its
        // report.
        self.stream.flush_with_timeout(viewer::FLUSH_TIMEOUT).ok();
        let Self {
            stream,
            file,
            viewers,
            served,
            ..
        } = self;
        // Dropping the last handle of the stream drops its sinks: the file's writer finishes
        // the file (its end-of-stream footer). Loggers must have dropped their clones before.
        drop(stream);
        let result = match file {
            None => Ok(()),
            Some((path, writer)) => {
                let written = writer.join();
                match written.error {
                    None => written
                        .file
                        .commit()
                        .map_err(|source| RecordingError::Unwritable { path, source }),
                    Some(source) => Err(RecordingError::Incomplete {
                        path,
                        partial: written.file.keep_partial(),
                        source,
                    }),
                }
            }
        };
        // The viewers' forwarders hand on what they still hold, within what is left of it.
        for v in &viewers {
            v.wait_closed(deadline.saturating_duration_since(std::time::Instant::now()));
        }
        let mut warnings: Vec<String> = viewers.iter().filter_map(|v| v.warning()).collect();
        warnings.extend(
            served
                .filter(|s| s.dropped_bytes() > 0)
                .map(|s| s.describe()),
        );
        Finished {
            file: result,
            warnings,
            viewers: viewers.iter().map(|v| v.report()).collect(),
        }
    }
}

/// Parses a `rerun+http://HOST:PORT/proxy` URL.
pub fn parse_proxy_url(url: &str) -> Result<rerun::external::re_uri::ProxyUri, RecordingError> {
    url.parse()
        .map_err(|e: rerun::external::re_uri::Error| RecordingError::BadUrl {
            url: url.to_owned(),
            why: e.to_string(),
        })
}

#[cfg(test)]
mod tests {
    use super::Listen;

    #[test]
    fn servers_listen_on_the_loopback_unless_told_and_urls_name_them_right() {
        let local = Listen::default();
        assert!(local.address.is_loopback());
        assert_eq!(local.url_host(), "127.0.0.1");
        let everywhere = Listen {
            address: "0.0.0.0".parse().unwrap(),
            host: "node17".to_owned(),
        };
        assert_eq!(
            everywhere.reachable(),
            "127.0.0.1",
            "checked on the loopback"
        );
        assert_eq!(everywhere.url_host(), "node17");
        let v6 = Listen {
            address: "::1".parse().unwrap(),
            host: "::1".to_owned(),
        };
        assert_eq!(v6.url_host(), "[::1]");
        assert_eq!(v6.reachable(), "::1");
    }
}
