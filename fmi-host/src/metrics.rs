//! The step-response metrics of `cosim/metrics.py`, computed as the loop
//! runs, one sample at a time, without keeping the record. The Python
//! definitions are the specification; this follows them sample for sample
//! (the same windows, selected by the same float comparisons on
//! `t_k = k·h`), with compensated sums for the means and Welford's update
//! for the standard deviations. `tests/test_native_metrics.py` compares
//! both on every scenario.

/// A compensated sum (Neumaier).
#[derive(Debug, Clone, Copy, Default)]
struct Sum {
    sum: f64,
    comp: f64,
}

impl Sum {
    fn push(&mut self, x: f64) {
        let t = self.sum + x;
        self.comp += if self.sum.abs() >= x.abs() {
            (self.sum - t) + x
        } else {
            (x - t) + self.sum
        };
        self.sum = t;
    }

    fn get(&self) -> f64 {
        self.sum + self.comp
    }
}

/// A running mean.
#[derive(Debug, Clone, Copy, Default)]
struct Mean {
    sum: Sum,
    n: u64,
}

impl Mean {
    fn push(&mut self, x: f64) {
        self.sum.push(x);
        self.n += 1;
    }

    fn get(&self) -> f64 {
        self.sum.get() / self.n as f64
    }
}

/// A running population standard deviation (numpy's `std`, ddof = 0): the
/// first two moments about the window's first sample `c`, summed with
/// compensation. `x − c` is exact for samples within a factor 2 of `c`, so
/// a nearly constant signal keeps its small spread (Welford's update lost
/// seven digits of a 4e-11 A spread of u).
#[derive(Debug, Clone, Copy, Default)]
struct Std {
    c: f64,
    s1: Sum,
    s2: Sum,
    n: u64,
}

impl Std {
    fn push(&mut self, x: f64) {
        if self.n == 0 {
            self.c = x;
        }
        let dx = x - self.c;
        self.s1.push(dx);
        self.s2.push(dx * dx);
        self.n += 1;
    }

    /// NaN without samples, as numpy's std of an empty array.
    fn get(&self) -> f64 {
        let n = self.n as f64;
        let m1 = self.s1.get() / n;
        (self.s2.get() / n - m1 * m1).max(0.0).sqrt()
    }
}

/// Minimum and maximum (NaN-free input: the loop checks every sample).
#[derive(Debug, Clone, Copy)]
struct Range {
    min: f64,
    max: f64,
}

