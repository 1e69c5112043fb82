/* band_areas.c — a one-sided interface's area (interface_band.c): the
 * side that cannot hold the species hands its eq. (7) area to the carrying
 * band particles around it, in proportion to W_ij A_i, so that the total
 * is the two-sided one (the paper's "special mapping"; doubling one side
 * is 2-4 % off on a circle). */
#include <stdlib.h>

#include "effect.h"

/* Each particle j that give[] marks hands its area to the neighbours i
 * that to[] marks and that have area, in proportion to W_ij A_i; a share
 * meant for a mirror image goes to its source.  Gathered, so that the
 * threads write apart: f_j = A_j / sum_i W_ij A_i over j's receivers, then
 * each receiver takes A_i sum_j W_ij f_j (the stencil is symmetric), and
 * the images' takings are added to their sources in the ghost list's
 * order.  add[] holds the takings of the particles held; f is scratch. */
static void hand_over(const rdsph_lattice *L, const double *area, const unsigned char *to,
                      const unsigned char *give, double *restrict f, double *restrict add)
{
    const rdsph_stencil *st = &L->st;
    const long w0 = (long)L->w0, w1 = (long)L->w1;
#pragma omp parallel for schedule(static)
    for (long j = w0; j < w1; j++) {
        double wsum = 0;
        if (give[j])
            for (int q = 0; q < st->n; q++) {
                const long i = j + st->off[q];
                if (to[i] && area[i] > 0)
                    wsum += st->W[q] * area[i];
            }
        f[j] = wsum > 0 ? area[j] / wsum : 0;
    }
#pragma omp parallel for schedule(static)
    for (long i = w0; i < w1; i++) {
        double t = 0;
        if (to[i] && area[i] > 0)
            for (int q = 0; q < st->n; q++) {
                const long j = i - st->off[q];
                if (j >= w0 && j < w1)
                    t += st->W[q] * f[j];
            }
        add[i] = area[i] * t;
    }
    for (size_t q = 0; q < L->nghost; q++) {
        const long g = L->ghost[q];
        if (g >= w0 && g < w1)
            add[L->gsrc[q]] += add[g], add[g] = 0;
    }
}

int rdsph_band_one_sided(const rdsph_lattice *L, int carry, double *area,
                         const rdsph_band_side *split, long nsplit)
{
    const rdsph_stencil *st = &L->st;
    double *add = calloc(L->np, sizeof(double)), *f = malloc(sizeof(double) * L->np);
    unsigned char *has = calloc(L->np, 1), *give = calloc(L->np, 1);
    if (!add || !f || !has || !give) {
        free(add), free(f), free(has), free(give);
        return -1;
    }
    /* a particle of the other side with no carrying band particle in
     * reach (beyond a cell the interface cuts) gives its area to the
     * neighbours of its side that have one (W_ij A_i weights), first: else
     * its share of the jump would be lost (1-2 % of a plane's area
     * where the cut cell lies on the other side) */
#pragma omp parallel for schedule(dynamic, 4096)
    for (size_t j = L->w0; j < L->w1; j++) {
        if (area[j] <= 0 || L->phase[j] == carry || !rdsph_lat_interior(L, j))
            continue;
        for (int q = 0; q < st->n && !has[j]; q++) {
            long i = (long)j + st->off[q];
            has[j] = L->phase[i] == carry && area[i] > 0;
        }
    }
    for (size_t q = 0; q < L->nghost; q++)
        has[L->ghost[q]] = has[L->gsrc[q]];
#pragma omp parallel for schedule(static)
    for (size_t j = L->w0; j < L->w1; j++)
        give[j] = area[j] > 0 && L->phase[j] != carry && !has[j] && rdsph_lat_interior(L, j);
    hand_over(L, area, has, give, f, add);
#pragma omp parallel for schedule(static)
    for (size_t j = L->w0; j < L->w1; j++) {
        if (L->phase[j] != carry && rdsph_lat_interior(L, j)) {
            if (give[j])
                area[j] = 0; /* given away */
            area[j] += add[j];
        }
    }
    for (size_t q = 0; q < L->nghost; q++)
        area[L->ghost[q]] = area[L->gsrc[q]];
    /* then every particle of the other side to the carrying side */
    unsigned char *to = has;
#pragma omp parallel for schedule(static)
    for (size_t i = L->w0; i < L->w1; i++) {
        to[i] = L->phase[i] == carry;
        give[i] = area[i] > 0 && L->phase[i] != carry && rdsph_lat_interior(L, i);
    }
    for (long q = 0; q < nsplit; q++) /* split givers hand each side its own */
        give[split[q].i] = 0;
    hand_over(L, area, to, give, f, add);
    rdsph_band_split_over(L, area, to, split, nsplit, add);
    free(has), free(give), free(f);
#pragma omp parallel for schedule(static)
    for (size_t i = L->w0; i < L->w1; i++)
        area[i] = L->phase[i] == carry ? area[i] + add[i] : 0;
    free(add);
    return 0;
}
