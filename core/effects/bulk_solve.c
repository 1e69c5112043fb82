/* bulk_solve.c — conjugate gradients on bulk diffusion's operator, with a
 * multigrid preconditioner (bulk_solve.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "multigrid.h"
#include "bulk_solve.h"

int rdsph_bulk_solver_init(rdsph_bulk_solver *S, const rdsph_scene *sc, const void *bulk)
{
    const rdsph_lattice *L = &sc->L;
    memset(S, 0, sizeof *S);
    S->L = L, S->bulk = bulk, S->vol = sc->vol[rdsph_bulk_diffusion_species(bulk)];
    S->nc = L->nint;
    S->cell = malloc(sizeof(long) * S->nc);
    S->u = calloc(S->nc, 1);
    S->field = calloc(L->np, sizeof(double));
    S->out = calloc(L->np, sizeof(double));
    S->part = malloc(sizeof(double) * (size_t)L->n[1] * (size_t)L->n[2]);
    S->r = malloc(sizeof(double) * S->nc), S->z = malloc(sizeof(double) * S->nc);
    S->p = malloc(sizeof(double) * S->nc), S->q = malloc(sizeof(double) * S->nc);
    if (!S->cell || !S->u || !S->field || !S->out || !S->part || !S->r || !S->z || !S->p || !S->q) {
        rdsph_bulk_solver_free(S);
        return -1;
    }
    for (int z = 0; z < L->n[2]; z++)
        for (int y = 0; y < L->n[1]; y++)
            for (int x = 0; x < L->n[0]; x++)
                S->cell[((size_t)z * (size_t)L->n[1] + (size_t)y) * (size_t)L->n[0] + (size_t)x] =
                    (long)rdsph_lat_index(L, L->g[0] + x, L->g[1] + y, L->g[2] + z);
    return 0;
}

void rdsph_bulk_solver_free(rdsph_bulk_solver *S)
{
    rdsph_mg_free(S->mg);
    free(S->cell), free(S->u), free(S->field), free(S->out), free(S->part);
    free(S->r), free(S->z), free(S->p), free(S->q);
    memset(S, 0, sizeof *S);
}

double rdsph_bulk_solver_bytes(double np, double nc)
{
    /* cell, u, four vectors; two fields; the hierarchy's conductances
     * (three axes, copied, and about 1/7 more for the coarse levels) and
     * its vectors; the set-up's six arrays of conductances */
    return nc * (8 + 1 + 32) + np * 16 + nc * (48 * 8.0 / 7 + 24) + nc * 48;
}

/* the compact vector x (0 where not solved for) into the field */
static void scatter(const rdsph_bulk_solver *S, const double *x, double *f)
{
    memset(f, 0, sizeof(double) * S->L->np);
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < S->nc; c++)
        f[S->cell[c]] = S->u[c] ? x[c] : 0.0;
}

void rdsph_bulk_solver_apply(rdsph_bulk_solver *S, const double *x, double *y)
{
    scatter(S, x, S->field);
    rdsph_bulk_diffusion_rate(S->bulk, S->field, S->out, 1);
    const double sg = S->sigma;
    if (sg == 0) { /* the steady state's */
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
        for (size_t c = 0; c < S->nc; c++)
            y[c] = S->u[c] ? -rdsph_vol(S->vol, S->cell[c]) * S->out[S->cell[c]] : 0.0;
        return;
    }
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < S->nc; c++)
        y[c] = S->u[c] ? rdsph_vol(S->vol, S->cell[c]) * (sg * x[c] - S->out[S->cell[c]]) : 0.0;
}

double rdsph_bulk_solver_dot(rdsph_bulk_solver *S, const double *a, const double *b)
{
    /* by lattice row, the rows' sums then added in order: the same bits on
     * any number of threads */
    const long nx = S->L->n[0], nr = (long)(S->nc / (size_t)nx);
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
    for (long r = 0; r < nr; r++) {
        double t = 0;
        for (size_t c = (size_t)(r * nx); c < (size_t)((r + 1) * nx); c++)
            t += a[c] * b[c];
        S->part[r] = t;
    }
    double t = 0;
    for (long r = 0; r < nr; r++)
        t += S->part[r];
    return t;
}

