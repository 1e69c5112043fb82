/* steady.c — the steady state of bulk diffusion (steady.h).
 *
 * The step's operator is affine in C: dC/dt = R(C) = R0(C) + R(0), R0 the
 * operator with the held values and the Dirichlet corrections' boundary
 * values taken as zero (bulk_operator.c).  Its pair weights are symmetric,
 * so A = -vol R0 (vol the particles' volumes over V) is symmetric, and
 * positive definite on each connected part a held value reaches: the
 * steady state solves A x = b, b = vol R(0), by conjugate gradients.  The
 * preconditioner is one V-cycle (multigrid.c) of the face-neighbour
 * Laplacian of the same particles: conductance 2 D_i D_j / (D_i + D_j) /
 * dx^2 between face neighbours both solved for, 2 D_i / dx^2 to a held
 * face neighbour (the boundary half a spacing away) — spectrally equivalent
 * to eq. (12)'s operator on the same geometry, so the iterations stay
 * nearly flat as dx shrinks.  Dot products are summed by lattice plane in
 * order: the result does not depend on the number of threads. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "multigrid.h"
#include "steady.h"

typedef struct solver {
    const rdsph_lattice *L;
    const void *bulk;
    const double *vol;
    size_t nc;           /* interior cells (the compact vectors' length) */
    long *cell;          /* lattice index of each compact cell */
    unsigned char *u;    /* solved for, per compact cell */
    double *field, *out; /* np scratch for the operator */
    double *part;        /* partial sums, per lattice row */
} solver;

/* the compact vector x (0 where not solved for) into the field */
static void scatter(const solver *S, const double *x, double *f)
{
    memset(f, 0, sizeof(double) * S->L->np);
#pragma omp parallel for schedule(static)
    for (size_t c = 0; c < S->nc; c++)
        f[S->cell[c]] = S->u[c] ? x[c] : 0.0;
}

/* y = A x = -vol R0(x) over the solved cells */
static void apply(solver *S, const double *x, double *y)
{
    scatter(S, x, S->field);
    rdsph_bulk_diffusion_rate(S->bulk, S->field, S->out, 1);
#pragma omp parallel for schedule(static)
    for (size_t c = 0; c < S->nc; c++)
        y[c] = S->u[c] ? -rdsph_vol(S->vol, S->cell[c]) * S->out[S->cell[c]] : 0.0;
}

static double dot(solver *S, const double *a, const double *b)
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

/* The preconditioner's conductances over the compact cells. */
static rdsph_mg *precond(const solver *S, const rdsph_scene *sc, int sp, const unsigned char *held)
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
#pragma omp parallel for schedule(static)
    for (size_t c = 0; c < S->nc; c++) {
        if (!S->u[c])
            continue;
        const long i = S->cell[c];
        const size_t at[3] = {c % (size_t)L->n[0], c / cs[1] % (size_t)L->n[1], c / cs[2]};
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
    return mg;
}

/* The parts, which of them a held value reaches, and the cells solved
 * for; -1 out of memory. */
static int parts(solver *S, const rdsph_scene *sc, int sp, long *label, unsigned char *held,
                 rdsph_steady_stats *st)
{
    const rdsph_lattice *L = S->L;
    const long np = rdsph_bulk_diffusion_parts(S->bulk, label);
    if (np < 0)
        return -1;
    unsigned char *reach = calloc((size_t)np + 1, 1);
    if (!reach)
        return -1;
    for (size_t q = 0; q < sc->nfix[sp]; q++)
        held[sc->fix[sp][q]] = 1;
    /* a part is reached where one of its particles pairs with a held one */
    const rdsph_stencil *stn = &L->st;
    for (size_t q = 0; q < sc->nfix[sp]; q++) {
        const long h = sc->fix[sp][q];
        for (int k = 0; k < stn->n; k++) {
            const long j = h + stn->off[k];
            if (j < 0 || (size_t)j >= L->np || label[j] < 0 || reach[label[j]])
                continue;
            reach[label[j]] = !rdsph_bulk_diffusion_cut(S->bulk, j, -stn->off[k]);
        }
    }
    st->parts = np;
    st->closed = st->closed_n = st->unknowns = 0;
    for (long p = 0; p < np; p++)
        st->closed += !reach[p];
    for (size_t c = 0; c < S->nc; c++) {
        const long i = S->cell[c];
        S->u[c] = label[i] >= 0 && reach[label[i]];
        st->unknowns += S->u[c];
        st->closed_n += label[i] >= 0 && !reach[label[i]];
    }
    free(reach);
    return 0;
}

