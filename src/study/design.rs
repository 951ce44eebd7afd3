//! Who plays what in which order: Williams balanced Latin squares over the
//! conditions, indexed by the participant's number, with the levels crossed
//! with the conditions (`assets/STUDY.md`, "Design").

use super::protocol::{Design, Protocol};

/// The rows of a Williams design for `k` conditions: every condition once
/// per row and at each position equally often, and every ordered pair of
/// different conditions adjacent (first-order carry-over) equally often:
/// once over the `k` rows for even `k`, twice over the `2k` rows (the square
/// and its mirror) for odd `k`.
pub fn williams(k: usize) -> Vec<Vec<usize>> {
    if k == 0 {
        return Vec::new();
    }
    // First row 0, 1, k-1, 2, k-2, ...; row r adds r to each (mod k).
    let mut first = vec![0usize];
    let (mut lo, mut hi) = (1usize, k - 1);
    while first.len() < k {
        first.push(lo);
        lo += 1;
        if first.len() < k {
            first.push(hi);
            hi -= 1;
        }
    }
    let mut rows: Vec<Vec<usize>> = (0..k).map(|r| first.iter().map(|c| (c + r) % k).collect()).collect();
    if !k.is_multiple_of(2) {
        let mirrored: Vec<Vec<usize>> = rows.iter().map(|r| r.iter().rev().copied().collect()).collect();
        rows.extend(mirrored);
    }
    rows
}

/// The participant's number: the whole number at the end of the id
/// (`P07` is 7), which picks their row of the design.
pub fn participant_number(id: &str) -> Option<u64> {
    let digits: String = id.chars().rev().take_while(|c| c.is_ascii_digit()).collect::<Vec<_>>().into_iter().rev().collect();
    digits.parse().ok()
}

/// Why a participant id is refused, if it is: it names a directory and a
/// column, so it is 1 to 32 letters, digits, `_` or `-`, ending in a number.
pub fn check_participant(id: &str) -> Result<u64, String> {
    let valid = (1..=32).contains(&id.len()) && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    match participant_number(id) {
        Some(n) if valid => Ok(n),
        _ => Err(format!(
            "participant id \"{id}\" must be 1 to 32 letters, digits, '_' or '-', ending in the participant's number (e.g. P07)"
        )),
    }
}

/// One trial of a participant's session.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Trial {
    /// 1-based, in play order.
    pub trial: u32,
    /// The place (1-based) of the trial's condition in the participant's
    /// order of conditions (within); the trial number (between).
    pub position: u32,
    /// Index into [`Protocol::conditions`].
    pub condition: usize,
    /// Index into [`Protocol::levels`].
    pub level: usize,
}

/// The rows of a Latin square over `l` levels: the first `l` rows of
/// [`williams`] (every level once per row and once at each place; for an
/// even `l` also every ordered pair of levels adjacent once).
fn level_orders(l: usize) -> Vec<Vec<usize>> {
    let mut rows = williams(l);
    rows.truncate(l);
    rows
}

/// How many participants complete the design, every count of the
/// balance it promises equal ([`schedule`]): within subjects the rows of
/// [`williams`] times the levels, between subjects the conditions times
/// the levels. (Within, 3 conditions on 3 levels: 18.)
pub fn cycle(protocol: &Protocol) -> u64 {
    let (k, l) = (protocol.conditions.len(), protocol.levels.len().max(1));
    match protocol.design {
        Design::Within => (williams(k).len() * l) as u64,
        Design::Between => (k * l) as u64,
    }
}

/// The trials of participant number `n` in play order.
///
/// Within: the conditions in row `r = (n - 1) mod R` of [`williams`] (R
/// rows), each a block of every level; condition `c`'s block plays the
/// levels in row `(s + c) mod L` of a Latin square over the `L` levels,
/// where `s = (r + m) mod L` and `m = ((n - 1) div R) mod L` is the pass
/// through the Williams rows. Over [`cycle`] = R·L participants every
/// (Williams row, level square row) pair comes once, so each condition
/// meets each level equally often at every trial position and at every
/// place of its block; over the first R (when L divides R) each condition
/// already plays each order of the levels equally often. Between:
/// condition `(n - 1) mod k` on every level, the levels in row
/// `((n - 1) div k) mod L` of the square.
pub fn schedule(protocol: &Protocol, n: u64) -> Vec<Trial> {
    let k = protocol.conditions.len();
    let l = protocol.levels.len();
    let orders = level_orders(l);
    let i = n.saturating_sub(1) as usize;
    let mut out = Vec::new();
    let mut push = |position: u32, condition: usize, order: usize| {
        for &level in &orders[order % l] {
            let trial = out.len() as u32 + 1;
            let position = if protocol.design == Design::Within { position } else { trial };
            out.push(Trial { trial, position, condition, level });
        }
    };
    match protocol.design {
        Design::Within => {
            let rows = williams(k);
            let r = i % rows.len();
            let s = r + (i / rows.len()) % l;
            for (j, &c) in rows[r].iter().enumerate() {
                push(j as u32 + 1, c, s + c);
            }
        }
        Design::Between => push(1, i % k, (i / k) % l),
    }
    out
}

/// The seed of a trial: from the protocol's seed, the participant's number
/// and the trial (SplitMix64 of their mix), recorded in the episode.
pub fn trial_seed(protocol_seed: u64, n: u64, trial: u32) -> u64 {
    let mut z = protocol_seed ^ n.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ ((trial as u64) << 48);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn williams_squares_balance_position_and_first_order_carry_over() {
        for k in 2..=6 {
            let rows = williams(k);
            assert_eq!(rows.len(), if k % 2 == 0 { k } else { 2 * k }, "k = {k}");
            let mut at = vec![vec![0; k]; k];
            let mut pairs = vec![vec![0; k]; k];
            for row in &rows {
                let mut sorted = row.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..k).collect::<Vec<_>>(), "k = {k}: {row:?} is not an order of the conditions");
                for (p, &c) in row.iter().enumerate() {
                    at[c][p] += 1;
                }
                for w in row.windows(2) {
                    pairs[w[0]][w[1]] += 1;
                }
            }
            let per_place = rows.len() / k;
            let per_pair = if k % 2 == 0 { 1 } else { 2 };
            for a in 0..k {
                assert!(at[a].iter().all(|&x| x == per_place), "k = {k}: positions {:?}", at[a]);
                for (b, &count) in pairs[a].iter().enumerate() {
                    let want = if a == b { 0 } else { per_pair };
                    assert_eq!(count, want, "k = {k}: {a} before {b}");
                }
            }
        }
    }

    #[test]
    fn participant_numbers() {
        assert_eq!(participant_number("P07"), Some(7));
        assert_eq!(participant_number("12"), Some(12));
        assert_eq!(participant_number("pilot"), None);
        assert_eq!(check_participant("P-3"), Ok(3));
        assert!(check_participant("../P1").is_err());
        assert!(check_participant("alice").is_err());
    }

    #[test]
    fn trial_seeds_differ() {
        let s: std::collections::BTreeSet<u64> = (1..=6).flat_map(|n| (1..=9).map(move |t| trial_seed(0, n, t))).collect();
        assert_eq!(s.len(), 54);
    }
}