int rdsph_bulk_solver_precond(rdsph_bulk_solver *S, const rdsph_scene *sc, int sp,
                              const unsigned char *held, double sigma)
{
    const rdsph_lattice *L = S->L;
    const double *D = sc->D[sp], idx2 = 1 / (L->dx * L->dx);
    double *g[3] = {NULL, NULL, NULL}, *dd[3] = {NULL, NULL, NULL};
    rdsph_mg *mg = NULL;
    for (int a = 0; a < 3; a++)
        if (!(g[a] = calloc(S->nc, sizeof(double))) || !(dd[a] = calloc(S->nc, sizeof(double))))
            goto done;
    const long off[3] = {1, L->N[0], (long)L->N[0] * L->N[1]};
    const size_t cs[3] = {1, (size_t)L->n[0], (size_t)L->n[0] * (size_t)L->n[1]};
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < S->nc; c++) {
        if (!S->u[c])
            continue;
        const long i = S->cell[c];
        const size_t at[3] = {c % (size_t)L->n[0], c / cs[1] % (size_t)L->n[1], c / cs[2]};
        if (sigma > 0)
            dd[0][c] = sigma * rdsph_vol(S->vol, i);
        for (int a = 0; a < L->dim; a++)
            for (int sg = -1; sg <= 1; sg += 2) {
                const long j = i + sg * off[a];
                if (held[j]) {
                    dd[a][c] += 2 * D[i] * idx2;
                    continue;
                }
                if (sg < 0 || at[a] + 1 >= (size_t)L->n[a] || !S->u[c + cs[a]] ||
                    rdsph_bulk_diffusion_cut(S->bulk, i, off[a]))
                    continue;
                g[a][c] = 2 * D[i] * D[j] / (D[i] + D[j]) * idx2;
            }
    }
    mg = rdsph_mg_new(L->n, g, dd);
done:
    for (int a = 0; a < 3; a++)
        free(g[a]), free(dd[a]);
    if (!mg)
        return -1;
    rdsph_mg_free(S->mg);
    S->mg = mg;
    return 0;
}

void rdsph_bulk_solver_cg(rdsph_bulk_solver *S, double *x, const double *b, int guess, double rtol,
                          int maxit, int progress, int *iters, double *resid)
{
    const size_t n = S->nc;
    double *r = S->r, *z = S->z, *p = S->p, *q = S->q;
    const double bn = sqrt(rdsph_bulk_solver_dot(S, b, b));
    if (guess) {
        rdsph_bulk_solver_apply(S, x, q);
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
        for (size_t c = 0; c < n; c++)
            r[c] = b[c] - q[c];
    } else {
        memcpy(r, b, sizeof(double) * n);
        memset(x, 0, sizeof(double) * n);
    }
    rdsph_mg_apply(S->mg, r, z);
    memcpy(p, z, sizeof(double) * n);
    double rz = rdsph_bulk_solver_dot(S, r, z), last = rdsph_wtime();
    double rn = guess ? sqrt(rdsph_bulk_solver_dot(S, r, r)) : bn;
    int it = 0;
    const int tty = progress && isatty(2);
    while (bn > 0 && rn > rtol * bn && it < maxit) {
        rdsph_bulk_solver_apply(S, p, q);
        const double pq = rdsph_bulk_solver_dot(S, p, q), al = rz / pq;
        if (!(pq > 0))
            break;
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
        for (size_t c = 0; c < n; c++)
            x[c] += al * p[c], r[c] -= al * q[c];
        rn = sqrt(rdsph_bulk_solver_dot(S, r, r));
        it++;
        if (tty && rdsph_wtime() - last > 1) {
            fprintf(stderr, "\r  iteration %d, residual %.2e (to %.0e)", it, rn / bn, rtol);
            last = rdsph_wtime();
        }
        if (rn <= rtol * bn)
            break;
        rdsph_mg_apply(S->mg, r, z);
        const double rz1 = rdsph_bulk_solver_dot(S, r, z), be = rz1 / rz;
        rz = rz1;
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
        for (size_t c = 0; c < n; c++)
            p[c] = z[c] + be * p[c];
    }
    if (tty && it > 0 && last > 0)
        fprintf(stderr, "\r%60s\r", "");
    /* the true residual */
    rdsph_bulk_solver_apply(S, x, q);
#pragma omp parallel for schedule(static) if (S->nc >= RDSPH_OMP_GRAIN)
    for (size_t c = 0; c < n; c++)
        r[c] = b[c] - q[c];
    *iters = it;
    *resid = bn > 0 ? sqrt(rdsph_bulk_solver_dot(S, r, r)) / bn : 0.0;
}
