//! The open MCAP writer: the file, its four channels and their message counts.

use super::{ExportError, TOPICS, schemas::schemas};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, WriteOptions, Writer};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The channels, as indexes into [`TOPICS`].
#[derive(Debug, Clone, Copy)]
pub(super) enum Topic {
    State = 0,
    Applied = 1,
    Timing = 2,
    Step = 3,
}

/// [`ExportError::Write`] of the file `path`.
fn write_error(path: &Path) -> impl Fn(mcap::McapError) -> ExportError + '_ {
    move |source| ExportError::Write { path: path.to_owned(), source }
}

/// The open MCAP writer and its channels.
pub(super) struct Out {
    writer: Writer<BufWriter<File>>,
    /// The file, for the errors.
    path: PathBuf,
    channel_ids: [u16; 4],
    sequence: [u32; 4],
    /// Messages written per channel, in [`TOPICS`] order.
    pub(super) counts: [u64; 4],
    /// One message's JSON, reused.
    buf: Vec<u8>,
}

impl Out {
    /// Creates `path` and writes the header, the schemas and the channels.
    pub(super) fn create(path: &Path) -> Result<Self, ExportError> {
        let file = File::create(path).map_err(|source| ExportError::Create { path: path.to_owned(), source })?;
        // Chunked (the default), zstd-compressed: much smaller than uncompressed JSON
        // (docs/performance.md, "MCAP size and write time"), and every MCAP reader (Foxglove,
        // PlotJuggler, the `mcap` CLI and Python package) reads zstd chunks.
        let options = WriteOptions::new().compression(Some(mcap::Compression::Zstd)).library(format!(
            "bench {} ({})",
            env!("CARGO_PKG_VERSION"),
            mcap::LIBRARY_IDENTIFIER
        ));
        let mut writer = Writer::with_options(BufWriter::new(file), options).map_err(write_error(path))?;
        let mut channel_ids = [0; 4];
        for (i, (topic, name, schema, source)) in schemas().into_iter().enumerate() {
            let schema_id =
                writer.add_schema(name, "jsonschema", schema.to_string().as_bytes()).map_err(write_error(path))?;
            let metadata = BTreeMap::from([("source".to_owned(), source.to_owned())]);
            channel_ids[i] = writer.add_channel(schema_id, topic, "json", &metadata).map_err(write_error(path))?;
        }
        Ok(Self {
            writer,
            path: path.to_owned(),
            channel_ids,
            sequence: [0; 4],
            counts: [0; 4],
            buf: Vec::with_capacity(1024),
        })
    }

    /// Writes `message` as JSON on `topic`'s channel, stamped `log_time` (also its publish time).
    pub(super) fn put<M: Serialize>(&mut self, topic: Topic, log_time: u64, message: &M) -> Result<(), ExportError> {
        let i = topic as usize;
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message)
            .map_err(|source| ExportError::Encode { topic: TOPICS[i], source })?;
        let header = MessageHeader {
            channel_id: self.channel_ids[i],
            sequence: self.sequence[i],
            log_time,
            publish_time: log_time,
        };
        self.writer.write_to_known_channel(&header, &self.buf).map_err(write_error(&self.path))?;
        self.sequence[i] = self.sequence[i].wrapping_add(1);
        self.counts[i] += 1;
        Ok(())
    }

    /// Writes the metadata record `name`.
    pub(super) fn metadata(&mut self, name: &str, metadata: BTreeMap<String, String>) -> Result<(), ExportError> {
        let record = Metadata { name: name.to_owned(), metadata };
        self.writer.write_metadata(&record).map_err(write_error(&self.path))
    }

    /// Writes an attachment.
    pub(super) fn attach(&mut self, attachment: &Attachment<'_>) -> Result<(), ExportError> {
        self.writer.attach(attachment).map_err(write_error(&self.path))
    }

    /// Writes the summary section and the footer, closes the file; returns its size, bytes.
    pub(super) fn finish(mut self) -> Result<u64, ExportError> {
        self.writer.finish().map_err(write_error(&self.path))?;
        let path = self.path;
        let file = self
            .writer
            .into_inner()
            .into_inner()
            .map_err(|e| ExportError::Flush { path: path.clone(), source: e.into_error() })?;
        Ok(file.metadata().map(|m| m.len()).unwrap_or(0))
    }
}
