/* validation_chemistry.c — general chemistry (contract version 2) against
 * independent references, each computed here:
 *  - A + B -> C (bimolecular, a bulk model) well mixed in a closed box
 *    against a GSL ODE solve (rk8pd, rtol 1e-12);
 *  - Langmuir-Hinshelwood (A*, B* react, P released) and deposition with
 *    site blocking on a circle, the bulk held, against GSL ODE solves of
 *    the interface's mean coverages;
 *  - Langmuir-Hinshelwood in a closed box: every species' balance and
 *    the model's conserved A and B units to round-off, and a faster
 *    surface reaction consumes more B (the contract-1 plugin that tried
 *    raised it);
 *  - first-order decay in a slab with one fixed face: the steady profile
 *    cosh(k(L-x))/cosh(kL), k = sqrt(kr/D), converging at second order;
 *    the same with a flux face, cosh(k(L-x))/(k sinh kL);
 *  - a 2D annulus whose inner wall adsorbs and deposits (deposition, a
 *    surface-only deposit) against a fine radial finite-volume reference
 *    (400 cells, GSL rk8pd), C at second order.
 * Limits are 2-3 x what rdsph measures (docs/validation.md). */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "runcase.h"
#include "tap.h"

typedef int (*rhs_fn)(double t, const double y[], double f[], void *p);

/* y at t from y0 at 0 (GSL rk8pd, rtol 1e-12) */
static void ode(rhs_fn f, size_t n, const double *p, double t, double *y)
{
    gsl_odeiv2_system sys = {f, NULL, n, (void *)p};
    gsl_odeiv2_driver *d =
        gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-14, 1e-12);
    double t0 = 0;
    if (t > 0)
        gsl_odeiv2_driver_apply(d, &t0, t, y);
    gsl_odeiv2_driver_free(d);
}

static double mean_G(const rdsph_sim *s, int k, int a)
{
    double m = 0, A = 0;
    for (size_t e = 0; e < s->sc.band[k]->nbi; e++)
        m += s->st.m[k][a][e], A += s->sc.band[k]->A[e];
    return m / A;
}

/* bulk + surface mass of species sp, less what setting round-off below
 * zero to zero added (booked) */
static double total(const rdsph_sim *s, int sp)
{
    double b, m;
    rdsph_sim_mass(s, sp, &b, &m, NULL);
    return b + m - s->ledger[RDSPH_LEDGER_CLIP(sp)];
}

static double balance(const rdsph_sim *s, int sp)
{
    double b, m;
    rdsph_sim_mass(s, sp, &b, &m, NULL);
    const double ref = fmax(fabs(s->mass0[sp]), fabs(b) + fabs(m));
    const double d = b + m - s->mass0[sp] - s->inflow[sp] + s->ledger[RDSPH_LEDGER_CONV(sp)] -
                     s->ledger[RDSPH_LEDGER_CLIP(sp)];
    return ref > 0 ? fabs(d) / ref : 0;
}

/* ---- A + B -> C, well mixed ---- */
static int abc_rhs(double t, const double y[], double f[], void *p)
{
    (void)t;
    const double w = ((const double *)p)[0] * y[0] * y[1];
    f[0] = -w, f[1] = -w, f[2] = w;
    return GSL_SUCCESS;
}

static const char abc_case[] = "description: A + B -> C well mixed\n"
                               "dimension: 2\n"
                               "dx: 0.1\n"
                               "domain: {min: [0, 0], max: [1, 1]}\n"
                               "phases: [gas]\n"
                               "species:\n"
                               "  - {name: a, diffusivity: {gas: 0.1}, initial: 1.0}\n"
                               "  - {name: b, diffusivity: {gas: 0.1}, initial: 0.6}\n"
                               "  - {name: c, diffusivity: {gas: 0.1}, initial: 0.0}\n"
                               "reactions:\n"
                               "  - {name: abc, phase: gas, model: bimolecular,\n"
                               "     slots: {a: a, b: b, c: c}, parameters: {k: 2.0}}\n"
                               "time: {end: 2.0, dt: 0.002}\n"
                               "output: {file: abc.h5}\n";

