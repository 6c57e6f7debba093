/* The plant of eqs. (1)-(3) in plain C with the plant FMU's integrator: an
 * adaptive Dormand-Prince 5(4) written from the equations of rk4_plant.c and
 * the algorithm of fmu-plant/src/solver.rs. The anchor of the doStep
 * benchmark: the same numerical work as the FMU without the FMI layer, the
 * model's optional features or function pointers.
 *
 * The algorithm: FSAL, k1 recomputed only when the input u changed, the RMS
 * error norm with the nominal scales (Ps, Ps, 1, 1), the PI step-size
 * controller (DOPRI5's constants), the initial-step estimate (HINIT), the
 * step guess carried across communication steps, the last step clipped to
 * t + h (or stretched to it within 1 %), trials leaving the stroke or
 * non-finite rejected.
 *
 * The right-hand side is eqs. (1)-(3) in the floating-point order of
 * fmu-plant/src/physics.rs (alpha*(Ps + Pr - 2P)/(1 + gamma*|u|), k*u*root),
 * so that the FMU's bits are reproduced; the orifice "paper" (sqrt arguments
 * clamped at 0), no end stops (the open-loop case stays between them), no
 * cavitation. The step-size control's exp and ln, and the pow of the initial
 * step, are the FMU's (the Rust libm crate, through bench/src/c_dopri5.rs):
 * the system's differ from them in the last bit for some arguments, and one
 * such step size changes every later bit. Compile without -ffast-math and
 * with -ffp-contract=off (no fused multiply-add, as the Rust build). */
#include <math.h>

#include "plant_nomenclature.h"

/* The FMU's elementary functions (defined in bench/src/c_dopri5.rs). */
double fmu_bench_exp(double x);
double fmu_bench_ln(double x);
double fmu_bench_pow(double x, double y);

/* dx/dt for x = [P1, P2, v, y]: eqs. (1a)-(1d) with the flows (2)-(3). */
static inline void rhs(double kl, double u, double d, const double x[4], double f[4]) {
    double p1 = x[0], p2 = x[1], v = x[2], y = x[3];
    double r1, r2, q1, q2;
    if (u >= 0.0) {
        r1 = root(PS - p1);
        r2 = root(p2 - PR);
    } else {
        r1 = root(p1 - PR);
        r2 = root(PS - p2);
    }
    q1 = KV * u * r1 + ALPHA * (PS + PR - 2.0 * p1) / (1.0 + GAMMA * fabs(u));  /* (2) */
    q2 = -KV * u * r2 + ALPHA * (PS + PR - 2.0 * p2) / (1.0 + GAMMA * fabs(u)); /* (3) */
    f[0] = B / (V0 + S1 * y) * (q1 - S1 * v);                  /* (1a) */
    f[1] = B / (V0 - S2 * y) * (q2 + S2 * v);                  /* (1b) */
    f[2] = (S1 * p1 - S2 * p2 - BF * v - kl * y - 0.0) / M_TOT; /* (1c), F_load = 0 */
    f[3] = v + d;                                              /* (1d) */
}

/* The right-hand side out of line, for its cost per call. */
__attribute__((noinline)) void dopri5_plant_rhs(double u, const double x[4], double f[4]) {
    rhs(150000.0, u, 0.1, x, f);
}

/* Butcher tableau of DOPRI5(4) and the error weights b5 - b4. */
#define A21 (1.0 / 5.0)
#define A31 (3.0 / 40.0)
#define A32 (9.0 / 40.0)
#define A41 (44.0 / 45.0)
#define A42 (-56.0 / 15.0)
#define A43 (32.0 / 9.0)
#define A51 (19372.0 / 6561.0)
#define A52 (-25360.0 / 2187.0)
#define A53 (64448.0 / 6561.0)
#define A54 (-212.0 / 729.0)
#define A61 (9017.0 / 3168.0)
#define A62 (-355.0 / 33.0)
#define A63 (46732.0 / 5247.0)
#define A64 (49.0 / 176.0)
#define A65 (-5103.0 / 18656.0)
#define A71 (35.0 / 384.0)
#define A73 (500.0 / 1113.0)
#define A74 (125.0 / 192.0)
#define A75 (-2187.0 / 6784.0)
#define A76 (11.0 / 84.0)
#define E1 (71.0 / 57600.0)
#define E3 (-71.0 / 16695.0)
#define E4 (71.0 / 1920.0)
#define E5 (-17253.0 / 339200.0)
#define E6 (22.0 / 525.0)
#define E7 (-1.0 / 40.0)
/* Step-size control (DOPRI5's defaults, as solver.rs). */
#define SAFE 0.9
#define BETA 0.04
#define EXPO1 (0.2 - BETA * 0.75)
#define FACC2 0.1
#define FACC1 5.0
#define INVALID_SHRINK 0.25
#define FACOLD_MIN 1e-4
#define ERR_KEEPS_GUESS 0.05
#define STRETCH 1.01

