//! What the plant and controller processes share around their loops: command-line options
//! ([`options`]), named exit codes ([`exit`]), the errors outside the loop ([`error`]), the
//! checks made before anything starts ([`preflight`]) and the stats files each writes for the
//! launcher ([`stats`]).

pub mod error;
pub mod exit;
pub mod options;
pub mod preflight;
pub mod stats;
