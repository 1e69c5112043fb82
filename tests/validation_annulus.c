/* validation_annulus.c — the hollow cylinder of section 4 (and its 3D
 * companion, the spherical shell) against series solutions: RMS error over
 * the fluid particles of the annulus (1 < r < 2) must stay within a limit
 * of C0 at dx = 0.05 at every listed time, and the errors at dx = 0.1,
 * 0.05 and 0.025 must converge with an observed order of at least a limit:
 * the least-squares slope of log(error) against log(dx) over the three (for
 * equally spaced log dx, the order between the coarsest and the finest).
 *
 * Robin walls also check the far field (r > 1 + 3 dx, beyond the band): the
 * exchange reads the concentration at the wall (band_wall.c) and the bulk
 * gives what it loses where the lattice blocks the wall's flux (the sharp
 * sink, exchange_commit.c), so that both the far field and the band are
 * second order (the band kept a first-order lead with the sink spread over
 * the areas of eq. (7), docs/validation.md).  Pairwise orders are
 * printed.  Argument: noflux | neumann | robin | robin-steady | robin-stiff |
 * shell. */
#include "reference/reference.h"
#include "runcase.h"
#include "tap.h"

typedef struct wall {
    const char *name, *file, *text;
    double D, K, Ceq, q0;
    const char *sets[4]; /* extra overrides of the case */
    double times[4];
    int nt;
    double rms_max, order_min; /* limits: 2-3 x the measured error, the measured order less ~0.2 */
    double far_order_min;      /* Robin: the far field's order, or 0 */
    double late_max;           /* Robin: the RMS limit at the last time (dx = 0.05), or 0 */
    double m4_max; /* the last time's cos 4 theta error on the ring r = 1.5 (dx = 0.025), or 0 */
} wall;

/* the spherical shell a = 1 < r < b = 2 in the octant x, y, z > 0 (the
 * symmetry faces are exact mirrors, docs/method.md) */
static const char shell_text[] =
    "dimension: 3\ndx: 0.05\ndomain: {min: [0, 0, 0], max: [2.2, 2.2, 2.2]}\n"
    "phases: [gas, solid]\n"
    "geometry: [{shape: sphere, center: [0, 0, 0], radius: 1.0, phase: solid}]\n"
    "species: [{name: A, diffusivity: {gas: 0.12}, initial: 0.0}]\n"
    "interfaces: [{name: wall, phases: [gas, solid], model: robin, slots: {species: A}, "
    "parameters: {K: 1.5, Ceq: 0.4}}]\n"
    "reservoirs: [{name: outer, region: {shape: sphere, center: [0, 0, 0], radius: 2.0, "
    "invert: true}, values: {A: 1.0}}]\n"
    "time: {end: 8}\n";

static const wall walls[] = {
    /* measured (dx = 0.05): RMS 0.0088-0.088 %, orders 1.77-2.55 (with the
     * lattice's staircase volumes: 0.054-0.109 %, orders 1.51-2.21, the
     * pairwise -0.26 to 4.2; the last time's limit fails with them) */
    {"noflux",
     "annulus-noflux.yaml",
     NULL,
     1,
     0,
     0,
     0,
     {NULL},
     {0.1, 0.5, 1},
     3,
     0.0025,
     1.55,
     0,
     2.7e-4,
     0},
    /* measured: RMS 0.017-0.088 %, orders 1.18-1.99: the dx = 0.1 level is
     * the better at t = 0.5 (pairwise 0.83, 1.53), and next to the wall the
     * exchange's splitting from the diffusion leaves a layer of O(dt/dx)
     * (it shrinks 5x at a quarter of the dt; docs/validation.md) */
    {"neumann",
     "annulus-neumann.yaml",
     NULL,
     1,
     0,
     0,
     0.1,
     {NULL},
     {0.1, 0.5, 1},
     3,
     0.0025,
     1.0,
     0,
     0,
     0},
    /* measured: RMS 0.0038-0.463 %, orders 1.70-2.15 (the lowest at t = 5,
     * where the errors are 1.2e-4 / 3.8e-5 / 1.1e-5); the far field's
     * 1.65-2.23 */
    {"robin",
     "annulus-robin.yaml",
     NULL,
     0.1,
     1,
     0.5,
     0,
     {NULL},
     {0.1, 0.5, 1, 5},
     4,
     0.012,
     1.5,
     1.45,
     1.2e-4,
     0},
    /* the same to its steady state (t = 10 is within 1e-3 of it): measured
     * RMS 0.0048 %, orders 2.10, the far field's 2.07, the cos 4 theta
     * error on r = 1.5 2.85e-7 at dx = 0.025.  With the averaged normal's
     * direction in the areas of eq. (7) and in the wall's lead, that error
     * was 1.6e-6 at dx = 0.025 and 1.9e-6 at 0.0125: it did not converge,
     * and the steady RMS order of the finest pair (0.025 -> 0.0125) was 0.4
     * (it is 2.1; docs/validation.md) */
    {"robin-steady",
     "annulus-robin.yaml",
     NULL,
     0.1,
     1,
     0.5,
     0,
     {"time.end=40"},
     {10, 40},
     2,
     1.5e-4,
     1.9,
     1.85,
     1.5e-4,
     8e-7},
    /* a stiff wall, K/D = 62.5: measured RMS 0.0080-0.295 %, orders 1.57-2.11,
     * the far field's 1.63-2.11 */
    {"robin-stiff",
     "annulus-robin.yaml",
     NULL,
     0.04,
     2.5,
     0.3,
     0,
     {"species.A.diffusivity.gas=0.04", "interfaces.wall.parameters.K=2.5",
      "interfaces.wall.parameters.Ceq=0.3", "time.end=10"},
     {0.5, 2, 10},
     3,
     0.008,
     1.35,
     1.4,
     2.4e-4,
     0},
    /* the 3D shell: measured RMS 0.0100-0.146 %, orders 2.01-2.28, the far
     * field's 1.89-2.24 */
    {"shell",
     "shell.yaml",
     shell_text,
     0.12,
     1.5,
     0.4,
     0,
     {NULL},
     {0.5, 2, 8},
     3,
     0.004,
     1.8,
     1.65,
     3e-4,
     0},
};
#define NWALLS ((int)(sizeof walls / sizeof walls[0]))

