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

/* dm = L(G) for diffusivity Ds; G must be current (eq. (11)) on all
 * entries.  Two sweeps of the band's CSR lists: the gradient of eq. (10)
 * into lambda, then the divergence of eq. (9),
 *   sum_j lap_j (lambda_i + lambda_j) . e_j.
 * DIM is a constant at each call, so the 2D sweep carries two components. */
static inline void surface_rate_dim(const surfdiff *sd, double Ds, const double *restrict G,
                                    double *restrict dm, const int DIM, const int WIDE)
{
    const rdsph_band *b = sd->b;
    const double V = sd->sc->L.V;
    const int tang = sd->tangential;
    const long nbi = (long)b->nbi;
    const size_t *restrict row = b->row;
    const int *restrict col = b->col;
    const short *restrict dcol = b->dcol;
    const unsigned char *restrict sq = b->sq;
    const rdsph_v4 *restrict wq = sd->wq;
#define J(k) (WIDE ? col[k] : dcol[k]) /* neighbour, from the row's base */
    const unsigned *restrict grow = b->grow;
    const int *restrict gsrc = b->gsrc;
    const unsigned char *restrict gq = b->gq, *restrict gq2 = b->gq2;
    const double *restrict ginv = sd->ginv, *restrict A = b->A;
    rdsph_v4 *restrict lam = sd->lam4;
#pragma omp parallel for schedule(dynamic, 8192) if (nbi >= RDSPH_OMP_GRAIN / 4)
    for (long e = 0; e < nbi; e++) {
        const double Ge = G[e];
        const double *restrict Gb = WIDE ? G : G + e;
        /* two partial sums: the FMA latency, not the loads, bounds one chain */
        rdsph_v4 s0 = {0, 0, 0, 0}, s1 = {0, 0, 0, 0};
        size_t k = row[e];
        const size_t end = row[e + 1];
        for (; k + 2 <= end; k += 2) {
            s0 += (Gb[J(k)] - Ge) * wq[sq[k]];
            s1 += (Gb[J(k + 1)] - Ge) * wq[sq[k + 1]];
        }
        if (k < end)
            s0 += (Gb[J(k)] - Ge) * wq[sq[k]];
        for (unsigned q = grow[e]; q < grow[e + 1]; q++) /* mirror images: G of the source */
            s1 += (G[gsrc[q]] - Ge) * wq[gq[q]];
        rdsph_v4 g = (s0 + s1) * ginv[e];
        if (tang) {
            const double *n = b->nrm + 3 * e;
            const double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
            g[0] -= gn * n[0], g[1] -= gn * n[1], g[2] -= gn * n[2];
        }
        if (DIM == 2)
            g[2] = 0;
        lam[e] = g * (Ds * A[e] / V);
    }
    const double V2 = V * V;
#pragma omp parallel for schedule(dynamic, 8192) if (nbi >= RDSPH_OMP_GRAIN / 4)
    for (long e = 0; e < nbi; e++) {
        const rdsph_v4 *restrict lb = WIDE ? lam : lam + e;
        const rdsph_v4 le = lam[e];
        rdsph_v4 s0 = {0, 0, 0, 0}, s1 = {0, 0, 0, 0};
        size_t k = row[e];
        const size_t end = row[e + 1];
        for (; k + 2 <= end; k += 2) {
            s0 += wq[sq[k]] * (le + lb[J(k)]);
            s1 += wq[sq[k + 1]] * (le + lb[J(k + 1)]);
        }
        if (k < end)
            s0 += wq[sq[k]] * (le + lb[J(k)]);
        /* mirror images: lambda_j = flip(lambda_src), and
         * e_q . flip(lambda_src) = e_q2 . lambda_src */
        for (unsigned q = grow[e]; q < grow[e + 1]; q++)
            s1 += wq[gq[q]] * le + wq[gq2[q]] * lam[gsrc[q]];
        const rdsph_v4 t = s0 + s1;
        dm[e] = V2 * ((t[0] + t[1]) + (t[2] + t[3]));
    }
#undef J
}

