//! The open MCAP writer: the Foxglove SDK's MCAP sink on a file, the channels, their message
//! counts, and the live server's channels when there is one.

use super::controller_step::ControllerStep;
use super::frames::RobotDescription;
use super::live::Live;
use super::plant_applied::PlantApplied;
use super::plant_state::PlantState;
use super::timing::CycleTiming;
use super::{ExportError, TOPICS};
use foxglove::messages::FrameTransforms;
use foxglove::{Channel, Context, Encode, McapCompression, McapWriteOptions, McapWriterHandle, PartialMetadata};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The channels, as indexes into [`TOPICS`].
#[derive(Debug, Clone, Copy)]
pub(super) enum Topic {
    State = 0,
    Applied = 1,
    Timing = 2,
    Step = 3,
    Tf = 4,
    Description = 5,
}

/// One channel of each message type, on one SDK context.
pub(super) struct Channels {
    state: Channel<PlantState>,
    applied: Channel<PlantApplied>,
    timing: Channel<CycleTiming>,
    step: Channel<ControllerStep>,
    tf: Channel<FrameTransforms>,
    description: Channel<RobotDescription>,
}

impl Channels {
    /// Advertises every channel of [`TOPICS`] on `context`, each with the file its data comes from.
    pub(super) fn new(context: &Arc<Context>) -> Self {
        fn channel<T: Encode>(context: &Arc<Context>, topic: Topic, source: &str) -> Channel<T> {
            let metadata = BTreeMap::from([("source".to_owned(), source.to_owned())]);
            context.channel_builder(TOPICS[topic as usize]).metadata(metadata).build()
        }
        Self {
            state: channel(context, Topic::State, "telemetry.csv"),
            applied: channel(context, Topic::Applied, "telemetry.csv"),
            timing: channel(context, Topic::Timing, "timing.csv"),
            step: channel(context, Topic::Step, "controller.csv"),
            tf: channel(context, Topic::Tf, "telemetry.csv and the scenario's URDF (plant::kinematics)"),
            description: channel(context, Topic::Description, "the scenario's URDF"),
        }
    }
}

/// A message type of one of the channels.
pub(super) trait Message: Encode + Sized {
    /// Its channel.
    const TOPIC: Topic;
    /// Its channel among `channels`.
    fn channel(channels: &Channels) -> &Channel<Self>;
}

macro_rules! message {
    ($type:ty, $topic:ident, $field:ident) => {
        impl Message for $type {
            const TOPIC: Topic = Topic::$topic;
            fn channel(channels: &Channels) -> &Channel<Self> {
                &channels.$field
            }
        }
    };
}
message!(PlantState, State, state);
message!(PlantApplied, Applied, applied);
message!(CycleTiming, Timing, timing);
message!(ControllerStep, Step, step);
message!(FrameTransforms, Tf, tf);
message!(RobotDescription, Description, description);

/// zstd's level: 3 (zstd's default) keeps the file below the JSON exporter's size with `/tf`
/// added; 1 saves a fifth of the recorder's time for a file 5 % larger (docs/performance.md,
/// "MCAP size and write time").
const COMPRESSION_LEVEL: u32 = 3;

/// The file under the SDK's writer, keeping the first I/O error: the SDK reports a failed write
/// only as a log line, and a recording with a hole must not pass for a whole one.
struct TrackedFile {
    file: BufWriter<File>,
    /// The first error, read once the SDK hands the file back.
    failure: Option<std::io::Error>,
}

impl TrackedFile {
    fn keep<T>(&mut self, result: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &result
            && self.failure.is_none()
        {
            self.failure = Some(std::io::Error::new(e.kind(), e.to_string()));
        }
        result
    }
}

impl Write for TrackedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let result = self.file.write(buf);
        self.keep(result)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let result = self.file.flush();
        self.keep(result)
    }
}

impl Seek for TrackedFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        let result = self.file.seek(pos);
        self.keep(result)
    }
}

