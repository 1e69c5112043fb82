/* reference.h — independent references for validation: the analytic
 * hollow-cylinder solution (Carslaw & Jaeger) and high-accuracy ODE
 * solutions of Langmuir kinetics (GSL odeiv2). */
#ifndef RDSPH_REFERENCE_H
#define RDSPH_REFERENCE_H

/* Diffusion in a < r < b with C(b, t) = C0, C(r, 0) = 0 and the wall
 * condition D dC/dr|_a = K (C - Ceq) + q0 (no-flux: K = q0 = 0; Neumann:
 * K = 0; Robin: q0 = 0).  Steady part plus eigenfunction series in J0, Y0,
 * J1, Y1. */
typedef struct rdsph_cylinder_ref {
    double a, b, C0, D, K, Ceq, q0;
    double alpha, beta; /* steady state alpha + beta ln r */
    int n;
    double *lam, *coef;
} rdsph_cylinder_ref;

int rdsph_cylinder_ref_init(rdsph_cylinder_ref *c, double a, double b, double C0, double D,
                            double K, double Ceq, double q0, int maxterms);
double rdsph_cylinder_ref_eval(const rdsph_cylinder_ref *c, double r, double t);
void rdsph_cylinder_ref_fini(rdsph_cylinder_ref *c);

/* The same in the spherical shell a < r < b (3D): u = r C reduces it to a
 * slab; linear steady part plus a sine series (sphere.c). */
typedef struct rdsph_sphere_ref {
    double a, b, C0, D, K, Ceq, q0;
    double alpha, beta; /* steady state (alpha + beta r)/r */
    int n;
    double *lam, *coef;
} rdsph_sphere_ref;

int rdsph_sphere_ref_init(rdsph_sphere_ref *c, double a, double b, double C0, double D, double K,
                          double Ceq, double q0, int maxterms);
double rdsph_sphere_ref_eval(const rdsph_sphere_ref *c, double r, double t);
void rdsph_sphere_ref_fini(rdsph_sphere_ref *c);

/* Competitive Langmuir, eq. (15) and eq. (16), at constant bulk concentrations:
 * integrates from G = (0, 0) to time t (rtol 1e-12).  Returns 0 on success. */
int rdsph_ref_competitive(const double k[4], int n_oxy, int n_chr, double c_oxy, double c_chr,
                          double t, double G[2]);

/* Langmuir, eq. (18), in a closed box: dG/dt = S, dC/dt = -S area/volume,
 * from (C0, G0) to time t (rtol 1e-12). */
int rdsph_ref_langmuir_closed(double k1, double k2, double gmax, double area_per_volume, double C0,
                              double G0, double t, double *C, double *G);

#endif
