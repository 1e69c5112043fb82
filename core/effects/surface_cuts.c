/* surface_cuts.c — surface diffusion across the pairs a thin wall cuts
 * (surface_diffusion.c's sweeps sum the whole stencil; these particles
 * take their own corrected sums). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "surface_diffusion.h"

/* The moments of band entry e's stencil over its band neighbours that no
 * thin wall cuts (cut its mask, or NULL): S = sum lap e and M = sum lap e e^T. */
void rdsph_sd_moments(const surfdiff *sd, long e, const uint64_t *cut, double S[3], double M[3][3])
{
    const rdsph_band *b = sd->b;
    const rdsph_stencil *st = &sd->sc->L.st;
    const long i = b->idx[e];
    for (int d = 0; d < 3; d++)
        S[d] = M[d][0] = M[d][1] = M[d][2] = 0;
    for (int q = 0; q < st->n; q++) { /* mirror images included */
        if (b->map[i + st->off[q]] < 0 || rdsph_cut(cut, q))
            continue;
        for (int d = 0; d < 3; d++) {
            S[d] += st->lap[q] * st->e[q][d];
            for (int f = 0; f < 3; f++)
                M[d][f] += st->lap[q] * st->e[q][d] * st->e[q][f];
        }
    }
}

/* The entries with pairs a thin wall cuts (scene.h), again without those
 * pairs (the sweeps sum the whole stencil): lambda_i (cut_lambda) with the
 * S_i and T_i of their uncut band neighbours (built with the effect), then
 * eq. (9) (cut_divergence); a cut pair is left out at both its ends, so
 * the surface mass stays conserved. */
int rdsph_sd_cut_build(surfdiff *sd)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    if (!b->ncut)
        return 0;
    sd->cutst = malloc(sizeof(double) * 12 * (size_t)b->ncut);
    if (!sd->cutst)
        return -1;
    for (long c = 0; c < b->ncut; c++) {
        const long e = b->cut_e[c];
        double *S = sd->cutst + 12 * c, M[3][3], T[3][3], nb_[3];
        rdsph_sd_moments(sd, e, b->cut_m + 2 * c, S, M);
        rdsph_surface_norm(L, M, b->A[e] / L->V, rdsph_surface_normal(sd, e, nb_), T);
        for (int d = 0; d < 3; d++)
            for (int f = 0; f < 3; f++)
                S[3 + 3 * d + f] = T[d][f];
    }
    return 0;
}

void rdsph_sd_cut_lambda(const surfdiff *sd, double Ds)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    const rdsph_stencil *st = &L->st;
    for (long c = 0; c < b->ncut; c++) {
        const long e = b->cut_e[c], i = b->idx[e];
        if (!rdsph_par_owns(L, i))
            continue;
        const uint64_t *cut = b->cut_m + 2 * c;
        const double *S = sd->cutst + 12 * c, *T = S + 3;
        double raw[3] = {0, 0, 0}, g[3] = {0, 0, 0};
        for (int q = 0; q < st->n; q++)
            if (!rdsph_cut(cut, q) && b->map[i + st->off[q]] >= 0)
                for (int d = 0; d < 3; d++)
                    raw[d] += st->lap[q] * st->e[q][d] * sd->glat[i + st->off[q]];
        for (int d = 0; d < 3; d++)
            raw[d] -= sd->glat[i] * S[d];
        for (int d = 0; d < L->dim; d++)
            for (int f = 0; f < L->dim; f++)
                g[d] += Ds * T[3 * d + f] * raw[f];
        if (sd->tangential) {
            const double *n = b->nrm + 3 * e;
            const double gn = g[0] * n[0] + g[1] * n[1] + g[2] * n[2];
            for (int d = 0; d < L->dim; d++)
                g[d] -= gn * n[d];
        }
        for (int d = 0; d < L->dim; d++)
            sd->lc[(size_t)d * (b->nb + 1) + (size_t)e] = g[d];
    }
}

void rdsph_sd_cut_divergence(const surfdiff *sd, int d, const double *f, double *dm)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    const rdsph_stencil *st = &L->st;
    for (long c = 0; c < b->ncut; c++) {
        const long e = b->cut_e[c], i = b->idx[e];
        if (!rdsph_par_owns(L, i))
            continue;
        const uint64_t *cut = b->cut_m + 2 * c;
        const double *S = sd->cutst + 12 * c;
        double td = f[i] * S[d];
        for (int q = 0; q < st->n; q++)
            if (!rdsph_cut(cut, q))
                td += st->lap[q] * st->e[q][d] * f[i + st->off[q]];
        sd->cutacc[c] = d == 0 ? 0 + td : sd->cutacc[c] + td; /* t += td, from t = 0 */
        if (d == L->dim - 1)
            dm[e] = L->V * L->V * sd->cutacc[c];
    }
}