/* The integrator's memory across communication steps. */
struct dp5 {
    double rtol, atol, max_step;
    double h;      /* step guess (0 = not chosen yet) */
    double facold; /* PI memory */
    int reject_last;
    int k1_valid;
    double k1[4]; /* FSAL derivative */
    long accepted, rejected, nrhs;
};

static const double NOMINAL[4] = {PS, PS, 1.0, 1.0};

static int inside(const double x[4]) { return V0 + S1 * x[3] > 0.0 && V0 - S2 * x[3] > 0.0; }

static double dmin(double a, double b) { return b < a ? b : a; }
static double dmax(double a, double b) { return b > a ? b : a; }

/* HINIT (Hairer-Norsett-Wanner II.4), as solver.rs's initial_step. */
static double initial_step(struct dp5 *s, double kl, double u, double d, const double x[4]) {
    double dnf = 0.0, dny = 0.0, der2 = 0.0, der12, h, h1, x1[4], f1[4];
    int i;
    for (i = 0; i < 4; i++) {
        double sc = s->atol * NOMINAL[i] + s->rtol * fabs(x[i]);
        dnf += (s->k1[i] / sc) * (s->k1[i] / sc);
        dny += (x[i] / sc) * (x[i] / sc);
    }
    h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : sqrt(dny / dnf) * 0.01;
    h = dmin(h, s->max_step);
    for (i = 0; i < 4; i++) x1[i] = x[i] + s->k1[i] * h;
    rhs(kl, u, d, x1, f1);
    s->nrhs++;
    for (i = 0; i < 4; i++) {
        double sc = s->atol * NOMINAL[i] + s->rtol * fabs(x[i]);
        der2 += ((f1[i] - s->k1[i]) / sc) * ((f1[i] - s->k1[i]) / sc);
    }
    der2 = sqrt(der2) / h;
    der12 = dmax(der2, sqrt(dnf));
    h1 = !(der12 > 1e-15) ? dmax(h * 1e-3, 1e-6) : fmu_bench_pow(0.01 / der12, 0.2);
    h = dmin(dmin(100.0 * h, h1), s->max_step);
    return (isfinite(h) && h > 0.0) ? h : 1e-6;
}

/* Integrates from t0 to exactly t1 with u held; 0 on success, -1 if the step
 * fell below its minimum. */