static void surface_rate(const surfdiff *sd, double Ds, const double *G, double *dm)
{
    const int wide = sd->b->col != NULL;
    if (sd->sc->L.dim == 3 && wide)
        surface_rate_dim(sd, Ds, G, dm, 3, 1);
    else if (sd->sc->L.dim == 3)
        surface_rate_dim(sd, Ds, G, dm, 3, 0);
    else if (wide)
        surface_rate_dim(sd, Ds, G, dm, 2, 1);
    else
        surface_rate_dim(sd, Ds, G, dm, 2, 0);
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

int rdsph_surface_diffusion_slot(surfdiff *sd, rdsph_ctx *ctx, int a, double dt,
                                 rdsph_surface_rate L)
{
    const rdsph_band *b = sd->b;
    double *m = ctx->state->m[sd->k][a];
    L(sd, sd->Ds[a], ctx->state->G[sd->k][a], sd->dm);
    if (sd->heun) {
        if (!sd->mstar) {
            sd->mstar = calloc(b->nb + 1, sizeof(double));
            sd->gstar = calloc(b->nb + 1, sizeof(double));
            sd->dm2 = calloc(b->nb + 1, sizeof(double));
            if (!sd->mstar || !sd->gstar || !sd->dm2)
                return -1;
        }
        for (size_t e = 0; e < b->nbi; e++)
            sd->mstar[e] = m[e] + dt * sd->dm[e];
        double *lat = rdsph_ctx_lattice(ctx, b);
        if (!lat)
            return -1;
        rdsph_band_average_lines(b, &sd->sc->L, 1, &sd->mstar, &sd->gstar, lat);
        L(sd, sd->Ds[a], sd->gstar, sd->dm2);
        for (size_t e = 0; e < b->nbi; e++)
            sd->dm[e] = 0.5 * (sd->dm[e] + sd->dm2[e]);
    }
    rdsph_surface_diffusion_update(sd, m, a, dt);
    return 0;
}

static int sd_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err)
{
    surfdiff *sd = state;
    for (int a = 0; a < sd->ns; a++)
        if (sd->diffuse[a] && rdsph_surface_diffusion_slot(sd, ctx, a, dt, surface_rate))
            return rdsph_fail_set(err, RDSPH_EFAIL, sd->sp[a], sd->k, -1,
                                  "out of memory in the surface diffusion", "%s", "");
    return rdsph_surface_diffusion_check(sd, ctx, err);
}

void rdsph_surface_diffusion_heun(void *state)
{
    ((surfdiff *)state)->heun = 1;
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
    free(sd->lam), free(sd->dm), free(sd->old), free(sd->wq), free(sd->ginv);
    free(sd->lam4), free(sd->mstar), free(sd->gstar), free(sd->dm2);
    free(sd);
}

/* n zeroed 4-lane vectors, aligned for them */
static rdsph_v4 *v4_alloc(size_t n)
{
    rdsph_v4 *v = aligned_alloc(sizeof(rdsph_v4), sizeof(rdsph_v4) * n);
    if (v)
        memset(v, 0, sizeof(rdsph_v4) * n);
    return v;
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
    sd->lam = sc->naive ? malloc(sizeof(double) * 3 * nb) : NULL; /* the naive twin's */
    sd->dm = malloc(sizeof(double) * nb);
    sd->old = malloc(sizeof(double) * nb * (size_t)sd->ns);
    const rdsph_band *b = sd->b;
    const rdsph_stencil *st = &sc->L.st;
    sd->wq = v4_alloc((size_t)st->n + 1);
    sd->lam4 = v4_alloc(nb);
    sd->ginv = malloc(sizeof(double) * nb);
    if ((sc->naive && !sd->lam) || !sd->dm || !sd->old || !sd->wq || !sd->lam4 || !sd->ginv)
        goto oom;
    for (int q = 0; q < st->n; q++)
        for (int d = 0; d < 3; d++)
            sd->wq[q][d] = st->lap[q] * st->e[q][d];
    for (size_t e = 0; e < b->nbi; e++) {
        double den = 0;
        for (size_t k = b->row[e]; k < b->row[e + 1]; k++)
            den += st->r[b->sq[k]] * st->r[b->sq[k]] * st->lap[b->sq[k]];
        for (unsigned g = b->grow[e]; g < b->grow[e + 1]; g++)
            den += st->r[b->gq[g]] * st->r[b->gq[g]] * st->lap[b->gq[g]];
        sd->ginv[e] = den > 0 ? sc->L.dim / den : 0;
    }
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
    tmp.lam4 = v4_alloc(b->nb + 1);
    double *lat = calloc(sd->sc->L.np, sizeof(double)); /* for the averages' stencil lines */
    if (!x || !g || !dm || !tmp.lam4 || !lat) {
        free(x), free(g), free(dm), free(tmp.lam4), free(lat);
        return HUGE_VAL;
    }
    unsigned long long r = 0x9e3779b97f4a7c15ULL;
    for (size_t e = 0; e < b->nbi; e++) {
        r ^= r << 13, r ^= r >> 7, r ^= r << 17;
        x[e] = ((double)(r >> 11) * 0x1.0p-53 - 0.5) * b->A[e];
    }
    double rho = 0;
    for (int it = 0; it < 24; it++) {
        rdsph_band_average_lines(b, &sd->sc->L, 1, &x, &g, lat);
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
    free(x), free(g), free(dm), free(tmp.lam4), free(lat);
    /* the estimate approaches rho from below: 25 % margin */
    return rho > 0 ? 2.0 / (1.25 * rho) : HUGE_VAL;
}

static void sd_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    const surfdiff *sd = state;
    const rdsph_interface *f = &sc->c->ifc[sd->k];
    size_t n = (size_t)snprintf(buf, len, "%s%s", sd->tangential ? "tangential" : "diffuse",
                                sd->heun ? ", Heun" : "");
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
