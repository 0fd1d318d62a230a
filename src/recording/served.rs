//! The stream served to viewers that connect (`--serve`, `--web`): Rerun's gRPC server, which
//! keeps a history for viewers that join late, within a memory limit past which it drops the
//! oldest data (its timeline data first, then its static data — never the layout). A viewer
//! that joins after that sees only what is left: the rest of the run, not its beginning.
//!
//! [`ServedSink`] counts what the server holds as the server counts it (each message encoded
//! as the server stores it: LZ4-compressed), so that [`ServedHistory`] can say whether, and
//! how much, a late viewer misses.

use rerun::external::re_log_encoding::{Compression, ToTransport};
use rerun::log::LogMsg;
use rerun::sink::{LogSink, SinkFlushError};
use rerun::{MemoryLimit, SizeBytes as _};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// What a served stream has held for viewers that join late.
#[derive(Debug)]
pub struct ServedHistory {
    limit: MemoryLimit,
    served: AtomicU64,
}

impl ServedHistory {
    /// A history kept within `limit`, nothing served yet.
    fn new(limit: MemoryLimit) -> Self {
        Self {
            limit,
            served: AtomicU64::new(0),
        }
    }

    /// The bytes served so far, as the server counts them (its history, had it dropped
    /// nothing).
    pub fn served_bytes(&self) -> u64 {
        self.served.load(Ordering::Relaxed)
    }

    /// The oldest bytes the server has dropped, at least (whole messages go, until what is
    /// left fits): what a viewer joining now misses. Zero while everything is kept.
    pub fn dropped_bytes(&self) -> u64 {
        let limit = self.limit.as_bytes();
        self.served_bytes().saturating_sub(limit)
    }

    /// What a viewer joining now gets, in words.
    pub fn describe(&self) -> String {
        let served = self.served_bytes();
        let mib = |bytes: u64| bytes as f64 / (1024.0 * 1024.0);
        if self.dropped_bytes() == 0 {
            format!(
                "the server holds the whole stream ({:.1} MiB) for viewers that join late",
                mib(served)
            )
        } else {
            format!(
                "the server dropped the oldest {:.1} MiB of the {:.1} MiB served \
                 (--serve-memory-limit {}): a viewer that joins now misses the start of the \
                 stream",
                mib(self.dropped_bytes()),
                mib(served),
                self.limit
            )
        }
    }

    fn add(&self, bytes: u64) {
        self.served.fetch_add(bytes, Ordering::Relaxed);
    }
}

/// The size of `msg` as the gRPC server's history counts it: encoded for transport,
/// LZ4-compressed (a message that cannot be encoded is not kept by the server either).
fn held_bytes(msg: &LogMsg) -> u64 {
    msg.to_transport(Compression::LZ4)
        .map_or(0, |encoded| encoded.total_size_bytes())
}

/// Rerun's gRPC server sink, counting what it serves into a [`ServedHistory`].
pub struct ServedSink {
    server: rerun::grpc_server::GrpcServerSink,
    history: Arc<ServedHistory>,
}

impl ServedSink {
    /// Serves through `server`, which keeps at most `limit` of history.
    pub fn new(server: rerun::grpc_server::GrpcServerSink, limit: MemoryLimit) -> Self {
        Self {
            server,
            history: Arc::new(ServedHistory::new(limit)),
        }
    }

    /// What it has served.
    pub fn history(&self) -> Arc<ServedHistory> {
        Arc::clone(&self.history)
    }
}

impl LogSink for ServedSink {
    fn send(&self, msg: LogMsg) {
        self.history.add(held_bytes(&msg));
        self.server.send(msg);
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        self.server.flush_blocking(timeout)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_history_past_its_limit_says_how_much_a_late_viewer_misses() {
        let history = ServedHistory::new(MemoryLimit::from_bytes(1000));
        history.add(600);
        assert_eq!(history.dropped_bytes(), 0);
        assert!(history.describe().contains("whole stream"));
        history.add(600);
        assert_eq!(history.dropped_bytes(), 200);
        assert!(history.describe().contains("dropped the oldest"));
    }
}
