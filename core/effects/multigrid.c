/* multigrid.c — the V-cycle of multigrid.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "multigrid.h"

#define MG_MAXLEV 24
#define MG_COARSE 512 /* cells of the grid solved directly */
#define MG_SWEEPS 2   /* red-black sweeps before and after the coarse correction */

typedef struct level {
    int n[3];
    size_t nc;
    double *g[3], *diag; /* conductances to the + neighbours, and the diagonal */
    double *x, *b, *r;
} level;

struct rdsph_mg {
    int nl;
    level l[MG_MAXLEV];
    /* the coarsest grid: its live cells, their dense Cholesky factor */
    long m, *cell;
    double *chol;
};

static size_t idx(const level *v, int x, int y, int z)
{
    return ((size_t)z * (size_t)v->n[1] + (size_t)y) * (size_t)v->n[0] + (size_t)x;
}

static int level_alloc(level *v)
{
    v->nc = (size_t)v->n[0] * (size_t)v->n[1] * (size_t)v->n[2];
    for (int a = 0; a < 3; a++)
        if (!(v->g[a] = calloc(v->nc, sizeof(double))))
            return -1;
    v->diag = calloc(v->nc, sizeof(double));
    v->x = calloc(v->nc, sizeof(double));
    v->b = calloc(v->nc, sizeof(double));
    v->r = calloc(v->nc, sizeof(double));
    return v->diag && v->x && v->b && v->r ? 0 : -1;
}

/* the diagonal: the conductances around each cell plus its own held ones */
static void level_diag(level *v, double *const dd[3])
{
    const size_t s[3] = {1, (size_t)v->n[0], (size_t)v->n[0] * (size_t)v->n[1]};
#pragma omp parallel for collapse(2) schedule(static) if (v->nc >= 8192)
    for (int z = 0; z < v->n[2]; z++)
        for (int y = 0; y < v->n[1]; y++)
            for (int x = 0; x < v->n[0]; x++) {
                const size_t c = idx(v, x, y, z);
                const int at[3] = {x, y, z};
                double d = 0;
                for (int a = 0; a < 3; a++) {
                    d += v->g[a][c] + dd[a][c];
                    if (at[a] > 0)
                        d += v->g[a][c - s[a]];
                }
                v->diag[c] = d;
            }
}

/* the next coarser grid's conductances from v's (and its held ones) */
static int coarsen(const level *v, level *w, double *const dd[3], double *ddc[3])
{
    int ratio[3];
    for (int a = 0; a < 3; a++) {
        ratio[a] = v->n[a] > 1 ? 2 : 1;
        w->n[a] = (v->n[a] + ratio[a] - 1) / ratio[a];
    }
    if (level_alloc(w))
        return -1;
    for (int a = 0; a < 3; a++)
        if (!(ddc[a] = calloc(w->nc, sizeof(double))))
            return -1;
            /* by coarse cell (the fine cells it covers in a fixed order): no two
             * threads add into one sum */
#pragma omp parallel for collapse(2) schedule(static) if (w->nc >= 8192)
    for (int Z = 0; Z < w->n[2]; Z++)
        for (int Y = 0; Y < w->n[1]; Y++)
            for (int X = 0; X < w->n[0]; X++) {
                const size_t P = idx(w, X, Y, Z);
                double gs[3] = {0, 0, 0}, ds[3] = {0, 0, 0};
                for (int z = Z * ratio[2]; z < (Z + 1) * ratio[2] && z < v->n[2]; z++)
                    for (int y = Y * ratio[1]; y < (Y + 1) * ratio[1] && y < v->n[1]; y++)
                        for (int x = X * ratio[0]; x < (X + 1) * ratio[0] && x < v->n[0]; x++) {
                            const size_t c = idx(v, x, y, z);
                            const int at[3] = {x, y, z}, top[3] = {X, Y, Z};
                            for (int a = 0; a < 3; a++) {
                                ds[a] += dd[a][c];
                                /* a face out of the aggregate on its + side */
                                if (at[a] == (top[a] + 1) * ratio[a] - 1)
                                    gs[a] += v->g[a][c];
                            }
                        }
                for (int a = 0; a < 3; a++) {
                    w->g[a][P] = gs[a] / ratio[a];
                    ddc[a][P] = ds[a] / ratio[a];
                }
            }
    level_diag(w, ddc);
    return 0;
}