static void bimolecular(void)
{
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "abc.yaml", abc_case, NULL, 0) == 0, "A + B -> C case loads"))
        return;
    int nrx = 0;
    for (int i = 0; i < s.plan.n; i++)
        nrx += s.plan.e[i].type == &rdsph_bulk_reaction_type;
    tap_ok(nrx == 1, "A + B -> C: one bulk-reaction effect in the plan (%d)", nrx);
    double worst = 0, wb = 0;
    int ok = 1;
    for (int n = 1; n <= 8 && ok; n++) {
        const double t = 0.25 * n, k = 2.0;
        double y[3] = {1.0, 0.6, 0.0};
        ok = rc_advance(&s, t) == 0;
        ode(abc_rhs, 3, &k, t, y);
        const long i = (long)rdsph_lat_index(&s.sc.L, RDSPH_GHOST + 4, RDSPH_GHOST + 5, 0);
        for (int sp = 0; sp < 3; sp++)
            worst = fmax(worst, fabs(s.st.C[sp][i] - y[sp]));
        for (int sp = 0; sp < 3; sp++)
            wb = fmax(wb, balance(&s, sp));
    }
    /* SDIRK2 at dt = 0.002 (k C dt = 0.004): measured 2.0e-7 */
    tap_ok(ok && worst <= 6e-7,
           "A + B -> C vs the GSL ODE: max |C - ODE| to t = 2 is %.2e "
           "(limit 6e-7: about 3 x the measured 2.0e-7)",
           worst);
    tap_ok(wb <= 8e-16,
           "A + B -> C: every species' balance with the converted mass %.1e "
           "(limit 8e-16: 2.9 x the measured 2.8e-16)",
           wb);
    const double units = total(&s, 0) + total(&s, 2);
    tap_near(units, s.mass0[0] + s.mass0[2], 5e-15 * s.mass0[0],
             "A + B -> C: A units conserved (limit 3 x the measured 1.6e-15)");
    rc_free(&c, &s);
}

/* ---- Langmuir-Hinshelwood and deposition, the bulk held ---- */
static const char lh_case[] =
    "description: Langmuir-Hinshelwood on a circle\n"
    "dimension: 2\n"
    "dx: 0.05\n"
    "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
    "phases: [gas, solid]\n"
    "geometry:\n"
    "  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}\n"
    "species:\n"
    "  - {name: a, diffusivity: {gas: 1.0}, initial: 1.0}\n"
    "  - {name: b, diffusivity: {gas: 1.0}, initial: 0.8}\n"
    "  - {name: p, diffusivity: {gas: 1.0}, initial: 0.0}\n"
    "interfaces:\n"
    "  - name: wall\n"
    "    phases: [gas, solid]\n"
    "    model: langmuir_hinshelwood\n"
    "    slots: {a: a, b: b, p: p}\n"
    "    parameters: {ka_a: 1.0, kd_a: 0.1, ka_b: 2.0, kd_b: 0.3, kr: 5.0}\n"
    "reservoirs:\n"
    "  - {name: bulk, region: {shape: all}, values: {a: 1.0, b: 0.8, p: 0.0}}\n"
    "time: {end: 4.0, tolerance: 1e-7}\n"
    "output: {file: lh.h5}\n";

static int lh_rhs(double t, const double y[], double f[], void *p)
{
    (void)t;
    const double *q = p; /* ka_a kd_a ka_b kd_b kr Gmax Ca Cb */
    const double v = q[5] - y[0] - y[1], w = q[4] * y[0] * y[1];
    f[0] = q[0] * q[6] * v - q[1] * y[0] - w;
    f[1] = q[2] * q[7] * v - q[3] * y[1] - w;
    return GSL_SUCCESS;
}

