//! Episode start times. One rule: files and file names carry UTC (RFC 3339,
//! to the millisecond in files, the second in names), whatever the machine's time zone; local time is only for
//! display. Parsing and formatting are the `time` crate's.

use time::format_description::well_known::Rfc3339;
use time::macros::format_description;
use time::{OffsetDateTime, UtcOffset};

/// A parsed RFC 3339 date-time such as `2026-12-12T05:41:06Z` or
/// `2026-12-12T06:41:06.5+01:00`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Timestamp(OffsetDateTime);

impl Timestamp {
    /// Parses an RFC 3339 date-time; `None` when `s` is not one.
    pub fn parse(s: &str) -> Option<Timestamp> {
        OffsetDateTime::parse(s, &Rfc3339).ok().map(Timestamp)
    }

    /// Seconds since 1970-01-01T00:00:00Z and the nanoseconds: the instant,
    /// for ordering.
    pub fn instant(&self) -> (i64, u32) {
        (self.0.unix_timestamp(), self.0.nanosecond())
    }

    /// `YYYYMMDD-HHMMSS` in UTC: the time part of a file name.
    pub fn compact(&self) -> String {
        let f = format_description!("[year][month][day]-[hour][minute][second]");
        self.0.to_offset(UtcOffset::UTC).format(&f).expect("a date-time formats")
    }

    /// `YYYY-MM-DD HH:MM` at `offset` (the local one, for listings).
    pub fn display_at(&self, offset: UtcOffset) -> String {
        let f = format_description!("[year]-[month]-[day] [hour]:[minute]");
        self.0.to_offset(offset).format(&f).expect("a date-time formats")
    }
}

/// The start time an episode records for `now`: RFC 3339 in UTC, to the
/// millisecond, so that episodes of one second still list in the order they
/// were played (the library reads no clock; the caller passes it).
pub fn start_time(now: OffsetDateTime) -> String {
    let now = now.to_offset(UtcOffset::UTC);
    let now = now.replace_millisecond(now.millisecond()).unwrap_or(now);
    now.format(&Rfc3339).expect("a UTC date-time formats as RFC 3339")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_utc_and_offsets_to_the_same_instant() {
        let a = Timestamp::parse("2026-12-12T05:41:06Z").unwrap();
        let b = Timestamp::parse("2026-12-12T06:41:06.000+01:00").unwrap();
        assert_eq!(a.instant(), b.instant());
        assert_eq!(a.instant().0, 1_797_054_066);
        assert_eq!(a.compact(), "20261212-054106");
        // File names are in UTC whatever offset the time was written with.
        assert_eq!(b.compact(), "20261212-054106");
        assert_eq!(Timestamp::parse("1970-01-01T00:00:00.25Z").unwrap().instant(), (0, 250_000_000));
    }

    #[test]
    fn start_times_are_utc_to_the_millisecond() {
        let t = Timestamp::parse("2026-12-12T06:41:06.75+01:00").unwrap();
        assert_eq!(start_time(t.0), "2026-12-12T05:41:06.75Z");
        let t = Timestamp::parse("2026-12-12T05:41:06.123456789Z").unwrap();
        assert_eq!(start_time(t.0), "2026-12-12T05:41:06.123Z");
        assert_eq!(t.display_at(UtcOffset::UTC), "2026-12-12 05:41");
        assert_eq!(t.display_at(UtcOffset::from_hms(2, 0, 0).unwrap()), "2026-12-12 07:41");
    }

    #[test]
    fn refuses_what_is_not_rfc_3339() {
        for s in [
            "",
            "yesterday",
            "2026-13-01T00:00:00Z",
            "2026-02-30T00:00:00Z",
            "2026-12-12T05:41:06",
            "2026-12-12T05:41:06+1:00",
            "2026-12-12T05:41:06.Z",
            "２０２６-12-12T05:41:06Z",
        ] {
            assert_eq!(Timestamp::parse(s), None, "{s}");
        }
    }
}
