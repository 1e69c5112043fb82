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

#include "../effects/bulk_solve.h"
#include "../effects/multigrid.h"
#include "steady.h"

/* The parts, which of them a held value reaches, and the cells solved
 * for; -1 out of memory. */
static int parts(rdsph_bulk_solver *S, const rdsph_scene *sc, int sp, long *label,
                 unsigned char *held, rdsph_steady_stats *st)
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
static int closed_mean(const rdsph_bulk_solver *S, const long *label, double *C)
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
    const void *bulk = find_bulk(s, sp);
    if (!bulk)
        return rdsph_err_set(err, RDSPH_EINPUT, "species '%s' does not diffuse in this case",
                             s->c->sp[sp].name);
    rdsph_bulk_solver S;
    if (rdsph_bulk_solver_init(&S, sc, bulk))
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the steady solve of '%s'",
                             s->c->sp[sp].name);
    long *own = label ? NULL : malloc(sizeof(long) * L->np);
    long *lab = label ? label : own;
    unsigned char *held = calloc(L->np, 1);
    double *x = calloc(S.nc, sizeof(double)), *b = calloc(S.nc, sizeof(double));
    int rc = RDSPH_EFAIL;
    if (!lab || !held || !x || !b)
        goto out;
    if (parts(&S, sc, sp, lab, held, st) || rdsph_bulk_solver_precond(&S, sc, sp, held, 0))
        goto out;
    st->levels = rdsph_mg_levels(S.mg);
    /* b = vol R(0): the held values' pull on the particles beside them */
    rdsph_bulk_diffusion_rate(S.bulk, S.field, S.out, 0);
    for (size_t c = 0; c < S.nc; c++)
        b[c] = S.u[c] ? rdsph_vol(S.vol, S.cell[c]) * S.out[S.cell[c]] : 0.0;
    st->setup_seconds = rdsph_wtime() - t0;
    rdsph_bulk_solver_cg(&S, x, b, 0, rtol, maxit, progress, &st->iterations, &st->residual);
    rc = 0;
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
    rdsph_bulk_solver_free(&S);
    free(own), free(held), free(x), free(b);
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