static void lh_held(void)
{
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "lh.yaml", lh_case, NULL, 0) == 0, "Langmuir-Hinshelwood loads"))
        return;
    const double q[8] = {1.0, 0.1, 2.0, 0.3, 5.0, 1.0, 1.0, 0.8};
    double worst = 0;
    int ok = 1;
    for (int n = 1; n <= 16 && ok; n++) {
        const double t = 0.25 * n;
        double y[2] = {0, 0};
        ok = rc_advance(&s, t) == 0;
        ode(lh_rhs, 2, q, t, y);
        for (int a = 0; a < 2; a++)
            worst = fmax(worst, fabs(mean_G(&s, 0, a) - y[a]));
    }
    /* measured 8.2e-8 (SDIRK2 at the exchange's accuracy, time.tolerance 1e-7) */
    tap_ok(ok && worst <= 2.5e-7,
           "Langmuir-Hinshelwood, bulk held: max |<Gamma> - ODE| for A* and B* to t = 4 is "
           "%.2e (limit 2.5e-7: 3 x the measured 8.2e-8)",
           worst);
    /* the product released into the held bulk is booked: uptake of p < 0 */
    tap_ok(s.ledger[RDSPH_LEDGER_UP(0, 2) + 1] > 0 && s.ledger[RDSPH_LEDGER_UP(0, 2)] == 0 &&
               s.inflow[2] < 0,
           "Langmuir-Hinshelwood: P released at the wall (release %.4g, the reservoir took %.4g)",
           s.ledger[RDSPH_LEDGER_UP(0, 2) + 1], s.inflow[2]);
    rc_free(&c, &s);
}

static const char dep_case[] = "description: deposition with site blocking on a circle\n"
                               "dimension: 2\n"
                               "dx: 0.05\n"
                               "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
                               "phases: [gas, solid]\n"
                               "geometry:\n"
                               "  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}\n"
                               "species:\n"
                               "  - {name: cr, diffusivity: {gas: 1.0}, initial: 0.5}\n"
                               "  - {name: dep, surface_only: true}\n"
                               "interfaces:\n"
                               "  - name: wall\n"
                               "    phases: [gas, solid]\n"
                               "    model: deposition\n"
                               "    slots: {cr: cr, dep: dep}\n"
                               "    parameters: {ka: 2.0, kd: 0.2, kdep: 0.5, beta: 1.0}\n"
                               "reservoirs:\n"
                               "  - {name: bulk, region: {shape: all}, values: {cr: 0.5}}\n"
                               "time: {end: 6.0, tolerance: 1e-7}\n"
                               "output: {file: dep.h5}\n";

static int dep_rhs(double t, const double y[], double f[], void *p)
{
    (void)t;
    const double *q = p; /* ka kd kdep Gmax beta C */
    const double v = fmax(q[3] - y[0] - q[4] * y[1], 0.0);
    const double j = q[0] * q[5] * v - q[1] * y[0];
    f[0] = j - q[2] * y[0];
    f[1] = q[2] * y[0];
    return GSL_SUCCESS;
}

static void deposition(void)
{
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "dep.yaml", dep_case, NULL, 0) == 0, "deposition loads"))
        return;
    const double q[6] = {2.0, 0.2, 0.5, 1.0, 1.0, 0.5};
    double worst = 0;
    int ok = 1;
    for (int n = 1; n <= 12 && ok; n++) {
        const double t = 0.5 * n;
        double y[2] = {0, 0};
        ok = rc_advance(&s, t) == 0;
        ode(dep_rhs, 2, q, t, y);
        for (int a = 0; a < 2; a++)
            worst = fmax(worst, fabs(mean_G(&s, 0, a) - y[a]));
    }
    double y[2] = {0, 0};
    ode(dep_rhs, 2, q, 6.0, y);
    /* measured 6.9e-8 (time.tolerance 1e-7) */
    tap_ok(ok && worst <= 2e-7,
           "deposition with site blocking, bulk held: max |<Gamma> - ODE| for Cr* and the "
           "deposit to t = 6 is %.2e (limit 2e-7: 3 x the measured 6.9e-8); deposit %.4f, free "
           "sites %.4f",
           worst, mean_G(&s, 0, 1), 1 - mean_G(&s, 0, 0) - mean_G(&s, 0, 1));
    rc_free(&c, &s);
}

