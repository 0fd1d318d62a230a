//! Streaming to a viewer or server over gRPC (`--connect`, `--spawn`) without ever letting
//! it hold the run up or lose the file's data.
//!
//! Rerun's gRPC client retries a dead address forever, holds 100 messages, and then blocks the
//! recording's one forwarding thread — the `.rrd` file's data waits behind it — and its drop
//! can block for ever on a viewer that stopped reading. [`ViewerSink`] puts a queue bounded in
//! bytes ([`QUEUE_BYTES`]) and a thread of its own in front of it: a viewer that is merely slow
//! still slows the run down (no sample is dropped), but one that has not taken a message for
//! [`STALL_TIMEOUT`], or whose connection broke, is given up: one warning names it and the
//! model time, the run and the file go on, and what the viewer missed is counted in its
//! [`ViewerReport`].

use crossbeam_channel::{bounded, RecvTimeoutError};
use re_quota_channel::sync::TrySendError;
use re_quota_channel::Sender;
use rerun::external::re_uri::ProxyUri;
use rerun::log::LogMsg;
use rerun::sink::{GrpcSink, GrpcSinkConnectionState, LogSink, SinkFlushError};
use rerun::SizeBytes as _;
use std::net::{TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// A viewer that has not taken a message for this long is given up.
pub const STALL_TIMEOUT: Duration = Duration::from_secs(5);
/// The longest the final flush waits for a viewer.
pub const FLUSH_TIMEOUT: Duration = Duration::from_secs(20);
/// How long a TCP connection attempt to a viewer may take before it counts as absent.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);
/// Bytes of messages queued for a viewer before logging waits for it (a larger message waits
/// until the queue is empty).
const QUEUE_BYTES: u64 = 4 * 1024 * 1024;
/// How often a full queue is tried again.
const RETRY: Duration = Duration::from_millis(1);

/// Whether something accepts TCP connections at `host:port`.
pub fn accepts_connections(host: &str, port: u16, timeout: Duration) -> bool {
    let Ok(addrs) = (host, port).to_socket_addrs() else {
        return false;
    };
    addrs
        .into_iter()
        .any(|addr| TcpStream::connect_timeout(&addr, timeout).is_ok())
}

/// The host and port a proxy URL dials.
pub fn host_and_port(uri: &ProxyUri) -> (String, u16) {
    let host = uri.origin.format_host();
    let host = host
        .strip_prefix('[')
        .and_then(|h| h.strip_suffix(']'))
        .map_or(host.clone(), str::to_owned);
    (host, uri.origin.port)
}

/// What became of one viewer, for the run's summary.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ViewerReport {
    /// The viewer's URL.
    pub url: String,
    /// Messages handed to it.
    pub messages_sent: u64,
    /// Messages it did not get because it had gone away (the file has them).
    pub messages_not_delivered: u64,
    /// Why it was given up, if it was.
    pub lost: Option<String>,
    /// Why the end of the stream may not have reached it, if it may not (its last flush
    /// failed or took longer than [`FLUSH_TIMEOUT`]).
    pub unconfirmed: Option<String>,
    /// The model time of the newest data logged when it was found gone.
    pub lost_at_t: Option<f64>,
}

/// What the process knows of one viewer while it streams.
#[derive(Debug)]
pub struct ViewerHealth {
    url: String,
    sent: AtomicU64,
    not_delivered: AtomicU64,
    lost: Mutex<Option<String>>,
    lost_at_t: Mutex<Option<f64>>,
    /// The model time of the newest data logged.
    logged_t: Mutex<Option<f64>>,
    warned: Mutex<bool>,
    /// The gRPC client's connection state, as last read by the monitor thread.
    status: Mutex<GrpcSinkConnectionState>,
    /// Set when the forwarder has ended: the monitor stops.
    forwarder_done: AtomicBool,
    /// The forwarder's last flush, once the stream is closed: `Some(Ok)` when everything
    /// was handed on.
    closed: (Mutex<Option<Result<(), String>>>, Condvar),
}

impl ViewerHealth {
    /// The viewer's URL.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// Why the viewer was given up, if it was: a broken connection or a stall.
    pub fn lost(&self) -> Option<String> {
        if let Some(why) = self.lost.lock().unwrap_or_else(|p| p.into_inner()).clone() {
            return Some(why);
        }
        match self.status() {
            GrpcSinkConnectionState::Disconnected(Err(why)) => {
                Some(format!("connection lost: {why}"))
            }
            GrpcSinkConnectionState::Disconnected(Ok(())) => {
                Some("it closed the connection".into())
            }
            _ => None,
        }
    }

