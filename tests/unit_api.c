/* unit_api.c — the C API (rdsph/rdsph.h) as a program uses it, linked to
 * the shared librdsph alone (no internal header): errors with their
 * position, registered models refused and accepted, the band's area
 * against the circle's circumference, fields written in place and
 * checked, a backwards advance refused, write and restart continuing
 * bitwise, the conformance battery on a registered model.  TAP output. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <rdsph/model.h>
#include <rdsph/rdsph.h>

#define TWO_PI 6.283185307179586

#define NCHECKS 21 /* every ok() below runs once */
static int n_ok, n_fail;
static void ok(int cond, const char *what, const char *detail)
{
    printf("%s %d - %s\n", cond ? "ok" : "not ok", ++n_ok, what);
    if (!cond) {
        n_fail++;
        if (detail)
            printf("# %s\n", detail);
    }
}

static int decay_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                       const double *G, double *J, double *R)
{
    (void)env, (void)G, (void)J;
    for (size_t i = 0; i < n; i++)
        R[i] = -p[0] * C[i];
    return 0;
}
static int decay_jac(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                     const double *G, double *dJdC, double *dJdG, double *dRdC, double *dRdG)
{
    (void)env, (void)C, (void)G, (void)dJdC, (void)dJdG, (void)dRdG;
    for (size_t i = 0; i < n; i++)
        dRdC[i] = -p[0];
    return 0;
}
static const rdsph_model_slot slots[] = {{"a", RDSPH_READS_C, "decaying species"}};
static const rdsph_model_param params[] = {{"k", "1/time", 1.0, 0, 0.0, HUGE_VAL, "rate"}};
static const unsigned char cr[] = {1, 0}, sinks[] = {1};
static const rdsph_model decay = {.abi = RDSPH_MODEL_ABI,
                                  .struct_size = sizeof(rdsph_model),
                                  .name = "api_decay",
                                  .version = "1",
                                  .summary = "r = -k C",
                                  .nslots = 1,
                                  .slots = slots,
                                  .nparams = 1,
                                  .params = params,
                                  .kind = RDSPH_MODEL_BULK,
                                  .coupling_r = cr,
                                  .rates = decay_rates,
                                  .rates_jacobian = decay_jac,
                                  .sinks = sinks};