static int integrate(struct dp5 *s, double kl, double u, double d, double t0, double t1,
                     double x[4]) {
    double t = t0;
    int i;
    if (!(t1 > t0)) return 0;
    if (!s->k1_valid) {
        rhs(kl, u, d, x, s->k1);
        s->nrhs++;
        s->k1_valid = 1;
    }
    if (!(s->h > 0.0)) s->h = initial_step(s, kl, u, d, x);
    for (;;) {
        double remaining = t1 - t, h_ctrl, h, h_min, err, sum;
        double k2[4], k3[4], k4[4], k5[4], k6[4], k7[4], xs[4], xn[4];
        const double *k1 = s->k1;
        int last, finite;
        if (!(remaining > 0.0)) return 0;
        h_ctrl = dmin(s->h, s->max_step);
        last = remaining <= h_ctrl || (remaining <= STRETCH * h_ctrl && remaining <= s->max_step);
        h = last ? remaining : h_ctrl;
        h_min = 1e-12 * dmax(fabs(t), 1.0);
        if (!last && h < h_min) return -1;

        /* One Dormand-Prince step (solver.rs's dp5_step, its order of terms). */
        for (i = 0; i < 4; i++) xs[i] = x[i] + k1[i] * (h * A21);
        rhs(kl, u, d, xs, k2);
        for (i = 0; i < 4; i++) xs[i] = x[i] + (k1[i] * A31 + k2[i] * A32) * h;
        rhs(kl, u, d, xs, k3);
        for (i = 0; i < 4; i++) xs[i] = x[i] + (k1[i] * A41 + k2[i] * A42 + k3[i] * A43) * h;
        rhs(kl, u, d, xs, k4);
        for (i = 0; i < 4; i++)
            xs[i] = x[i] + (k1[i] * A51 + k2[i] * A52 + k3[i] * A53 + k4[i] * A54) * h;
        rhs(kl, u, d, xs, k5);
        for (i = 0; i < 4; i++)
            xs[i] = x[i] + (k1[i] * A61 + k2[i] * A62 + k3[i] * A63 + k4[i] * A64 + k5[i] * A65) * h;
        rhs(kl, u, d, xs, k6);
        for (i = 0; i < 4; i++)
            xn[i] = x[i] + (k1[i] * A71 + k3[i] * A73 + k4[i] * A74 + k5[i] * A75 + k6[i] * A76) * h;
        rhs(kl, u, d, xn, k7);
        s->nrhs += 6;
        /* The RMS error norm, sc_i = atol*nominal_i + rtol*max(|x_i|, |xn_i|). */
        sum = 0.0;
        finite = 1;
        for (i = 0; i < 4; i++) {
            double e = (k1[i] * E1 + k3[i] * E3 + k4[i] * E4 + k5[i] * E5 + k6[i] * E6 + k7[i] * E7) * h;
            double sc = s->atol * NOMINAL[i] + s->rtol * dmax(fabs(x[i]), fabs(xn[i]));
            double r = e / sc;
            sum += r * r;
            finite &= isfinite(xn[i]);
        }
        err = sqrt(sum / 4.0);
        if (!(isfinite(err) && finite && inside(xn))) {
            s->rejected++;
            s->reject_last = 1;
            s->h = h * INVALID_SHRINK;
            if (s->h < h_min) return -1;
            continue;
        }
        if (err <= 1.0) {
            int clipped = last && h < h_ctrl;
            /* A clipped step with a small error leaves the controller alone
             * (solver.rs: skipping the update is exact). */
            if (!(clipped && err < ERR_KEEPS_GUESS && s->facold >= FACOLD_MIN)) {
                double q = fmu_bench_exp(EXPO1 * fmu_bench_ln(err) - BETA * fmu_bench_ln(s->facold));
                double fac = q / SAFE, hnew;
                fac = fac < FACC2 ? FACC2 : (fac > FACC1 ? FACC1 : fac);
                hnew = dmin(h / fac, s->max_step);
                if (s->reject_last) hnew = dmin(hnew, h);
                if (!clipped || hnew < h) {
                    s->h = hnew;
                    s->facold = dmax(err, FACOLD_MIN);
                }
            }
            s->accepted++;
            s->reject_last = 0;
            for (i = 0; i < 4; i++) {
                x[i] = xn[i];
                s->k1[i] = k7[i];
            }
            if (last) return 0;
            t += h;
        } else {
            double fac11 = fmu_bench_exp(EXPO1 * fmu_bench_ln(err));
            s->rejected++;
            s->reject_last = 1;
            s->h = h / dmin(fac11 / SAFE, FACC1);
            if (s->h < h_min) return -1;
        }
    }
}

/* The open-loop case of the doStep benchmark with the FMU's default
 * tolerances (rtol = atol = 1e-8, max_step = 1e-3 s): n communication steps
 * of h from x, u_k = 0.02 sin(2 pi 5 t_k) held over each, d = 0.1 m/s,
 * kl = 150000 N/m. Ends in x; counts[0..2] = accepted steps, rejected
 * trials, RHS evaluations. Returns 0, or -1 if a step failed. */
int dopri5_plant_open_loop(double h, long n, double x[4], long counts[3]) {
    const double two_pi_5 = 2.0 * 3.14159265358979323846 * 5.0;
    struct dp5 s = {1e-8, 1e-8, 1e-3, 0.0, 1e-4, 0, 0, {0.0, 0.0, 0.0, 0.0}, 0, 0, 0};
    double u_prev = 0.0;
    long k;
    int rc = 0;
    for (k = 0; k < n && rc == 0; k++) {
        double t = (double)k * h;
        double u = 0.02 * sin(two_pi_5 * t);
        /* The FMU drops its FSAL derivative when an input's bits change. */
        if (u != u_prev || signbit(u) != signbit(u_prev)) s.k1_valid = 0;
        u_prev = u;
        rc = integrate(&s, 150000.0, u, 0.1, t, t + h, x);
    }
    counts[0] = s.accepted;
    counts[1] = s.rejected;
    counts[2] = s.nrhs;
    return rc;
}