/* Cholesky of the coarsest grid's matrix over its live cells */
static int coarse_factor(rdsph_mg *mg)
{
    const level *v = &mg->l[mg->nl - 1];
    long m = 0;
    for (size_t c = 0; c < v->nc; c++)
        m += v->diag[c] > 0;
    mg->m = m;
    mg->cell = malloc(sizeof(long) * (size_t)(m + 1));
    long *where = malloc(sizeof(long) * (v->nc + 1));
    mg->chol = calloc((size_t)(m * m + 1), sizeof(double));
    if (!mg->cell || !where || !mg->chol) {
        free(where);
        return -1;
    }
    m = 0;
    for (size_t c = 0; c < v->nc; c++)
        where[c] = v->diag[c] > 0 ? (mg->cell[m] = (long)c, m++) : -1;
    double *A = mg->chol;
    const size_t s[3] = {1, (size_t)v->n[0], (size_t)v->n[0] * (size_t)v->n[1]};
    for (long i = 0; i < m; i++) {
        const size_t c = (size_t)mg->cell[i];
        A[i * mg->m + i] = v->diag[c];
        for (int a = 0; a < 3; a++)
            if (v->g[a][c] > 0 && c + s[a] < v->nc && where[c + s[a]] >= 0) {
                const long j = where[c + s[a]];
                A[i * mg->m + j] -= v->g[a][c];
                A[j * mg->m + i] -= v->g[a][c];
            }
    }
    free(where);
    for (long j = 0; j < m; j++) { /* lower triangle, row-major */
        double d = A[j * m + j];
        for (long k = 0; k < j; k++)
            d -= A[j * m + k] * A[j * m + k];
        /* a part of the coarsest grid with nothing held is singular: its
         * last pivot is round-off, and any positive value leaves the
         * cycle symmetric and positive */
        d = d > 1e-12 * A[j * m + j] && d > 0 ? sqrt(d) : sqrt(fabs(A[j * m + j]) + 1e-300);
        A[j * m + j] = d;
        for (long i = j + 1; i < m; i++) {
            double t = A[i * m + j];
            for (long k = 0; k < j; k++)
                t -= A[i * m + k] * A[j * m + k];
            A[i * m + j] = t / d;
        }
    }
    return 0;
}

static void coarse_solve(rdsph_mg *mg)
{
    level *v = &mg->l[mg->nl - 1];
    const long m = mg->m;
    const double *A = mg->chol;
    double *y = v->r; /* scratch */
    for (long i = 0; i < m; i++) {
        double t = v->b[mg->cell[i]];
        for (long k = 0; k < i; k++)
            t -= A[i * m + k] * y[k];
        y[i] = t / A[i * m + i];
    }
    for (long i = m - 1; i >= 0; i--) {
        double t = y[i];
        for (long k = i + 1; k < m; k++)
            t -= A[k * m + i] * y[k];
        y[i] = t / A[i * m + i];
    }
    memset(v->x, 0, sizeof(double) * v->nc);
    for (long i = 0; i < m; i++)
        v->x[mg->cell[i]] = y[i];
}

/* one Gauss-Seidel pass over the cells of one colour ((x + y + z) % 2) */
static void smooth(level *v, int colour)
{
    const size_t s[3] = {1, (size_t)v->n[0], (size_t)v->n[0] * (size_t)v->n[1]};
    double *restrict x = v->x;
    const double *restrict b = v->b, *restrict diag = v->diag;
    const double *restrict g0 = v->g[0], *restrict g1 = v->g[1], *restrict g2 = v->g[2];
#pragma omp parallel for collapse(2) schedule(static) if (v->nc >= 8192)
    for (int z = 0; z < v->n[2]; z++)
        for (int y = 0; y < v->n[1]; y++) {
            int x0 = (colour + y + z) & 1;
            for (int xx = x0; xx < v->n[0]; xx += 2) {
                const size_t c = idx(v, xx, y, z);
                if (!(diag[c] > 0))
                    continue;
                double t = b[c];
                if (xx + 1 < v->n[0])
                    t += g0[c] * x[c + 1];
                if (xx > 0)
                    t += g0[c - 1] * x[c - 1];
                if (y + 1 < v->n[1])
                    t += g1[c] * x[c + s[1]];
                if (y > 0)
                    t += g1[c - s[1]] * x[c - s[1]];
                if (z + 1 < v->n[2])
                    t += g2[c] * x[c + s[2]];
                if (z > 0)
                    t += g2[c - s[2]] * x[c - s[2]];
                x[c] = t / diag[c];
            }
        }
}

/* r = b - A x */
static void residual(level *v)
{
    const size_t s[3] = {1, (size_t)v->n[0], (size_t)v->n[0] * (size_t)v->n[1]};
#pragma omp parallel for collapse(2) schedule(static) if (v->nc >= 8192)
    for (int z = 0; z < v->n[2]; z++)
        for (int y = 0; y < v->n[1]; y++)
            for (int xx = 0; xx < v->n[0]; xx++) {
                const size_t c = idx(v, xx, y, z);
                if (!(v->diag[c] > 0)) {
                    v->r[c] = 0;
                    continue;
                }
                double t = v->b[c] - v->diag[c] * v->x[c];
                const int at[3] = {xx, y, z};
                for (int a = 0; a < 3; a++) {
                    if (at[a] + 1 < v->n[a])
                        t += v->g[a][c] * v->x[c + s[a]];
                    if (at[a] > 0)
                        t += v->g[a][c - s[a]] * v->x[c - s[a]];
                }
                v->r[c] = t;
            }
}

