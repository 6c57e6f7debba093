//! An explicit Dormand–Prince 5(4) integrator (Dormand & Prince 1980, with the
//! step-size control of Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4 and
//! their DOPRI5 code): FSAL, PI step-size control, mixed absolute/relative
//! error norm with a nominal value per component, no heap allocation.
//!
//! [`Dopri5::integrate`] lands exactly on the end of the interval (the last
//! step is clipped, never overshoots) and keeps its step-size guess, PI memory
//! and FSAL derivative across calls; [`Dopri5::save`]/[`Dopri5::load`] carry
//! all of it, so restore-and-continue is bit-identical.

use fmi_layer::{Reader, Writer, math};
use nalgebra::SVector;

// Butcher tableau of DOPRI5(4).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// b5 − b4 (the error estimate's weights).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// Step-size control (DOPRI5 defaults).
const SAFE: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// Largest step growth per step (1/FAC2 = 10 in DOPRI5).
const FACC2: f64 = 0.1;
/// Largest step reduction per step (1/FAC1 = 5 in DOPRI5).
const FACC1: f64 = 5.0;
/// Reduction after a trial that left the domain or was non-finite.
const INVALID_SHRINK: f64 = 0.25;
/// Floor of the PI memory `facold`.
const FACOLD_MIN: f64 = 1e-4;
/// Below this error an accepted step never asks for a smaller step while
/// `facold ≥ FACOLD_MIN`: err^EXPO1 / FACOLD_MIN^BETA / SAFE < 0.97 < 1.
const ERR_KEEPS_GUESS: f64 = 0.05;

/// `err^EXPO1 / facold^BETA`, the PI controller's quotient (Hairer's DOPRI5),
/// as `exp(EXPO1·ln err − BETA·ln facold)`: two `ln` and one `exp` of
/// `fmi_layer::math` cost about 190 instructions, two of its `pow` about 530
/// (the system's: 250), which made the plant's doStep at h = 1e-3 s 10 %
/// dearer (docs/libm.md). The step size needs no last-bit accuracy of the
/// quotient (it is scaled by SAFE and clamped); the two forms differ by the
/// rounding of the exponent, relative 3e-15 at most for err ≥ 1e-30.
/// `err = 0` gives 0, as the powers do.
#[inline]
fn pi_quotient(err: f64, facold: f64) -> f64 {
    math::exp(EXPO1 * math::ln(err) - BETA * math::ln(facold))
}

/// `err^EXPO1` in the same form as [`pi_quotient`].
#[inline]
fn err_factor(err: f64) -> f64 {
    math::exp(EXPO1 * math::ln(err))
}

/// A step within this fraction of the remaining interval is stretched to it,
/// so no sliver step is left over.
const STRETCH: f64 = 1.01;

/// One Dormand–Prince step of size `h` from `(t, x)` with `k1 = f(t, x)`.
/// Returns the 5th-order solution, its derivative `k7 = f(t + h, x5)` (FSAL)
/// and the local error estimate `x5 − x4`. Public for order tests.
#[inline]
pub fn dp5_step<const N: usize, F>(
    f: &mut F,
    t: f64,
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    h: f64,
) -> (SVector<f64, N>, SVector<f64, N>, SVector<f64, N>)
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let k2 = f(t + C2 * h, &(x + k1 * (h * A21)));
    let k3 = f(t + C3 * h, &(x + (k1 * A31 + k2 * A32) * h));
    let k4 = f(t + C4 * h, &(x + (k1 * A41 + k2 * A42 + k3 * A43) * h));
    let k5 = f(
        t + C5 * h,
        &(x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
    );
    let k6 = f(
        t + h,
        &(x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
    );
    let x5 = x + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
    let k7 = f(t + h, &x5);
    let err = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    (x5, k7, err)
}

/// Cumulative solver statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
/// (Counts saturate: a loaded FMU state may hold any count.)
pub struct Stats {
    /// Accepted internal steps.
    pub accepted: u64,
    /// Rejected trials (error too large, non-finite, or out of the domain).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs: u64,
}

/// Why [`Dopri5::integrate`] stopped before the end of the interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Failure {
    /// Trials kept leaving the domain (`inside` returned false) until the step
    /// fell below the minimum: the trajectory leaves the domain at about `t`.
    Domain { t: f64, x_bad_t: f64 },
    /// Trials kept producing non-finite values until the step fell below the
    /// minimum.
    NonFinite { t: f64 },
    /// The error test kept failing until the step fell below the minimum.
    StepUnderflow { t: f64, h: f64 },
    /// The starting state or derivative is not finite or not in the domain.
    BadStart { t: f64 },
    /// One call needed more than its budget of trial steps (see
    /// [`work_budget`]): the input drives the model where steps crawl.
    WorkLimit { t: f64, trials: u64 },
}

