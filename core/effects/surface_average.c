/* surface_average.c — the surface concentration, eq. (11) of Adami et al.:
 *   Gamma_i = sum_j m_j W_ij / sum_j A_j W_ij
 * over neighbouring interface particles (self included).  The surface mass
 * m is the conserved state; Gamma is derived from it by this average, which
 * keeps particles with tiny area at the band's fringes from producing
 * wild local concentrations (the paper's reason for the step).  The naive
 * twin is surface_average_naive.c. */
#include <math.h>
#include <stdlib.h>

#include "effect.h"

typedef struct average {
    const rdsph_scene *sc;
    int k, ns;
} average;

void rdsph_band_mirror(const rdsph_band *b, int ns, double *const *f)
{
    for (int a = 0; a < ns; a++)
        for (size_t e = b->nbi; e < b->nb; e++)
            f[a][e] = f[a][b->src[e]];
}

void rdsph_band_average(const rdsph_band *b, const rdsph_stencil *st, int ns, double *const *m,
                        double *const *G)
{
    rdsph_band_mirror(b, ns, m); /* ghosts mirror the masses */
    const long nbi = (long)b->nbi;
#pragma omp parallel for schedule(static)
    for (long e = 0; e < nbi; e++) {
        double num[RDSPH_MODEL_MAX_SLOTS], den = st->W0 * b->A[e];
        for (int a = 0; a < ns; a++)
            num[a] = st->W0 * m[a][e];
        const long i = b->idx[e];
        for (int q = 0; q < st->n; q++) {
            const int j = b->map[i + st->off[q]];
            if (j < 0)
                continue;
            den += st->W[q] * b->A[j];
            for (int a = 0; a < ns; a++)
                num[a] += st->W[q] * m[a][j];
        }
        for (int a = 0; a < ns; a++)
            G[a][e] = num[a] / den;
    }
    rdsph_band_mirror(b, ns, G);
}

int rdsph_surface_average_interface(const void *state)
{
    return ((const average *)state)->k;
}

int rdsph_effect_every_interface(const rdsph_scene *sc, int k)
{
    return k < sc->c->nif;
}

void *rdsph_surface_average_alloc(const rdsph_scene *sc, int k, rdsph_err *err)
{
    average *a = malloc(sizeof *a);
    if (!a) {
        rdsph_err_set(err, RDSPH_EFAIL, "out of memory");
        return NULL;
    }
    a->sc = sc;
    a->k = k;
    a->ns = rdsph_scene_slots(sc, k);
    return a;
}

void rdsph_surface_average_free(void *state)
{
    free(state);
}

static int average_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err)
{
    (void)dt, (void)err;
    const average *a = state;
    const rdsph_band *b = a->sc->band[a->k];
    rdsph_band_average(b, &a->sc->L.st, a->ns, ctx->state->m[a->k], ctx->state->G[a->k]);
    return 0;
}

const rdsph_effect_type rdsph_surface_average_type = {
    .name = "surface-average",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = "m,A",
    .writes = "G",
    .wants = rdsph_effect_every_interface,
    .alloc = rdsph_surface_average_alloc,
    .apply = average_apply,
    .free = rdsph_surface_average_free,
};