/* the effect whose operator is species sp's rate (its type's fact) */
/* A part no held value reaches: its steady state is uniform, its mean
 * (by the particles' volumes: mass is kept); -1 out of memory. */
static int closed_mean(const solver *S, const long *label, double *C)
{
    long np = 0;
    for (size_t c = 0; c < S->nc; c++)
        if (!S->u[c] && label[S->cell[c]] + 1 > np)
            np = label[S->cell[c]] + 1;
    if (!np)
        return 0;
    double *m = calloc(2 * (size_t)np, sizeof(double));
    if (!m)
        return -1;
    for (size_t c = 0; c < S->nc; c++) {
        const long i = S->cell[c], p = label[i];
        if (S->u[c] || p < 0)
            continue;
        const double v = rdsph_vol(S->vol, i);
        m[2 * p] += v * C[i], m[2 * p + 1] += v;
    }
    for (size_t c = 0; c < S->nc; c++) {
        const long i = S->cell[c], p = label[i];
        if (!S->u[c] && p >= 0 && m[2 * p + 1] > 0)
            C[i] = m[2 * p] / m[2 * p + 1];
    }
    free(m);
    return 0;
}

static void *find_bulk(const rdsph_sim *s, int sp)
{
    for (int e = 0; e < s->plan.n; e++)
        if (s->plan.e[e].type->rate && s->plan.e[e].target == sp)
            return s->plan.e[e].state;
    return NULL;
}

static int cg(solver *S, rdsph_mg *mg, double *x, const double *b, double rtol, int maxit,
              int progress, rdsph_steady_stats *st)
{
    const size_t n = S->nc;
    double *r = malloc(sizeof(double) * n), *z = malloc(sizeof(double) * n);
    double *p = malloc(sizeof(double) * n), *q = malloc(sizeof(double) * n);
    if (!r || !z || !p || !q) {
        free(r), free(z), free(p), free(q);
        return RDSPH_EFAIL;
    }
    const double bn = sqrt(dot(S, b, b));
    memcpy(r, b, sizeof(double) * n);
    memset(x, 0, sizeof(double) * n);
    rdsph_mg_apply(mg, r, z);
    memcpy(p, z, sizeof(double) * n);
    double rz = dot(S, r, z), rn = bn, last = rdsph_wtime();
    int it = 0;
    const int tty = progress && isatty(2);
    while (bn > 0 && rn > rtol * bn && it < maxit) {
        apply(S, p, q);
        const double pq = dot(S, p, q), al = rz / pq;
        if (!(pq > 0))
            break;
#pragma omp parallel for schedule(static)
        for (size_t c = 0; c < n; c++)
            x[c] += al * p[c], r[c] -= al * q[c];
        rn = sqrt(dot(S, r, r));
        it++;
        if (tty && rdsph_wtime() - last > 1) {
            fprintf(stderr, "\r  iteration %d, residual %.2e (to %.0e)", it, rn / bn, rtol);
            last = rdsph_wtime();
        }
        if (rn <= rtol * bn)
            break;
        rdsph_mg_apply(mg, r, z);
        const double rz1 = dot(S, r, z), be = rz1 / rz;
        rz = rz1;
#pragma omp parallel for schedule(static)
        for (size_t c = 0; c < n; c++)
            p[c] = z[c] + be * p[c];
    }
    if (tty && it > 0 && last > 0)
        fprintf(stderr, "\r%60s\r", "");
    /* the true residual */
    apply(S, x, q);
#pragma omp parallel for schedule(static)
    for (size_t c = 0; c < n; c++)
        r[c] = b[c] - q[c];
    st->iterations = it;
    st->residual = bn > 0 ? sqrt(dot(S, r, r)) / bn : 0.0;
    free(r), free(z), free(p), free(q);
    return 0;
}

