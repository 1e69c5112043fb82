/* validation_bulk_time.c — bulk diffusion stepped by accuracy (time.bulk:
 * implicit, SDIRK2, and rkl2) on the hollow cylinder with a no-flux inner
 * wall (annulus-noflux.yaml, dx = 0.05, C = 1 held at r >= 2, C = 0 at
 * t = 0):
 *   - the time error, against the other scheme at a step 4-8x shorter
 *     (two integrators that share only the operator), falls as dt^2;
 *   - forward Euler's at its stable step is far larger: the reason to
 *     step by accuracy;
 *   - the error against the series solution (the space error, once dt is
 *     resolved) stays within its limit;
 *   - mass: the balance closes to round-off;
 *   - a long step from the discontinuous start that would undershoot is
 *     taken again in parts;
 *   - --naive (the reference kernels, explicit only) refuses time.bulk at
 *     its line and column, and so does dt: auto (no step of its own).
 * Limits are 2.5x the measured values; orders the measured less ~0.2. */
#include "reference/reference.h"
#include "runcase.h"
#include "tap.h"

#define T_END 1.0

typedef struct run_out {
    double *C[2]; /* C at t = 0.5 and 1 (np) */
    double rms_exact, balance;
    long split, steps;
} run_out;

/* The case with scheme and dt (dt 0: auto, explicit), C kept at the two
 * times; -1 on failure. */
static int run(const char *scheme, double dt, double dx, double t_end, run_out *o)
{
    char s_dt[64], s_sch[64], s_dx[64], s_end[64];
    snprintf(s_sch, sizeof s_sch, "time.bulk=%s", scheme);
    snprintf(s_dt, sizeof s_dt, "time.dt=%.17g", dt);
    snprintf(s_dx, sizeof s_dx, "dx=%.17g", dx);
    snprintf(s_end, sizeof s_end, "time.end=%.17g", t_end);
    const char *sets[5] = {s_sch, s_dx, s_end};
    int ns = 3;
    if (t_end < 1) /* the case's output times lie beyond */
        sets[ns++] = "output.times=[0.05, 0.1]";
    if (dt > 0)
        sets[ns++] = s_dt;
    rdsph_case c;
    rdsph_sim s;
    memset(o, 0, sizeof *o);
    if (rc_load(&c, &s, "annulus-noflux.yaml", NULL, sets, ns))
        return -1;
    const double times[2] = {0.5 * t_end, t_end};
    for (int k = 0; k < 2; k++) {
        if (rc_advance(&s, times[k]))
            return rc_free(&c, &s), -1;
        o->C[k] = malloc(sizeof(double) * s.sc.L.np);
        memcpy(o->C[k], s.st.C[0], sizeof(double) * s.sc.L.np);
    }
    o->rms_exact = rc_cylinder_rms(&c, &s, 1, 0, 0);
    o->balance = rc_balance(&s);
    o->split = s.ctx.bulk_split, o->steps = s.st.step;
    printf("# %s dt = %g (dx = %g): %ld steps, RMS against the series %.4e, balance %.2e, %ld "
           "steps in parts\n",
           scheme, dt > 0 ? dt : s.dt, dx, s.st.step, o->rms_exact, o->balance, o->split);
    rc_free(&c, &s);
    return 0;
}

/* RMS of a - b over the fluid particles (C = 0 in the solid for both) */
static double rms_diff(const double *a, const double *b, size_t np)
{
    double se = 0;
    long n = 0;
    for (size_t i = 0; i < np; i++)
        if (a[i] != 0 || b[i] != 0)
            se += (a[i] - b[i]) * (a[i] - b[i]), n++;
    return n ? sqrt(se / (double)n) : 0;
}

static void run_free(run_out *o)
{
    free(o->C[0]), free(o->C[1]);
}

/* scheme at dt = 0.004, 0.002, 0.001 against ref: the time error at t = 1
 * falls with order >= order_min, and at dt = 0.004 within err_max */
static void time_order(const char *scheme, const run_out *ref, size_t np, double order_min,
                       double err_max, double exact_max, double *e4)
{
    const double dts[3] = {0.004, 0.002, 0.001};
    double e[3][2];
    int ok = 1;
    for (int r = 0; r < 3 && ok; r++) {
        run_out o;
        ok = run(scheme, dts[r], 0.05, T_END, &o) == 0;
        if (ok) {
            for (int k = 0; k < 2; k++)
                e[r][k] = rms_diff(o.C[k], ref->C[k], np);
            if (r == 1) {
                tap_ok(o.balance <= 2.5e-15, "%s: the mass balance closes to %.2e (limit 2.5e-15)",
                       scheme, o.balance);
                tap_ok(o.rms_exact <= exact_max,
                       "%s dt = 0.002: RMS error against the series at t = 1 is %.3e (limit %.2g)",
                       scheme, o.rms_exact, exact_max);
            }
        }
        run_free(&o);
    }
    if (!tap_ok(ok, "%s runs at dt = 0.004, 0.002, 0.001", scheme))
        return;
    for (int k = 0; k < 2; k++)
        printf("# %s t = %g: time error %.3e %.3e %.3e, pairwise orders %.2f %.2f\n", scheme,
               0.5 * (k + 1), e[0][k], e[1][k], e[2][k], log2(e[0][k] / e[1][k]),
               log2(e[1][k] / e[2][k]));
    const double ord = log2(e[0][1] / e[2][1]) / 2;
    tap_ok(ord >= order_min, "%s: the time error at t = 1 falls with order %.2f (>= %.3g)", scheme,
           ord, order_min);
    tap_ok(e[0][1] <= err_max, "%s dt = 0.004: time error %.3e at t = 1 (limit %.2g)", scheme,
           e[0][1], err_max);
    *e4 = e[0][1];
}

