/* surface_average.c — the surface concentration, eq. (11) of Adami et al.:
 *   Gamma_i = sum_j m_j W_ij / sum_j A_j W_ij
 * over neighbouring interface particles (self included).  The surface mass
 * m is the conserved state; Gamma is derived from it by this average, which
 * keeps particles with tiny area at the band's fringes from producing
 * wild local concentrations (the paper's reason for the step). */
#include <math.h>

#include "../sim.h"

void rdsph_band_ghosts(rdsph_sim *s, int k)
{
    rdsph_band *b = &s->band[k];
    for (int a = 0; a < b->ns; a++)
        for (size_t e = b->nbi; e < b->nb; e++) {
            b->m[a][e] = b->m[a][b->src[e]];
            b->G[a][e] = b->G[a][b->src[e]];
        }
}

void rdsph_surface_average(rdsph_sim *s, int k)
{
    rdsph_band *b = &s->band[k];
    const rdsph_stencil *st = &s->L.st;
    for (size_t e = b->nbi; e < b->nb; e++) /* ghosts mirror the masses */
        for (int a = 0; a < b->ns; a++)
            b->m[a][e] = b->m[a][b->src[e]];
    const long nbi = (long)b->nbi;
    const int ns = b->ns;
#pragma omp parallel for schedule(static)
    for (long e = 0; e < nbi; e++) {
        double num[16], den = st->W0 * b->A[e];
        for (int a = 0; a < ns; a++)
            num[a] = st->W0 * b->m[a][e];
        const long i = b->idx[e];
        for (int q = 0; q < st->n; q++) {
            const int j = b->map[i + st->off[q]];
            if (j < 0)
                continue;
            den += st->W[q] * b->A[j];
            for (int a = 0; a < ns; a++)
                num[a] += st->W[q] * b->m[a][j];
        }
        for (int a = 0; a < ns; a++)
            b->G[a][e] = num[a] / den;
    }
    rdsph_band_ghosts(s, k);
    s->ops[RDSPH_OP_SURFACE_AVERAGE]++;
}

void rdsph_surface_average_naive(rdsph_sim *s, int k)
{
    rdsph_band *b = &s->band[k];
    const rdsph_lattice *L = &s->L;
    for (size_t e = b->nbi; e < b->nb; e++)
        for (int a = 0; a < b->ns; a++)
            b->m[a][e] = b->m[a][b->src[e]];
    for (size_t e = 0; e < b->nbi; e++) {
        double xi[3], num[16] = {0}, den = 0;
        rdsph_lat_pos(L, (size_t)b->idx[e], xi);
        for (size_t f = 0; f < b->nb; f++) {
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
            for (int a = 0; a < b->ns; a++)
                num[a] += w * b->m[a][f];
        }
        for (int a = 0; a < b->ns; a++)
            b->G[a][e] = num[a] / den;
    }
    rdsph_band_ghosts(s, k);
    s->ops[RDSPH_OP_SURFACE_AVERAGE]++;
}
