//! The `.rrd` file sink: Rerun's encoder writing, on a thread of its own, into an
//! [`AtomicFile`], with every write error kept and returned rather than logged.
//!
//! Rerun's own `FileSink` opens its path itself (following symlinks) and, on a write error,
//! logs it to a `log` logger and stops writing; the error never reaches the caller. This sink
//! writes through pitchroll's atomic writer and hands the first error back when the file is
//! finished, so that a file that could not be written whole never gets its final name.

use crate::output::AtomicFile;
use crossbeam_channel::{bounded, RecvTimeoutError};
use re_quota_channel::{Receiver, Sender};
use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{EncodeError, Encoder, EncodingOptions};
use rerun::external::re_log_types::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};
use rerun::SizeBytes as _;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// Bytes of messages that may wait for the writer before logging blocks (a message larger
/// than this waits until the queue is empty).
const QUEUE_BYTES: u64 = 2 * 1024 * 1024;

enum Command {
    Write(LogMsg),
    Flush(crossbeam_channel::Sender<Result<(), String>>),
}

/// What the writer thread ends with: the file, and the first error if writing failed.
pub(crate) struct Written {
    pub file: AtomicFile,
    pub error: Option<EncodeError>,
}

/// The sink half, owned by the recording stream.
pub(crate) struct RrdFileSink {
    tx: Mutex<Option<Sender<Command>>>,
    failed: Arc<Mutex<Option<String>>>,
}

/// The owner's half: joins the writer once the stream is gone.
pub(crate) struct RrdFileWriter {
    handle: JoinHandle<Written>,
}

/// Starts writing a recording into `file`: the stream header is written at once (so that an
/// unwritable file fails here, and is removed), the rest on a writer thread.
pub(crate) fn start(file: AtomicFile) -> Result<(RrdFileSink, RrdFileWriter), EncodeError> {
    let encoder = Encoder::new_eager(
        CrateVersion::LOCAL,
        EncodingOptions::PROTOBUF_COMPRESSED,
        file,
    )?;
    let (tx, rx) = re_quota_channel::channel("rrd_writer", QUEUE_BYTES);
    let failed = Arc::new(Mutex::new(None));
    let shared = Arc::clone(&failed);
    let handle = std::thread::Builder::new()
        .name("rrd_writer".into())
        .spawn(move || write(encoder, rx, &shared))
        .expect("the rrd writer thread can be spawned");
    Ok((
        RrdFileSink {
            tx: Mutex::new(Some(tx)),
            failed,
        },
        RrdFileWriter { handle },
    ))
}

fn write(
    mut encoder: Encoder<AtomicFile>,
    rx: Receiver<Command>,
    failed: &Mutex<Option<String>>,
) -> Written {
    let mut error: Option<EncodeError> = None;
    let record = |e: EncodeError, error: &mut Option<EncodeError>| {
        *failed.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
        *error = Some(e);
    };
    for command in rx.iter() {
        match command {
            Command::Write(msg) if error.is_none() => {
                if let Err(e) = encoder.append(&msg) {
                    record(e, &mut error);
                }
            }
            Command::Write(_) => {}
            Command::Flush(done) => {
                let result = match &error {
                    Some(e) => Err(e.to_string()),
                    None => encoder.flush_blocking().map_err(|e| e.to_string()),
                };
                done.send(result).ok();
            }
        }
    }
    if error.is_none() {
        if let Err(e) = encoder.finish().and_then(|()| encoder.flush_blocking()) {
            record(e, &mut error);
        }
    }
    let file = encoder
        .into_inner()
        .expect("the encoder still holds its file");
    Written { file, error }
}

impl RrdFileWriter {
    /// Waits for the writer to finish (the sink must have been dropped with the stream) and
    /// returns the file and the first error.
    pub(crate) fn join(self) -> Written {
        self.handle
            .join()
            .expect("the rrd writer thread does not panic")
    }
}

impl LogSink for RrdFileSink {
    fn send(&self, msg: LogMsg) {
        if let Some(tx) = self.tx.lock().unwrap_or_else(|p| p.into_inner()).as_ref() {
            let size = msg.total_size_bytes();
            tx.send_with_size(Command::Write(msg), size).ok();
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        if let Some(message) = self
            .failed
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
        {
            return Err(SinkFlushError::failed(message));
        }
        let (done, result) = bounded(1);
        let sent = self
            .tx
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()
            .is_some_and(|tx| tx.send_with_size(Command::Flush(done), 0).is_ok());
        if !sent {
            return Err(SinkFlushError::failed("the rrd writer has stopped"));
        }
        match result.recv_timeout(timeout) {
            Ok(Ok(())) => Ok(()),
            Ok(Err(message)) => Err(SinkFlushError::failed(message)),
            Err(RecvTimeoutError::Timeout) => Err(SinkFlushError::Timeout),
            Err(RecvTimeoutError::Disconnected) => {
                Err(SinkFlushError::failed("the rrd writer has stopped"))
            }
        }
    }

    fn defers_finalization_to_shutdown(&self) -> bool {
        true
    }
}

impl Drop for RrdFileSink {
    /// Closes the queue: the writer finishes the file and ends.
    fn drop(&mut self) {
        self.tx.lock().unwrap_or_else(|p| p.into_inner()).take();
    }
}