/// The open file, its channels and what was written to them.
pub(super) struct Out {
    /// Holds the channels' context alive until the file is closed.
    _context: Arc<Context>,
    handle: McapWriterHandle<TrackedFile>,
    /// The file, for the errors.
    path: PathBuf,
    channels: Channels,
    /// Messages written per channel, in [`TOPICS`] order.
    pub(super) counts: [u64; TOPICS.len()],
    /// The live server, if one was asked for.
    live: Option<Live>,
}

impl Out {
    /// Creates `path` (replacing a file of that name) and advertises the channels.
    pub(super) fn create(path: &Path, live: Option<Live>) -> Result<Self, ExportError> {
        let file = File::create(path).map_err(|source| ExportError::Create { path: path.to_owned(), source })?;
        // The default buffer: each finished chunk (larger than it) reaches the file at once, so a
        // killed launcher leaves every chunk but the one being filled.
        let tracked = TrackedFile { file: BufWriter::new(file), failure: None };
        // Chunked (the default), zstd-compressed: every MCAP reader (Foxglove, PlotJuggler, the
        // `mcap` CLI and Python package) reads zstd chunks, and they are much smaller
        // (docs/performance.md, "MCAP size and write time").
        let options = McapWriteOptions::new()
            .compression(Some(McapCompression::Zstd))
            .compression_level(COMPRESSION_LEVEL)
            // In the recorder's own thread: zstd's worker threads would only compete with the
            // loops for the same cores.
            .compression_threads(0)
            .library(format!("bench {} (Foxglove SDK)", env!("CARGO_PKG_VERSION")));
        let context = Context::new();
        let handle = context
            .mcap_writer_with_options(options)
            .create(tracked)
            .map_err(|source| ExportError::Write { path: path.to_owned(), source })?;
        let channels = Channels::new(&context);
        Ok(Self { _context: context, handle, path: path.to_owned(), channels, counts: [0; TOPICS.len()], live })
    }

    /// Writes `message` on its channel, stamped `log_time` (also its publish time), and sends it
    /// to the live server if cycle `cycle` is one it streams.
    pub(super) fn put<M: Message>(&mut self, log_time: u64, cycle: u64, message: &M) {
        M::channel(&self.channels).log_with_meta(message, PartialMetadata::with_log_time(log_time));
        self.counts[M::TOPIC as usize] += 1;
        if let Some(live) = &mut self.live {
            live.put(log_time, cycle, message);
        }
    }

    /// Sends `message` to the live server only (the URDF again, for a viewer that joined late).
    pub(super) fn live_only<M: Message>(&mut self, log_time: u64, message: &M) {
        if let Some(live) = &mut self.live {
            live.put(log_time, 0, message);
        }
    }

    /// Writes the metadata record `name`.
    pub(super) fn metadata(&mut self, name: &str, metadata: BTreeMap<String, String>) -> Result<(), ExportError> {
        self.handle
            .write_metadata(name, metadata)
            .map_err(|source| ExportError::Write { path: self.path.clone(), source })
    }

    /// Writes an attachment.
    pub(super) fn attach(&mut self, attachment: &foxglove::McapAttachment<'_>) -> Result<(), ExportError> {
        self.handle.attach(attachment).map_err(|source| ExportError::Write { path: self.path.clone(), source })
    }

    /// Writes the summary section and the footer, closes the file; returns its size, bytes. Any
    /// write that failed on the way (a full disk) is the error.
    pub(super) fn finish(self) -> Result<u64, ExportError> {
        let path = self.path;
        if let Some(live) = self.live {
            live.stop();
        }
        let tracked = self.handle.close().map_err(|source| ExportError::Write { path: path.clone(), source })?;
        if let Some(source) = tracked.failure {
            return Err(ExportError::Flush { path, source });
        }
        let file =
            tracked.file.into_inner().map_err(|e| ExportError::Flush { path: path.clone(), source: e.into_error() })?;
        Ok(file.metadata().map(|m| m.len()).unwrap_or(0))
    }
}
