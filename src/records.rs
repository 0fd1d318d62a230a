//! Checksummed records: the framing of the files that hold an experiment's units (checkpoints,
//! shards' parts), so that a torn or damaged file is told from a whole one before any of it is
//! read as data.
//!
//! A record is its length (8 bytes, little-endian), the CRC-32 of that length and the payload
//! (4 bytes, little-endian), then the payload. A reader knows the file's size, so a length that
//! claims more than the file holds is refused without allocating it; a record whose checksum
//! does not match is refused; and a file that ends inside a record is told apart from one
//! damaged in the middle ([`RecordError::is_torn_end`]): what a process killed while
//! appending leaves.

use std::io::{self, Read, Write};

/// The bytes before a record's payload: its length and its checksum.
pub(crate) const RECORD_HEADER: usize = 12;

/// Why the next record cannot be read.
#[derive(Debug, thiserror::Error)]
pub(crate) enum RecordError {
    /// The file ends inside the record (in its header, or before the end its length gives).
    #[error("the record at byte {offset} is cut short: it needs {needed} bytes, the file has {left} left")]
    Cut {
        /// Where the record starts.
        offset: u64,
        /// The bytes it needs, header included.
        needed: u64,
        /// The bytes the file has from there.
        left: u64,
    },
    /// The record's bytes are not those that were written.
    #[error(
        "the record at byte {offset} is damaged: its checksum does not match its {length} bytes"
    )]
    Checksum {
        /// Where the record starts.
        offset: u64,
        /// Its payload's length.
        length: u64,
        /// Whether it is the file's last record.
        last: bool,
    },
    /// The file cannot be read.
    #[error("{0}")]
    Io(#[from] io::Error),
}

impl RecordError {
    /// Whether this is what a process killed while appending the file's last record leaves: a
    /// last record cut short or not all written, nothing after it.
    pub(crate) fn is_torn_end(&self) -> bool {
        matches!(
            self,
            RecordError::Cut { .. } | RecordError::Checksum { last: true, .. }
        )
    }
}

fn checksum(length: [u8; 8], payload: &[u8]) -> u32 {
    let mut hasher = crc32fast::Hasher::new();
    hasher.update(&length);
    hasher.update(payload);
    hasher.finalize()
}

/// Writes `payload` as one record.
pub(crate) fn write_record(out: &mut impl Write, payload: &[u8]) -> io::Result<()> {
    let length = (payload.len() as u64).to_le_bytes();
    out.write_all(&length)?;
    out.write_all(&checksum(length, payload).to_le_bytes())?;
    out.write_all(payload)
}

/// Reads the records of a file of known size, one at a time.
pub(crate) struct RecordReader<R> {
    input: R,
    /// Where the next record starts.
    offset: u64,
    /// The file's size.
    size: u64,
}

impl<R: Read> RecordReader<R> {
    /// A reader of the `size` bytes of `input`.
    pub(crate) fn new(input: R, size: u64) -> Self {
        Self {
            input,
            offset: 0,
            size,
        }
    }

    /// Where the next record starts: after the last one read whole.
    pub(crate) fn offset(&self) -> u64 {
        self.offset
    }

    /// The next record's payload; `None` at the end of the file. After an error the reader
    /// is not to be read further.
    pub(crate) fn next_record(&mut self) -> Result<Option<Vec<u8>>, RecordError> {
        let left = self.size - self.offset;
        if left == 0 {
            return Ok(None);
        }
        let cut = |needed: u64| RecordError::Cut {
            offset: self.offset,
            needed,
            left,
        };
        if left < RECORD_HEADER as u64 {
            return Err(cut(RECORD_HEADER as u64));
        }
        let mut header = [0u8; RECORD_HEADER];
        self.input.read_exact(&mut header)?;
        let length: [u8; 8] = header[..8].try_into().expect("eight bytes");
        let expected = u32::from_le_bytes(header[8..].try_into().expect("four bytes"));
        let payload_length = u64::from_le_bytes(length);
        let needed = (RECORD_HEADER as u64).saturating_add(payload_length);
        if needed > left {
            return Err(cut(needed));
        }
        let mut payload = vec![0u8; payload_length as usize];
        self.input.read_exact(&mut payload)?;
        if checksum(length, &payload) != expected {
            return Err(RecordError::Checksum {
                offset: self.offset,
                length: payload_length,
                last: needed == left,
            });
        }
        self.offset += needed;
        Ok(Some(payload))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn file(payloads: &[Vec<u8>]) -> Vec<u8> {
        let mut bytes = Vec::new();
        for p in payloads {
            write_record(&mut bytes, p).unwrap();
        }
        bytes
    }

    fn read_all(bytes: &[u8]) -> (Vec<Vec<u8>>, Option<RecordError>) {
        let mut reader = RecordReader::new(bytes, bytes.len() as u64);
        let mut records = Vec::new();
        loop {
            match reader.next_record() {
                Ok(Some(r)) => records.push(r),
                Ok(None) => return (records, None),
                Err(e) => return (records, Some(e)),
            }
        }
    }

    #[test]
    fn records_come_back_and_a_huge_length_is_refused_without_allocating_it() {
        let payloads = vec![b"header".to_vec(), vec![], vec![7u8; 1000]];
        let (back, error) = read_all(&file(&payloads));
        assert!(error.is_none());
        assert_eq!(back, payloads);
        // A length of 2^60 bytes, checksummed as if it were true: cut, not allocated.
        let length = (1u64 << 60).to_le_bytes();
        let mut bytes = length.to_vec();
        bytes.extend(checksum(length, &[]).to_le_bytes());
        bytes.extend([0u8; 16]);
        let (back, error) = read_all(&bytes);
        assert!(back.is_empty());
        let error = error.unwrap();
        assert!(error.is_torn_end());
        assert!(error.to_string().contains("cut short"), "{error}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Every prefix of a file reads as the whole records it holds, then a torn end (or
        /// nothing, at a record's boundary).
        #[test]
        fn every_truncation_reads_as_its_whole_records_then_a_torn_end(
            payloads in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..40), 1..6),
            cut in any::<prop::sample::Index>(),
        ) {
            let bytes = file(&payloads);
            let cut = cut.index(bytes.len() + 1);
            let (back, error) = read_all(&bytes[..cut]);
            let boundaries: Vec<usize> = payloads
                .iter()
                .scan(0, |end, p| { *end += RECORD_HEADER + p.len(); Some(*end) })
                .collect();
            let whole = boundaries.iter().filter(|&&b| b <= cut).count();
            prop_assert_eq!(&back[..], &payloads[..whole]);
            match error {
                None => prop_assert!(cut == 0 || boundaries.contains(&cut)),
                Some(e) => prop_assert!(e.is_torn_end(), "{}", e),
            }
        }

        /// A flipped byte anywhere is never read as data: the records before it come back,
        /// the damaged one is refused.
        #[test]
        fn a_flipped_byte_is_never_read_as_data(
            payloads in prop::collection::vec(prop::collection::vec(any::<u8>(), 1..40), 1..6),
            at in any::<prop::sample::Index>(),
            flip in 1u8..=255,
        ) {
            let mut bytes = file(&payloads);
            let at = at.index(bytes.len());
            bytes[at] ^= flip;
            let (back, error) = read_all(&bytes);
            prop_assert!(error.is_some(), "a flip at {} went unseen", at);
            let mut start = 0;
            let damaged = payloads
                .iter()
                .position(|p| { start += RECORD_HEADER + p.len(); at < start })
                .unwrap();
            prop_assert_eq!(&back[..], &payloads[..damaged]);
        }
    }
}
