/* fields.c — the C API's view of a simulation's state: the lattice, the
 * bulk fields in place, phases, soluble masks and volumes, the bands'
 * surface fields, mass balances, outputs and restarts. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "../effects/effect.h"
#include "api.h"

static rdsph_context *ctx_of(const rdsph_sim *s)
{
    return s->api ? ((rdsph_api_sim *)s->api)->ctx : NULL;
}

static int species_index(const rdsph_case *c, const char *name)
{
    for (int sp = 0; name && sp < c->nsp; sp++)
        if (!strcmp(c->sp[sp].name, name))
            return sp;
    return -1;
}

static int interface_index(const rdsph_case *c, const char *name)
{
    for (int k = 0; name && k < c->nif; k++)
        if (!strcmp(c->ifc[k].name, name))
            return k;
    return -1;
}

void rdsph_sim_grid(const rdsph_sim *s, rdsph_grid *g)
{
    const rdsph_lattice *L = &s->sc.L;
    memset(g, 0, sizeof *g);
    g->dim = L->dim;
    for (int d = 0; d < 3; d++) {
        g->shape[d] = (size_t)L->N[2 - d];
        g->lo[d] = (size_t)L->g[2 - d];
        g->n[d] = (size_t)L->n[2 - d];
    }
    g->dx = L->dx;
    rdsph_lat_pos(L, 0, g->origin);
    g->volume = L->V;
}

double *rdsph_sim_concentration(rdsph_sim *s, const char *species)
{
    const int sp = species_index(s->c, species);
    if (sp < 0 || s->c->sp[sp].surface_only) {
        rdsph_api_failf(ctx_of(s), RDSPH_EINPUT, "no bulk field of species '%s'",
                        species ? species : "(null)");
        return NULL;
    }
    return s->st.C[sp];
}

const unsigned char *rdsph_sim_phases(const rdsph_sim *s)
{
    return s->sc.L.phase;
}

int rdsph_sim_soluble(const rdsph_sim *s, const char *species, unsigned char *mask)
{
    const int sp = species_index(s->c, species);
    if (sp < 0)
        return rdsph_api_failf(ctx_of(s), RDSPH_EINPUT, "no species '%s'",
                               species ? species : "(null)");
    const rdsph_lattice *L = &s->sc.L;
    for (size_t i = 0; i < L->np; i++)
        mask[i] = (unsigned char)(s->c->sp[sp].soluble[L->phase[i]] != 0);
    return RDSPH_OK;
}

void rdsph_sim_volumes(const rdsph_sim *s, const char *species, double *v)
{
    const int sp = species_index(s->c, species);
    const double *vol = sp >= 0 ? s->sc.vol[sp] : s->sc.vf;
    const rdsph_lattice *L = &s->sc.L;
    for (size_t i = 0; i < L->np; i++)
        v[i] = L->V * rdsph_vol(vol, (long)i);
}

const long *rdsph_sim_band(const rdsph_sim *s, const char *interface, size_t *n,
                           const double **area)
{
    const int k = interface_index(s->c, interface);
    const rdsph_band *b = k >= 0 ? s->sc.band[k] : NULL;
    *n = b ? b->nbi : 0;
    if (area)
        *area = b ? b->A : NULL;
    return b ? b->idx : NULL;
}

double *rdsph_sim_surface(rdsph_sim *s, const char *interface, const char *species, char which)
{
    const int k = interface_index(s->c, interface), sp = species_index(s->c, species);
    if (k < 0 || !s->sc.band[k] || sp < 0 || (which != 'G' && which != 'm')) {
        rdsph_api_failf(ctx_of(s), RDSPH_EINPUT,
                        "no surface field '%c' of species '%s' on interface '%s'", which,
                        species ? species : "(null)", interface ? interface : "(null)");
        return NULL;
    }
    for (int a = 0; a < rdsph_scene_slots(&s->sc, k); a++)
        if (s->c->ifc[k].slot_species[a] == sp)
            return which == 'G' ? s->st.G[k][a] : s->st.m[k][a];
    rdsph_api_failf(ctx_of(s), RDSPH_EINPUT, "species '%s' is not on interface '%s'", species,
                    interface);
    return NULL;
}

int rdsph_sim_refresh(rdsph_sim *s)
{
    rdsph_context *ctx = ctx_of(s);
    rdsph_api_clear(ctx);
    rdsph_err err;
    for (int k = 0; k < s->c->nif; k++)
        if (s->sc.band[k] &&
            rdsph_band_average(s->sc.band[k], &s->sc.L, rdsph_scene_slots(&s->sc, k), s->st.m[k],
                               s->st.G[k]))
            return rdsph_api_failf(ctx, RDSPH_ENOMEM, "out of memory");
    const rdsph_lattice *L = &s->sc.L;
    for (int sp = 0; sp < s->c->nsp; sp++) {
        const double *C = s->st.C[sp], lo = s->sc.cmin[sp];
        for (size_t i = 0; C && !s->c->sp[sp].surface_only && i < L->np; i++) {
            double x[3];
            if (rdsph_lat_pos(L, i, x) ||
                (isfinite(C[i]) && (C[i] >= lo || !s->c->sp[sp].soluble[L->phase[i]])))
                continue; /* finite everywhere; not below the floor where it dissolves */
            return rdsph_api_failf(ctx, RDSPH_EINPUT,
                                   "rdsph_sim_refresh: species '%s' is %g at particle %zu, x = "
                                   "(%g, %g, %g): the fields must be finite and >= %g (its "
                                   "floor)",
                                   s->c->sp[sp].name, C[i], i, x[0], x[1], x[2], lo);
        }
    }
    (void)err;
    /* the fields as they are now are the mass balance's reference: what
     * the caller wrote is a source, not an error */
    for (int sp = 0; sp < s->c->nsp; sp++) {
        double b, m;
        rdsph_sim_mass(s, sp, &b, &m, NULL);
        s->mass0[sp] = b + m - s->inflow[sp] + s->ledger[RDSPH_LEDGER_CONV(sp)] -
                       s->ledger[RDSPH_LEDGER_CLIP(sp)];
    }
    return RDSPH_OK;
}

