/* converge_interp.c — `rdsph converge`'s interpolation of the finest
 * level onto a coarser one's particles (converge.c): tensor cubic Lagrange
 * through the 4^d nearest fine particles, the 2^d-point linear one next to
 * walls and held particles; Gamma: the area-weighted mean of the fine band
 * particles inside the coarse particle's cell; and the ladder's one time
 * scheme under time.bulk: auto. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../case/case.h"
#include "cli.h"

#include "converge.h"

static void cubic_w(double s, double w[4])
{
    w[0] = -s * (s - 1) * (s - 2) / 6;
    w[1] = (s + 1) * (s - 1) * (s - 2) / 2;
    w[2] = -(s + 1) * s * (s - 2) / 2;
    w[3] = (s + 1) * s * (s - 1) / 6;
}

static size_t lat_q(const level *F, int X, int Y, int Z)
{
    return ((size_t)Z * (size_t)F->n[1] + (size_t)Y) * (size_t)F->n[0] + (size_t)X;
}

/* Position of interior particle q of level v. */
static void pos_of(const level *v, size_t q, double *x)
{
    const size_t nx = (size_t)v->n[0], ny = (size_t)v->n[1];
    const size_t X = q % nx, Y = (q / nx) % ny, Z = q / (nx * ny);
    x[0] = v->lo[0] + ((double)X + 0.5) * v->dx;
    x[1] = v->lo[1] + ((double)Y + 0.5) * v->dx;
    x[2] = v->dim == 3 ? v->lo[2] + ((double)Z + 0.5) * v->dx : 0;
}

/* Stencil of coarse point x in the fine level F (field f), at most max
 * entries written to (col, w); returns the count, 0 if none. */
static size_t stencil(const level *F, int f, char kind, const double *x, double hc, size_t max,
                      size_t *col, double *w)
{
    if (kind == 'G') { /* area-weighted mean of the fine band in the coarse cell */
        int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
        for (int a = 0; a < F->dim; a++) {
            lo[a] = (int)ceil((x[a] - 0.5 * hc - F->lo[a]) / F->dx - 0.5 - 1e-9);
            hi[a] = (int)floor((x[a] + 0.5 * hc - F->lo[a]) / F->dx - 0.5 + 1e-9);
            if (lo[a] < 0)
                lo[a] = 0;
            if (hi[a] >= F->n[a])
                hi[a] = F->n[a] - 1;
        }
        size_t m = 0;
        double asum = 0;
        for (int Z = lo[2]; Z <= hi[2]; Z++)
            for (int Y = lo[1]; Y <= hi[1]; Y++)
                for (int X = lo[0]; X <= hi[0]; X++) {
                    const size_t q = lat_q(F, X, Y, Z);
                    if (F->ok[f][q] && m < max)
                        col[m] = q, w[m] = F->A[f][q], asum += F->A[f][q], m++;
                }
        for (size_t i = 0; i < m; i++)
            w[i] /= asum;
        return asum > 0 ? m : 0;
    }
    int j0[3] = {0, 0, 0};
    double fr[3] = {0, 0, 0};
    for (int a = 0; a < F->dim; a++) {
        const double u = (x[a] - F->lo[a]) / F->dx - 0.5;
        j0[a] = (int)floor(u);
        fr[a] = u - j0[a];
    }
    for (int order = 4; order >= 2; order -= 2) {
        double wa[3][4];
        int base[3], cnt[3];
        for (int a = 0; a < 3; a++) {
            if (a >= F->dim)
                base[a] = 0, cnt[a] = 1, wa[a][0] = 1;
            else if (order == 4)
                base[a] = j0[a] - 1, cnt[a] = 4, cubic_w(fr[a], wa[a]);
            else
                base[a] = j0[a], cnt[a] = 2, wa[a][0] = 1 - fr[a], wa[a][1] = fr[a];
        }
        size_t m = 0;
        int good = 1;
        for (int k = 0; k < cnt[2] && good; k++)
            for (int j = 0; j < cnt[1] && good; j++)
                for (int i = 0; i < cnt[0] && good; i++) {
                    const int X = base[0] + i, Y = base[1] + j, Z = base[2] + k;
                    good = X >= 0 && Y >= 0 && Z >= 0 && X < F->n[0] && Y < F->n[1] &&
                           Z < F->n[2] && F->ok[f][lat_q(F, X, Y, Z)];
                    if (good)
                        col[m] = lat_q(F, X, Y, Z), w[m++] = wa[0][i] * wa[1][j] * wa[2][k];
                }
        if (good)
            return m;
    }
    return 0;
}

