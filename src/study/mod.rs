//! Studies with people (`cobot study`, documented in `assets/STUDY.md`):
//! protocol files, the counterbalanced order of trials, each participant's
//! session with its answers, and the report.
//!
//! Nothing here draws or reads a clock; the terminal screens of
//! `study run` live in `src/tui/` and drive a [`ParticipantSession`].

pub mod design;
pub mod participant;
pub mod protocol;
pub mod report;

pub use design::{Trial, cycle, schedule, williams};
pub use participant::{LogRecord, Next, ParticipantSession, Progress};
pub use protocol::{Condition, Design, FreeText, Protocol, ProtocolError, Question, StudyLevel};
