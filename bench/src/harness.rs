//! The timing harness: repeated runs, median with the spread (min, max).
//! Plain `std::time::Instant`; nothing here asserts a speed.

use std::time::Instant;

/// Median and spread of repeated measurements of one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub runs: usize,
}

impl Summary {
    /// The summary of `samples` (at least one).
    pub fn of(samples: &[f64]) -> Summary {
        assert!(!samples.is_empty(), "no samples");
        let mut s = samples.to_vec();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let median = if n % 2 == 1 {
            s[n / 2]
        } else {
            0.5 * (s[n / 2 - 1] + s[n / 2])
        };
        Summary {
            median,
            min: s[0],
            max: s[n - 1],
            runs: n,
        }
    }

    /// Every figure multiplied by `k` (unit conversion).
    pub fn scale(self, k: f64) -> Summary {
        Summary {
            median: self.median * k,
            min: self.min * k,
            max: self.max * k,
            runs: self.runs,
        }
    }

    /// `median [min – max]` with `prec` decimals.
    pub fn show(&self, prec: usize) -> String {
        format!(
            "{:.p$} [{:.p$}–{:.p$}]",
            self.median,
            self.min,
            self.max,
            p = prec
        )
    }
}

/// Runs `f` `warmup` times unmeasured, then `runs` times; `f` returns the
/// measured figure of one run.
pub fn sample(warmup: usize, runs: usize, mut f: impl FnMut() -> f64) -> Summary {
    for _ in 0..warmup {
        f();
    }
    let v: Vec<f64> = (0..runs).map(|_| f()).collect();
    Summary::of(&v)
}

/// Wall time of `iters` calls of `body(i)`, in ns per call.
#[inline(always)]
pub fn ns_per_iter(iters: u64, mut body: impl FnMut(u64)) -> f64 {
    let t0 = Instant::now();
    for i in 0..iters {
        body(i);
    }
    t0.elapsed().as_nanos() as f64 / iters as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_spread() {
        let s = Summary::of(&[3.0, 1.0, 2.0]);
        assert_eq!((s.median, s.min, s.max, s.runs), (2.0, 1.0, 3.0, 3));
        assert_eq!(Summary::of(&[4.0, 1.0, 2.0, 3.0]).median, 2.5);
        assert_eq!(s.scale(2.0).max, 6.0);
        assert_eq!(s.show(1), "2.0 [1.0–3.0]");
    }
}