/// The most trial steps one `integrate` call over `span` seconds may take:
/// 100 000, plus one per 0.1 µs of span. Normal operation, even stalled
/// against a stroke end with the valve open, averages steps of microseconds;
/// an average below 0.1 µs means the call would run for minutes.
pub fn work_budget(span: f64) -> u64 {
    WORK_BUDGET_BASE + (span / 1e-7).min(1e12) as u64
}

/// The constant part of [`work_budget`], its least value.
const WORK_BUDGET_BASE: u64 = 100_000;

/// The budget of a call over `span`, if `trials` exceed it (out of line,
/// so that the budget is not worked out at every call).
#[cold]
#[inline(never)]
fn over_budget(trials: u64, span: f64) -> Option<u64> {
    let budget = work_budget(span);
    (trials > budget).then_some(budget)
}

impl Failure {
    /// The last good time (where the state was left).
    pub fn t(&self) -> f64 {
        match *self {
            Failure::Domain { t, .. }
            | Failure::NonFinite { t }
            | Failure::StepUnderflow { t, .. }
            | Failure::BadStart { t }
            | Failure::WorkLimit { t, .. } => t,
        }
    }
}

/// Adaptive Dormand–Prince 5(4) on `SVector<f64, N>`.
///
/// Error test per trial: `sqrt(mean((e_i / sc_i)²)) ≤ 1` with
/// `sc_i = atol·nominal_i + rtol·max(|x_i|, |x_new_i|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5<const N: usize> {
    pub rtol: f64,
    /// Absolute tolerance, in units of each component's `nominal` value.
    pub atol: f64,
    /// Largest internal step [s].
    pub max_step: f64,
    /// Nominal magnitude of each component (scales `atol`).
    pub nominal: SVector<f64, N>,
    /// Step-size guess for the next step (0 = not yet chosen).
    h: f64,
    /// PI controller memory (previous accepted error, ≥ 1e-4).
    facold: f64,
    /// Whether the last trial was rejected (no growth right after).
    reject_last: bool,
    /// FSAL derivative at the current point, if still valid.
    k1: SVector<f64, N>,
    k1_valid: bool,
    /// Whether the state passed to the last call is known finite and in
    /// the domain: it ended there on an accepted step (or passed the start's
    /// test), and neither it nor the domain changed since (not saved: a
    /// loaded integrator tests its first start again).
    x_good: bool,
    pub stats: Stats,
}

impl<const N: usize> Dopri5<N> {
    pub fn new(rtol: f64, atol: f64, max_step: f64, nominal: SVector<f64, N>) -> Self {
        Dopri5 {
            rtol,
            atol,
            max_step,
            nominal,
            h: 0.0,
            facold: 1e-4,
            reject_last: false,
            k1: SVector::zeros(),
            k1_valid: false,
            x_good: false,
            stats: Stats::default(),
        }
    }

    /// Forgets the step guess, the PI memory, the FSAL derivative and the
    /// statistics (a fresh start).
    pub fn reset(&mut self) {
        self.h = 0.0;
        self.facold = 1e-4;
        self.reject_last = false;
        self.k1 = SVector::zeros();
        self.k1_valid = false;
        self.x_good = false;
        self.stats = Stats::default();
    }

    /// Marks the stored derivative stale and the state untested: call it
    /// whenever the state or the domain (`inside`) changed since the last
    /// call.
    pub fn invalidate(&mut self) {
        self.k1_valid = false;
        self.x_good = false;
    }

    /// Marks the stored derivative stale: call it whenever the right-hand
    /// side's inputs changed since the last call (the state and the domain
    /// did not; else [`Dopri5::invalidate`]).
    pub fn inputs_changed(&mut self) {
        self.k1_valid = false;
    }

    /// The current step-size guess [s] (0 before the first step).
    pub fn step_guess(&self) -> f64 {
        self.h
    }