static char **extra_set; /* argv[2..]: more overrides (studies), up to 4 */
static int n_extra;

/* RMS errors at each time for spacing dx, over all fluid particles of the
 * annulus and over those beyond the band; returns -1 on failure. */
static int run(const wall *w, double dx, double *rms, double *far, double *m4)
{
    const int shell = w->text != NULL;
    char s_dx[64];
    snprintf(s_dx, sizeof s_dx, "dx=%.17g", dx);
    const char *sets[14] = {s_dx};
    int ns = 1;
    if (!shell) {
        sets[ns++] = "reservoirs.outer.region.radius=2";
        sets[ns++] = "domain.min=[-2.3, -2.3]";
        sets[ns++] = "domain.max=[2.3, 2.3]";
    }
    for (int k = 0; k < 4 && w->sets[k]; k++)
        sets[ns++] = w->sets[k];
    for (int q = 0; q < n_extra; q++) /* a study's overrides from the command line */
        sets[ns++] = extra_set[q];
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, w->file, w->text, sets, ns))
        return -1;
    rdsph_cylinder_ref cyl;
    rdsph_sphere_ref sph;
    if (shell)
        rdsph_sphere_ref_init(&sph, 1, 2, 1, w->D, w->K, w->Ceq, w->q0, 4000);
    else
        rdsph_cylinder_ref_init(&cyl, 1, 2, 1, w->D, w->K, w->Ceq, w->q0, 4000);
    int gas = rdsph_case_phase_index(&c, "gas");
    double t0 = rdsph_wtime();
    for (int k = 0; k < w->nt; k++) {
        if (rc_advance(&s, w->times[k]))
            return -1;
        double se = 0, sf = 0, ring[6] = {0}; /* n, sum e, e cos, e sin, cos, sin */
        long n = 0, nf = 0;
        for (size_t i = 0; i < s.sc.L.np; i++) {
            double x[3];
            if (rdsph_lat_pos(&s.sc.L, i, x) || s.sc.L.phase[i] != gas)
                continue;
            double r = shell ? sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) : hypot(x[0], x[1]);
            if (r < 1 || r > 2)
                continue;
            double ref = shell ? rdsph_sphere_ref_eval(&sph, r, s.st.t)
                               : rdsph_cylinder_ref_eval(&cyl, r, s.st.t);
            double e = s.st.C[0][i] - ref;
            se += e * e;
            n++;
            if (r > 1 + 3 * dx)
                sf += e * e, nf++;
            if (!shell && fabs(r - 1.5) < 0.1) {
                const double th = 4 * atan2(x[1], x[0]);
                ring[0] += 1, ring[1] += e, ring[2] += e * cos(th), ring[3] += e * sin(th);
                ring[4] += cos(th), ring[5] += sin(th);
            }
        }
        rms[k] = sqrt(se / (double)n);
        far[k] = sqrt(sf / (double)nf);
        /* the amplitude of the error's cos 4 theta (the lattice's own
         * symmetry) about its mean on the ring */
        if (ring[0] > 0) {
            const double mean = ring[1] / ring[0];
            m4[k] = 2 / ring[0] * hypot(ring[2] - mean * ring[4], ring[3] - mean * ring[5]);
        }
    }
    if (shell)
        rdsph_sphere_ref_fini(&sph);
    else
        rdsph_cylinder_ref_fini(&cyl);
    printf("# %s dx = %g: %zu particles, %ld steps, %.2f s (including the reference)\n", w->name,
           dx, s.sc.L.nint, s.st.step, rdsph_wtime() - t0);
    rc_free(&c, &s);
    return 0;
}

