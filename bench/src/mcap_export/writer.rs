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
use foxglove::{Context, Encode, McapCompression, McapWriteOptions, McapWriterHandle, PartialMetadata, RawChannel};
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

/// One channel of each message type, on one SDK context, as the SDK's raw channels: the recorder
/// encodes each message into one buffer it keeps ([`Channels::log`]). The SDK's typed
/// `Channel::log` encodes into a fresh 256 KiB stack buffer grown byte by byte, which took about a
/// quarter of the recorder's time (docs/performance.md, "The recorder at half its cost").
pub(super) struct Channels {
    /// In [`TOPICS`] order.
    raw: [Arc<RawChannel>; TOPICS.len()],
    /// The encoded message, reused from message to message.
    scratch: Vec<u8>,
}

impl Channels {
    /// Advertises every channel of [`TOPICS`] on `context`, each with the file its data comes from
    /// (`controller_log`: the controller's, `controller.csv` or `controller.f64`).
    pub(super) fn new(context: &Arc<Context>, controller_log: &str) -> Self {
        fn channel<T: Encode>(context: &Arc<Context>, topic: Topic, source: &str) -> Arc<RawChannel> {
            let metadata = BTreeMap::from([("source".to_owned(), source.to_owned())]);
            context
                .channel_builder(TOPICS[topic as usize])
                .message_encoding(T::get_message_encoding())
                .schema(T::get_schema())
                .metadata(metadata)
                .build_raw()
                // The SDK refuses only a channel without a message encoding, given here.
                .expect("the message encoding is given")
        }
        // In `Topic` order, which is `TOPICS`' (the unit test below checks it).
        let raw = [
            channel::<PlantState>(context, Topic::State, "telemetry.csv"),
            channel::<PlantApplied>(context, Topic::Applied, "telemetry.csv"),
            channel::<CycleTiming>(context, Topic::Timing, "timing.csv"),
            channel::<ControllerStep>(context, Topic::Step, controller_log),
            channel::<FrameTransforms>(context, Topic::Tf, "telemetry.csv and the scenario's URDF (plant::kinematics)"),
            channel::<RobotDescription>(context, Topic::Description, "the scenario's URDF"),
        ];
        Self { raw, scratch: Vec::with_capacity(4096) }
    }

    /// Encodes `message` and logs it on its channel, stamped `log_time` (also its publish time).
    pub(super) fn log<M: Message>(&mut self, log_time: u64, message: &M) {
        self.scratch.clear();
        // A `Vec` grows as needed, so encoding cannot run out of room (the SDK unwraps it too).
        message.encode(&mut self.scratch).expect("encoding into a Vec cannot run out of room");
        self.raw[M::TOPIC as usize].log_with_meta(&self.scratch, PartialMetadata::with_log_time(log_time));
    }
}

/// A message type of one of the channels.
pub(super) trait Message: Encode + Sized {
    /// Its channel.
    const TOPIC: Topic;
}

macro_rules! message {
    ($type:ty, $topic:ident) => {
        impl Message for $type {
            const TOPIC: Topic = Topic::$topic;
        }
    };
}
message!(PlantState, State);
message!(PlantApplied, Applied);
message!(CycleTiming, Timing);
message!(ControllerStep, Step);
message!(FrameTransforms, Tf);
message!(RobotDescription, Description);

/// zstd's level: 2 takes 15 % less of the recorder's time than zstd's default 3 for a file 3 %
/// larger, still below the JSON exporter's 28.6 MB with `/tf` added; 1 saves a little more time
/// but its file is larger than the JSON one (docs/performance.md, "MCAP size and write time").
const COMPRESSION_LEVEL: u32 = 2;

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
    /// Creates `path` (replacing a file of that name) and advertises the channels, the
    /// controller's steps read from `controller_log`.
    pub(super) fn create(path: &Path, live: Option<Live>, controller_log: &str) -> Result<Self, ExportError> {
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
        let channels = Channels::new(&context, controller_log);
        Ok(Self { _context: context, handle, path: path.to_owned(), channels, counts: [0; TOPICS.len()], live })
    }

    /// Writes `message` on its channel, stamped `log_time` (also its publish time), and sends it
    /// to the live server if cycle `cycle` is one it streams.
    pub(super) fn put<M: Message>(&mut self, log_time: u64, cycle: u64, message: &M) {
        self.channels.log(log_time, message);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_topic_indexes_its_own_channel() {
        let channels = Channels::new(&Context::new(), controller::diagnostics_log::CSV_NAME);
        for (i, channel) in channels.raw.iter().enumerate() {
            assert_eq!(channel.topic(), TOPICS[i]);
        }
        let topics = [Topic::State, Topic::Applied, Topic::Timing, Topic::Step, Topic::Tf, Topic::Description];
        for topic in topics {
            assert_eq!(channels.raw[topic as usize].topic(), TOPICS[topic as usize]);
        }
    }
}
