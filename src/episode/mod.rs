//! Episodes: the record of one played episode, as a JSON Lines file
//! (format in `assets/EPISODES.md`).
//!
//! - [`RecordingSession`] owns a [`Session`](crate::session::Session) and
//!   writes one line per step as it happens, so a killed process loses at
//!   most the step in flight.
//! - [`load`] reads a file back, re-simulates it from the embedded level and
//!   the recorded actions, and compares every recorded state: a loaded
//!   [`Episode`] holds every state, ready to be stepped through.
//! - [`check`] also recomputes T\* and checks the footer; [`list`] summarises
//!   a directory of episodes.
//!
//! Nothing here reads a clock: the start time and the decision times are
//! given by the caller.

mod check;
mod format;
mod list;
mod load;
mod record;
mod stamp;
mod strict;

pub use check::{CheckReport, check, check_against};
pub use format::{EventRecord, FORMAT_VERSION, Footer, Header, HumanSpec, ParBounds, Record, Seats, StepRecord, StepTiming, StudyTag};
pub use list::{LevelKey, Summary, best_scores, best_scores_with, bounded_par, level_key, list, list_with};
pub use load::{Attempt, Completeness, Episode, EpisodeError, MAX_LINE_BYTES, load, max_lines, parse};
pub use record::{RecordingSession, Sink, episode_file_name};
pub use stamp::{Timestamp, start_time};