/* ---- Langmuir-Hinshelwood, a closed box ---- */
static void lh_closed(void)
{
    double bulk_b[2] = {0, 0}, worst = 0, law = 0, drift = 0;
    for (int r = 0; r < 2; r++) {
        rdsph_case c;
        rdsph_sim s;
        const char *sets[] = {"reservoirs=[]", "time.dt=0.001", "time.tolerance=1e-6",
                              r ? "interfaces.wall.parameters.kr=50"
                                : "interfaces.wall.parameters.kr=5"};
        if (!tap_ok(rc_load(&c, &s, "lh.yaml", lh_case, sets, 4) == 0,
                    "Langmuir-Hinshelwood in a closed box loads (kr = %d)", r ? 50 : 5))
            return;
        const double u0 = s.mass0[0] + s.mass0[2], v0 = s.mass0[1] + s.mass0[2];
        int ok = rc_advance(&s, 2.0) == 0;
        for (int sp = 0; sp < 3; sp++)
            worst = fmax(worst, balance(&s, sp));
        law = fmax(law, fabs(total(&s, 0) + total(&s, 2) - u0) / u0);
        law = fmax(law, fabs(total(&s, 1) + total(&s, 2) - v0) / v0);
        double m;
        rdsph_sim_mass(&s, 1, &bulk_b[r], &m, NULL);
        static char name[RDSPH_LEDGER_MAX][RDSPH_LEDGER_NAME];
        double val[RDSPH_LEDGER_MAX];
        const int nl = rdsph_sim_ledger(&s, name, val, RDSPH_LEDGER_MAX);
        for (int q = 0; q < nl; q++)
            if (!strncmp(name[q], "drift:", 6))
                drift = fmax(drift, fabs(val[q]));
        tap_ok(ok, "Langmuir-Hinshelwood closed box runs to t = 2 (kr = %d)", r ? 50 : 5);
        rc_free(&c, &s);
    }
    tap_ok(worst <= 6e-14,
           "closed box: each species' balance, converted mass included, %.1e "
           "(limit 6e-14: 2.6 x the measured 2.3e-14)",
           worst);
    tap_ok(law <= 1e-13,
           "closed box: the model's conserved A and B units drift by %.1e "
           "(limit 1e-13: 2.9 x the measured 3.4e-14)",
           law);
    /* measured 9.0e-16 */
    tap_ok(drift <= 3e-15,
           "closed box: the ledger's drift of each conserved combination through "
           "the model %.1e (limit 3e-15)",
           drift);
    tap_ok(bulk_b[1] < bulk_b[0],
           "closed box: a faster surface reaction consumes more B "
           "(bulk B %.4f at kr = 50, %.4f at kr = 5)",
           bulk_b[1], bulk_b[0]);
}

/* ---- first-order decay in a slab ---- */
/* flux: 0 a fixed face C = 1 at x = 0; 1 a flux face q = 1 there, the
 * steady profile (q/(D k)) cosh(k(L-x))/sinh(kL) */
static double slab(double dx, double *t_used, int flux, double *balance_err)
{
    char text[1600];
    snprintf(text, sizeof text,
             "description: first-order decay in a slab\n"
             "dimension: 2\n"
             "dx: %g\n"
             "domain:\n"
             "  min: [0, 0]\n"
             "  max: [1, %g]\n"
             "  boundaries: {x-: {%s: {a: 1.0}}, x+: no-flux, y-: symmetry, y+: symmetry}\n"
             "phases: [gas]\n"
             "species:\n"
             "  - {name: a, diffusivity: {gas: 1.0}, initial: 0.0}\n"
             "reactions:\n"
             "  - {name: decay, phase: gas, model: first_order, slots: {a: a}, parameters: {k: "
             "4.0}}\n"
             "time: {end: 5.0}\n"
             "output: {file: slab.h5}\n",
             dx, 4 * dx, flux ? "flux" : "fixed");
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, "slab.yaml", text, NULL, 0))
        return NAN;
    const double t0 = rdsph_wtime();
    double err = NAN;
    if (rc_advance(&s, 5.0) == 0) {
        const double k = 2.0; /* sqrt(kr/D) */
        double e2 = 0;
        long n = 0;
        for (int x = 0; x < c.n[0]; x++) {
            double pos[3];
            const size_t i = rdsph_lat_index(&s.sc.L, x + RDSPH_GHOST, RDSPH_GHOST, 0);
            rdsph_lat_pos(&s.sc.L, i, pos);
            const double ex =
                flux ? cosh(k * (1 - pos[0])) / (k * sinh(k)) : cosh(k * (1 - pos[0])) / cosh(k);
            e2 += (s.st.C[0][i] - ex) * (s.st.C[0][i] - ex), n++;
        }
        err = sqrt(e2 / (double)n);
        if (balance_err)
            *balance_err = balance(&s, 0);
    }
    *t_used = rdsph_wtime() - t0;
    rc_free(&c, &s);
    return err;
}