int rdsph_sim_mass_balance(const rdsph_sim *s, const char *species, rdsph_species_balance *b)
{
    const int sp = species_index(s->c, species);
    memset(b, 0, sizeof *b);
    if (sp < 0)
        return rdsph_api_failf(ctx_of(s), RDSPH_EINPUT, "no species '%s'",
                               species ? species : "(null)");
    rdsph_sim_mass(s, sp, &b->bulk, &b->surface, NULL);
    b->initial = s->mass0[sp];
    b->inflow = s->inflow[sp];
    b->converted = s->ledger[RDSPH_LEDGER_CONV(sp)];
    /* as the run's summary: round-off set to zero is booked, not lost */
    const double bal = b->bulk + b->surface - b->initial - b->inflow + b->converted -
                       s->ledger[RDSPH_LEDGER_CLIP(sp)];
    const double ref = fmax(fabs(b->initial), fabs(b->bulk) + fabs(b->surface));
    b->error = ref > 0 ? fabs(bal) / ref : fabs(bal);
    return RDSPH_OK;
}

void rdsph_api_output_close(rdsph_sim *s)
{
    rdsph_api_sim *a = s->api;
    if (a && a->open) {
        rdsph_output_close(&a->out);
        a->open = 0;
    }
}

int rdsph_sim_close_output(rdsph_sim *s)
{
    rdsph_api_sim *a = s->api;
    rdsph_api_clear(ctx_of(s));
    if (a && a->open) {
        const int rc = rdsph_output_close(&a->out);
        a->open = 0;
        if (rc)
            return rdsph_api_failf(ctx_of(s), RDSPH_EFAIL, "closing the output failed");
    }
    return RDSPH_OK;
}

/* the output a is writing is path's (the same file) */
static int same_output(const rdsph_api_sim *a, const char *path)
{
    struct stat x, y;
    return a->open && a->out.path && stat(a->out.path, &x) == 0 && stat(path, &y) == 0 &&
           x.st_dev == y.st_dev && x.st_ino == y.st_ino;
}

int rdsph_sim_write(rdsph_sim *s, const char *path)
{
    rdsph_api_sim *a = s->api;
    rdsph_context *ctx = ctx_of(s);
    rdsph_api_clear(ctx);
    if (!a || !path)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "rdsph_sim_write: no path");
    rdsph_err err;
    int rc = rdsph_sim_sync(s);
    if (rc)
        return rdsph_api_failf(ctx, rc, "%s", s->fail.message);
    if (!same_output(a, path)) {
        rdsph_api_output_close(s);
        if ((rc = rdsph_output_open(&a->out, path, s, &err))) {
            rdsph_output_close(&a->out); /* its lock and file, whatever was made */
            return rdsph_api_fail(ctx, &err);
        }
        a->open = 1;
    }
    if (rdsph_series_record(&a->out.ser, s, 1)) /* the series' row at this time */
        return rdsph_api_failf(ctx, RDSPH_ENOMEM, "out of memory for the output's series");
    if ((rc = rdsph_output_write(&a->out, s, &err)))
        return rdsph_api_fail(ctx, &err);
    return RDSPH_OK;
}

int rdsph_sim_restart(rdsph_sim *s, const char *path)
{
    rdsph_api_sim *a = s->api;
    rdsph_context *ctx = ctx_of(s);
    rdsph_api_clear(ctx);
    if (!a || !path)
        return rdsph_api_failf(ctx, RDSPH_EINPUT, "rdsph_sim_restart: no path");
    rdsph_api_output_close(s);
    /* what a refused restart must leave as it was: the fields and counters */
    rdsph_snapshot q;
    double mass0[RDSPH_MAXSP], inflow[2 * RDSPH_MAXSP], ledger[2 * RDSPH_LEDGER_N];
    const double t = s->st.t;
    const long step = s->st.step;
    memcpy(mass0, s->mass0, sizeof mass0), memcpy(inflow, s->inflow, sizeof inflow);
    memcpy(ledger, s->ledger, sizeof ledger);
    if (rdsph_snapshot_take(&q, s))
        return rdsph_api_failf(ctx, RDSPH_ENOMEM, "out of memory");
    rdsph_err err;
    const int rc = rdsph_output_resume(&a->out, path, s, &err);
    if (rc) {
        rdsph_output_close(&a->out); /* its lock and file, whatever was opened */
        rdsph_snapshot_restore(&q, s);
        s->st.t = t, s->st.step = step;
        memcpy(s->mass0, mass0, sizeof mass0), memcpy(s->inflow, inflow, sizeof inflow);
        memcpy(s->ledger, ledger, sizeof ledger);
    }
    rdsph_snapshot_free(&q);
    if (rc)
        return rdsph_api_fail(ctx, &err);
    a->open = 1;
    return RDSPH_OK;
}