/* least-squares slope of log e against log dx */
static double order(const double *dxs, const double *e, int n)
{
    double mx = 0, my = 0, sxy = 0, sxx = 0;
    for (int r = 0; r < n; r++)
        mx += log(dxs[r]) / n, my += log(e[r]) / n;
    for (int r = 0; r < n; r++) {
        sxy += (log(dxs[r]) - mx) * (log(e[r]) - my);
        sxx += (log(dxs[r]) - mx) * (log(dxs[r]) - mx);
    }
    return sxy / sxx;
}

int main(int argc, char **argv)
{
    const wall *w = NULL;
    for (int i = 0; i < NWALLS; i++)
        if (argc > 1 && !strcmp(argv[1], walls[i].name))
            w = &walls[i];
    if (!w) {
        printf("usage: validation_annulus noflux|neumann|robin|robin-steady|robin-stiff|shell "
               "[KEY=VALUE]\n");
        return 2;
    }
    extra_set = argv + 2, n_extra = argc > 6 ? 4 : argc > 2 ? argc - 2 : 0;
    double dxs[3] = {0.1, 0.05, 0.025}, rms[3][4], far[3][4], m4[3][4] = {{0}};
    const int nres = 3;
    tap_plan(nres + (w->far_order_min > 0 ? 3 : 2) * w->nt + (w->late_max > 0) + (w->m4_max > 0));
    for (int r = 0; r < nres; r++)
        if (!tap_ok(run(w, dxs[r], rms[r], far[r], m4[r]) == 0, "%s wall runs at dx = %g", w->name,
                    dxs[r]))
            return tap_done();
    for (int k = 0; k < w->nt; k++) {
        double e[3], f[3];
        printf("# %s t = %g: RMS", w->name, w->times[k]);
        for (int r = 0; r < nres; r++)
            printf("  dx=%g: %.4e", dxs[r], rms[r][k]), e[r] = rms[r][k], f[r] = far[r][k];
        printf("\n# far field (r > 1 + 3 dx): %.4e %.4e %.4e\n", f[0], f[1], f[2]);
        if (!w->text)
            printf("# cos 4 theta on the ring r = 1.5: %.2e %.2e %.2e\n", m4[0][k], m4[1][k],
                   m4[2][k]);
        tap_ok(e[1] <= w->rms_max, "%s t = %g: RMS error %.4f%% of C0 at dx = 0.05 (limit %.2g%%)",
               w->name, w->times[k], 100 * e[1], 100 * w->rms_max);
        printf("# pairwise orders: %.2f, %.2f (far field %.2f, %.2f)\n",
               log(e[0] / e[1]) / log(2.0), log(e[1] / e[2]) / log(2.0),
               log(f[0] / f[1]) / log(2.0), log(f[1] / f[2]) / log(2.0));
        tap_ok(order(dxs, e, nres) >= w->order_min,
               "%s t = %g: observed order %.2f over dx = 0.1, 0.05, 0.025 (>= %.2g)", w->name,
               w->times[k], order(dxs, e, nres), w->order_min);
        if (w->far_order_min > 0)
            tap_ok(order(dxs, f, nres) >= w->far_order_min,
                   "%s t = %g: the far field's observed order %.2f (>= %.3g)", w->name, w->times[k],
                   order(dxs, f, nres), w->far_order_min);
    }
    if (w->late_max >
        0) /* where the wall's flux has the band in step: well below the limit above */
        tap_ok(rms[1][w->nt - 1] <= w->late_max,
               "%s t = %g: RMS error %.4f%% of C0 at dx = 0.05 (limit %.2g%%)", w->name,
               w->times[w->nt - 1], 100 * rms[1][w->nt - 1], 100 * w->late_max);
    if (w->m4_max > 0)
        tap_ok(m4[2][w->nt - 1] <= w->m4_max,
               "%s t = %g: the error's cos 4 theta on the ring r = 1.5 is %.2e at dx = 0.025 "
               "(limit %.2g)",
               w->name, w->times[w->nt - 1], m4[2][w->nt - 1], w->m4_max);
    return tap_done();
}