int rdsph_converge_interp_build(interp *I, const level *v, const level *F, int f)
{
    memset(I, 0, sizeof *I);
    const char kind = v->fl[f].kind;
    size_t cap = 0;
    for (size_t q = 0; q < v->nint; q++)
        cap += v->ok[f][q];
    /* the most fine particles one coarse particle reads: 4^d for the
     * cubic, the fine particles in a coarse cell for Gamma */
    const double side = kind == 'G' ? floor(v->dx / F->dx + 1e-9) + 2 : 4;
    const size_t per = (size_t)pow(side, F->dim);
    size_t nnz = 0, lim = cap * (kind == 'G' ? per / 2 + 1 : per) + per;
    I->pt = malloc(sizeof(size_t) * (cap + 1));
    I->row = malloc(sizeof(size_t) * (cap + 2));
    I->col = malloc(sizeof(size_t) * lim);
    I->w = malloc(sizeof(double) * lim);
    if (!I->pt || !I->row || !I->col || !I->w)
        return -1;
    I->row[0] = 0;
    for (size_t q = 0; q < v->nint; q++) {
        if (!v->ok[f][q])
            continue;
        if (nnz + per > lim) { /* room for the next stencil */
            lim *= 2;
            if (rdsph_grow(&I->col, lim, sizeof *I->col) || rdsph_grow(&I->w, lim, sizeof *I->w))
                return -1;
        }
        double x[3];
        pos_of(v, q, x);
        const size_t m = stencil(F, f, kind, x, v->dx, per, I->col + nnz, I->w + nnz);
        if (m == 0)
            continue;
        nnz += m;
        I->pt[I->n++] = q;
        I->row[I->n] = nnz;
    }
    return 0;
}

void rdsph_converge_interp_free(interp *I)
{
    free(I->pt), free(I->row), free(I->col), free(I->w);
}

/* time.bulk: auto decides by dx (forward Euler's step against RKL2's):
 * every level takes the finest level's choice, so that the ladder's
 * differences are one scheme's. */
int rdsph_converge_pin_scheme(const char *file, const char **sets, int *nsets, double dx)
{
    char dxset[64];
    snprintf(dxset, sizeof dxset, "dx=%.17g", dx);
    const char *all[MAXSETS + 1];
    for (int i = 0; i < *nsets; i++)
        all[i] = sets[i];
    all[*nsets] = dxset;
    rdsph_case c;
    rdsph_err err;
    int rc = rdsph_case_load(&c, file, NULL, all, *nsets + 1, &err);
    if (rc) {
        rdsph_err_print(&err);
        rdsph_case_fini(&c);
        return rc;
    }
    const int rkl2 = c.bulk_implicit == RDSPH_BULK_RKL2, was_auto = c.bulk_why[0] != 0;
    const int coupled = c.exchange_scheme == RDSPH_EXCHANGE_COUPLED;
    rdsph_case_fini(&c);
    if (!was_auto)
        return 0;
    if (*nsets + 2 > MAXSETS)
        return rdsph_cli_error("converge", RDSPH_EINPUT, "more than %d --set", MAXSETS - 2);
    sets[(*nsets)++] = rkl2 ? "time.bulk=rkl2" : "time.bulk=explicit";
    if (rkl2 && coupled)
        sets[(*nsets)++] = "time.exchange=coupled";
    fprintf(stderr,
            "rdsph converge: time.bulk: auto chose %s at the finest dx, %g; every level "
            "takes it\n",
            rkl2 ? "RKL2 by accuracy" : "forward Euler", dx);
    return 0;
}
