/* surface_average_naive.c — the naive twin of surface_average.c: eq. (11)
 * as a plain pair loop over all band particles with the kernel evaluated
 * per pair.  Tests plan it in place of the fast type. */
#include <math.h>

#include "effect.h"

static int naive_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    (void)dt;
    const int k = rdsph_surface_average_interface(state);
    const rdsph_band *b = ctx->sc->band[k];
    const int ns = rdsph_scene_slots(ctx->sc, k);
    const rdsph_lattice *L = &ctx->sc->L;
    double *const *m = ctx->state->m[k];
    double *const *G = ctx->state->G[k];
    rdsph_band_mirror(b, ns, m);
    for (size_t e = 0; e < b->nbi; e++) {
        double xi[3], num[RDSPH_MODEL_MAX_SLOTS] = {0}, den = 0;
        rdsph_lat_pos(L, (size_t)b->idx[e], xi);
        const uint64_t *cut = rdsph_band_cut_mask(b, (long)e);
        for (size_t f = 0; f < b->nb; f++) {
            if (cut && rdsph_band_pair_cut(L, cut, b->idx[e], b->idx[f]))
                continue;
            double xj[3], r2 = 0;
            rdsph_lat_pos(L, (size_t)b->idx[f], xj);
            for (int d = 0; d < 3; d++)
                r2 += (xi[d] - xj[d]) * (xi[d] - xj[d]);
            double r = sqrt(r2);
            if (r >= 3 * L->h * (1 - 1e-12))
                continue;
            double w, dw;
            rdsph_kernel_eval(L->kernel, L->dim, r, L->h, &w, &dw);
            den += w * b->A[f];
            for (int a = 0; a < ns; a++)
                num[a] += w * m[a][f];
        }
        for (int a = 0; a < ns; a++)
            G[a][e] = num[a] / den;
    }
    rdsph_band_mirror(b, ns, G);
    return rdsph_surface_floor(ctx->sc, k, ctx, err);
}

static int naive_place(const rdsph_scene *sc, int k, rdsph_place *out)
{
    return rdsph_surface_average_place(sc, k, 1, out);
}

const rdsph_effect_type rdsph_surface_average_naive_type = {
    .name = "surface-average-naive",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = RDSPH_F_M | RDSPH_F_A,
    .writes = RDSPH_F_G,
    .place = naive_place,
    .alloc = rdsph_surface_average_alloc,
    .apply = naive_apply,
    .free = rdsph_surface_average_free,
};
