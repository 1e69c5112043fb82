/* api.c — the C API of include/rdsph/rdsph.h over the core: the context
 * (settings, registered models, the last error), cases and simulations.
 * The public rdsph_case and rdsph_sim are the core's own structures, opaque
 * to callers; what the API adds to a simulation (its context, its open
 * output) hangs off rdsph_sim.api.  Fields, bands, balances and outputs:
 * fields.c. */
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api.h"

/* ---- errors ---- */

void rdsph_api_clear(rdsph_context *ctx)
{
    if (ctx)
        ctx->error.code = RDSPH_OK, ctx->error.message[0] = 0;
}

int rdsph_api_fail(rdsph_context *ctx, const rdsph_err *e)
{
    if (ctx) {
        ctx->error.code = e->code ? e->code : RDSPH_EFAIL;
        rdsph_err_format(e, "error", ctx->error.message, sizeof ctx->error.message);
    }
    return e->code ? e->code : RDSPH_EFAIL;
}

int rdsph_api_failf(rdsph_context *ctx, int code, const char *fmt, ...)
{
    if (ctx) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(ctx->error.message, sizeof ctx->error.message, fmt, ap);
        va_end(ap);
        ctx->error.code = code;
    }
    return code;
}

/* ---- the context ---- */

rdsph_context *rdsph_context_new(void)
{
    return calloc(1, sizeof(rdsph_context));
}

void rdsph_context_free(rdsph_context *ctx)
{
    if (!ctx)
        return;
    for (int g = 0; g < RDSPH_API_GEOMETRIES; g++)
        if (ctx->geo[g].owner) {
            rdsph_shared_fini(&ctx->geo[g].sh);
            rdsph_case_fini(ctx->geo[g].owner);
            free(ctx->geo[g].owner), free(ctx->geo[g].images);
        }
    free(ctx);
}

int rdsph_context_share_geometry(rdsph_context *ctx, int on)
{
    rdsph_api_clear(ctx);
    ctx->share = on != 0;
    return RDSPH_OK;
}

long rdsph_context_geometry_builds(const rdsph_context *ctx)
{
    long n = 0;
    for (int g = 0; g < RDSPH_API_GEOMETRIES; g++)
        if (ctx->geo[g].owner)
            n += ctx->geo[g].sh.geometry_builds;
    return n;
}

/* The sizes and content hashes of c's images (the manifest's image lines
 * without their paths: the same file may be reached by other paths, and
 * two files of one name in two directories differ): malloc'd. */
static char *image_key(const rdsph_case *c)
{
    char *m = rdsph_inputs_manifest(c), *out = m ? calloc(strlen(m) + 1, 1) : NULL;
    size_t o = 0;
    for (const char *l = m; out && l && *l;) {
        const char *e = strchr(l, '\n');
        const size_t n = e ? (size_t)(e - l) : strlen(l);
        char kind[16] = "", size[32] = "", hash[32] = "";
        if (sscanf(l, "%15s %*s %31s %31s", kind, size, hash) == 3 && !strcmp(kind, "image"))
            o += (size_t)sprintf(out + o, "%s %s;", size, hash);
        l += n + (e != NULL);
    }
    free(m);
    return out;
}

/* The context's geometry of c, built on first use from the context's own
 * copy of c (the lattice, geometry and bands outlive the caller's case);
 * NULL with err set on failure, or when every slot holds another. */
static rdsph_shared *geometry_of(rdsph_context *ctx, const rdsph_case *c, rdsph_err *err)
{
    char *images = image_key(c);
    if (!images) {
        rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        return NULL;
    }
    int g = 0;
    while (g < RDSPH_API_GEOMETRIES && ctx->geo[g].owner &&
           (strcmp(ctx->geo[g].owner->geometry_key, c->geometry_key) ||
            strcmp(ctx->geo[g].images, images)))
        g++;
    if (g == RDSPH_API_GEOMETRIES || ctx->geo[g].owner)
        free(images);
    if (g == RDSPH_API_GEOMETRIES) {
        rdsph_err_set(err, RDSPH_EINPUT,
                      "the context already holds %d geometries: share_geometry keeps at most "
                      "that many (use another context)",
                      RDSPH_API_GEOMETRIES);
        return NULL;
    }
    if (ctx->geo[g].owner)
        return &ctx->geo[g].sh;
    rdsph_case *own = calloc(1, sizeof *own);
    if (!own) {
        free(images);
        rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        return NULL;
    }
    rdsph_plugin_registry = &ctx->reg;
    int rc = rdsph_case_load(own, c->file, c->resolved, NULL, 0, err);
    rdsph_plugin_registry = NULL;
    rdsph_sim first;
    if (!rc) { /* building a simulation of it fills the cache */
        rc = rdsph_sim_init_shared(&first, own, 0, &ctx->geo[g].sh, err);
        rdsph_sim_fini(&first);
    }
    if (rc) {
        rdsph_shared_fini(&ctx->geo[g].sh);
        memset(&ctx->geo[g].sh, 0, sizeof ctx->geo[g].sh);
        rdsph_case_fini(own);
        free(own), free(images);
        return NULL;
    }
    ctx->geo[g].owner = own, ctx->geo[g].images = images;
    return &ctx->geo[g].sh;
}