impl Default for Range {
    fn default() -> Self {
        Range {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Range {
    fn push(&mut self, x: f64) {
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }
}

/// The metrics of `cosim.metrics.compute`, in its units (SI, fractions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    pub u_std: f64,
    pub ts5: f64,
    pub settled: bool,
    pub overshoot: f64,
    pub sse: f64,
    pub y_swing: f64,
    pub v_ripple: f64,
    pub p1_min: f64,
    pub p1_max: f64,
    pub p2_min: f64,
    pub p2_max: f64,
    pub p_min_50ms: f64,
    pub p_max_50ms: f64,
}

impl Metrics {
    /// `(name, value)` in the order and with the names of `cosim.metrics.compute`
    /// (`settled` as 0 or 1).
    pub fn named(&self) -> [(&'static str, f64); 13] {
        [
            ("u_std", self.u_std),
            ("ts5", self.ts5),
            ("settled", f64::from(u8::from(self.settled))),
            ("overshoot", self.overshoot),
            ("sse", self.sse),
            ("y_swing", self.y_swing),
            ("v_ripple", self.v_ripple),
            ("P1_min", self.p1_min),
            ("P1_max", self.p1_max),
            ("P2_min", self.p2_min),
            ("P2_max", self.p2_max),
            ("P_min_50ms", self.p_min_50ms),
            ("P_max_50ms", self.p_max_50ms),
        ]
    }
}

/// The first k in 0..=n with `k·h >= threshold` (n + 1 if none), exactly
/// as the comparison on every sample would find it.
fn first_at(h: f64, n: u64, threshold: f64) -> u64 {
    let guess = (threshold / h).max(0.0).min(n as f64 + 1.0) as u64;
    let mut k = guess.saturating_sub(2);
    while k <= n && (k as f64 * h) < threshold {
        k += 1;
    }
    while k > 0 && ((k - 1) as f64 * h) >= threshold {
        k -= 1;
    }
    k
}

/// The metrics of a run of `n` steps of `h` (samples k = 0..=n), fed one
/// sample at a time with [`Accumulator::push`].
#[derive(Debug, Clone)]
pub struct Accumulator {
    h: f64,
    n: u64,
    y_ref: f64,
    d: f64,
    /// The first sample of each window: the first k whose `t_k = k·h`
    /// passes the Python expression's `t >= threshold`.
    k_last_half: u64,
    k_last_second: u64,
    k_ripple: u64,
    k_50ms: u64,
    /// The last sample index outside the 5 % band.
    last_outside: Option<u64>,
    y: Range,
    y_tail: Range,
    y_tail_mean: Mean,
    ripple: Std,
    u_tail: Std,
    p1: Range,
    p2: Range,
    p_50ms: Range,
    samples: u64,
}

impl Accumulator {
    /// For a run of `n` communication steps of `h` (its samples at t_k = k·h,
    /// k = 0..=n) with the reference `y_ref` and the perturbation `d`.
    pub fn new(h: f64, n: u64, y_ref: f64, d: f64) -> Accumulator {
        let t_end = n as f64 * h; // t[-1] of np.arange(n + 1) * h
        Accumulator {
            h,
            n,
            y_ref,
            d,
            k_last_half: first_at(h, n, t_end - 0.5 - 1e-12),
            k_last_second: first_at(h, n, t_end - 1.0 - 1e-12),
            k_ripple: first_at(h, n, 1.0 - 1e-12),
            k_50ms: first_at(h, n, 0.05 - 1e-12),
            last_outside: None,
            y: Range::default(),
            y_tail: Range::default(),
            y_tail_mean: Mean::default(),
            ripple: Std::default(),
            u_tail: Std::default(),
            p1: Range::default(),
            p2: Range::default(),
            p_50ms: Range::default(),
            samples: 0,
        }
    }

    /// The sample k (the next one) of y, v, P1, P2, u.
    pub fn push(&mut self, y: f64, v: f64, p1: f64, p2: f64, u: f64) {
        let k = self.samples;
        self.samples += 1;
        if (y - self.y_ref).abs() > 0.05 * self.y_ref.abs() {
            self.last_outside = Some(k);
        }
        self.y.push(y);
        if k >= self.k_last_half {
            self.y_tail.push(y);
            self.y_tail_mean.push(y);
        }
        if k >= self.k_ripple {
            self.ripple.push(v + self.d);
        }
        if k >= self.k_last_second {
            self.u_tail.push(u);
        }
        self.p1.push(p1);
        self.p2.push(p2);
        if k >= self.k_50ms {
            self.p_50ms.push(p1);
            self.p_50ms.push(p2);
        }
    }

    /// The metrics; all `n + 1` samples must have been pushed.
    pub fn finish(&self) -> Metrics {
        debug_assert_eq!(self.samples, self.n + 1);
        let (ts5, settled) = match self.last_outside {
            None => (0.0, true),
            Some(k) => (k as f64 * self.h, k != self.samples - 1),
        };
        let ripple = if self.ripple.n > 0 {
            self.ripple.get()
        } else {
            f64::NAN
        };
        let (p_lo, p_hi) = if self.p_50ms.min <= self.p_50ms.max {
            (self.p_50ms.min, self.p_50ms.max)
        } else {
            (f64::NAN, f64::NAN)
        };
        Metrics {
            u_std: self.u_tail.get(),
            ts5,
            settled,
            overshoot: (self.y.max - self.y_ref) / self.y_ref,
            sse: (self.y_ref - self.y_tail_mean.get()) / self.y_ref,
            y_swing: self.y_tail.max - self.y_tail.min,
            v_ripple: ripple,
            p1_min: self.p1.min,
            p1_max: self.p1.max,
            p2_min: self.p2.min,
            p2_max: self.p2.max,
            p_min_50ms: p_lo,
            p_max_50ms: p_hi,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-computed values of a five-sample run (h = 0.5 s, t = 0 … 2 s).
    #[test]
    fn five_samples() {
        let mut a = Accumulator::new(0.5, 4, 1.0, 0.5);
        for (y, v, u) in [
            (0.0, 0.0, 1.0),
            (1.2, 1.0, 3.0),
            (1.0, 0.5, -1.0),
            (0.96, -0.5, 1.0),
            (1.04, 0.0, 3.0),
        ] {
            a.push(y, v, 10.0 * y, -y, u);
        }
        let m = a.finish();
        assert_eq!((m.ts5, m.settled), (0.5, true));
        assert!((m.overshoot - 0.2).abs() < 1e-15);
        // The last 0.5 s: t = 1.5 and 2.0.
        assert!((m.sse - 0.0).abs() < 1e-15, "{}", m.sse);
        assert!((m.y_swing - 0.08).abs() < 1e-15);
        // v + d over t >= 1 s: 1.0, 0.0, 0.5: std sqrt(1/6).
        assert!((m.v_ripple - (1.0f64 / 6.0).sqrt()).abs() < 1e-15);
        // u over t >= 1 s: -1, 1, 3: std sqrt(8/3).
        assert!((m.u_std - (8.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(
            (m.p1_min, m.p1_max, m.p2_min, m.p2_max),
            (0.0, 12.0, -1.2, 0.0)
        );
        assert_eq!((m.p_min_50ms, m.p_max_50ms), (-1.2, 12.0));
    }

    /// The window starts equal the first sample passing the comparison.
    #[test]
    fn window_starts() {
        for (h, n) in [
            (1e-5, 300_000u64),
            (1e-3, 3000),
            (2e-3, 1500),
            (0.3, 7),
            (1e-4, 4),
        ] {
            for thr in [
                -1.0,
                0.05 - 1e-12,
                1.0 - 1e-12,
                n as f64 * h - 0.5 - 1e-12,
                1e9,
            ] {
                let want = (0..=n).find(|&k| k as f64 * h >= thr).unwrap_or(n + 1);
                assert_eq!(first_at(h, n, thr), want, "h {h}, n {n}, threshold {thr}");
            }
        }
    }

    /// A run that ends outside the band: Ts5 is the last sample's time.
    #[test]
    fn not_settled() {
        let mut a = Accumulator::new(0.1, 2, 1.0, 0.0);
        for y in [0.0, 1.0, 0.5] {
            a.push(y, 0.0, 0.0, 0.0, 0.0);
        }
        let m = a.finish();
        assert_eq!((m.ts5, m.settled), (0.2, false));
        assert!(m.v_ripple.is_nan());
    }
}