static void naive_refused(void)
{
    static const char text[] =
        "dimension: 2\ndx: 0.1\ndomain: {min: [0, 0], max: [1, 1], boundaries: {x-: {fixed: "
        "{A: 1}}}}\nphases: [gas]\nspecies: [{name: A, diffusivity: {gas: 1}, initial: 0}]\n"
        "time: {end: 0.1, dt: 0.01,\n       bulk: implicit}\n";
    rdsph_case c;
    rdsph_sim s;
    rdsph_err err;
    int rc = rdsph_case_load(&c, "naive.yaml", text, NULL, 0, &err);
    if (!rc)
        rc = rdsph_sim_init(&s, &c, RDSPH_SIM_NAIVE, &err), rdsph_sim_fini(&s);
    const char *m = rc_err(&err);
    printf("# %s\n", m);
    tap_ok(rc == RDSPH_EINPUT && strstr(m, "naive.yaml:7:14") && strstr(m, "no naive twin"),
           "--naive refuses time.bulk: implicit at naive.yaml:7:14");
    rdsph_case_fini(&c);
    /* and dt: auto, which it has no step of its own for */
    const char *sets[] = {"time.dt=auto"};
    rc = rdsph_case_load(&c, "auto.yaml", text, sets, 1, &err);
    if (!rc)
        rc = rdsph_sim_init(&s, &c, 0, &err), rdsph_sim_fini(&s);
    m = rc_err(&err);
    printf("# %s\n", m);
    tap_ok(rc == RDSPH_EINPUT && strstr(m, "auto.yaml:7:14") && strstr(m, "give time.dt"),
           "time.bulk: implicit with dt: auto is refused at auto.yaml:7:14, asking for time.dt");
    rdsph_case_fini(&c);
}

int main(void)
{
    tap_plan(16);
    run_out ri, rr, ex;
    /* the references: each scheme at a short step, for the other */
    const int ok = run("implicit", 0.00025, 0.05, T_END, &ri) == 0 &&
                   run("rkl2", 0.00025, 0.05, T_END, &rr) == 0 &&
                   run("explicit", 0, 0.05, T_END, &ex) == 0;
    if (!tap_ok(ok, "the references run"))
        return tap_done();
    const size_t np = 8100; /* 90 x 90 at dx = 0.05 */
    /* measured: RKL2 time errors 8.85e-7 / 2.48e-7 / 7.1e-8 (orders 1.83,
     * 1.80 against SDIRK2 at dt/16); SDIRK2 5.65e-7 / 1.48e-7 / 4.4e-8
     * (1.93, 1.76 against RKL2 at dt/16); series RMS 5.3e-5 (the space
     * error), balance <= 6e-16 */
    double e_rkl = 0, e_imp = 0;
    time_order("rkl2", &ri, np, 1.6, 2.2e-6, 1.35e-4, &e_rkl);
    time_order("implicit", &rr, np, 1.65, 1.4e-6, 1.35e-4, &e_imp);
    /* forward Euler at its stable step (dt = 0.00117): measured 1.04e-4,
     * 118 x RKL2's at 3.4 x the step */
    const double e_ex = rms_diff(ex.C[1], ri.C[1], np);
    tap_ok(e_ex >= 40 * e_rkl,
           "forward Euler's time error at its stable step, %.3e, is %.0f x RKL2's at dt = 0.004 "
           "(>= 40)",
           e_ex, e_ex / e_rkl);
    tap_ok(ex.rms_exact <= 2.3e-4,
           "forward Euler: RMS error against the series at t = 1 is %.3e (limit 2.3e-4)",
           ex.rms_exact);
    run_free(&ri), run_free(&rr), run_free(&ex);
    /* the discontinuous start at dx = 0.025, dt = 0.004 (12 x the explicit
     * step): SDIRK2's first steps would undershoot (C = -2.4e-10); they are
     * taken in parts (measured: 2 steps, in up to 4 parts) */
    run_out p;
    const int pr = run("implicit", 0.004, 0.025, 0.1, &p);
    tap_ok(pr == 0 && p.split >= 1 && p.split <= 5,
           "SDIRK2 from a discontinuous start at 12 x the explicit step: %ld steps taken again "
           "in parts (1 to 5), the run completes",
           p.split);
    run_free(&p);
    naive_refused();
    return tap_done();
}
