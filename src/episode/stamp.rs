//! RFC 3339 start times, read without a clock: file names and the
//! newest-first order of `cobot episodes` come from them.

use std::fmt;

/// A parsed RFC 3339 date-time such as `2026-12-12T05:41:06Z` or
/// `2026-12-12T06:41:06.5+01:00`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Timestamp {
    pub year: u16,
    pub month: u8,
    pub day: u8,
    pub hour: u8,
    pub minute: u8,
    pub second: u8,
    pub nanos: u32,
    /// Offset from UTC in minutes.
    pub offset_minutes: i16,
}

impl Timestamp {
    /// Parses an RFC 3339 date-time; `None` when `s` is not one.
    pub fn parse(s: &str) -> Option<Timestamp> {
        let b = s.as_bytes();
        if b.len() < 20 || !b.is_ascii() {
            return None;
        }
        let num = |range: std::ops::Range<usize>| -> Option<u32> {
            let part = &s[range];
            part.bytes().all(|c| c.is_ascii_digit()).then(|| part.parse().ok())?
        };
        let sep = |i: usize, c: &[u8]| c.contains(&b[i]);
        if !(sep(4, b"-") && sep(7, b"-") && sep(10, b"Tt ") && sep(13, b":") && sep(16, b":")) {
            return None;
        }
        let (year, month, day) = (num(0..4)?, num(5..7)?, num(8..10)?);
        let (hour, minute, second) = (num(11..13)?, num(14..16)?, num(17..19)?);
        if !(1..=12).contains(&month) || day == 0 || day > days_in_month(year, month) || hour > 23 || minute > 59 || second > 60 {
            return None;
        }
        let mut i = 19;
        let mut nanos = 0u32;
        if b[i] == b'.' {
            let start = i + 1;
            i = start;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            let digits = &s[start..i];
            if digits.is_empty() {
                return None;
            }
            let mut frac: String = digits.chars().take(9).collect();
            while frac.len() < 9 {
                frac.push('0');
            }
            nanos = frac.parse().ok()?;
        }
        let rest = &s[i..];
        let offset_minutes = match rest {
            "Z" | "z" => 0,
            _ if rest.len() == 6 && (rest.starts_with('+') || rest.starts_with('-')) && &rest[3..4] == ":" => {
                let (h, m) = (num(i + 1..i + 3)?, num(i + 4..i + 6)?);
                if h > 23 || m > 59 {
                    return None;
                }
                let v = (h * 60 + m) as i16;
                if rest.starts_with('-') { -v } else { v }
            }
            _ => return None,
        };
        Some(Timestamp {
            year: year as u16,
            month: month as u8,
            day: day as u8,
            hour: hour as u8,
            minute: minute as u8,
            second: second as u8,
            nanos,
            offset_minutes,
        })
    }

    /// Seconds since 1970-01-01T00:00:00Z and the nanoseconds: the instant,
    /// for ordering.
    pub fn instant(&self) -> (i64, u32) {
        let days = days_from_civil(self.year as i64, self.month as i64, self.day as i64);
        let secs = days * 86_400 + self.hour as i64 * 3600 + self.minute as i64 * 60 + self.second as i64 - self.offset_minutes as i64 * 60;
        (secs, self.nanos)
    }

    /// `YYYYMMDD-HHMMSS` in the time's own offset: the time part of a file name.
    pub fn compact(&self) -> String {
        format!("{:04}{:02}{:02}-{:02}{:02}{:02}", self.year, self.month, self.day, self.hour, self.minute, self.second)
    }
}

impl fmt::Display for Timestamp {
    /// `YYYY-MM-DD HH:MM`, for listings.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:04}-{:02}-{:02} {:02}:{:02}", self.year, self.month, self.day, self.hour, self.minute)
    }
}

fn days_in_month(year: u32, month: u32) -> u32 {
    match month {
        2 if (year.is_multiple_of(4) && !year.is_multiple_of(100)) || year.is_multiple_of(400) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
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
        assert_eq!(Timestamp::parse("1970-01-01T00:00:00.25Z").unwrap().instant(), (0, 250_000_000));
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