    fn status(&self) -> GrpcSinkConnectionState {
        *self.status.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn give_up(&self, why: String) {
        let mut lost = self.lost.lock().unwrap_or_else(|p| p.into_inner());
        if lost.is_none() {
            *lost = Some(why);
            self.mark_lost_at();
        }
    }

    /// Records the newest logged time as the time the viewer was found gone, once.
    fn mark_lost_at(&self) {
        let logged = *self.logged_t.lock().unwrap_or_else(|p| p.into_inner());
        let mut at = self.lost_at_t.lock().unwrap_or_else(|p| p.into_inner());
        if at.is_none() {
            *at = logged;
        }
    }

    /// Called by the logger after each block with the model time of its newest data:
    /// `Some(warning)` the first time the viewer is found gone.
    pub fn check(&self, t: f64) -> Option<String> {
        *self.logged_t.lock().unwrap_or_else(|p| p.into_inner()) = Some(t);
        self.warning()
    }

    /// `Some(warning)` the first time the viewer is found gone, naming it and the model time.
    pub fn warning(&self) -> Option<String> {
        let why = self.lost()?;
        let mut warned = self.warned.lock().unwrap_or_else(|p| p.into_inner());
        if *warned {
            return None;
        }
        *warned = true;
        self.mark_lost_at();
        let at = (*self.lost_at_t.lock().unwrap_or_else(|p| p.into_inner()))
            .map_or(String::new(), |t| format!(" at t = {t:.3}"));
        Some(format!(
            "the viewer at {} went away{at} ({why}); it gets nothing more",
            self.url
        ))
    }

    /// The report, as it stands.
    pub fn report(&self) -> ViewerReport {
        let closed = self
            .closed
            .0
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone();
        ViewerReport {
            url: self.url.clone(),
            messages_sent: self.sent.load(Ordering::Relaxed),
            messages_not_delivered: self.not_delivered.load(Ordering::Relaxed),
            lost: self.lost(),
            lost_at_t: *self.lost_at_t.lock().unwrap_or_else(|p| p.into_inner()),
            unconfirmed: match closed {
                Some(Ok(())) => None,
                Some(Err(why)) => Some(why),
                None => Some(format!(
                    "the last messages were still on their way after {} s",
                    FLUSH_TIMEOUT.as_secs()
                )),
            },
        }
    }

    /// Waits, at most `timeout`, until everything the closed stream gave the viewer has been
    /// handed to its connection (call after the recording stream is dropped).
    /// A viewer found gone is not waited for.
    pub fn wait_closed(&self, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        let (closed, signal) = &self.closed;
        let mut guard = closed.lock().unwrap_or_else(|p| p.into_inner());
        while guard.is_none() && self.lost().is_none() {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return;
            }
            guard = signal
                .wait_timeout(guard, left.min(Duration::from_millis(50)))
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }

    fn close(&self, result: Result<(), String>) {
        let (closed, signal) = &self.closed;
        *closed.lock().unwrap_or_else(|p| p.into_inner()) = Some(result);
        signal.notify_all();
    }

    /// Waits until the connection is up; `false` if it is refused or not up within `timeout`.
    pub fn wait_connected(&self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            match self.status() {
                GrpcSinkConnectionState::Connected => return true,
                GrpcSinkConnectionState::Disconnected(_) => return false,
                GrpcSinkConnectionState::Connecting { .. } if Instant::now() >= deadline => {
                    return false
                }
                GrpcSinkConnectionState::Connecting { .. } => {
                    std::thread::sleep(Duration::from_millis(20))
                }
            }
        }
    }
}

enum Command {
    Send(LogMsg),
    Flush(crossbeam_channel::Sender<Result<(), SinkFlushError>>),
}

/// Why a command was not queued.
enum Unqueued {
    /// The queue stayed full for the whole wait.
    Stalled,
    /// The forwarder is gone.
    Closed,
}

/// Queues `command` (of `size` bytes) on `tx`, waiting for room until `timeout` has passed.
fn queue_within(
    tx: &Sender<Command>,
    mut command: Command,
    size: u64,
    timeout: Duration,
) -> Result<(), Unqueued> {
    let deadline = Instant::now() + timeout;
    loop {
        match tx.try_send(command, size) {
            Ok(()) => return Ok(()),
            Err(TrySendError::Full(back)) if Instant::now() < deadline => {
                command = back;
                std::thread::sleep(RETRY);
            }
            Err(TrySendError::Full(_)) => return Err(Unqueued::Stalled),
            Err(TrySendError::Disconnected(_)) => return Err(Unqueued::Closed),
        }
    }
}

/// A gRPC sink that never blocks the recording for longer than [`STALL_TIMEOUT`] and whose
/// drop never blocks at all.
pub struct ViewerSink {
    tx: Mutex<Option<Sender<Command>>>,
    health: Arc<ViewerHealth>,
}

