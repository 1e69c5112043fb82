/* bulk_diffusion_naive.c — the naive twin of bulk_diffusion.c: eq. (12)
 * with the kernel evaluated per pair, as a textbook SPH code would, over
 * every particle of the box.  Same state and same finish (bounds, restore,
 * Dirichlet relaxation); the tests and benchmarks plan it in place of the
 * fast type to check it to round-off. */
#include <math.h>

#include "bulk_diffusion.h"

/* A pair's diffusivity and whether a thin wall cuts it, as the fast type
 * builds them (its state): the naive twin reads them per pair. */
double rdsph_bulk_diffusion_pair_d(const void *state, long i, long off)
{
    const bulk *b = state;
    const double *D = b->D;
    const double sum = D[i] + D[i + off];
    const rdsph_stencil *st = &b->sc->L.st;
    int k = 0;
    while (k < st->n && st->off[k] != off)
        k++;
    /* the harmonic mean, times the factor for the flux along a wall */
    const double h = (sum > 0 ? 2 * D[i] * D[i + off] / sum : 0) *
                     (k < st->n ? rdsph_bulk_parallel_pair(b, i, k) : 1.0);
    if (!b->pdi || k == st->n)
        return h;
    const long q = rdsph_par_lower(b->gen, (long)b->ngen, i);
    if (q >= (long)b->ngen || b->gen[q] != i || b->pdi[q] < 0)
        return h;
    return b->pd[(size_t)b->pdi[q] * (size_t)st->n + (size_t)k];
}

int rdsph_bulk_diffusion_cut(const void *state, long i, long off)
{
    const bulk *b = state;
    if (!b->ncut)
        return 0;
    const long lo = rdsph_par_lower(b->gen, (long)b->ngen, i);
    if (lo >= (long)b->ngen || b->gen[lo] != i)
        return 0;
    const rdsph_stencil *st = &b->sc->L.st;
    for (int k = 0; k < st->n; k++)
        if (st->off[k] == off)
            return (int)(b->gmask[2 * lo + (k >> 6)] >> (k & 63) & 1);
    return 0;
}

static int naive_once(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    const int sp = rdsph_bulk_diffusion_species(state);
    const rdsph_lattice *L = &ctx->sc->L;
    const double *C = ctx->state->C[sp], *vol = ctx->sc->vol[sp];
    double *out = rdsph_bulk_diffusion_rates(state);
    if (!out)
        return rdsph_err_numeric(err, RDSPH_ENOMEM, sp, -1, -1, "out of memory", "%s", "");
    const int R = 3, zr = L->dim == 3 ? R : 0;
    for (size_t i = 0; i < L->np; i++) {
        double xi[3];
        if (rdsph_lat_pos(L, i, xi))
            continue;
        double acc = 0.0;
        for (int oz = -zr; oz <= zr; oz++)
            for (int oy = -R; oy <= R; oy++)
                for (int ox = -R; ox <= R; ox++) {
                    long j = (long)i + ((long)oz * L->N[1] + oy) * L->N[0] + ox;
                    double xj[3];
                    rdsph_lat_pos(L, (size_t)j, xj);
                    double r2 = 0;
                    for (int d = 0; d < 3; d++)
                        r2 += (xi[d] - xj[d]) * (xi[d] - xj[d]);
                    double r = sqrt(r2);
                    if (r == 0 || r >= 3 * L->h * (1 - 1e-12) ||
                        rdsph_bulk_diffusion_cut(state, (long)i, j - (long)i))
                        continue;
                    double w, dw;
                    rdsph_kernel_eval(L->kernel, L->dim, r, L->h, &w, &dw);
                    const double dij = rdsph_bulk_diffusion_pair_d(state, (long)i, j - (long)i);
                    /* eq. (12) with V_i = V_j = V, kernel moment normalised */
                    acc += dij * 2 * L->V * L->V * (C[i] - C[j]) / r * dw / L->st.mu;
                }
        /* V_i dC_i/dt = the pair fluxes, V_i the cut cell's volume (volumes.c) */
        out[i] = acc / (L->V * rdsph_vol(vol, (long)i));
    }
    return rdsph_bulk_diffusion_finish(state, ctx, dt, err);
}

static int naive_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    return rdsph_bulk_diffusion_positive(state, ctx, dt, err, naive_once, 8);
}

/* the reference kernels take the fast ones' place (rdsph run --naive) */
static int naive_place(const rdsph_scene *sc, int sp, rdsph_place *out)
{
    return sc->naive && rdsph_bulk_diffusion_wants(sc, sp)
               ? rdsph_place_at(out, RDSPH_STEP_TRANSPORT, 1, 0, 0)
               : 0;
}

const rdsph_effect_type rdsph_bulk_diffusion_naive_type = {
    .name = "bulk-diffusion-naive",
    .target = RDSPH_TARGET_SPECIES,
    .reads = RDSPH_F_C | RDSPH_F_CFRAME,
    .writes = RDSPH_F_C,
    .place = naive_place,
    .alloc = rdsph_bulk_diffusion_alloc,
    .apply = naive_apply,
    .dt_limit = rdsph_bulk_diffusion_dt_limit,
    .free = rdsph_bulk_diffusion_free,
    .dt_class = RDSPH_DT_BULK,
    .order = rdsph_bulk_diffusion_order,
    .bytes = rdsph_bulk_diffusion_bytes,
    .held_flux = rdsph_bulk_dirichlet_flux,
    .publish = rdsph_bulk_curved_publish, /* (the fast path's sinks: the same factors) */
};