static void slab_order(void)
{
    const double dxs[3] = {0.1, 0.05, 0.025};
    double e[3], t;
    for (int l = 0; l < 3; l++) {
        e[l] = slab(dxs[l], &t, 0, NULL);
        printf("# slab dx = %g: RMS error %.4e (%.2f s)\n", dxs[l], e[l], t);
    }
    const double p1 = log2(e[0] / e[1]), p2 = log2(e[1] / e[2]);
    tap_ok(p1 >= 1.8 && p2 >= 1.8,
           "first-order decay in a slab: observed orders %.2f, %.2f "
           "(>= 1.8)",
           p1, p2);
    tap_ok(e[2] <= 6e-4,
           "slab: RMS error at dx = 0.025 is %.2e (limit 6e-4: 2.4 x the measured "
           "2.55e-4)",
           e[2]);
}

static void flux_face(void)
{
    const double dxs[3] = {0.1, 0.05, 0.025};
    double e[3], t, bal = 0, b;
    for (int l = 0; l < 3; l++) {
        e[l] = slab(dxs[l], &t, 1, &b);
        bal = fmax(bal, b);
        printf("# flux face dx = %g: RMS error %.4e (%.2f s), balance %.1e\n", dxs[l], e[l], t, b);
    }
    const double p1 = log2(e[0] / e[1]), p2 = log2(e[1] / e[2]);
    tap_ok(p1 >= 1.8 && p2 >= 1.8,
           "a flux face {flux: {a: 1}} with first-order decay: the steady "
           "profile cosh(k(L-x))/(k sinh kL) at observed orders %.2f, %.2f (>= 1.8); RMS %.2e at "
           "dx = 0.025",
           p1, p2, e[2]);
    tap_ok(bal <= 1e-13,
           "flux face: the balance with the inflow and the decayed mass %.1e "
           "(limit 1e-13)",
           bal);
}

/* ---- an annulus with a consuming surface reaction ---- */
/* the radial reference: C on [1, 2] by finite volumes (N cells, second
 * order), C = 1 at r = 2, the deposition wall at r = 1 with D C_r = J(C_w,
 * Gamma) and C_w from the wall's gradient; y = C_0..C_N-1, G_cr, G_dep */
#define AN_N 400
typedef struct an_par {
    double D, ka, kd, kdep, gmax, beta;
} an_par;

static double an_wall(const an_par *q, const double *y, double *J)
{
    const double h = 1.0 / AN_N, gc = y[AN_N], gd = y[AN_N + 1];
    const double v = fmax(q->gmax - gc - q->beta * gd, 0.0);
    /* J = ka v C_w - kd gc, C_w = C_0 - (h/2) J/D: linear in C_w */
    const double a = h / (2 * q->D);
    const double cw = (y[0] + a * q->kd * gc) / (1 + a * q->ka * v);
    *J = q->ka * v * cw - q->kd * gc;
    return cw;
}

