//! The world of a parametric bootstrap: the log a fitted bench would have recorded.
//!
//! `pneu.identify(..., bootstrap=B)` asks how its estimator scatters and how far it is biased
//! on this very log. It replays the log on the fitted bench (the same commands, load and
//! segment resets, [`super::replay::Replayer::synthetic`]), adds fresh sensor noise, fits each
//! such log again and reads the intervals off the spread of the refits.
//!
//! A replay restarts every segment from the log's measured states, so its simulated signals
//! jump at each reset by the error the segment accumulated. A real log has no such jumps, and
//! a refit's reset (a centred mean and a line fit over `±w` samples) must not straddle one.
//! [`join_segments`] therefore moves each jump `w` samples earlier: the `w` samples before a
//! reset take the new segment's own trajectory, extrapolated back by the quadratic through
//! its first three samples, and are marked invalid, so that neither the replay's comparison
//! nor the friction force balance's filter windows (which need every sample valid) read
//! across a jump. The refits lose those samples (2 of every 100 at the default 0.2 s segment
//! and ±4 ms window), so their spread is, if anything, a little wider than the real log's.

/// The first sample of every free-running segment after the first: where `segments` (one
/// id per sample, [`super::replay::Replayer::segments`]) changes.
pub fn segment_starts(segments: &[u32]) -> Vec<usize> {
    segments.windows(2).enumerate().filter(|(_, w)| w[0] != w[1]).map(|(k, _)| k + 1).collect()
}

/// The value `j` samples before `k` on the quadratic through `y[k]`, `y[k+1]`, `y[k+2]`
/// (Lagrange; the line through two samples, or the sample itself, when fewer lie in `k..end`).
fn back(y: &[f64], k: usize, end: usize, j: usize) -> f64 {
    let t = -(j as f64);
    match end.saturating_sub(k) {
        0 | 1 => y[k],
        2 => y[k] + t * (y[k + 1] - y[k]),
        _ => {
            let (a, b, c) = (y[k], y[k + 1], y[k + 2]);
            a * (t - 1.0) * (t - 2.0) / 2.0 - b * t * (t - 2.0) + c * t * (t - 1.0) / 2.0
        }
    }
}

/// Moves each segment's jump `w` samples before its start (see the module): for every start
/// `k` in `starts`, the samples `k-w .. k-1` of every column take the quadratic
/// back-extrapolation of the samples `k, k+1, k+2` (those before the next start), and are
/// marked invalid in `valid`.
pub fn join_segments(columns: &mut [Vec<f64>], valid: &mut [bool], starts: &[usize], w: usize) {
    let n = valid.len();
    for (i, &k) in starts.iter().enumerate() {
        let end = starts.get(i + 1).copied().unwrap_or(n).min(n);
        for j in 1..=w.min(k) {
            for col in columns.iter_mut() {
                col[k - j] = back(col, k, end, j);
            }
            valid[k - j] = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_are_where_the_segment_changes() {
        assert_eq!(segment_starts(&[0, 0, 0, 1, 1, 2, 2, 2]), vec![3, 5]);
        assert!(segment_starts(&[0, 0]).is_empty() && segment_starts(&[]).is_empty());
    }

    #[test]
    fn a_jump_moves_before_the_window_and_the_join_is_the_new_segments_quadratic() {
        // two quadratics, the second offset by a jump at its start (sample 10)
        let q = |k: usize| 0.5 + 0.1 * k as f64 - 0.003 * (k * k) as f64;
        let mut col: Vec<f64> = (0..20).map(|k| if k < 10 { q(k) } else { q(k) + 7.0 }).collect();
        let mut valid = vec![true; 20];
        join_segments(std::slice::from_mut(&mut col), &mut valid, &[10], 2);
        // samples 8 and 9 continue the second segment exactly (a quadratic is extrapolated
        // without error), and are invalid; the first segment is untouched
        for k in 8..10 {
            assert!((col[k] - (q(k) + 7.0)).abs() < 1e-12, "{k}: {}", col[k]);
            assert!(!valid[k]);
        }
        assert!((0..8).all(|k| col[k] == q(k) && valid[k]));
        assert!((10..20).all(|k| valid[k]));
    }

    #[test]
    fn short_segments_and_early_starts_stay_in_bounds() {
        let mut col = vec![1.0, 2.0, 3.0, 10.0, 20.0];
        let mut valid = vec![true; 5];
        // a start at 1 (only one sample before it), then segments of two samples: a line
        join_segments(std::slice::from_mut(&mut col), &mut valid, &[1, 3], 2);
        assert_eq!(col[0], 1.0, "on the line through samples 1 and 2 (2, 3)");
        assert_eq!(&col[1..], &[-10.0, 0.0, 10.0, 20.0][..], "samples 1, 2 on the line of 3, 4");
        assert_eq!(valid, vec![false, false, false, true, true]);
    }
}