int rdsph_steady_solve(rdsph_sim *s, int sp, double rtol, int maxit, int progress, long *label,
                       rdsph_steady_stats *st, rdsph_err *err)
{
    const double t0 = rdsph_wtime();
    memset(st, 0, sizeof *st);
    const rdsph_scene *sc = &s->sc;
    const rdsph_lattice *L = &sc->L;
    if (rdsph_par_on(L))
        return rdsph_err_set(err, RDSPH_EINPUT,
                             "the steady solve runs on one process, not on "
                             "MPI ranks");
    solver S = {.L = L, .bulk = find_bulk(s, sp), .vol = sc->vol[sp]};
    if (!S.bulk)
        return rdsph_err_set(err, RDSPH_EINPUT, "species '%s' does not diffuse in this case",
                             s->c->sp[sp].name);
    S.nc = L->nint;
    long *own = label ? NULL : malloc(sizeof(long) * L->np);
    long *lab = label ? label : own;
    unsigned char *held = calloc(L->np, 1);
    S.cell = malloc(sizeof(long) * S.nc);
    S.u = calloc(S.nc, 1);
    S.field = calloc(L->np, sizeof(double));
    S.out = calloc(L->np, sizeof(double));
    S.part = malloc(sizeof(double) * (size_t)L->n[1] * (size_t)L->n[2]);
    double *x = calloc(S.nc, sizeof(double)), *b = calloc(S.nc, sizeof(double));
    rdsph_mg *mg = NULL;
    int rc = RDSPH_EFAIL;
    if (!lab || !held || !S.cell || !S.u || !S.field || !S.out || !S.part || !x || !b)
        goto out;
    for (int z = 0; z < L->n[2]; z++)
        for (int y = 0; y < L->n[1]; y++)
            for (int xx = 0; xx < L->n[0]; xx++)
                S.cell[((size_t)z * (size_t)L->n[1] + (size_t)y) * (size_t)L->n[0] + (size_t)xx] =
                    (long)rdsph_lat_index(L, L->g[0] + xx, L->g[1] + y, L->g[2] + z);
    if (parts(&S, sc, sp, lab, held, st) || !(mg = precond(&S, sc, sp, held)))
        goto out;
    st->levels = rdsph_mg_levels(mg);
    /* b = vol R(0): the held values' pull on the particles beside them */
    rdsph_bulk_diffusion_rate(S.bulk, S.field, S.out, 0);
    for (size_t c = 0; c < S.nc; c++)
        b[c] = S.u[c] ? rdsph_vol(S.vol, S.cell[c]) * S.out[S.cell[c]] : 0.0;
    st->setup_seconds = rdsph_wtime() - t0;
    rc = cg(&S, mg, x, b, rtol, maxit, progress, st);
    if (rc)
        goto out;
    double *C = s->st.C[sp];
    for (size_t c = 0; c < S.nc; c++)
        if (S.u[c])
            C[S.cell[c]] = x[c];
    if (closed_mean(&S, lab, C)) {
        rc = RDSPH_EFAIL;
        goto out;
    }
    for (size_t q = 0; q < sc->nfix_interior[sp]; q++)
        C[sc->fix[sp][q]] = sc->fixval[sp][q];
    rdsph_ghosts_refresh(sc, sp, C);
    if (!(st->residual <= rtol * 10))
        rc = rdsph_err_set(err, RDSPH_ENUMERIC,
                           "the steady solve of '%s' reached a residual of %.3g after %d "
                           "iterations, not %.3g (raise the iterations or the tolerance)",
                           s->c->sp[sp].name, st->residual, st->iterations, rtol);
out:
    if (rc == RDSPH_EFAIL)
        rc = rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the steady solve of '%s'",
                           s->c->sp[sp].name);
    st->seconds = rdsph_wtime() - t0;
    rdsph_mg_free(mg);
    free(own), free(held), free(S.cell), free(S.u), free(S.field), free(S.out), free(S.part);
    free(x), free(b);
    return rc;
}