static int an_rhs(double t, const double y[], double f[], void *p)
{
    (void)t;
    const an_par *q = p;
    const double h = 1.0 / AN_N;
    double J;
    an_wall(q, y, &J);
    for (int i = 0; i < AN_N; i++) {
        const double r = 1 + (i + 0.5) * h, rl = r - 0.5 * h, rr = r + 0.5 * h;
        const double fl = i == 0 ? J * rl : q->D * rl * (y[i] - y[i - 1]) / h;
        const double fr = i == AN_N - 1 ? q->D * rr * (1.0 - y[i]) / (0.5 * h)
                                        : q->D * rr * (y[i + 1] - y[i]) / h;
        f[i] = (fr - fl) / (r * h);
    }
    const double gc = y[AN_N];
    f[AN_N] = J - q->kdep * gc;
    f[AN_N + 1] = q->kdep * gc;
    return GSL_SUCCESS;
}

static const char an_case[] =
    "description: an annulus with a depositing inner wall\n"
    "dimension: 2\n"
    "dx: 0.05\n"
    "domain: {min: [-2.25, -2.25], max: [2.25, 2.25]}\n"
    "phases: [gas, solid]\n"
    "geometry:\n"
    "  - {shape: disk, center: [0, 0], radius: 1.0, phase: solid}\n"
    "species:\n"
    "  - {name: cr, diffusivity: {gas: 0.1}, initial: 0.0}\n"
    "  - {name: dep, surface_only: true}\n"
    "interfaces:\n"
    "  - name: wall\n"
    "    phases: [gas, solid]\n"
    "    model: deposition\n"
    "    slots: {cr: cr, dep: dep}\n"
    "    parameters: {ka: 1.0, kd: 0.1, kdep: 0.5, Gmax: 1.0, beta: 1.0}\n"
    "reservoirs:\n"
    "  - {name: outer, region: {shape: disk, center: [0, 0], radius: 2.0, invert: true},\n"
    "     values: {cr: 1.0}}\n"
    "time: {end: 1.0}\n"
    "output: {file: an.h5}\n";

static void annulus(void)
{
    const an_par q = {0.1, 1.0, 0.1, 0.5, 1.0, 1.0};
    static double y[AN_N + 2];
    const double T = 1.0;
    ode(an_rhs, AN_N + 2, (const double *)&q, T, y);
    const double dxs[3] = {0.1, 0.05, 0.025};
    double e[3] = {NAN, NAN, NAN}, eg[3] = {NAN, NAN, NAN};
    for (int l = 0; l < 3; l++) {
        char dx[32];
        snprintf(dx, sizeof dx, "dx=%g", dxs[l]);
        const char *sets[] = {dx};
        rdsph_case c;
        rdsph_sim s;
        if (rc_load(&c, &s, "an.yaml", an_case, sets, 1) || rc_advance(&s, T)) {
            printf("# annulus dx = %g failed\n", dxs[l]);
            continue;
        }
        double e2 = 0;
        long n = 0;
        for (size_t i = 0; i < s.sc.L.np; i++) {
            double x[3];
            if (rdsph_lat_pos(&s.sc.L, i, x) || s.sc.L.phase[i] != 0)
                continue;
            const double r = hypot(x[0], x[1]);
            if (r <= 1 || r >= 2)
                continue;
            const double u = (r - 1) * AN_N - 0.5; /* the reference, linear between cells */
            const int k = u < 0 ? 0 : u >= AN_N - 1 ? AN_N - 2 : (int)u;
            const double w = fmin(fmax(u - k, 0), 1);
            const double ref = u < 0 ? y[0] + u * (y[1] - y[0]) : (1 - w) * y[k] + w * y[k + 1];
            e2 += (s.st.C[0][i] - ref) * (s.st.C[0][i] - ref), n++;
        }
        e[l] = sqrt(e2 / (double)n);
        eg[l] = fabs(mean_G(&s, 0, 1) - y[AN_N + 1]) / y[AN_N + 1];
        printf("# annulus dx = %g: RMS |C - ref| %.3e, deposit %.6f (reference %.6f, relative "
               "error %.2e)\n",
               dxs[l], e[l], mean_G(&s, 0, 1), y[AN_N + 1], eg[l]);
        rc_free(&c, &s);
    }
    const double p1 = log2(e[0] / e[1]), p2 = log2(e[1] / e[2]);
    printf("# annulus: orders %.2f, %.2f (deposit %.2f, %.2f)\n", p1, p2, log2(eg[0] / eg[1]),
           log2(eg[1] / eg[2]));
    tap_ok(e[1] <= 2e-3,
           "annulus with a depositing wall vs the radial reference (%d cells): "
           "RMS of C at t = 1, dx = 0.05, %.2e (limit 2e-3: 2.8 x the measured 7.3e-4)",
           AN_N, e[1]);
    /* the deposit, relative: 3.2e-2, 1.7e-2, 5.4e-3 at dx = 0.1, 0.05, 0.025 */
    tap_ok(eg[2] <= 1.5e-2,
           "annulus: the deposit at t = 1, dx = 0.025, within %.2e of the "
           "reference, relative (limit 1.5e-2: 2.8 x the measured 5.4e-3)",
           eg[2]);
    tap_ok(p1 >= 1.8 && p2 >= 1.8, "annulus: C converges at orders %.2f, %.2f (>= 1.8)", p1, p2);
}