    #[inline]
    fn err_norm(&self, x: &SVector<f64, N>, xn: &SVector<f64, N>, e: &SVector<f64, N>) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            // max(|x_i|, |xn_i|) by one comparison: `x` is finite, and a
            // trial with a non-finite `xn` is rejected whatever its norm.
            let (a, b) = (x[i].abs(), xn[i].abs());
            let sc = self.atol * self.nominal[i] + self.rtol * if b > a { b } else { a };
            let r = e[i] / sc;
            s += r * r;
        }
        (s / N as f64).sqrt()
    }

    /// Initial step (Hairer–Nørsett–Wanner, II.4, algorithm HINIT).
    fn initial_step<F>(
        &mut self,
        f: &mut F,
        t: f64,
        x: &SVector<f64, N>,
        k1: &SVector<f64, N>,
    ) -> f64
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..N {
            let sc = self.atol * self.nominal[i] + self.rtol * x[i].abs();
            dnf += (k1[i] / sc).powi(2);
            dny += (x[i] / sc).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(self.max_step);
        let x1 = x + k1 * h;
        let f1 = f(t + h, &x1);
        self.stats.rhs = self.stats.rhs.saturating_add(1);
        let mut der2 = 0.0;
        for i in 0..N {
            let sc = self.atol * self.nominal[i] + self.rtol * x[i].abs();
            der2 += ((f1[i] - k1[i]) / sc).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.max(dnf.sqrt());
        let h1 = if !(der12 > 1e-15) {
            (h * 1e-3).max(1e-6)
        } else {
            math::pow(0.01 / der12, 0.2)
        };
        let h = (100.0 * h).min(h1).min(self.max_step);
        if h.is_finite() && h > 0.0 { h } else { 1e-6 }
    }

    /// Integrates `ẋ = f(t, x)` from `t0` to exactly `t1`, in place.
    ///
    /// `inside(x)` says whether a state is in the model's domain; a trial
    /// ending outside it, or with any non-finite value, is rejected and the
    /// step shrunk. If the step falls below `1e-12·max(1, |t|)` the call stops
    /// and returns where it stopped; `x` then holds the state at that
    /// (good, finite, inside) point.
    pub fn integrate<F, D>(
        &mut self,
        mut f: F,
        inside: D,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
    ) -> Result<(), Failure>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
        D: Fn(&SVector<f64, N>) -> bool,
    {
        if !(t1 > t0) {
            return Ok(());
        }
        // Every x_i finite by one comparison (as for the trials below),
        // unless the last call left x there.
        if !self.x_good {
            if x.iter().fold(0.0, |z, &v| z + v * 0.0) != 0.0 || !inside(x) {
                return Err(Failure::BadStart { t: t0 });
            }
            self.x_good = true;
        }
        if !self.k1_valid {
            self.k1 = f(t0, x);
            self.stats.rhs = self.stats.rhs.saturating_add(1);
            if !self.k1.iter().all(|v| v.is_finite()) {
                return Err(Failure::BadStart { t: t0 });
            }
            self.k1_valid = true;
        }
        if !(self.h > 0.0) {
            let k1 = self.k1;
            self.h = self.initial_step(&mut f, t0, x, &k1);
        }
        let mut t = t0;
        let mut trials = 0u64;
        loop {
            let remaining = t1 - t;
            if !(remaining > 0.0) {
                return Ok(());
            }
            trials += 1;
            // The budget is at least its constant part: it is worked out
            // only past that (rarely, out of line), not at every call.
            if trials > WORK_BUDGET_BASE {
                if let Some(budget) = over_budget(trials, t1 - t0) {
                    return Err(Failure::WorkLimit { t, trials: budget });
                }
            }
            // min and max by comparison: h, max_step and t are finite here.
            let h_ctrl = if self.max_step < self.h {
                self.max_step
            } else {
                self.h
            };
            let last = remaining <= h_ctrl
                || (remaining <= STRETCH * h_ctrl && remaining <= self.max_step);
            let h = if last { remaining } else { h_ctrl };
            let h_min = 1e-12 * if t.abs() > 1.0 { t.abs() } else { 1.0 };
            if !last && h < h_min {
                // The solution runs into a singularity (e.g. a chamber volume
                // going to 0): steps would shrink forever.
                return Err(Failure::StepUnderflow { t, h });
            }

            let (xn, k7, e) = dp5_step(&mut f, t, x, &self.k1, h);
            self.stats.rhs = self.stats.rhs.saturating_add(6);
            let err = self.err_norm(x, &xn, &e);

            // Whether err and every xn_i are finite, by one comparison:
            // v·0 is ±0 for a finite v and NaN for an infinite or NaN one, so
            // the sum is 0 exactly when all are finite (cheaper than a test
            // of the bits of each).
            let finite = xn.iter().fold(err * 0.0, |z, &v| z + v * 0.0) == 0.0;
            let ok_domain = finite && inside(&xn);
            if !ok_domain {
                self.stats.rejected = self.stats.rejected.saturating_add(1);
                self.reject_last = true;
                self.h = h * INVALID_SHRINK;
                if self.h < h_min {
                    return Err(if finite {
                        Failure::Domain { t, x_bad_t: t + h }
                    } else {
                        Failure::NonFinite { t }
                    });
                }
                continue;
            }

            if err <= 1.0 {
                // Accepted.
                let clipped = last && h < h_ctrl;
                // A clipped step only updates the controller if hnew < h,
                // i.e. fac > 1; with err < ERR_KEEPS_GUESS and facold ≥ 1e-4,
                // fac < 1 (see `keeps_guess_bound`), so the update, and its
                // logarithms, would do nothing: skipping it is exact.
                if !(clipped && err < ERR_KEEPS_GUESS && self.facold >= FACOLD_MIN) {
                    let fac = (pi_quotient(err, self.facold) / SAFE).clamp(FACC2, FACC1);
                    let mut hnew = (h / fac).min(self.max_step);
                    if self.reject_last {
                        hnew = hnew.min(h);
                    }
                    if clipped {
                        // A clipped step says little about the step the error
                        // allows: keep the unclipped guess unless it must shrink.
                        if hnew < h {
                            self.h = hnew;
                            self.facold = err.max(FACOLD_MIN);
                        }
                    } else {
                        self.h = hnew;
                        self.facold = err.max(FACOLD_MIN);
                    }
                }
                self.stats.accepted = self.stats.accepted.saturating_add(1);
                self.reject_last = false;
                *x = xn;
                self.k1 = k7;
                if last {
                    return Ok(());
                }
                t += h;
            } else {
                // Rejected: shrink, no growth on the next success.
                let fac11 = err_factor(err);
                self.stats.rejected = self.stats.rejected.saturating_add(1);
                self.reject_last = true;
                self.h = h / (fac11 / SAFE).min(FACC1);
                if self.h < h_min {
                    return Err(Failure::StepUnderflow { t, h: self.h });
                }
            }
        }
    }

    /// Writes the controller state, the FSAL derivative and the statistics
    /// (not the tolerances, which the owner saves as its parameters).
    pub fn save(&self, w: &mut Writer) {
        w.f64(self.h);
        w.f64(self.facold);
        w.bool(self.reject_last);
        w.bool(self.k1_valid);
        w.f64s(self.k1.as_slice());
        w.u64(self.stats.accepted);
        w.u64(self.stats.rejected);
        w.u64(self.stats.rhs);
    }

    /// Reads what [`Dopri5::save`] wrote.
    pub fn load(&mut self, r: &mut Reader) -> Result<(), String> {
        let h = r.f64()?;
        let facold = r.f64()?;
        let reject_last = r.bool()?;
        let k1_valid = r.bool()?;
        let k1: [f64; N] = r.f64s()?;
        let accepted = r.u64()?;
        let rejected = r.u64()?;
        let rhs = r.u64()?;
        if !(h.is_finite() && h >= 0.0) {
            return Err(format!("solver step guess {h} is not a finite value >= 0"));
        }
        if !(facold.is_finite() && facold > 0.0) {
            return Err(format!("solver PI memory {facold} is not finite and > 0"));
        }
        if !k1.iter().all(|v| v.is_finite()) {
            return Err("solver FSAL derivative is not finite".to_string());
        }
        self.h = h;
        self.facold = facold;
        self.reject_last = reject_last;
        self.k1_valid = k1_valid;
        self.x_good = false;
        self.k1 = SVector::from(k1);
        self.stats = Stats {
            accepted,
            rejected,
            rhs,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Found by the fuzz target state-plant: a loaded FMU state may hold
    /// counts near u64::MAX, and the next step overflowed them (a panic in
    /// a build with overflow checks, a wrap to 0 without). They saturate.
    #[test]
    fn statistics_saturate() {
        let mut s = Dopri5::<1>::new(1e-6, 1e-9, 1e-3, SVector::from([1.0]));
        s.stats = Stats {
            accepted: u64::MAX,
            rejected: u64::MAX,
            rhs: u64::MAX - 3,
        };
        let mut x = SVector::from([1.0]);
        // A stiff enough decay to be rejected at the first guess now and then.
        s.integrate(|_, x| x * -50.0, |_| true, 0.0, 0.1, &mut x)
            .unwrap();
        assert!((x[0] - (-5.0f64).exp()).abs() < 1e-4, "{}", x[0]);
        assert_eq!(s.stats.accepted, u64::MAX);
        assert_eq!(s.stats.rhs, u64::MAX);
    }

    /// The start's test is skipped only while the state is where the last
    /// call left it: after a change of the inputs alone it is not needed,
    /// and a state changed since (`invalidate`) is tested again.
    #[test]
    fn a_changed_start_is_tested_again() {
        let mut s = Dopri5::<1>::new(1e-6, 1e-9, 1e-3, SVector::from([1.0]));
        let inside = |x: &SVector<f64, 1>| x[0] > 0.0;
        let mut x = SVector::from([1.0]);
        s.integrate(|_, x| x * -1.0, inside, 0.0, 0.01, &mut x)
            .unwrap();
        s.inputs_changed();
        s.integrate(|_, x| x * -2.0, inside, 0.01, 0.02, &mut x)
            .unwrap();
        assert!((x[0] - (-0.03f64).exp()).abs() < 1e-6, "{}", x[0]);
        for bad in [f64::NAN, f64::INFINITY, -1.0] {
            let mut y = SVector::from([bad]);
            s.invalidate();
            let r = s.integrate(|_, x| x * -1.0, inside, 0.02, 0.03, &mut y);
            assert_eq!(r, Err(Failure::BadStart { t: 0.02 }), "{bad}");
            assert_eq!(y[0].to_bits(), bad.to_bits());
        }
        // A loaded integrator tests its first start.
        let mut w = Writer::default();
        s.save(&mut w);
        let mut t = Dopri5::<1>::new(1e-6, 1e-9, 1e-3, SVector::from([1.0]));
        t.load(&mut Reader::new(&w.buf)).unwrap();
        let mut y = SVector::from([f64::NAN]);
        let r = t.integrate(|_, x| x * -1.0, inside, 0.02, 0.03, &mut y);
        assert_eq!(r, Err(Failure::BadStart { t: 0.02 }));
    }

    /// The logarithmic form of the PI quotient is the quotient of the powers
    /// to within the rounding of its exponent `x` (relative 2·(1 + |x|)·ε),
    /// over the errors and memories of a run and beyond; an exact step
    /// (err = 0) gives 0 and an infinite error an infinite factor, as the
    /// powers do.
    #[test]
    fn pi_quotient_is_the_quotient_of_the_powers() {
        let within = |got: f64, want: f64, x: f64| {
            (got / want - 1.0).abs() <= 2.0 * (1.0 + x.abs()) * f64::EPSILON
        };
        for i in 0..=3000 {
            let err = 10f64.powf(-30.0 + 33.0 * i as f64 / 3000.0);
            for j in 0..=100 {
                let facold = FACOLD_MIN * 10f64.powf(8.0 * j as f64 / 100.0);
                let want = math::pow(err, EXPO1) / math::pow(facold, BETA);
                let x = EXPO1 * err.ln() - BETA * facold.ln();
                let got = pi_quotient(err, facold);
                assert!(
                    within(got, want, x),
                    "err {err:e}, facold {facold:e}: {got:e}, {want:e}"
                );
            }
            let (got, want) = (err_factor(err), math::pow(err, EXPO1));
            assert!(
                within(got, want, EXPO1 * err.ln()),
                "err {err:e}: {got:e}, {want:e}"
            );
        }
        assert_eq!(pi_quotient(0.0, 1.0), 0.0);
        assert_eq!(err_factor(0.0), 0.0);
        assert_eq!(err_factor(f64::INFINITY), f64::INFINITY);
    }

    /// The premise of the shortcut for clipped steps: for every err below
    /// ERR_KEEPS_GUESS and facold ≥ FACOLD_MIN, the computed fac is < 1, so
    /// `hnew = h / fac > h` and the clipped step leaves the controller alone.
    #[test]
    fn keeps_guess_bound() {
        let mut worst: f64 = 0.0;
        for i in 0..=2000 {
            // err from 1e-30 up to just below ERR_KEEPS_GUESS, log-spaced.
            let err = ERR_KEEPS_GUESS * 10f64.powf(-30.0 * (1.0 - i as f64 / 2000.0));
            let err = if err >= ERR_KEEPS_GUESS {
                f64::from_bits(ERR_KEEPS_GUESS.to_bits() - 1)
            } else {
                err
            };
            // facold from its floor to 1e4 (it is ≤ 1 in a run; a loaded
            // state may hold more, and fac only falls as facold grows).
            for j in 0..=400 {
                let facold = FACOLD_MIN * 10f64.powf(8.0 * j as f64 / 400.0);
                let fac = (pi_quotient(err, facold) / SAFE).clamp(FACC2, FACC1);
                worst = worst.max(fac);
                let h = 1e-5;
                assert!(h / fac > h, "err {err:e}, facold {facold:e}: fac {fac}");
            }
        }
        assert!(worst < 0.97, "largest fac {worst}");
    }
}