int main(int argc, char **argv)
{
    printf("1..%d\n", NCHECKS); /* the plan first: a run that stops early fails */
    const char *cases = argc > 1 ? argv[1] : "cases", *plugins = argc > 2 ? argv[2] : "";
    char path[1024], buf[512];
    rdsph_context *ctx = rdsph_context_new();
    ok(ctx && rdsph_context_error(ctx)->code == 0 && !rdsph_context_set_plugin_path(ctx, plugins),
       "a context, searching the build tree's plugins", NULL);
    ok(RDSPH_VERSION_NUMBER > 0 &&
           !strncmp(rdsph_version(), RDSPH_VERSION_STRING, strlen(RDSPH_VERSION_STRING)),
       "the header's version is the library's", rdsph_version());
    /* errors: one type, code and positioned message */
    rdsph_case *bad = NULL;
    int rc = rdsph_case_open_string(ctx, "dimension: 2\ndx: -1\n", "bad.yaml", NULL, 0, &bad);
    const rdsph_error *e = rdsph_context_error(ctx);
    ok(rc == RDSPH_EINPUT && e->code == RDSPH_EINPUT && !bad &&
           !strncmp(e->message, "bad.yaml:2:5: error: 'dx' must be a number > 0", 46),
       "a bad case: RDSPH_EINPUT and FILE:LINE:COL in the message", e->message);
    ok(!strcmp(rdsph_strerror(e->code), "bad input") &&
           !strcmp(rdsph_strerror(RDSPH_ENUMERIC), "numerical failure") &&
           !strcmp(rdsph_strerror(RDSPH_OK), "success") &&
           !strcmp(rdsph_strerror(RDSPH_ENOMEM), "out of memory") &&
           !strcmp(rdsph_strerror(12345), "unknown error code"),
       "rdsph_strerror names the codes, and an unknown one as such", rdsph_strerror(e->code));
    rdsph_model broken = decay;
    broken.rates = NULL;
    rc = rdsph_context_register_model(ctx, &broken);
    ok(rc == RDSPH_EINPUT && strstr(rdsph_context_error(ctx)->message, "api_decay"),
       "a descriptor without rates() is refused, naming it", rdsph_context_error(ctx)->message);
    ok(rdsph_context_register_model(ctx, &decay) == 0, "a good descriptor is registered",
       rdsph_context_error(ctx)->message);
    char *json = NULL;
    rc = rdsph_context_check_model(ctx, "api_decay", &json);
    ok(rc == 0 && json && strstr(json, "\"pass\": true"), "the battery passes the registered model",
       json ? json : rdsph_context_error(ctx)->message);
    free(json);
    /* the band of the annulus: its area against the circumference 2 pi */
    snprintf(path, sizeof path, "%s/annulus-robin.yaml", cases);
    const char *sets[] = {"time.end=0.2", "output.times=[0.1, 0.2]", "output.reference=null"};
    rdsph_case *c = NULL;
    rdsph_sim *s = NULL, *s2 = NULL;
    rc = rdsph_case_open(ctx, path, sets, 3, &c);
    ok(rc == 0 && rdsph_case_nspecies(c) == 1 && !strcmp(rdsph_case_species(c, 0), "A") &&
           rdsph_case_ninterfaces(c) == 1 && !strcmp(rdsph_case_interface(c, 0), "wall") &&
           rdsph_case_end_time(c) == 0.2,
       "a case file with overrides", rdsph_context_error(ctx)->message);
    if (rc || rdsph_sim_create(ctx, c, &s)) {
        printf("# %s\n", rdsph_context_error(ctx)->message);
        return 1;
    }
    size_t nb = 0;
    const double *area = NULL;
    const long *idx = rdsph_sim_band(s, "wall", &nb, &area);
    double A = 0;
    for (size_t q = 0; q < nb; q++)
        A += area[q];
    snprintf(buf, sizeof buf, "%zu band particles, area %.6f vs 2 pi = %.6f", nb, A, TWO_PI);
    /* measured: 6.2776 (-0.09 %) at dx = 0.05 */
    ok(idx && nb > 100 && fabs(A / (TWO_PI)-1) < 3e-3, "the band's area is the circle's", buf);
    /* fields in place: a NaN written is caught by refresh, naming the species */
    rdsph_grid g;
    rdsph_sim_grid(s, &g);
    double *C = rdsph_sim_concentration(s, "A");
    const size_t mid = (g.lo[0] * g.shape[1] + g.lo[1] + 2) * g.shape[2] + g.lo[2] + 2;
    const double keep = C[mid];
    C[mid] = NAN;
    rc = rdsph_sim_refresh(s);
    ok(rc != 0 && strstr(rdsph_context_error(ctx)->message, "'A'"),
       "a NaN written into the field is refused by refresh, naming the species",
       rdsph_context_error(ctx)->message);
    C[mid] = keep;
    ok(rdsph_sim_refresh(s) == 0, "... and the field put back passes", NULL);
    unsigned char *sol = malloc(g.shape[0] * g.shape[1] * g.shape[2]);
    const unsigned char *ph = rdsph_sim_phases(s);
    size_t nsol = 0, ngas = 0;
    rdsph_sim_soluble(s, "A", sol);
    for (size_t q = 0; q < g.shape[0] * g.shape[1] * g.shape[2]; q++)
        nsol += sol[q], ngas += ph[q] == 0;
    ok(nsol == ngas && nsol > 0, "A dissolves exactly in the gas", NULL);
    free(sol);
    /* advance, write, restart: the continued run is bitwise the straight one */
    ok(rdsph_sim_advance(s, 0.1) == 0 && rdsph_sim_time(s) == 0.1, "advanced to t = 0.1",
       rdsph_context_error(ctx)->message);
    ok(rdsph_sim_advance(s, 0.05) == RDSPH_EINPUT, "advancing backwards is refused",
       rdsph_context_error(ctx)->message);
    remove("api_restart.h5"), remove("api_restart.xmf");
    ok(rdsph_sim_write(s, "api_restart.h5") == 0, "written", rdsph_context_error(ctx)->message);
    ok(rdsph_sim_create(ctx, c, &s2) == 0 && rdsph_sim_restart(s2, "api_restart.h5") != 0 &&
           strstr(rdsph_context_error(ctx)->message, "another rdsph run is writing this output"),
       "a restart from an output another simulation writes is refused",
       rdsph_context_error(ctx)->message);
    rdsph_sim_destroy(s2);
    ok(rdsph_sim_close_output(s) == 0, "the output closed", NULL);
    ok(rdsph_sim_create(ctx, c, &s2) == 0 && rdsph_sim_restart(s2, "api_restart.h5") == 0 &&
           rdsph_sim_time(s2) == 0.1 && rdsph_sim_steps(s2) == rdsph_sim_steps(s),
       "a second simulation restarts from the file at t = 0.1", rdsph_context_error(ctx)->message);
    rdsph_sim_advance(s, 0.2), rdsph_sim_advance(s2, 0.2);
    const double *C1 = rdsph_sim_concentration(s, "A"), *C2 = rdsph_sim_concentration(s2, "A");
    const double *m1 = rdsph_sim_surface(s, "wall", "A", 'm');
    const double *m2 = rdsph_sim_surface(s2, "wall", "A", 'm');
    ok(!memcmp(C1, C2, sizeof(double) * g.shape[0] * g.shape[1] * g.shape[2]) && m1 && m2 &&
           !memcmp(m1, m2, sizeof(double) * nb),
       "... and at t = 0.2 both are bitwise equal (bulk and surface)", NULL);
    rdsph_species_balance b;
    rdsph_sim_mass_balance(s2, "A", &b);
    snprintf(buf, sizeof buf, "balance error %.2e", b.error);
    ok(b.error < 1e-13 && b.inflow > 0, "the restarted run's balance holds", buf);
    /* a refused restart leaves no lock: the same path can be written */
    rdsph_sim *s3 = NULL;
    remove("api_missing.h5"), remove("api_missing.xmf");
    ok(rdsph_sim_create(ctx, c, &s3) == 0 && rdsph_sim_restart(s3, "api_missing.h5") != 0 &&
           rdsph_sim_write(s3, "api_missing.h5") == 0,
       "a refused restart leaves no lock behind: the path is written next",
       rdsph_context_error(ctx)->message);
    rdsph_sim_destroy(s3);
    remove("api_missing.h5"), remove("api_missing.xmf");
    rdsph_sim_destroy(s2);
    rdsph_sim_destroy(s);
    rdsph_case_close(c);
    remove("api_restart.h5"), remove("api_restart.xmf");
    rdsph_context_free(ctx);
    if (n_ok != NCHECKS)
        printf("# %d checks ran, the plan says %d\n", n_ok, NCHECKS);
    return n_fail != 0 || n_ok != NCHECKS;
}
