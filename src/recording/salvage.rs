//! Salvaging a recording cut short (`pitchroll salvage`). A process killed mid-run (SIGKILL, an
//! out-of-memory kill, a lost node) leaves its recording under `NAME.rrd.partial`: every message
//! the writer had written is there whole, the last one perhaps torn, and the stream has no end.
//! Salvage copies every whole message, in order, into a valid `.rrd` under the final name
//! (written atomically, like every output), and says what it holds.

use super::inspect::{inspect, Inspection};
use crate::output::{AtomicFile, OutputError};
use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{DecoderApp, EncodeError, Encoder, EncodingOptions};
use std::path::{Path, PathBuf};

/// What a salvage recovered.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Salvaged {
    /// The `.rrd` written.
    pub file: PathBuf,
    /// The messages copied into it: every whole one (a torn last message is dropped).
    pub messages: u64,
    /// What the salvaged file holds, read back, when it is a run's recording.
    pub run: Option<Inspection>,
}

/// Why a recording cannot be salvaged.
#[derive(Debug, thiserror::Error)]
pub enum SalvageError {
    /// The file cannot be opened.
    #[error("cannot open {}: {source}", path.display())]
    Open {
        /// The file.
        path: PathBuf,
        /// Why not.
        source: std::io::Error,
    },
    /// The file does not start as a Rerun recording.
    #[error("{} is not a Rerun recording: {why}", path.display())]
    NotARecording {
        /// The file.
        path: PathBuf,
        /// The decoder's complaint.
        why: String,
    },
    /// The salvaged file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// Rerun's encoder refused a message or the stream's end.
    #[error("cannot write {}: {source}", path.display())]
    Encode {
        /// The file being written.
        path: PathBuf,
        /// Why not.
        source: EncodeError,
    },
}

/// Copies every whole message of the cut-short recording `partial` into a valid recording at
/// `out`; what was recovered. `partial` is left as it is. The copy is written under a name of
/// its own (`OUT.salvaging`, through its own `.partial`) and renamed onto `out` once whole:
/// `out`'s temporary name is `partial` itself when `out` is the name the run was writing.
pub fn salvage(partial: &Path, out: &Path) -> Result<Salvaged, SalvageError> {
    let reader = std::fs::File::open(partial)
        .map(std::io::BufReader::new)
        .map_err(|source| SalvageError::Open {
            path: partial.to_owned(),
            source,
        })?;
    let messages = DecoderApp::decode_eager(reader).map_err(|e| SalvageError::NotARecording {
        path: partial.to_owned(),
        why: e.to_string(),
    })?;
    let encode = |source| SalvageError::Encode {
        path: out.to_owned(),
        source,
    };
    let mut staging = out.as_os_str().to_owned();
    staging.push(".salvaging");
    let staging = PathBuf::from(staging);
    let mut encoder = Encoder::new_eager(
        CrateVersion::LOCAL,
        EncodingOptions::PROTOBUF_COMPRESSED,
        AtomicFile::create(&staging)?,
    )
    .map_err(encode)?;
    let mut copied = 0;
    // Rerun's decoder ends at the last whole message of a cut stream; one that does not
    // decode ends the copy there too.
    for message in messages.map_while(Result::ok) {
        encoder.append(&message).map_err(encode)?;
        copied += 1;
    }
    encoder.finish().map_err(encode)?;
    encoder.flush_blocking().map_err(encode)?;
    let file = encoder
        .into_inner()
        .expect("the encoder still holds its file");
    file.commit()?;
    std::fs::rename(&staging, out).map_err(|e| OutputError::new(out, e))?;
    Ok(Salvaged {
        file: out.to_owned(),
        messages: copied,
        run: inspect(out, 0.1).ok(),
    })
}
