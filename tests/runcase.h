/* runcase.h — test helpers: load a case file with overrides, build the
 * simulation and step it to given times with exact landing. */
#ifndef RDSPH_RUNCASE_H
#define RDSPH_RUNCASE_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case/case.h"
#include "integrate/sim.h"
#include "reference/reference.h"

#ifndef RDSPH_SOURCE_ROOT
#define RDSPH_SOURCE_ROOT "."
#endif

/* Load SOURCE_ROOT/cases/NAME (or an absolute path / inline text) with
 * overrides; exits the test with a message on failure. */
/* The formatted error (one buffer per call site is enough for the tests). */
static inline const char *rc_err(const rdsph_err *e)
{
    static char buf[RDSPH_ERRLEN + 600];
    return rdsph_err_format(e, "error", buf, sizeof buf);
}

static inline int rc_load_flags(rdsph_case *c, rdsph_sim *s, const char *name, const char *text,
                                const char *const *sets, int nsets, int flags)
{
    char path[1024];
    if (name[0] == '/' || text)
        snprintf(path, sizeof path, "%s", name);
    else
        snprintf(path, sizeof path, "%s/cases/%s", RDSPH_SOURCE_ROOT, name);
    rdsph_err err;
    if (rdsph_case_load(c, path, text, sets, nsets, &err)) {
        printf("# case error: %s\n", rc_err(&err));
        rdsph_case_fini(c);
        return -1;
    }
    if (rdsph_sim_init(s, c, flags, &err)) {
        printf("# init error: %s\n", rc_err(&err));
        rdsph_sim_fini(s);
        rdsph_case_fini(c);
        return -1;
    }
    return 0;
}

static inline int rc_load(rdsph_case *c, rdsph_sim *s, const char *name, const char *text,
                          const char *const *sets, int nsets)
{
    return rc_load_flags(c, s, name, text, sets, nsets, 0);
}

/* Step to time t, shortening the last step to land on it (the landing
 * rule of the run loop and the C API, rdsph_sim_advance_to). */
static inline int rc_advance(rdsph_sim *s, double t)
{
    if (rdsph_sim_advance_to(s, t, NULL, NULL)) {
        printf("# numerical failure: %s\n", s->fail.message);
        return -1;
    }
    return 0;
}

static inline void rc_free(rdsph_case *c, rdsph_sim *s)
{
    rdsph_sim_fini(s);
    rdsph_case_fini(c);
}

/* Relative drift of bulk + surface mass of species sp. */
static inline double rc_mass_drift(const rdsph_sim *s, int sp)
{
    double b, m;
    rdsph_sim_mass(s, sp, &b, &m, NULL);
    return fabs(b + m - s->mass0[sp]) / fmax(fabs(s->mass0[sp]), 1e-300);
}

/* The hollow cylinder (a = 1, b = 2, C0 = 1 held at r >= 2): the RMS of
 * species 0's C against its series solution (diffusivity D, Robin K and
 * Ceq; K = 0 a no-flux wall) over the gas particles with 1 <= r <= 2, at
 * the simulation's time. */
static inline double rc_cylinder_rms(const rdsph_case *c, const rdsph_sim *s, double D, double K,
                                     double Ceq)
{
    rdsph_cylinder_ref ref;
    rdsph_cylinder_ref_init(&ref, 1, 2, 1, D, K, Ceq, 0, 4000);
    const int gas = rdsph_case_phase_index(c, "gas");
    double se = 0;
    long n = 0;
    for (size_t i = 0; i < s->sc.L.np; i++) {
        double x[3];
        if (rdsph_lat_pos(&s->sc.L, i, x) || s->sc.L.phase[i] != gas)
            continue;
        const double r = hypot(x[0], x[1]);
        if (r < 1 || r > 2)
            continue;
        const double e = s->st.C[0][i] - rdsph_cylinder_ref_eval(&ref, r, s->st.t);
        se += e * e, n++;
    }
    rdsph_cylinder_ref_fini(&ref);
    return sqrt(se / (double)n);
}

/* The run summary's mass balance of species 0, relative to its bulk
 * (round-off set to zero is booked as clipped). */
static inline double rc_balance(const rdsph_sim *s)
{
    double bulk, surf;
    rdsph_sim_mass(s, 0, &bulk, &surf, NULL);
    return fabs(bulk + surf - s->mass0[0] - s->inflow[0] - s->ledger[RDSPH_LEDGER_CLIP(0)]) /
           fabs(bulk);
}

#endif
