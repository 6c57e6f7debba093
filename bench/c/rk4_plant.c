/* The plant of eqs. (1)-(3) in plain C, with a classical fixed-step RK4: the
 * hand-written baseline of the doStep benchmark. Written from the equations
 * in fmu-plant/README.md and the nomenclature's values (docs/paper-notes.md),
 * not from the Rust code. Orifice "paper": sqrt arguments clamped at 0; no
 * end stops (the open-loop case stays between them), no cavitation. */
#include <math.h>

#include "plant_nomenclature.h"

/* dx/dt for x = [P1, P2, v, y]: eqs. (1a)-(1d) with the flows (2)-(3). */
static void rhs(double kl, double u, double d, const double x[4], double f[4]) {
    double p1 = x[0], p2 = x[1], v = x[2], y = x[3];
    double leak = ALPHA / (1.0 + GAMMA * fabs(u));
    double q1, q2;
    if (u >= 0.0) {
        q1 = KV * u * root(PS - p1) + leak * (PS + PR - 2.0 * p1); /* (2) */
        q2 = -KV * u * root(p2 - PR) + leak * (PS + PR - 2.0 * p2); /* (3) */
    } else {
        q1 = KV * u * root(p1 - PR) + leak * (PS + PR - 2.0 * p1);
        q2 = -KV * u * root(PS - p2) + leak * (PS + PR - 2.0 * p2);
    }
    f[0] = B / (V0 + S1 * y) * (q1 - S1 * v);                  /* (1a) */
    f[1] = B / (V0 - S2 * y) * (q2 + S2 * v);                  /* (1b) */
    f[2] = (S1 * p1 - S2 * p2 - BF * v - kl * y) / M_TOT;      /* (1c) */
    f[3] = v + d;                                              /* (1d) */
}

/* One classical RK4 step of size h, in place. */
static void rk4_step(double kl, double u, double d, double x[4], double h) {
    double k1[4], k2[4], k3[4], k4[4], xs[4];
    int i;
    rhs(kl, u, d, x, k1);
    for (i = 0; i < 4; i++) xs[i] = x[i] + 0.5 * h * k1[i];
    rhs(kl, u, d, xs, k2);
    for (i = 0; i < 4; i++) xs[i] = x[i] + 0.5 * h * k2[i];
    rhs(kl, u, d, xs, k3);
    for (i = 0; i < 4; i++) xs[i] = x[i] + h * k3[i];
    rhs(kl, u, d, xs, k4);
    for (i = 0; i < 4; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/* The open-loop case of the doStep benchmark: n communication steps of h
 * from x (P1 = P2 = (Ps + Pr)/2, v = y = 0 for the benchmark), the input
 * u_k = 0.02 sin(2 pi 5 t_k) held over each, d = 0.1 m/s, kl = 150000 N/m,
 * `sub` RK4 steps of h/sub per communication step. Ends in x. */
void rk4_plant_open_loop(double h, long n, long sub, double x[4]) {
    const double two_pi_5 = 2.0 * 3.14159265358979323846 * 5.0;
    double hs = h / (double)sub;
    long k, j;
    for (k = 0; k < n; k++) {
        double u = 0.02 * sin(two_pi_5 * ((double)k * h));
        for (j = 0; j < sub; j++) rk4_step(150000.0, u, 0.1, x, hs);
    }
}
