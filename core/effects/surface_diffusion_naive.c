/* surface_diffusion_naive.c — the naive twin of surface_diffusion.c:
 * eq. (8), eq. (9) and eq. (10) as a plain pair loop over all interface particles with the
 * kernel evaluated per pair.  Same state; tests plan it in place of the
 * fast type and compare to round-off. */
#include <math.h>
#include <stdlib.h>

#include "surface_diffusion.h"

/* x_e - x_f, its length and dW/dr, if f is a neighbour of e (r < 3h). */
static int naive_pair(const rdsph_lattice *L, const double *xs, size_t e, size_t f, double *d,
                      double *r, double *dw)
{
    double r2 = 0, w;
    for (int q = 0; q < 3; q++)
        d[q] = xs[3 * e + q] - xs[3 * f + q], r2 += d[q] * d[q];
    *r = sqrt(r2);
    if (*r == 0 || *r >= 3 * L->h * (1 - 1e-12))
        return 0;
    rdsph_kernel_eval(L->kernel, L->dim, *r, L->h, &w, dw);
    return 1;
}

/* dm = L(G) for diffusivity Ds, as pair loops over the whole band (the
 * positions are recomputed each call: this twin is for tests). */
static void naive_rate(const surfdiff *sd, double Ds, const double *G, double *dm)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    const int dim = L->dim;
    const double V = L->V, mu = L->st.mu;
    double *xs = malloc(sizeof(double) * 3 * (b->nb + 1));
    if (!xs) { /* no rate: NaN, which the check reports */
        for (size_t e = 0; e < b->nbi; e++)
            dm[e] = NAN;
        return;
    }
    for (size_t e = 0; e < b->nb; e++)
        rdsph_lat_pos(L, (size_t)b->idx[e], xs + 3 * e);
    for (size_t e = 0; e < b->nbi; e++) { /* eq. (10) (surface_norm.c) and the flux */
        double num[3] = {0, 0, 0}, M[3][3] = {{0}}, T[3][3], nb_[3];
        const uint64_t *cut = rdsph_band_cut_mask(b, (long)e);
        for (size_t f = 0; f < b->nb; f++) {
            double d[3], r, dw;
            if (!naive_pair(L, xs, e, f, d, &r, &dw) ||
                (cut && rdsph_band_pair_cut(L, cut, b->idx[e], b->idx[f])))
                continue;
            for (int q = 0; q < 3; q++) { /* (G_j - G_i) lap e, and the moments lap e e */
                num[q] += (G[f] - G[e]) * d[q] / r * dw / mu;
                for (int u = 0; u < 3; u++)
                    M[q][u] += -dw / (r * mu) * d[q] * d[u];
            }
        }
        rdsph_surface_norm(L, M, 1.0, rdsph_surface_normal(sd, (long)e, nb_), T);
        double g[3] = {0, 0, 0};
        for (int q = 0; q < dim; q++)
            for (int u = 0; u < dim; u++)
                g[q] += T[q][u] * num[u];
        if (sd->tangential) {
            const double *n = b->nrm + 3 * e;
            double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
            for (int q = 0; q < 3; q++)
                g[q] -= gn * n[q];
        }
        for (int q = 0; q < 3; q++)
            sd->lam[3 * e + q] = Ds * b->A[e] / V * g[q];
        (void)mu;
    }
    /* ghost images carry the mirrored flux of their source (the gradient at
     * a ghost from its own truncated support would not be the mirror image
     * near the frame's outer edge) */
    for (size_t e = b->nbi; e < b->nb; e++)
        for (int q = 0; q < 3; q++)
            sd->lam[3 * e + q] =
                (b->flip[e] >> q & 1 ? -1 : 1) * sd->lam[3 * (size_t)b->src[e] + q];
    for (size_t e = 0; e < b->nbi; e++) { /* eq. (9) */
        double acc = 0;
        const uint64_t *cut = rdsph_band_cut_mask(b, (long)e);
        for (size_t f = 0; f < b->nb; f++) {
            double d[3], r, dw;
            if (!naive_pair(L, xs, e, f, d, &r, &dw) ||
                (cut && rdsph_band_pair_cut(L, cut, b->idx[e], b->idx[f])))
                continue;
            for (int q = 0; q < 3; q++)
                acc += (sd->lam[3 * e + q] + sd->lam[3 * f + q]) * d[q] / r * dw / mu;
        }
        dm[e] = V * V * acc;
    }
    free(xs);
}

static int naive_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    surfdiff *sd = state;
    for (int a = 0; a < sd->ns; a++) {
        if (!sd->diffuse[a])
            continue;
        if (rdsph_surface_diffusion_slot(sd, ctx, a, dt, sd->pw ? rdsph_sd_pairs_rate : naive_rate))
            return rdsph_err_numeric(err, RDSPH_ENOMEM, sd->sp[a], sd->k, -1, "out of memory", "%s",
                                     "");
        if (rdsph_surface_positive(sd, ctx, a, err))
            return err->code;
    }
    return rdsph_surface_diffusion_check(sd, ctx, err);
}

static int naive_place(const rdsph_scene *sc, int k, rdsph_place *out)
{
    return rdsph_surface_diffusion_place(sc, k, 1, out);
}

const rdsph_effect_type rdsph_surface_diffusion_naive_type = {
    .name = "surface-diffusion-naive",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = RDSPH_F_G | RDSPH_F_A,
    .writes = RDSPH_F_M,
    .place = naive_place,
    .alloc = rdsph_surface_diffusion_alloc,
    .apply = naive_apply,
    .dt_limit = rdsph_surface_diffusion_dt_limit,
    .free = rdsph_surface_diffusion_free,
    .dt_class = RDSPH_DT_SURFACE,
    .bytes = rdsph_surface_diffusion_bytes,
    .stages = rdsph_surface_diffusion_stages,
    .order = rdsph_surface_diffusion_order,
};