double rdsph_steady_plane_flux(rdsph_sim *s, int sp, int ax, int m)
{
    const rdsph_scene *sc = &s->sc;
    const rdsph_lattice *L = &sc->L;
    const void *bulk = find_bulk(s, sp);
    double *f = calloc(L->np, sizeof(double)), *out = calloc(L->np, sizeof(double));
    double *one = calloc(L->np, sizeof(double)), *out1 = calloc(L->np, sizeof(double));
    double F = NAN;
    if (!bulk || !f || !out || !one || !out1)
        goto done;
    const double *C = s->st.C[sp], *D = sc->D[sp];
    /* F = sum over i right of the plane of vol_i (R0_i(C on the left) -
     * C_i R0_i(1 on the left)) = sum of K_ij (C_j - C_i) over the pairs
     * with j on the left: two applications of the operator */
    for (int z = 0; z < L->n[2]; z++)
        for (int y = 0; y < L->n[1]; y++)
            for (int x = 0; x < L->n[0]; x++) {
                const size_t i = rdsph_lat_index(L, L->g[0] + x, L->g[1] + y, L->g[2] + z);
                const int at[3] = {x, y, z};
                if (D[i] > 0 && at[ax] < m)
                    f[i] = C[i], one[i] = 1.0;
            }
    rdsph_bulk_diffusion_rate_cut(bulk, f, out, ax);
    rdsph_bulk_diffusion_rate_cut(bulk, one, out1, ax);
    double t = 0;
    for (int z = 0; z < L->n[2]; z++)
        for (int y = 0; y < L->n[1]; y++)
            for (int x = 0; x < L->n[0]; x++) {
                const size_t i = rdsph_lat_index(L, L->g[0] + x, L->g[1] + y, L->g[2] + z);
                const int at[3] = {x, y, z};
                if (D[i] > 0 && at[ax] >= m && !rdsph_bulk_diffusion_held(bulk, (long)i))
                    t += rdsph_vol(sc->vol[sp], (long)i) * (out[i] - C[i] * out1[i]);
            }
    F = t * L->V;
done:
    free(f), free(out), free(one), free(out1);
    return F;
}

void rdsph_steady_flux_field(const rdsph_sim *s, int sp, double *const f[4])
{
    const rdsph_scene *sc = &s->sc;
    const rdsph_lattice *L = &sc->L;
    const rdsph_stencil *st = &L->st;
    const void *bulk = find_bulk(s, sp);
    const double *C = s->st.C[sp], *D = sc->D[sp];
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < L->np; i++) {
        double j[3] = {0, 0, 0};
        if (rdsph_lat_interior(L, i) && D[i] > 0)
            for (int k = 0; k < st->n; k++) {
                const long q = (long)i + st->off[k];
                if (!(D[q] > 0) || (bulk && rdsph_bulk_diffusion_cut(bulk, (long)i, st->off[k])))
                    continue;
                const double w = L->V * 2 * D[i] * D[q] / (D[i] + D[q]) * st->lap[k];
                for (int a = 0; a < 3; a++)
                    j[a] += w * (C[i] - C[q]) * st->e[k][a];
            }
        for (int a = 0; a < 3; a++)
            f[a][i] = j[a];
        f[3][i] = sqrt(j[0] * j[0] + j[1] * j[1] + j[2] * j[2]);
    }
}