/* ---- a rate of time and position (the env inputs) ---- */
static void env_inputs(const char *fixtures)
{
    char text[1400];
    snprintf(text, sizeof text,
             "description: decay at a rate of t and x\n"
             "dimension: 2\n"
             "dx: 0.1\n"
             "domain: {min: [0, 0], max: [2, 0.5]}\n"
             "phases: [gas]\n"
             "species:\n"
             "  - {name: a, diffusivity: {gas: 0.0}, initial: 1.0}\n"
             "reactions:\n"
             "  - {name: r, phase: gas, model: %s/v2_env.so, slots: {a: a}}\n"
             "time: {end: 1.0, dt: %s}\n"
             "output: {file: env.h5}\n",
             fixtures, "DT");
    double err[2];
    const char *dts[2] = {"0.02", "0.01"};
    for (int l = 0; l < 2; l++) {
        char t2[1400], *p = strstr(text, "DT");
        snprintf(t2, sizeof t2, "%.*s%s%s", (int)(p - text), text, dts[l], p + 2);
        rdsph_case c;
        rdsph_sim s;
        err[l] = NAN;
        if (rc_load(&c, &s, "env.yaml", t2, NULL, 0) || rc_advance(&s, 1.0))
            continue;
        double w = 0;
        for (size_t i = 0; i < s.sc.L.np; i++) {
            double x[3];
            if (rdsph_lat_pos(&s.sc.L, i, x))
                continue;
            const double ex = exp(-(0.5 + 0.5 + 0.8 * x[0]));
            w = fmax(w, fabs(s.st.C[0][i] - ex));
        }
        err[l] = w;
        rc_free(&c, &s);
    }
    printf("# env inputs: max |C - exp(-(k0 t + kt t^2/2 + kx x t))| %.3e at dt = 0.02, %.3e at "
           "0.01\n",
           err[0], err[1]);
    /* measured 1.68e-5 and 4.22e-6: second order in dt */
    tap_ok(err[1] <= 1.2e-5 && log2(err[0] / err[1]) >= 1.8,
           "a rate of time and position (env->t at each stage, env->x): max error %.2e at dt = "
           "0.01 (limit 1.2e-5: 2.8 x the measured 4.2e-6), order in dt %.2f (>= 1.8)",
           err[1], log2(err[0] / err[1]));
}