const rdsph_error *rdsph_context_error(const rdsph_context *ctx)
{
    static const rdsph_error none = {RDSPH_ENOMEM, "no context (out of memory?)"};
    return ctx ? &ctx->error : &none;
}

int rdsph_context_set_plugin_path(rdsph_context *ctx, const char *dirs)
{
    rdsph_api_clear(ctx);
    if (dirs && strlen(dirs) >= sizeof ctx->reg.path)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "the plugin path has %zu characters; at most %zu",
                               strlen(dirs), sizeof ctx->reg.path - 1);
    snprintf(ctx->reg.path, sizeof ctx->reg.path, "%s", dirs ? dirs : "");
    return RDSPH_OK;
}

int rdsph_context_set_cache_dir(rdsph_context *ctx, const char *dir)
{
    rdsph_api_clear(ctx);
    if (dir && strlen(dir) >= sizeof ctx->cache)
        return rdsph_api_failf(ctx, RDSPH_EINPUT,
                               "the cache directory has %zu characters; at most %zu", strlen(dir),
                               sizeof ctx->cache - 1);
    snprintf(ctx->cache, sizeof ctx->cache, "%s", dir ? dir : "");
    return RDSPH_OK;
}

int rdsph_context_set_threads(rdsph_context *ctx, int threads)
{
    rdsph_api_clear(ctx);
    if (threads < 0 || threads > 1024)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "threads must be 0 to 1024, got %d", threads);
    ctx->threads = threads;
    return RDSPH_OK;
}

int rdsph_context_register_model(rdsph_context *ctx, const rdsph_model *m)
{
    rdsph_api_clear(ctx);
    rdsph_err err;
    int v2 = 0;
    if (!m)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "rdsph_context_register_model: no descriptor");
    if (rdsph_plugin_check_descriptor("(a registered model)", m, &v2, &err))
        return rdsph_api_fail(ctx, &err);
    for (int k = 0; k < ctx->reg.n; k++)
        if (!strcmp(ctx->reg.m[k]->name, m->name)) {
            ctx->reg.m[k] = m; /* registered again: the newer one */
            return RDSPH_OK;
        }
    if (ctx->reg.n == RDSPH_REGISTRY_MAX)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "at most %d models may be registered",
                               RDSPH_REGISTRY_MAX);
    ctx->reg.m[ctx->reg.n++] = m;
    return RDSPH_OK;
}

/* ---- cases ---- */

static int case_open(rdsph_context *ctx, const char *file, const char *text,
                     const char *const *overrides, int n, rdsph_case **out)
{
    rdsph_api_clear(ctx);
    *out = NULL;
    if (n < 0 || (n > 0 && !overrides))
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "%d overrides given without their array", n);
    rdsph_case *c = calloc(1, sizeof *c);
    if (!c)
        return rdsph_api_failf(ctx, RDSPH_ENOMEM, "out of memory");
    rdsph_err err;
    rdsph_plugin_registry = &ctx->reg; /* the context's models, while this case loads */
    const int rc = rdsph_case_load(c, file, text, overrides, n, &err);
    rdsph_plugin_registry = NULL;
    if (rc) {
        rdsph_case_fini(c);
        free(c);
        return rdsph_api_fail(ctx, &err);
    }
    *out = c;
    return RDSPH_OK;
}

int rdsph_case_open(rdsph_context *ctx, const char *path, const char *const *overrides, int n,
                    rdsph_case **out)
{
    if (!path)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "rdsph_case_open: no path");
    return case_open(ctx, path, NULL, overrides, n, out);
}

int rdsph_case_open_string(rdsph_context *ctx, const char *text, const char *name,
                           const char *const *overrides, int n, rdsph_case **out)
{
    if (!text)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "rdsph_case_open_string: no text");
    return case_open(ctx, name && *name ? name : "(string)", text, overrides, n, out);
}

void rdsph_case_close(rdsph_case *c)
{
    if (!c)
        return;
    rdsph_case_fini(c);
    free(c);
}

const char *rdsph_case_resolved(const rdsph_case *c)
{
    return c->resolved ? c->resolved : "";
}

int rdsph_case_dimension(const rdsph_case *c)
{
    return c->dim;
}

double rdsph_case_end_time(const rdsph_case *c)
{
    return c->t_end;
}

const double *rdsph_case_output_times(const rdsph_case *c, int *n)
{
    *n = c->nout;
    return c->tout;
}

int rdsph_case_nspecies(const rdsph_case *c)
{
    return c->nsp;
}

const char *rdsph_case_species(const rdsph_case *c, int i)
{
    return i >= 0 && i < c->nsp ? c->sp[i].name : NULL;
}

int rdsph_case_nphases(const rdsph_case *c)
{
    return c->nph;
}

const char *rdsph_case_phase(const rdsph_case *c, int i)
{
    return i >= 0 && i < c->nph ? c->phase[i] : NULL;
}

