//! (a range, a predicate true on a prefix of it) ⇒ where the prefix ends, by bisection.

use std::ops::Range;

/// The first index of `range` where `holds` fails, `range.end` if it never does; `holds`
/// must hold on a prefix of the range and fail after it (as `slice::partition_point`,
/// without a slice).
pub fn partition_point(range: Range<usize>, holds: impl Fn(usize) -> bool) -> usize {
    let (mut lo, mut hi) = (range.start, range.end);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if holds(mid) { lo = mid + 1 } else { hi = mid }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_point_is_where_a_slice_would_put_it() {
        let values = [1, 3, 3, 5, 8, 13];
        for limit in 0..15 {
            for start in 0..=values.len() {
                let expected = start + values[start..].partition_point(|&v| v < limit);
                assert_eq!(partition_point(start..values.len(), |k| values[k] < limit), expected, "{limit}, {start}");
            }
        }
        assert_eq!(partition_point(4..4, |_| true), 4, "an empty range");
    }
}