/* ---- a front at a depositing wall: the wall reading limits increments ---- */
static void limited(const char *fixtures)
{
    static const char front[] =
        "description: a sharp front at a fast wall\n"
        "dimension: 2\n"
        "dx: 0.1\n"
        "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
        "phases: [gas, solid]\n"
        "geometry:\n"
        "  - {shape: disk, center: [0, 0], radius: 0.8, phase: solid}\n"
        "species:\n"
        "  - {name: a, diffusivity: {gas: 1.0}, initial: \"0.5*(1+tanh(x/0.01))\"}\n"
        "  - {name: b, diffusivity: {gas: 1.0}, initial: 0.5}\n"
        "  - {name: p, diffusivity: {gas: 1.0}, initial: 0.0}\n"
        "interfaces:\n"
        "  - name: wall\n"
        "    phases: [gas, solid]\n"
        "    model: langmuir_hinshelwood\n"
        "    slots: {a: a, b: b, p: p}\n"
        "    parameters: {ka_a: 1000, ka_b: 1000, kr: 5, Gmax: 5}\n"
        "time: {end: 0.5}\n"
        "output: {file: lim.h5}\n";
    rdsph_case c;
    rdsph_sim s;
    if (!tap_ok(rc_load(&c, &s, "lim.yaml", front, NULL, 0) == 0, "a front at a fast wall loads"))
        return;
    const double u0 = s.mass0[0] + s.mass0[2];
    const int ok = rc_advance(&s, 0.5) == 0;
    static char name[RDSPH_LEDGER_MAX][RDSPH_LEDGER_NAME];
    double val[RDSPH_LEDGER_MAX], drift = 0;
    const int nl = rdsph_sim_ledger(&s, name, val, RDSPH_LEDGER_MAX);
    for (int q = 0; q < nl; q++)
        if (!strncmp(name[q], "drift:", 6))
            drift = fmax(drift, fabs(val[q]));
    const double units = fabs(total(&s, 0) + total(&s, 2) - u0) / u0;
    /* before the whole increment was scaled, limiting the bulk's share
     * alone left the laws' drift at 1.4e-4 */
    /* measured: drift 2.3e-17, the A units 1.8e-15 */
    tap_ok(ok && s.ctx.wall_limited > 0 && drift <= 1e-16 && units <= 5e-15,
           "a front at a fast wall: %ld increments limited at the wall, the laws' drift %.1e "
           "(limit 1e-16), the A units' total %.1e (limit 5e-15)",
           s.ctx.wall_limited, drift, units);
    rc_free(&c, &s);
    /* a wall model reading positions, implicit (the time.tolerance estimate
     * calls it too) */
    char text[1400];
    snprintf(text, sizeof text,
             "description: uptake growing along x\n"
             "dimension: 2\n"
             "dx: 0.1\n"
             "domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}\n"
             "phases: [gas, solid]\n"
             "geometry:\n"
             "  - {shape: disk, center: [0, 0], radius: 0.8, phase: solid}\n"
             "species:\n"
             "  - {name: a, diffusivity: {gas: 1.0}, initial: 1.0}\n"
             "interfaces:\n"
             "  - {name: wall, phases: [gas, solid], model: %s/v2_wall_env.so, slots: {a: a}}\n"
             "time: {end: 0.2}\n"
             "output: {file: xw.h5}\n",
             fixtures);
    const int l = rc_load(&c, &s, "xw.yaml", text, NULL, 0) == 0;
    const int ok2 = l && rc_advance(&s, 0.2) == 0;
    /* the uptake grows with x^2: more on the disk's flanks than at its poles */
    double flank = 0, pole = 0;
    for (size_t e = 0; ok2 && e < s.sc.band[0]->nbi; e++) {
        double x[3];
        rdsph_lat_pos(&s.sc.L, (size_t)s.sc.band[0]->idx[e], x);
        const double g = s.st.m[0][0][e] / s.sc.band[0]->A[e];
        if (fabs(x[0]) > 0.7)
            flank = fmax(flank, g);
        if (fabs(x[0]) < 0.1)
            pole = fmax(pole, g);
    }
    tap_ok(ok2 && flank > pole,
           "a wall model reading env->x runs implicit: Gamma %.4f on the "
           "flanks, %.4f at the poles",
           flank, pole);
    if (l)
        rc_free(&c, &s);
}

int main(int argc, char **argv)
{
    tap_plan(29);
    bimolecular();
    lh_held();
    deposition();
    lh_closed();
    slab_order();
    flux_face();
    annulus();
    if (argc > 1)
        env_inputs(argv[1]), limited(argv[1]);
    else
        for (int k = 0; k < 4; k++)
            tap_skip("the env inputs' and the wall reading's tests need the fixture directory as "
                     "their argument");
    return tap_done();
}