int rdsph_case_ninterfaces(const rdsph_case *c)
{
    return c->nif;
}

const char *rdsph_case_interface(const rdsph_case *c, int k)
{
    return k >= 0 && k < c->nif ? c->ifc[k].name : NULL;
}

/* ---- simulations ---- */

int rdsph_sim_create(rdsph_context *ctx, const rdsph_case *c, rdsph_sim **out)
{
    rdsph_api_clear(ctx);
    *out = NULL;
    rdsph_sim *s = calloc(1, sizeof *s);
    rdsph_api_sim *a = calloc(1, sizeof *a);
    if (!s || !a) {
        free(s), free(a);
        return rdsph_api_failf(ctx, RDSPH_ENOMEM, "out of memory");
    }
    if (ctx->threads || c->threads)
        omp_set_num_threads(ctx->threads ? ctx->threads : c->threads);
    rdsph_err err;
    rdsph_shared *sh = ctx->share ? geometry_of(ctx, c, &err) : NULL;
    const int rc = ctx->share && !sh ? err.code
                   : sh              ? rdsph_sim_init_shared(s, c, 0, sh, &err)
                                     : rdsph_sim_init(s, c, 0, &err);
    if (rc) {
        rdsph_sim_fini(s);
        free(s), free(a);
        return rdsph_api_fail(ctx, &err);
    }
    a->ctx = ctx;
    s->api = a;
    *out = s;
    return RDSPH_OK;
}

void rdsph_sim_destroy(rdsph_sim *s)
{
    if (!s)
        return;
    rdsph_api_sim *a = s->api;
    if (a) {
        rdsph_api_output_close(s);
        free(a);
    }
    rdsph_sim_fini(s);
    free(s);
}

char *rdsph_sim_plan(const rdsph_sim *s)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return NULL;
    rdsph_sim_print_plan(s, f);
    fclose(f);
    return buf;
}

void rdsph_sim_plan_info(const rdsph_sim *s, rdsph_plan_info *info)
{
    memset(info, 0, sizeof *info);
    info->particles = s->sc.L.nint;
    info->memory_bytes = rdsph_sim_memory(s->c, s);
    info->dt = s->dt;
    info->dt_limit = s->dt_limit ? s->dt_limit : "";
    info->steps = rdsph_sim_planned_steps(s);
    char why[256];
    const rdsph_api_sim *a = s->api;
    rdsph_estimate_dir = a && a->ctx ? a->ctx->cache : NULL;
    const double sec = rdsph_estimate(s, info->steps, s->c->nout, why, sizeof why);
    rdsph_estimate_dir = NULL;
    info->seconds = sec == sec && sec >= 0 ? sec : 0;
}

void rdsph_context_interrupt(rdsph_context *ctx)
{
    if (ctx)
        ctx->stop = 1;
}

/* before each step: an interrupt stops there; while an output is open,
 * its series' rows */
static int before_step(rdsph_sim *s, double dt, int last, void *arg)
{
    (void)dt, (void)last;
    rdsph_api_sim *a = arg;
    if (a->ctx && a->ctx->stop) {
        a->ctx->stop = 0;
        return rdsph_err_set(
            &s->fail, RDSPH_INTERRUPTED,
            "interrupted at t = %g (step %ld), between steps: advance again to continue", s->st.t,
            s->st.step);
    }
    if (a->open && rdsph_series_record(&a->out.ser, s, 0)) {
        return rdsph_err_set(&s->fail, RDSPH_ENOMEM, "out of memory for the output's series");
    }
    return 0;
}

int rdsph_sim_advance(rdsph_sim *s, double t)
{
    rdsph_api_sim *a = s->api;
    rdsph_context *ctx = a ? a->ctx : NULL;
    rdsph_api_clear(ctx);
    rdsph_err_set(&s->fail, RDSPH_OK, "%s", "");
    if (!isfinite(t) || (t - s->st.t) / s->dt > RDSPH_MAX_STEPS)
        return rdsph_api_failf(ctx, RDSPH_EINPUT,
                               "rdsph_sim_advance: t = %g would take %.3g steps of %g from t = %g; "
                               "a finite time within %.0e steps is allowed",
                               t, isfinite(t) ? (t - s->st.t) / s->dt : HUGE_VAL, s->dt, s->st.t,
                               (double)RDSPH_MAX_STEPS);
    const int rc = rdsph_sim_advance_to(s, t, a ? before_step : NULL, a);
    if (rc == RDSPH_EINPUT)
        rdsph_err_set(&s->fail, rc, "rdsph_sim_advance: t = %g is before the simulation's time %g",
                      t, s->st.t);
    if (rc)
        return rdsph_api_failf(ctx, rc, "%s", s->fail.message);
    return RDSPH_OK;
}

double rdsph_sim_time(const rdsph_sim *s)
{
    return s->st.t;
}

long rdsph_sim_steps(const rdsph_sim *s)
{
    return s->st.step;
}

const char *rdsph_sim_error(const rdsph_sim *s)
{
    return s->fail.message;
}
