//! Repeated measurements summed up: the median, the range, and the median's 95 % interval
//! that decides when a point has frames enough (`SETTLED`) and what the gates compare.

/// Median, range and the median's 95 % interval of repeated measurements, in milliseconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    /// The median's 95 % confidence interval from the order statistics: ranks
    /// n/2 - 1.96 sqrt(n)/2 and 1 + n/2 + 1.96 sqrt(n)/2, rounded (the binomial's, with no
    /// assumption on how the times are distributed, and none of a bootstrap's randomness);
    /// the range itself below 6 measurements.
    pub low: f64,
    pub high: f64,
}

impl Timing {
    pub fn of(values: &[f64]) -> Option<Timing> {
        if values.is_empty() {
            return None;
        }
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median =
            if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) };
        let half = 0.98 * (n as f64).sqrt();
        // Rounded, not widened: the floor and ceiling cover 98 % at 30 frames.
        let lower = ((n as f64 / 2.0 - half).round().max(1.0) as usize).min(n);
        let upper = ((1.0 + n as f64 / 2.0 + half).round().max(1.0) as usize).min(n);
        Some(Timing {
            median,
            min: sorted[0],
            max: sorted[n - 1],
            low: sorted[lower - 1],
            high: sorted[upper - 1],
        })
    }

    /// One measurement: a median without a spread.
    pub fn single(ms: f64) -> Timing {
        Timing { median: ms, min: ms, max: ms, low: ms, high: ms }
    }

    /// The interval's half-width over the median.
    pub fn relative_half_width(&self) -> f64 {
        if self.median > 0.0 {
            0.5 * (self.high - self.low) / self.median
        } else {
            0.0
        }
    }

    /// Whether the median is known to within `SETTLED` (its interval's half-width).
    pub fn settled(&self) -> bool {
        self.relative_half_width() <= SETTLED
    }

    /// The range over the median: (max - min) / median.
    pub fn spread(&self) -> f64 {
        if self.median > 0.0 {
            (self.max - self.min) / self.median
        } else {
            0.0
        }
    }

    /// Whether the median is not known to within `SETTLED` (its interval is wider): it is
    /// then not to be trusted (flagged in the table and the plot). (The range is not the
    /// test: it only widens as frames are added, one stalled frame being enough.)
    pub fn noisy(&self) -> bool {
        !self.settled()
    }
}

/// A point's frames go on (past `BenchSpec::frames`, within `BenchSpec::max_seconds`) until
/// its median's interval is within this share of it.
pub const SETTLED: f64 = 0.05;
/// Fewer timed frames than this, or fewer warm-up frames than `MIN_WARMUP`, earn a warning.
pub const MIN_FRAMES: usize = 5;
/// See `MIN_FRAMES`.
pub const MIN_WARMUP: usize = 1;

#[cfg(test)]
mod tests {
    use super::*;

    /// The median's interval holds the distribution's median in about 95 % of samples (a
    /// rank one off either way, or the range's ends, would cover 90 % or 100 %), and its
    /// ranks are the tables' (40 and 61 of 100).
    #[test]
    fn the_medians_interval_covers_the_median_95_percent_of_the_time() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [30usize, 100] {
            let trials = 4000;
            let covered = (0..trials)
                .filter(|_| {
                    // Skewed like frame times: a floor and a long tail; median 1 + ln 2.
                    let times: Vec<f64> = (0..n).map(|_| 1.0 - (1.0 - uniform()).ln()).collect();
                    let t = Timing::of(&times).unwrap();
                    t.low <= 1.0 + std::f64::consts::LN_2 && std::f64::consts::LN_2 + 1.0 <= t.high
                })
                .count();
            let share = covered as f64 / trials as f64;
            assert!((0.935..0.975).contains(&share), "n = {n}: {share}");
        }
        let ranks: Vec<f64> = (1..=100).map(f64::from).collect();
        let t = Timing::of(&ranks).unwrap();
        assert_eq!((t.low, t.high, t.median), (40.0, 61.0, 50.5));
        assert!(!Timing::of(&[1.0, 1.2, 0.9, 1.1, 1.0]).unwrap().settled());
        assert!(Timing::of(&[1.0; 8]).unwrap().settled());
    }
}