static void cycle(rdsph_mg *mg, int l)
{
    if (l == mg->nl - 1) {
        coarse_solve(mg);
        return;
    }
    level *v = &mg->l[l], *w = &mg->l[l + 1];
    memset(v->x, 0, sizeof(double) * v->nc);
    for (int k = 0; k < (l == 0 ? 1 : MG_SWEEPS); k++)
        smooth(v, 0), smooth(v, 1);
    residual(v);
    int ratio[3];
    for (int a = 0; a < 3; a++)
        ratio[a] = v->n[a] > 1 ? 2 : 1;
#pragma omp parallel for collapse(2) schedule(static) if (w->nc >= 8192)
    for (int Z = 0; Z < w->n[2]; Z++)
        for (int Y = 0; Y < w->n[1]; Y++)
            for (int X = 0; X < w->n[0]; X++) {
                double t = 0;
                for (int z = Z * ratio[2]; z < (Z + 1) * ratio[2] && z < v->n[2]; z++)
                    for (int y = Y * ratio[1]; y < (Y + 1) * ratio[1] && y < v->n[1]; y++)
                        for (int x = X * ratio[0]; x < (X + 1) * ratio[0] && x < v->n[0]; x++)
                            t += v->r[idx(v, x, y, z)];
                w->b[idx(w, X, Y, Z)] = t;
            }
    cycle(mg, l + 1);
#pragma omp parallel for collapse(2) schedule(static) if (v->nc >= 8192)
    for (int z = 0; z < v->n[2]; z++)
        for (int y = 0; y < v->n[1]; y++)
            for (int x = 0; x < v->n[0]; x++) {
                const size_t c = idx(v, x, y, z);
                if (v->diag[c] > 0)
                    v->x[c] += w->x[idx(w, x / ratio[0], y / ratio[1], z / ratio[2])];
            }
    for (int k = 0; k < (l == 0 ? 1 : MG_SWEEPS); k++)
        smooth(v, 1), smooth(v, 0);
}

rdsph_mg *rdsph_mg_new(const int n[3], double *const g[3], double *const dd[3])
{
    rdsph_mg *mg = calloc(1, sizeof *mg);
    if (!mg)
        return NULL;
    level *v = &mg->l[0];
    memcpy(v->n, n, sizeof v->n);
    mg->nl = 1;
    if (level_alloc(v))
        goto oom;
    for (int a = 0; a < 3; a++)
        memcpy(v->g[a], g[a], sizeof(double) * v->nc);
    level_diag(v, dd);
    double *cur[3] = {dd[0], dd[1], dd[2]}, *next[3] = {NULL, NULL, NULL};
    int own = 0;
    while (mg->nl < MG_MAXLEV && mg->l[mg->nl - 1].nc > MG_COARSE) {
        const level *f = &mg->l[mg->nl - 1];
        if (f->n[0] == 1 && f->n[1] == 1 && f->n[2] == 1)
            break;
        int rc = coarsen(f, &mg->l[mg->nl], cur, next);
        mg->nl++;
        if (own)
            for (int a = 0; a < 3; a++)
                free(cur[a]);
        for (int a = 0; a < 3; a++)
            cur[a] = next[a], next[a] = NULL;
        own = 1;
        if (rc)
            goto oom_own;
    }
    if (own)
        for (int a = 0; a < 3; a++)
            free(cur[a]);
    if (coarse_factor(mg))
        goto oom;
    return mg;
oom_own:
    for (int a = 0; a < 3; a++)
        free(cur[a]);
oom:
    rdsph_mg_free(mg);
    return NULL;
}

void rdsph_mg_apply(rdsph_mg *mg, const double *r, double *z)
{
    level *v = &mg->l[0];
    memcpy(v->b, r, sizeof(double) * v->nc);
    cycle(mg, 0);
    memcpy(z, v->x, sizeof(double) * v->nc);
}

int rdsph_mg_levels(const rdsph_mg *mg)
{
    return mg->nl;
}

void rdsph_mg_free(rdsph_mg *mg)
{
    if (!mg)
        return;
    for (int l = 0; l < mg->nl; l++) {
        level *v = &mg->l[l];
        for (int a = 0; a < 3; a++)
            free(v->g[a]);
        free(v->diag), free(v->x), free(v->b), free(v->r);
    }
    free(mg->cell), free(mg->chol);
    free(mg);
}
