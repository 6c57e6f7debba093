/* The nomenclature's values (SI; u in A) and the orifice root of the plant,
 * shared by the C baselines of the doStep benchmark (rk4_plant.c,
 * dopri5_plant.c). */
#ifndef PLANT_NOMENCLATURE_H
#define PLANT_NOMENCLATURE_H
#include <math.h>

#define B 2.2e9     /* bulk modulus [Pa] */
#define PS 300e5    /* supply pressure [Pa] */
#define PR 1e5      /* return pressure [Pa] */
#define M_TOT 70.0  /* m + m0 [kg] */
#define S1 3.1e-3   /* piston area, chamber 1 [m^2] */
#define S2 1.5e-3   /* piston area, chamber 2 [m^2] */
#define V0 0.458e-3 /* chamber volume at y = 0 [m^3] */
#define BF 590.0    /* viscous friction b [kg/s] */
#define KV 1.46e-5  /* valve flow gain k */
#define ALPHA 4.605e-13
#define GAMMA 10622.0

/* The orifice "paper": the square root of a pressure drop, 0 below 0. */
static double root(double dp) { return dp > 0.0 ? sqrt(dp) : 0.0; }

#endif
