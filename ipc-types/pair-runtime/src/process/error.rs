//! The ways a pair process fails outside its loop, shared by the plant and the controller, with
//! the exit code each maps to.

use crate::live::LiveStartError;
use crate::process::exit::ProcessExit;
use crate::process::preflight::{BufferFitError, RunDirError};
use crate::transport::OpenError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a pair process could not start or could not keep its records.
#[derive(Debug, Error)]
pub enum ProcessError {
    /// The command line or the scenario was refused before anything started.
    #[error("{0}")]
    Invalid(String),
    /// The run folder cannot take the records.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// The record buffers do not fit in the memory available.
    #[error(transparent)]
    Buffers(#[from] BufferFitError),
    /// The live stream could not start.
    #[error(transparent)]
    Live(#[from] LiveStartError),
    /// The pair's endpoint could not be opened.
    #[error(transparent)]
    Open(#[from] OpenError),
    /// The records could not be written.
    #[error("cannot write to {}: {source}", dir.display())]
    Write {
        /// The run folder.
        dir: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

impl ProcessError {
    /// Refused input, from anything that says what was wrong.
    pub fn invalid(reason: impl std::fmt::Display) -> Self {
        Self::Invalid(reason.to_string())
    }

    /// The exit code: refused input (including a run folder that cannot be written, buffers
    /// that do not fit, a live target no socket can reach, a domain this user cannot use and a
    /// pair that already has this role or a publisher) is [`ProcessExit::InvalidInput`], the rest
    /// [`ProcessExit::RuntimeFailure`].
    pub fn exit(&self) -> ProcessExit {
        match self {
            Self::Invalid(_) | Self::RunDir(_) | Self::Buffers(_) | Self::Live(_) => ProcessExit::InvalidInput,
            Self::Open(e) if e.is_refusal() => ProcessExit::InvalidInput,
            Self::Open(_) | Self::Write { .. } => ProcessExit::RuntimeFailure,
        }
    }
}