impl ViewerSink {
    /// Streams to the viewer or server at `uri` (shown as `url`).
    pub fn new(uri: ProxyUri, url: &str) -> (Self, Arc<ViewerHealth>) {
        let grpc = Arc::new(GrpcSink::new(uri));
        let health = Arc::new(ViewerHealth {
            url: url.to_owned(),
            sent: AtomicU64::new(0),
            not_delivered: AtomicU64::new(0),
            lost: Mutex::new(None),
            lost_at_t: Mutex::new(None),
            logged_t: Mutex::new(None),
            warned: Mutex::new(false),
            status: Mutex::new(grpc.status()),
            forwarder_done: AtomicBool::new(false),
            closed: (Mutex::new(None), Condvar::new()),
        });
        let (tx, rx) = re_quota_channel::channel::<Command>("viewer", QUEUE_BYTES);
        // Two detached threads hold the gRPC client, so that wherever its last handle is
        // dropped (its drop may block on a stalled viewer), nothing waits for it.
        let (forwarder, client) = (Arc::clone(&health), Arc::clone(&grpc));
        std::thread::Builder::new()
            .name("viewer_forwarder".into())
            .spawn(move || {
                for command in rx.iter() {
                    match command {
                        Command::Send(msg) if forwarder.lost().is_none() => client.send(msg),
                        Command::Send(_) => {
                            forwarder.not_delivered.fetch_add(1, Ordering::Relaxed);
                        }
                        Command::Flush(done) => {
                            done.send(client.flush_blocking(FLUSH_TIMEOUT)).ok();
                        }
                    }
                }
                // The stream is closed: hand on what the client still holds, bounded.
                let result = match forwarder.lost() {
                    Some(why) => Err(format!("it went away ({why})")),
                    None => client
                        .flush_blocking(FLUSH_TIMEOUT)
                        .map_err(|e| e.to_string()),
                };
                forwarder.close(result);
                forwarder.forwarder_done.store(true, Ordering::Relaxed);
            })
            .expect("the viewer forwarder thread can be spawned");
        let monitor = Arc::clone(&health);
        std::thread::Builder::new()
            .name("viewer_monitor".into())
            .spawn(move || {
                while !monitor.forwarder_done.load(Ordering::Relaxed) {
                    *monitor.status.lock().unwrap_or_else(|p| p.into_inner()) = grpc.status();
                    std::thread::sleep(Duration::from_millis(20));
                }
            })
            .expect("the viewer monitor thread can be spawned");
        (
            Self {
                tx: Mutex::new(Some(tx)),
                health: Arc::clone(&health),
            },
            health,
        )
    }
}

impl LogSink for ViewerSink {
    fn send(&self, msg: LogMsg) {
        let health = &self.health;
        if health.lost().is_some() {
            health.not_delivered.fetch_add(1, Ordering::Relaxed);
            return;
        }
        let tx = self.tx.lock().unwrap_or_else(|p| p.into_inner());
        let Some(tx) = tx.as_ref() else {
            return;
        };
        let size = msg.total_size_bytes();
        match queue_within(tx, Command::Send(msg), size, STALL_TIMEOUT) {
            Ok(()) => {
                health.sent.fetch_add(1, Ordering::Relaxed);
            }
            Err(Unqueued::Stalled) => {
                health.give_up(format!("it took no data for {} s", STALL_TIMEOUT.as_secs()));
                health.not_delivered.fetch_add(1, Ordering::Relaxed);
            }
            Err(Unqueued::Closed) => {
                health.not_delivered.fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        // The recording stream passes Duration::MAX: bound it.
        let timeout = timeout.min(FLUSH_TIMEOUT);
        if let Some(why) = self.health.lost() {
            return Err(SinkFlushError::failed(format!(
                "the viewer at {} went away ({why})",
                self.health.url
            )));
        }
        let (done, result) = bounded(1);
        let queued = self
            .tx
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()
            .is_some_and(|tx| queue_within(tx, Command::Flush(done), 0, timeout).is_ok());
        if !queued {
            return Err(SinkFlushError::Timeout);
        }
        match result.recv_timeout(timeout) {
            Ok(result) => result,
            Err(RecvTimeoutError::Timeout) => Err(SinkFlushError::Timeout),
            Err(RecvTimeoutError::Disconnected) => {
                Err(SinkFlushError::failed("the viewer forwarder stopped"))
            }
        }
    }
}

impl Drop for ViewerSink {
    /// Closes the queue without waiting: the forwarder hands on what is queued and ends, and
    /// the gRPC client is dropped on that thread, which may block but holds nothing up.
    fn drop(&mut self) {
        self.tx.lock().unwrap_or_else(|p| p.into_inner()).take();
    }
}
