/* upscale_uptake.c — `rdsph upscale --uptake`: the case's own chemistry
 * run as written (its boundaries, interfaces, reactions, time.end), the
 * species' surface and bulk mass per volume of the box sampled at 40
 * times, and the volume-averaged uptake fitted by a first-order law
 *   q(t) = q_inf (1 - exp(-k t)),
 * q_inf the effective capacity (mass per volume) and k the effective rate
 * of uptake (least squares: q_inf linear, k by golden section on log k);
 * with the case's surface diffusion and again without it, which says how
 * much surface diffusion adds to the transport into the structure. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../case/case.h"
#include "../integrate/sim.h"
#include "upscale.h"

/* the residual of q_inf (1 - e^{-k t}) with the best q_inf for this k */
static double misfit(const rdsph_uptake_run *u, double k, double *qinf)
{
    double sf = 0, ff = 0;
    for (int i = 0; i < u->n; i++) {
        const double f = -expm1(-k * u->t[i]);
        sf += u->surf[i] * f, ff += f * f;
    }
    const double q = ff > 0 ? sf / ff : 0;
    double r = 0;
    for (int i = 0; i < u->n; i++) {
        const double d = u->surf[i] + q * expm1(-k * u->t[i]);
        r += d * d;
    }
    *qinf = q;
    return r;
}

static void fit(rdsph_uptake_run *u)
{
    const double T = u->t[u->n - 1];
    double a = log(1e-3 / T), b = log(1e4 / T), q;
    const double g = (sqrt(5.0) - 1) / 2;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = misfit(u, exp(x1), &q), f2 = misfit(u, exp(x2), &q);
    for (int it = 0; it < 200 && b - a > 1e-10; it++) {
        if (f1 < f2)
            b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = misfit(u, exp(x1), &q);
        else
            a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = misfit(u, exp(x2), &q);
    }
    u->rate = exp(0.5 * (a + b));
    const double r = misfit(u, u->rate, &u->capacity);
    const double last = fabs(u->surf[u->n - 1]);
    u->misfit = last > 0 ? sqrt(r / u->n) / last : 0;
    /* the data fix the capacity only once the uptake bends over: k T >= 1
     * (63 % of it reached by the end); before, it is a line */
    if (!(u->rate * T >= 1))
        u->capacity = u->rate = NAN;
}

/* One transient run of the case (nosd: no surface diffusion) into u. */
static int run_one(const char *file, const char *const *sets, int nsets, const char *sp_name,
                   int nosd, const char *scheme, int quiet, rdsph_uptake_run *u, rdsph_err *err)
{
    const char *all[RDSPH_UPSCALE_MAXSETS + 4];
    int n = 0;
    for (int i = 0; i < nsets; i++)
        all[n++] = sets[i];
    char sd[256];
    if (nosd) {
        snprintf(sd, sizeof sd, "species.%s.surface_diffusivity=0", sp_name);
        all[n++] = sd;
    }
    if (scheme) { /* time.bulk: auto's choice for the case as given */
        all[n++] = scheme;
        if (!strcmp(scheme, "time.bulk=rkl2"))
            all[n++] = "time.exchange=coupled";
    }
    rdsph_case c;
    rdsph_sim s;
    memset(&s, 0, sizeof s);
    int rc = rdsph_case_load(&c, file, NULL, all, n, err);
    int sp = 0;
    for (int i = 0; !rc && i < c.nsp; i++)
        if (strcmp(c.sp[i].name, sp_name) == 0)
            sp = i;
    if (!rc)
        rc = rdsph_sim_init(&s, &c, 0, err);
    const double t0 = rdsph_wtime();
    const int tty = !quiet && isatty(2);
    double box = 1;
    for (int a = 0; a < c.dim; a++)
        box *= c.hi[a] - c.lo[a];
    u->n = 0;
    for (int q = 1; !rc && q <= RDSPH_UPTAKE_SAMPLES; q++) {
        const double t = c.t_end * q / RDSPH_UPTAKE_SAMPLES;
        rdsph_sim_target(&s, t);
        rc = rdsph_sim_advance_to(&s, t, NULL, NULL);
        if (rc) {
            rdsph_err_set(err, rc, "the uptake run%s: %s", nosd ? " without surface diffusion" : "",
                          s.fail.message);
            break;
        }
        double mb, ms;
        rdsph_sim_mass(&s, sp, &mb, &ms, NULL);
        u->t[u->n] = t, u->surf[u->n] = ms / box, u->bulk[u->n] = mb / box;
        u->n++;
        if (tty)
            fprintf(stderr, "\r  uptake run%s: t = %-10.4g (%d/%d, %.0f s)",
                    nosd ? " without surface diffusion" : "", t, q, RDSPH_UPTAKE_SAMPLES,
                    rdsph_wtime() - t0);
    }
    if (tty)
        fprintf(stderr, "\r%70s\r", "");
    u->seconds = rdsph_wtime() - t0;
    if (!rc)
        fit(u);
    rdsph_sim_fini(&s);
    rdsph_case_fini(&c);
    return rc;
}

int rdsph_upscale_uptake(const char *file, const char *const *sets, int nsets, const char *sp,
                         int quiet, rdsph_uptake *u, rdsph_err *err)
{
    memset(u, 0, sizeof *u);
    rdsph_case c;
    int rc = rdsph_case_load(&c, file, NULL, sets, nsets, err);
    int has_sd = 0, has_if = 0;
    for (int i = 0; !rc && i < c.nsp; i++)
        if (strcmp(c.sp[i].name, sp) == 0)
            for (int k = 0; k < c.nif; k++)
                for (int a = 0; a < c.ifc[k].plugin->model.nslots; a++)
                    if (c.ifc[k].slot_species[a] == i) {
                        has_sd |= c.sp[i].Ds[k] > 0;
                        has_if = 1;
                    }
    /* time.bulk: auto decides by D_s too: the run without it takes the
     * case's choice, so that the two differ in surface diffusion alone */
    const char *scheme =
        !rc && c.bulk_why[0]
            ? c.bulk_implicit == RDSPH_BULK_RKL2 ? "time.bulk=rkl2" : "time.bulk=explicit"
            : NULL;
    rdsph_case_fini(&c);
    if (rc)
        return rc;
    if (!has_if)
        return rdsph_err_set(err, RDSPH_EINPUT,
                             "--uptake: no interface of the case takes up '%s' (give an "
                             "interface whose model has a slot for it, or another --species)",
                             sp);
    rc = run_one(file, sets, nsets, sp, 0, NULL, quiet, &u->with, err);
    if (!rc && has_sd)
        rc = run_one(file, sets, nsets, sp, 1, scheme, quiet, &u->without, err);
    u->has_sd = has_sd;
    u->done = !rc;
    return rc;
}
