/* surface_diffusion.c — surface diffusion, eq. (8), eq. (9) and eq. (10) of Adami et al.
 *
 *   eq. (10): grad Gamma_i = n sum_j (Gamma_i - Gamma_j) grad W_ij / sum_j r_ij W'_ij
 *             over interface particles only (full support is missing at fringes);
 *   lambda_i = D_s |grad c_i| P_i grad Gamma_i;
 *   eq. (9):  dm_i/dt = sum_j (lambda_i V_i^2 + lambda_j V_j^2) . grad W_ij,
 * antisymmetric per pair, so surface mass is conserved to round-off.
 * Forward Euler, one instance per interface with a mobile slot species.
 *
 * P is the tangential projector I - n n of eq. (8) in `tangential` mode.
 * The default `diffuse` mode keeps P = I: the diffuse-interface form
 * div(|grad c| D_s grad Gamma)/|grad c| (Raetz & Voigt), which equals eq. (8)
 * for Gamma constant along normals but also relaxes Gamma across the band;
 * with the projection the band's layers decouple and a cos(theta) mode on a
 * circle decays 13 % too slowly (DESIGN, measured).  |grad c_i| is A_i/V_i.
 * The naive twin is surface_diffusion_naive.c. */
#include "surface_diffusion.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* dm = L(G) for diffusivity Ds; G must be current (eq. (11)) on all entries. */
static void surface_rate(const surfdiff *sd, double Ds, const double *G, double *dm)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    const rdsph_stencil *st = &L->st;
    const int dim = L->dim, tang = sd->tangential;
    const double V = L->V;
    const long nbi = (long)b->nbi;
    double *lam = sd->lam;
#pragma omp parallel for schedule(static)
    for (long e = 0; e < nbi; e++) {
        const long i = b->idx[e];
        double num[3] = {0, 0, 0}, den = 0;
        for (int q = 0; q < st->n; q++) {
            const int j = b->map[i + st->off[q]];
            if (j < 0)
                continue;
            const double dG = G[j] - G[e];
            for (int d = 0; d < 3; d++)
                num[d] += dG * st->e[q][d] * st->lap[q];
            den += st->r[q] * st->r[q] * st->lap[q];
        }
        double g[3] = {0, 0, 0};
        if (den > 0)
            for (int d = 0; d < dim; d++)
                g[d] = dim * num[d] / den;
        if (tang) {
            const double *n = b->nrm + 3 * e;
            double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
            for (int d = 0; d < 3; d++)
                g[d] -= gn * n[d];
        }
        const double f = Ds * b->A[e] / V;
        for (int d = 0; d < 3; d++)
            lam[3 * e + d] = f * g[d];
    }
    for (size_t e = b->nbi; e < b->nb; e++) /* mirror images */
        for (int d = 0; d < 3; d++)
            lam[3 * e + d] = (b->flip[e] >> d & 1 ? -1 : 1) * lam[3 * (size_t)b->src[e] + d];
#pragma omp parallel for schedule(static)
    for (long e = 0; e < nbi; e++) {
        const long i = b->idx[e];
        const double *li = lam + 3 * e;
        double acc = 0;
        for (int q = 0; q < st->n; q++) {
            const int j = b->map[i + st->off[q]];
            if (j < 0)
                continue;
            const double *lj = lam + 3 * (size_t)j;
            acc += st->lap[q] * ((li[0] + lj[0]) * st->e[q][0] + (li[1] + lj[1]) * st->e[q][1] +
                                 (li[2] + lj[2]) * st->e[q][2]);
        }
        dm[e] = V * V * acc;
    }
}

void rdsph_surface_diffusion_update(surfdiff *sd, double *m, int a, double dt)
{
    double *old = sd->old + (size_t)a * sd->b->nb;
    for (size_t e = 0; e < sd->b->nbi; e++) {
        old[e] = m[e];
        m[e] += dt * sd->dm[e];
    }
}

int rdsph_surface_diffusion_check(surfdiff *sd, rdsph_ctx *ctx, rdsph_fail *err)
{
    const rdsph_band *b = sd->b;
    for (int a = 0; a < sd->ns; a++) {
        if (!sd->diffuse[a])
            continue;
        const double *m = ctx->state->m[sd->k][a];
        for (size_t e = 0; e < b->nbi; e++) {
            if (isfinite(m[e]))
                continue;
            const double g = m[e] / b->A[e];
            for (int c = 0; c < sd->ns; c++)
                if (sd->diffuse[c])
                    memcpy(ctx->state->m[sd->k][c], sd->old + (size_t)c * b->nb,
                           sizeof(double) * b->nbi);
            return rdsph_fail_set(err, RDSPH_ENUMERIC, sd->sp[a], sd->k, b->idx[e],
                                  "non-finite surface concentration", "Gamma = %g", g);
        }
    }
    return 0;
}

static int sd_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err)
{
    surfdiff *sd = state;
    for (int a = 0; a < sd->ns; a++) {
        if (!sd->diffuse[a])
            continue;
        surface_rate(sd, sd->Ds[a], ctx->state->G[sd->k][a], sd->dm);
        rdsph_surface_diffusion_update(sd, ctx->state->m[sd->k][a], a, dt);
    }
    return rdsph_surface_diffusion_check(sd, ctx, err);
}

