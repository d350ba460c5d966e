//! The exit codes of the plant and controller processes, which the launcher and scripts read.

/// How a process ended, as its exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum ProcessExit {
    /// 0: the run ended normally (completed, last sample answered, or interrupted by Ctrl-C).
    Ok = 0,
    /// 1: the transport or the file system failed mid-run.
    RuntimeFailure = 1,
    /// 2: invalid configuration or command line, refused before anything started.
    InvalidInput = 2,
    /// 3: the peer died, left, never connected, or refused to start.
    PeerGone = 3,
}

impl ProcessExit {
    /// The numeric code.
    pub fn code(self) -> u8 {
        self as u8
    }
}

impl From<ProcessExit> for std::process::ExitCode {
    fn from(exit: ProcessExit) -> Self {
        std::process::ExitCode::from(exit.code())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_codes_are_the_documented_ones() {
        assert_eq!(
            [ProcessExit::Ok, ProcessExit::RuntimeFailure, ProcessExit::InvalidInput, ProcessExit::PeerGone]
                .map(ProcessExit::code),
            [0, 1, 2, 3]
        );
    }
}
