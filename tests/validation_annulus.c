/* validation_annulus.c — the hollow cylinder of section 4 against the
 * Carslaw & Jaeger series: RMS error over the fluid particles of the
 * annulus (1 < r < 2) must stay within a limit of C0 at dx = 0.05 at
 * t = 0.1, 0.5, 1 (and 5 for the Robin wall), and the errors at dx = 0.1,
 * 0.05 and 0.025 must converge with an observed order of at least a
 * limit: the
 * least-squares slope of log(error) against log(dx) over the three (for
 * equally spaced log dx, the order between the coarsest and the finest).
 * Pairwise orders are printed; where the error is ~1e-4 they scatter with
 * how the lattice meets the inner wall.  Argument: noflux|neumann|robin. */
#include "reference/reference.h"
#include "runcase.h"
#include "tap.h"

typedef struct wall {
    const char *name, *file;
    double D, K, Ceq, q0;
    double times[4];
    int nt;
    double rms_max, order_min; /* limits: 2-3 x the measured error, the measured order less ~0.2 */
} wall;

static const wall walls[] = {
    /* measured (dx = 0.05): RMS 0.054-0.109 %, orders 1.51-2.21 */
    {"noflux", "annulus-noflux.yaml", 1, 0, 0, 0, {0.1, 0.5, 1}, 3, 0.003, 1.3},
    /* measured: RMS 0.053-0.103 %, orders 1.54-2.00 */
    {"neumann", "annulus-neumann.yaml", 1, 0, 0, 0.1, {0.1, 0.5, 1}, 3, 0.003, 1.3},
    /* measured: RMS 0.51-0.87 %, orders 0.97-1.46 (first order: the Robin
     * flux reads the band particles' own C, not the wall's) */
    {"robin", "annulus-robin.yaml", 0.1, 1, 0.5, 0, {0.1, 0.5, 1, 5}, 4, 0.015, 0.8},
};

/* RMS errors at each time for spacing dx; returns -1 on failure. */
static int run(const wall *w, double dx, double *rms)
{
    char s_dx[64], s_res[96], s_min[96], s_max[96];
    snprintf(s_dx, sizeof s_dx, "dx=%.17g", dx);
    snprintf(s_res, sizeof s_res, "reservoirs.outer.region.radius=2");
    snprintf(s_min, sizeof s_min, "domain.min=[-2.3, -2.3]");
    snprintf(s_max, sizeof s_max, "domain.max=[2.3, 2.3]");
    const char *sets[] = {s_dx, s_res, s_min, s_max};
    rdsph_case c;
    rdsph_sim s;
    if (rc_load(&c, &s, w->file, NULL, sets, 4))
        return -1;
    rdsph_cylinder_ref ref;
    rdsph_cylinder_ref_init(&ref, 1, 2, 1, w->D, w->K, w->Ceq, w->q0, 4000);
    int gas = rdsph_case_phase_index(&c, "gas");
    double t0 = rdsph_wtime();
    for (int k = 0; k < w->nt; k++) {
        if (rc_advance(&s, w->times[k]))
            return -1;
        double se = 0;
        long n = 0;
        for (size_t i = 0; i < s.sc.L.np; i++) {
            double x[3];
            if (rdsph_lat_pos(&s.sc.L, i, x) || s.sc.L.phase[i] != gas)
                continue;
            double r = hypot(x[0], x[1]);
            if (r < 1 || r > 2)
                continue;
            double e = s.st.C[0][i] - rdsph_cylinder_ref_eval(&ref, r, s.st.t);
            se += e * e;
            n++;
        }
        rms[k] = sqrt(se / (double)n);
    }
    rdsph_cylinder_ref_fini(&ref);
    printf("# %s dx = %g: %zu particles, %ld steps, %.2f s (including the reference)\n", w->name,
           dx, s.sc.L.nint, s.st.step, rdsph_wtime() - t0);
    rc_free(&c, &s);
    return 0;
}

int main(int argc, char **argv)
{
    const wall *w = NULL;
    for (int i = 0; i < 3; i++)
        if (argc > 1 && !strcmp(argv[1], walls[i].name))
            w = &walls[i];
    if (!w) {
        printf("usage: validation_annulus noflux|neumann|robin [fine]\n");
        return 2;
    }
    double dxs[3] = {0.1, 0.05, 0.025}, rms[3][4];
    const int nres = 3;
    tap_plan(nres + 2 * w->nt);
    for (int r = 0; r < nres; r++)
        if (!tap_ok(run(w, dxs[r], rms[r]) == 0, "%s wall runs at dx = %g", w->name, dxs[r]))
            return tap_done();
    for (int k = 0; k < w->nt; k++) {
        printf("# %s t = %g: RMS", w->name, w->times[k]);
        for (int r = 0; r < nres; r++)
            printf("  dx=%g: %.4e", dxs[r], rms[r][k]);
        printf("\n");
        tap_ok(rms[1][k] <= w->rms_max,
               "%s t = %g: RMS error %.4f%% of C0 at dx = 0.05 (limit %.2g%%)", w->name,
               w->times[k], 100 * rms[1][k], 100 * w->rms_max);
        double mx = 0, my = 0, sxy = 0, sxx = 0;
        for (int r = 0; r < nres; r++)
            mx += log(dxs[r]) / nres, my += log(rms[r][k]) / nres;
        for (int r = 0; r < nres; r++) {
            sxy += (log(dxs[r]) - mx) * (log(rms[r][k]) - my);
            sxx += (log(dxs[r]) - mx) * (log(dxs[r]) - mx);
        }
        printf("# pairwise orders: %.2f, %.2f\n", log(rms[0][k] / rms[1][k]) / log(2.0),
               log(rms[1][k] / rms[2][k]) / log(2.0));
        tap_ok(sxy / sxx >= w->order_min,
               "%s t = %g: observed order %.2f over dx = 0.1, 0.05, 0.025 (>= %.2g)", w->name,
               w->times[k], sxy / sxx, w->order_min);
    }
    return tap_done();
}