int rdsph_surface_diffusion_wants(const rdsph_scene *sc, int k)
{
    return k < sc->c->nif && rdsph_scene_surface_diffusion(sc, k);
}

void rdsph_surface_diffusion_free(void *state)
{
    surfdiff *sd = state;
    if (!sd)
        return;
    free(sd->lam), free(sd->dm), free(sd->old);
    free(sd);
}

void *rdsph_surface_diffusion_alloc(const rdsph_scene *sc, int k, rdsph_err *err)
{
    const rdsph_interface *f = &sc->c->ifc[k];
    surfdiff *sd = calloc(1, sizeof *sd);
    if (!sd)
        goto oom;
    sd->sc = sc;
    sd->b = sc->band[k];
    sd->k = k;
    sd->ns = rdsph_scene_slots(sc, k);
    sd->tangential = sd->b->nrm != NULL;
    for (int a = 0; a < sd->ns; a++) {
        sd->sp[a] = f->slot_species[a];
        sd->Ds[a] = sc->c->sp[f->slot_species[a]].Ds[k];
        sd->diffuse[a] = sd->Ds[a] > 0;
    }
    const size_t nb = sd->b->nb + 1;
    sd->lam = malloc(sizeof(double) * 3 * nb);
    sd->dm = malloc(sizeof(double) * nb);
    sd->old = malloc(sizeof(double) * nb * (size_t)sd->ns);
    if (!sd->lam || !sd->dm || !sd->old)
        goto oom;
    return sd;
oom:
    rdsph_surface_diffusion_free(sd);
    rdsph_err_set(err, RDSPH_EFAIL, "out of memory for the surface diffusion on '%s'", f->name);
    return NULL;
}

/* Power iteration on the linear map m -> dm/dt (eq. (11) then eq. (9) and eq. (10))
 * for the most mobile slot, on private copies: its spectral radius rho
 * gives the forward-Euler limit dt < 2/rho. */
double rdsph_surface_diffusion_dt_limit(const void *state, const rdsph_ctx *ctx)
{
    (void)ctx;
    const surfdiff *sd = state;
    const rdsph_band *b = sd->b;
    double dsmax = 0;
    for (int a = 0; a < sd->ns; a++)
        if (sd->diffuse[a] && sd->Ds[a] > dsmax)
            dsmax = sd->Ds[a];
    if (!(dsmax > 0) || b->nbi == 0)
        return HUGE_VAL;
    double *x = calloc(b->nb + 1, sizeof(double)), *g = calloc(b->nb + 1, sizeof(double));
    double *dm = malloc(sizeof(double) * (b->nb + 1));
    surfdiff tmp = *sd; /* private scratch for lambda */
    tmp.lam = malloc(sizeof(double) * 3 * (b->nb + 1));
    if (!x || !g || !dm || !tmp.lam) {
        free(x), free(g), free(dm), free(tmp.lam);
        return HUGE_VAL;
    }
    unsigned long long r = 0x9e3779b97f4a7c15ULL;
    for (size_t e = 0; e < b->nbi; e++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        x[e] = ((double)(r >> 11) * 0x1.0p-53 - 0.5) * b->A[e];
    }
    double rho = 0;
    for (int it = 0; it < 24; it++) {
        rdsph_band_average(b, &sd->sc->L.st, 1, &x, &g);
        surface_rate(&tmp, dsmax, g, dm);
        double nx = 0, ny = 0;
        for (size_t e = 0; e < b->nbi; e++) {
            nx += x[e] * x[e];
            ny += dm[e] * dm[e];
        }
        if (!(nx > 0) || !(ny > 0))
            break;
        rho = fmax(rho, sqrt(ny / nx));
        double sc = 1 / sqrt(ny);
        for (size_t e = 0; e < b->nbi; e++)
            x[e] = dm[e] * sc;
    }
    free(x), free(g), free(dm), free(tmp.lam);
    /* the estimate approaches rho from below: 25 % margin */
    return rho > 0 ? 2.0 / (1.25 * rho) : HUGE_VAL;
}

static void sd_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    const surfdiff *sd = state;
    const rdsph_interface *f = &sc->c->ifc[sd->k];
    size_t n = (size_t)snprintf(buf, len, "%s", sd->tangential ? "tangential" : "diffuse");
    for (int a = 0; a < sd->ns && n < len; a++)
        if (sd->diffuse[a])
            n += (size_t)snprintf(buf + n, len - n, ", %s D_s = %g",
                                  sc->c->sp[f->slot_species[a]].name, sd->Ds[a]);
}

const rdsph_effect_type rdsph_surface_diffusion_type = {
    .name = "surface-diffusion",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = "G,A",
    .writes = "m",
    .wants = rdsph_surface_diffusion_wants,
    .alloc = rdsph_surface_diffusion_alloc,
    .apply = sd_apply,
    .dt_limit = rdsph_surface_diffusion_dt_limit,
    .describe = sd_describe,
    .free = rdsph_surface_diffusion_free,
};
