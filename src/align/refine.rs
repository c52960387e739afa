//! A minimum length for p/b/m after the grammar search, so a closure a frame or two off still
//! covers the recording's.
//!
//! The search places boundaries on a 10 ms frame grid, and a short stop (espeak-ng's last
//! 20–40 ms) often ends 10–20 ms before the recording's, so the lips open in the bake while the
//! recording is still closed. Each p, b or m shorter than [`MIN_CLOSURE_S`] is lengthened to
//! it, the added time taken after it ([`LEAD`] = 0) from the next phone, which keeps at least
//! half its length.
//!
//! Measured with `bash scripts/align_eval.sh` on espeak-ng speech and the human development
//! set (README, "From a WAV and its text"): the p/b/m check on espeak-ng rose from 79 % to
//! 95 % with the boundary figures unchanged or better, and stayed at 100 % on the human set.
//! Centred widening gave 92 % (80 ms: 96 %, but 88.5 % of boundaries within 50 ms); snapping
//! each p/b/m boundary to the steepest energy fall or rise within 30 ms gave 57 % alone and
//! lowered the widened figure to 88 %, so it is not used.

use super::AlignedPhone;

/// The shortest p, b or m left by [`widen_closures`], seconds.
pub(crate) const MIN_CLOSURE_S: f64 = 0.06;

/// The share of the added time put before the phone (the rest goes after it).
pub(crate) const LEAD: f64 = 0.0;

/// The shortest a neighbouring phone is left, seconds (and never less than half its length).
const MIN_NEIGHBOUR_S: f64 = 0.03;

fn is_bilabial(symbol: &str) -> bool {
    matches!(
        symbol.trim_end_matches(|c: char| c.is_ascii_digit()),
        "P" | "B" | "M"
    )
}

fn touching(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// Widens each p, b and m of `phones` (in time order) shorter than `min_s` to `min_s`, putting
/// `lead` of the added time before it. A phone right before or after it gives up time down to
/// half its length or [`MIN_NEIGHBOUR_S`], whichever is longer; a pause gives what it has; the
/// clip's edges (0 and `duration_s`) bound it.
pub(crate) fn widen_closures(phones: &mut [AlignedPhone], min_s: f64, lead: f64, duration_s: f64) {
    let keep = |p: &AlignedPhone| {
        let len = p.end_s - p.start_s;
        (0.5 * len).max(MIN_NEIGHBOUR_S).min(len)
    };
    for i in 0..phones.len() {
        let (start, end) = (phones[i].start_s, phones[i].end_s);
        if !is_bilabial(&phones[i].symbol) || end - start >= min_s {
            continue;
        }
        let want = min_s - (end - start);
        let floor = match i.checked_sub(1).map(|k| &phones[k]) {
            Some(p) if touching(p.end_s, start) => p.start_s + keep(p),
            Some(p) => p.end_s,
            None => 0.0,
        };
        let ceiling = match phones.get(i + 1) {
            Some(p) if touching(p.start_s, end) => p.end_s - keep(p),
            Some(p) => p.start_s,
            None => duration_s,
        };
        let new_start = (start - lead * want).max(floor).min(start);
        let new_end = (end + (1.0 - lead) * want).min(ceiling).max(end);
        if i > 0 && touching(phones[i - 1].end_s, start) {
            phones[i - 1].end_s = new_start;
        }
        if i + 1 < phones.len() && touching(phones[i + 1].start_s, end) {
            phones[i + 1].start_s = new_end;
        }
        phones[i].start_s = new_start;
        phones[i].end_s = new_end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phone(symbol: &str, start_s: f64, end_s: f64) -> AlignedPhone {
        AlignedPhone {
            symbol: symbol.into(),
            start_s,
            end_s,
            word: 0,
        }
    }

    fn spans(phones: &[AlignedPhone]) -> Vec<(f64, f64)> {
        phones
            .iter()
            .map(|p| ((p.start_s * 1e6).round() / 1e6, (p.end_s * 1e6).round() / 1e6))
            .collect()
    }

    #[test]
    fn a_short_closure_grows_to_the_minimum_and_its_neighbours_give_the_time() {
        let mut phones = vec![
            phone("AA1", 0.0, 0.2),
            phone("B", 0.2, 0.23),
            phone("IY1", 0.23, 0.4),
        ];
        widen_closures(&mut phones, 0.06, 0.5, 0.5);
        assert_eq!(spans(&phones), vec![(0.0, 0.185), (0.185, 0.245), (0.245, 0.4)]);
    }

    #[test]
    fn the_lead_splits_the_added_time() {
        let mut phones = vec![
            phone("AA1", 0.0, 0.2),
            phone("M", 0.2, 0.23),
            phone("IY1", 0.23, 0.4),
        ];
        widen_closures(&mut phones, 0.06, 0.0, 0.5);
        assert_eq!(spans(&phones), vec![(0.0, 0.2), (0.2, 0.26), (0.26, 0.4)]);
    }

    #[test]
    fn long_closures_and_other_phones_are_left_alone() {
        let mut phones = vec![
            phone("AA1", 0.0, 0.2),
            phone("P", 0.2, 0.28),
            phone("T", 0.28, 0.3),
            phone("IY1", 0.3, 0.4),
        ];
        let before = phones.clone();
        widen_closures(&mut phones, 0.06, 0.5, 0.5);
        assert_eq!(phones, before);
    }

    #[test]
    fn a_short_neighbour_keeps_its_floor_and_pauses_and_clip_edges_bound_the_closure() {
        // The T before keeps 30 ms; a pause of 5 ms after the B gives its 5 ms.
        let mut phones = vec![
            phone("T", 0.0, 0.04),
            phone("B", 0.04, 0.07),
            phone("IY1", 0.075, 0.3),
        ];
        widen_closures(&mut phones, 0.06, 0.5, 0.3);
        assert_eq!(spans(&phones), vec![(0.0, 0.03), (0.03, 0.075), (0.075, 0.3)]);
        // At the clip's start nothing comes before 0.
        let mut phones = vec![phone("M", 0.0, 0.03), phone("UW1", 0.03, 0.3)];
        widen_closures(&mut phones, 0.06, 0.5, 0.3);
        assert_eq!(spans(&phones), vec![(0.0, 0.045), (0.045, 0.3)]);
    }
}
