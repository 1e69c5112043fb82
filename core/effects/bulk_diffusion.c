/* bulk_diffusion.c — bulk diffusion, eq. (12) of Adami et al.:
 *   dm_i/dt = sum_j 2 D_i D_j / (D_i + D_j) (V_i^2 + V_j^2) (C_i - C_j)/r_ij dW/dr,
 * with the harmonic inter-particle mean, which gives no flux into a phase
 * where the species is insoluble (D = 0 there).  On the lattice V_i = V and
 * the weights -W'/r are normalised (lattice.c), so dC_i/dt =
 * 2 V sum_j D_ij lap_j (C_j - C_i).  Forward Euler; one instance per mobile
 * species.
 *
 * Fast path: a particle whose neighbours have its own diffusivity or are
 * insoluble (C = 0 there, boundaries.c) gets 2 V D_i (sum_j lap_j C_j - C_i
 * W_i), W_i = sum of lap_j over the neighbours with D > 0: a row-vectorised
 * stencil sweep (stencil entry outer, x inner, which the compiler turns into
 * packed FMAs), walls included.  Particles with other diffusivities around
 * them (gen) are recomputed on the general path.  The naive twin
 * (bulk_diffusion_naive.c) evaluates the kernel per pair.
 *
 * Dirichlet accuracy: a reservoir or fixed face is a staircase of lattice
 * particles, so holding them at C0 puts the boundary wherever the lattice
 * happens to fall (an O(dx) error whose sign flips with the lattice, see
 * DESIGN).  Each pair of a free particle i (distance d_i inside the
 * boundary) and a fixed one j (d_j beyond it) instead sees
 *   C_j* = C0 + beta (C0 - C_i),  beta = d_j / d_i,
 * the linear extrapolation that puts C0 on the true boundary (Morris et al.
 * 1997 use the same construction for no-slip walls, capping beta at 1.5 for
 * stability; taken implicitly it needs no cap, and capping it measurably
 * leaves the boundary short of C0: 1.2 % against 0.4 % RMS on the annulus).
 * Distances come from the reservoir's shape (exact for primitives) or the
 * box face.  The extra term w (C0 - C_i) is a relaxation that raises the
 * diagonal of the operator, so it is taken implicitly (backward Euler, per
 * particle) to keep the explicit limit of eq. (12) unchanged. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../geometry/shape.h"
#include "effect.h"

typedef struct bulk {
    const rdsph_scene *sc;
    int sp;
    double cmin, dmax; /* lower bound of C; largest diffusivity over the phases */
    const double *D;
    const double *vol; /* cut cells' volumes over V (volumes.c), or NULL */
    const double *Dv;  /* fast path: D / vol (own_dv), or D itself */
    double *own_dv;
    double *W; /* fast path: sum of lap over neighbours with D > 0 */
    long *gen; /* particles needing the general (mixed-D) path */
    size_t ngen;
    size_t ndir; /* Dirichlet corrections: per particle sum w and sum w C0 */
    long *dir_i;
    double *dir_w, *dir_c0;
    double *rate; /* np: dC/dt, then the previous C (restore on failure) */
    double *save; /* np: C at the step's start, for a step taken in parts */
    int book;     /* open scene: book the net inflow */
    int negative; /* the last failure was a finite C below the floor */
} bulk;

int rdsph_bulk_diffusion_wants(const rdsph_scene *sc, int sp)
{
    const rdsph_species *S = &sc->c->sp[sp];
    for (int r = 0; r < sc->c->nres; r++) { /* held everywhere: nothing diffuses */
        const rdsph_reservoir *R = &sc->c->res[r];
        if (R->has[sp] && R->shape.kind == RDSPH_SHAPE_ALL && !R->shape.invert)
            return 0;
    }
    for (int p = 0; p < sc->c->nph; p++)
        if (S->soluble[p] && S->D[p] > 0 && sc->nphase[p] > 0)
            return 1;
    return 0;
}

static int dirichlet_build(bulk *b, rdsph_err *err)
{
    const rdsph_scene *sc = b->sc;
    const rdsph_lattice *L = &sc->L;
    const rdsph_case *c = sc->c;
    const rdsph_stencil *st = &L->st;
    const int sp = b->sp;
    const double *D = b->D;
    const size_t n = sc->nfix[sp];
    int *entry = calloc(L->np, sizeof(int)); /* zero (not -1) beyond the particles held */
    size_t cap = 256, m = 0;
    long *li = malloc(sizeof(long) * cap);
    double *lw = malloc(sizeof(double) * cap), *lc = malloc(sizeof(double) * cap);
    if (!entry || !li || !lw || !lc)
        goto oom;
    size_t r0, r1; /* held, and the stencil's reach */
    rdsph_lat_reach(L, &r0, &r1);
    for (size_t i = r0; i < r1; i++)
        entry[i] = -1;
    for (size_t q = 0; q < n; q++)
        entry[sc->fix[sp][q]] = (int)q;
    /* mirror images of held particles beyond a symmetry face are held
     * too (the frame copies their C0): their pairs get the correction the
     * full domain's particles there would, with the distance at the
     * image's own position */
    for (size_t q = 0; q < L->nghost; q++) {
        const int e = entry[L->gsrc[q]];
        if (entry[L->ghost[q]] < 0 && e >= 0 && (size_t)e < sc->nfix_interior[sp])
            entry[L->ghost[q]] = e;
    }
    for (size_t i = L->w0; i < L->w1; i++) {
        double xi[3];
        if (entry[i] >= 0 || D[i] <= 0 || rdsph_lat_pos(L, i, xi))
            continue;
        for (int q = 0; q < st->n; q++) {
            const long j = (long)i + st->off[q];
            const int e = entry[j];
            if (e < 0 || D[i] + D[j] <= 0)
                continue;
            double xj[3], dj, di;
            rdsph_lat_pos(L, (size_t)j, xj);
            const int src = sc->fixsrc[sp][e];
            if (src >= 0) {
                const rdsph_shape *sh = &c->res[src].shape;
                dj = rdsph_shape_distance(sh, xj, c->dim);
                di = -rdsph_shape_distance(sh, xi, c->dim);
            } else {
                const int f = -1 - src, ax = f / 2;
                const double bd = f % 2 ? c->hi[ax] : c->lo[ax], sg = f % 2 ? 1 : -1;
                dj = sg * (xj[ax] - bd);
                di = sg * (bd - xi[ax]);
            }
            if (!isfinite(dj) || !isfinite(di) || di <= 1e-9 * L->dx || dj < 0)
                continue;
            if (m == cap) {
                cap *= 2;
                if (rdsph_grow(&li, cap, sizeof *li) || rdsph_grow(&lw, cap, sizeof *lw) ||
                    rdsph_grow(&lc, cap, sizeof *lc))
                    goto oom;
            }
            const double dh = 2 * D[i] * D[j] / (D[i] + D[j]);
            const double w = 2 * L->V * dh * st->lap[q] * (dj / di);
            if (m == 0 || li[m - 1] != (long)i) { /* one entry per particle */
                li[m] = (long)i;
                lw[m] = lc[m] = 0;
                m++;
            }
            const double vi = rdsph_vol(b->vol, (long)i); /* the rate of i's own volume */
            lw[m - 1] += w / vi;
            lc[m - 1] += w / vi * sc->fixval[sp][e];
        }
    }
    free(entry);
    b->dir_i = li;
    b->dir_w = lw;
    b->dir_c0 = lc;
    b->ndir = m;
    return 0;
oom:
    free(entry), free(li), free(lw), free(lc);
    return rdsph_err_set(err, RDSPH_EFAIL, "out of memory for the Dirichlet boundaries");
}

void rdsph_bulk_diffusion_free(void *state)
{
    bulk *b = state;
    if (!b)
        return;
    free(b->own_dv);
    free(b->W), free(b->gen), free(b->dir_i), free(b->dir_w), free(b->dir_c0), free(b->rate);
    free(b->save);
    free(b);
}

void *rdsph_bulk_diffusion_alloc(const rdsph_scene *sc, int sp, rdsph_err *err)
{
    const rdsph_lattice *L = &sc->L;
    const rdsph_species *S = &sc->c->sp[sp];
    bulk *b = calloc(1, sizeof *b);
    if (!b) {
        rdsph_err_set(err, RDSPH_EFAIL, "out of memory");
        return NULL;
    }
    b->sc = sc;
    b->sp = sp;
    b->cmin = S->cmin;
    for (int p = 0; p < sc->c->nph; p++)
        if (S->D[p] > b->dmax)
            b->dmax = S->D[p];
    b->D = sc->D[sp];
    b->vol = sc->vol[sp];
    b->Dv = b->D;
    b->book = sc->open_faces || sc->nfix_interior[sp] > 0;
    const double *D = b->D;
    if (b->vol) { /* V_i dC_i/dt = the pair fluxes: the fast path's D_i over vol_i */
        double *dv = b->own_dv = malloc(sizeof(double) * L->np);
        if (!dv)
            goto oom;
        size_t r0, r1;
        rdsph_lat_reach(L, &r0, &r1);
        for (size_t i = r0; i < r1; i++)
            dv[i] = D[i] > 0 ? D[i] / b->vol[i] : D[i];
        b->Dv = dv;
    }
    b->rate = calloc(L->np, sizeof(double));
    b->W = calloc(L->np, sizeof(double));
    size_t gcap = 1024;
    b->gen = malloc(sizeof(long) * gcap);
    if (!b->rate || !b->W || !b->gen)
        goto oom;
    if (dirichlet_build(b, err)) {
        rdsph_bulk_diffusion_free(b);
        return NULL;
    }
    unsigned char *mix = calloc(L->np, 1);
    if (!mix)
        goto oom;
#pragma omp parallel for schedule(dynamic, 4096)
    for (size_t i = L->w0; i < L->w1; i++) {
        if (!rdsph_lat_interior(L, i) || D[i] == 0.0)
            continue; /* D_i = 0: no flux either way, the fast path gives 0 */
        int mixed = 0;
        double w = 0;
        for (int q = 0; q < L->st.n; q++) {
            const long j = (long)i + L->st.off[q];
            if (D[j] > 0)
                w += L->st.lap[q];
            int zero_c =
                D[j] == 0.0 && (!S->soluble[L->phase[j]] || !rdsph_lat_interior(L, (size_t)j));
            mixed |= D[j] != D[i] && !zero_c;
        }
        b->W[i] = w, mix[i] = (unsigned char)mixed;
    }
    for (size_t i = L->w0; i < L->w1; i++) { /* in lattice order */
        if (!mix[i])
            continue;
        if (b->ngen == gcap) {
            gcap *= 2;
            long *ng = realloc(b->gen, sizeof(long) * gcap);
            if (!ng) {
                free(mix);
                goto oom;
            }
            b->gen = ng;
        }
        b->gen[b->ngen++] = (long)i;
    }
    free(mix);
    return b;
oom:
    rdsph_bulk_diffusion_free(b);
    rdsph_err_set(err, RDSPH_EFAIL, "out of memory for the bulk diffusion of '%s'", S->name);
    return NULL;
}

int rdsph_bulk_diffusion_species(const void *state)
{
    return ((const bulk *)state)->sp;
}

double *rdsph_bulk_diffusion_rates(void *state)
{
    return ((bulk *)state)->rate;
}

/* C over this rank's interior rows from src (the particles held) */
static void rows_copy(const rdsph_lattice *L, double *dst, const double *src)
{
    int z0, z1, y0, y1;
    rdsph_par_rows(L, 2, &z0, &z1);
    rdsph_par_rows(L, 1, &y0, &y1);
    for (int z = z0; z < z1; z++)
        for (int y = y0; y < y1; y++) {
            const size_t base = rdsph_lat_index(L, L->g[0], y, z);
            memcpy(dst + base, src + base, sizeof(double) * (size_t)L->n[0]);
        }
}

/* From the rates: book the inflow, update C (keeping the old values in the
 * rate buffer), check the bounds, restore on failure, then the implicit
 * Dirichlet relaxation. */
int rdsph_bulk_diffusion_finish(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err)
{
    bulk *b = state;
    const rdsph_lattice *L = &b->sc->L;
    const int sp = b->sp;
    double *restrict C = ctx->state->C[sp];
    double *restrict R = b->rate;
    const double cmin = b->cmin;
    const int nx = L->n[0];
    int z0, z1, y0, y1; /* this rank's rows (all of them in a serial run) */
    rdsph_par_rows(L, 2, &z0, &z1);
    rdsph_par_rows(L, 1, &y0, &y1);
    for (size_t q = 0; q < b->sc->nfix_interior[sp]; q++)
        R[b->sc->fix[sp][q]] = 0.0; /* held: what flows out of them is inflow */
    /* the update C += dt R, R keeping the old C (a failed step's), and the
     * net inflow through fixed faces for the mass balance (the sum of the
     * rates, times the volumes where they differ) in the same pass */
    double net = 0.0;
    int bad = 0;
    const double *restrict vol = b->vol;
    const int book = b->book;
#pragma omp parallel for collapse(2) schedule(static) reduction(| : bad) reduction(+ : net) if (L->nint >= RDSPH_OMP_GRAIN)
    for (int z = z0; z < z1; z++)
        for (int y = y0; y < y1; y++) {
            const size_t base = rdsph_lat_index(L, L->g[0], y, z);
            double *restrict c = C + base;
            double *restrict d = R + base;
            int bb = 0;
            double nr = 0.0;
            if (book && vol) {
                const double *restrict v = vol + base;
#pragma omp simd reduction(| : bb) reduction(+ : nr)
                for (int x = 0; x < nx; x++) {
                    const double old = c[x], r = d[x];
                    nr += r * v[x];
                    c[x] = old + dt * r;
                    d[x] = old;
                    bb |= !(c[x] >= cmin); /* also catches NaN */
                }
            } else if (book) {
#pragma omp simd reduction(| : bb) reduction(+ : nr)
                for (int x = 0; x < nx; x++) {
                    const double old = c[x], r = d[x];
                    nr += r;
                    c[x] = old + dt * r;
                    d[x] = old;
                    bb |= !(c[x] >= cmin);
                }
            } else {
#pragma omp simd reduction(| : bb)
                for (int x = 0; x < nx; x++) {
                    const double old = c[x];
                    c[x] = old + dt * d[x];
                    d[x] = old;
                    bb |= !(c[x] >= cmin);
                }
            }
            bad |= bb;
            net += nr;
        }
    if (bad) {
        long first = -1;
        double v = 0;
        for (size_t i = L->w0; i < L->w1 && first < 0; i++)
            if (rdsph_par_owns(L, (long)i) && rdsph_lat_interior(L, i) && !(C[i] >= cmin))
                first = (long)i, v = C[i];
        rows_copy(L, C, R);
        b->negative = isfinite(v);
        return rdsph_fail_set(err, RDSPH_ENUMERIC, sp, -1, first,
                              isfinite(v) ? "negative concentration" : "non-finite concentration",
                              "C = %g", v);
    }
    ctx->inflow[sp] += net * dt * L->V;
    double in = 0;
    for (size_t q = 0; q < b->ndir; q++) { /* sequential: order fixed */
        const long i = b->dir_i[q];
        if (!rdsph_par_owns(L, i))
            continue;
        const double c = (C[i] + dt * b->dir_c0[q]) / (1 + dt * b->dir_w[q]);
        in += (c - C[i]) * rdsph_vol(b->vol, i);
        C[i] = c;
    }
    ctx->inflow[sp] += in * L->V;
    return 0;
}

/* Forward Euler on eq. (12) keeps C >= its floor only for dt times the
 * largest row sum of the operator's off-diagonal weights <= 1 (a particle
 * then gets a convex combination of its neighbours), while the stability
 * limit allows more: 1.68 / 0.9 = 1.5 of it at time.safety 0.9 in 3D (the
 * quintic stencil's largest eigenvalue is 1.19 times the diagonal), 1.29 in
 * 2D.  Ahead of a front, where a particle holds a little and its
 * neighbours less (the band having given to the wall), the value can then
 * dip below 0.  Such a step is taken again in 2 parts (each within the
 * convex bound), or 4 or 8, the ghost frame and the halo refreshed between
 * them; mass stays exact (each part is), and the decision is the same on
 * every rank and thread count. */
int rdsph_bulk_diffusion_positive(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err,
                                  rdsph_bulk_once once)
{
    bulk *b = state;
    const rdsph_lattice *L = &b->sc->L;
    double *C = ctx->state->C[b->sp];
    const double in0 = ctx->inflow[b->sp];
    b->negative = 0;
    int rc = once(state, ctx, dt, err);
    if (!rdsph_par_any(L, rc == RDSPH_ENUMERIC && b->negative))
        return rc;
    if (!rc) /* another rank's particle: this rank's step undone (rate holds the old C) */
        rows_copy(L, C, b->rate), ctx->inflow[b->sp] = in0;
    if (!b->save && !(b->save = malloc(sizeof(double) * L->np)))
        return rdsph_fail_set(err, RDSPH_EFAIL, b->sp, -1, -1, "out of memory", "%s", "");
    rows_copy(L, b->save, C);
    for (int parts = 2; parts <= 8; parts *= 2) {
        int bad = 0;
        rc = 0;
        for (int j = 0; j < parts && !bad; j++) {
            if (j) {
                rdsph_ghosts_refresh(b->sc, b->sp, C);
                rdsph_par_halo(L, C, 1, 0);
            }
            b->negative = 0;
            rc = once(state, ctx, dt / parts, err);
            bad = rdsph_par_any(L, rc != 0);
        }
        if (!bad) {
            ctx->bulk_split++;
            if (parts > ctx->bulk_parts)
                ctx->bulk_parts = parts;
            return 0;
        }
        rows_copy(L, C, b->save), ctx->inflow[b->sp] = in0; /* the step's start again */
        if (!rdsph_par_any(L, rc == RDSPH_ENUMERIC && b->negative))
            break; /* not a dip below the floor: more parts will not help */
    }
    rdsph_ghosts_refresh(b->sc, b->sp, C);
    return rc;
}

static int bulk_once(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err)
{
    bulk *b = state;
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    const double *restrict C = ctx->state->C[b->sp];
    const double *restrict D = b->D, *restrict Dv = b->Dv, *restrict vol = b->vol;
    double *restrict out = b->rate;
    const double *restrict W = b->W;
    const double twoV = 2 * L->V;
    const int nx = L->n[0], ns = st->n;
    int z0, z1, y0, y1; /* this rank's rows (all of them in a serial run) */
    rdsph_par_rows(L, 2, &z0, &z1);
    rdsph_par_rows(L, 1, &y0, &y1);
#pragma omp parallel for collapse(2) schedule(static) if (L->nint >= RDSPH_OMP_GRAIN)
    for (int z = z0; z < z1; z++)
        for (int y = y0; y < y1; y++) {
            const size_t base = rdsph_lat_index(L, L->g[0], y, z);
            double *restrict o = out + base;
            const double *restrict c = C + base;
            const double *restrict d = Dv + base;
            const double *restrict wsum = W + base;
            for (int x = 0; x < nx; x++)
                o[x] = 0.0;
            /* eight stencil entries per sweep, then four, then one: one load
             * and store of o for eight neighbour rows (memory traffic, not
             * arithmetic, bounds it: four per sweep took 10 % longer) */
            int k = 0;
            for (; k + 8 <= ns; k += 8) {
                const double w0 = st->lap[k], w1 = st->lap[k + 1], w2 = st->lap[k + 2],
                             w3 = st->lap[k + 3], w4 = st->lap[k + 4], w5 = st->lap[k + 5],
                             w6 = st->lap[k + 6], w7 = st->lap[k + 7];
                const double
                    *restrict c0 = c + st->off[k],
                              *restrict c1 = c + st->off[k + 1], *restrict c2 = c + st->off[k + 2],
                              *restrict c3 = c + st->off[k + 3], *restrict c4 = c + st->off[k + 4],
                              *restrict c5 = c + st->off[k + 5], *restrict c6 = c + st->off[k + 6],
                              *restrict c7 = c + st->off[k + 7];
#pragma omp simd
                for (int x = 0; x < nx; x++)
                    o[x] += ((w0 * c0[x] + w1 * c1[x]) + (w2 * c2[x] + w3 * c3[x])) +
                            ((w4 * c4[x] + w5 * c5[x]) + (w6 * c6[x] + w7 * c7[x]));
            }
            for (; k + 4 <= ns; k += 4) {
                const double w0 = st->lap[k], w1 = st->lap[k + 1], w2 = st->lap[k + 2],
                             w3 = st->lap[k + 3];
                const double *restrict c0 = c + st->off[k], *restrict c1 = c + st->off[k + 1],
                                       *restrict c2 = c + st->off[k + 2],
                                       *restrict c3 = c + st->off[k + 3];
#pragma omp simd
                for (int x = 0; x < nx; x++)
                    o[x] += (w0 * c0[x] + w1 * c1[x]) + (w2 * c2[x] + w3 * c3[x]);
            }
            for (; k < ns; k++) {
                const double w = st->lap[k];
                const double *restrict ck = c + st->off[k];
#pragma omp simd
                for (int x = 0; x < nx; x++)
                    o[x] += w * ck[x];
            }
#pragma omp simd
            for (int x = 0; x < nx; x++)
                o[x] = twoV * d[x] * (o[x] - wsum[x] * c[x]);
        }
    /* general path: mixed diffusivity in the stencil */
    const long *gen = b->gen;
    long g0, ng; /* the mixed particles this rank owns (gen ascends) */
    rdsph_par_span(L, gen, (long)b->ngen, &g0, &ng);
#pragma omp parallel for schedule(dynamic, 1024) if (ng - g0 >= RDSPH_OMP_GRAIN / 8)
    for (long q = g0; q < ng; q++) {
        const long i = gen[q];
        const double di = D[i], ci = C[i];
        double acc = 0.0;
        for (int k = 0; k < ns; k++) {
            const long j = i + st->off[k];
            const double sum = di + D[j];
            if (sum > 0.0)
                acc += 2.0 * di * D[j] / sum * st->lap[k] * (C[j] - ci);
        }
        out[i] = twoV * acc / rdsph_vol(vol, i);
    }
    return rdsph_bulk_diffusion_finish(state, ctx, dt, err);
}

static int bulk_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_fail *err)
{
    return rdsph_bulk_diffusion_positive(state, ctx, dt, err, bulk_once);
}

/* Largest eigenvalue of the lattice operator for uniform D = D_max: its
 * symbol 2 V D sum_k lap_k (1 - cos(q . e_k)), maximised over wave vectors;
 * forward Euler is stable for dt < 2 / lambda. */
double rdsph_bulk_diffusion_dt_limit(const void *state, const rdsph_ctx *ctx)
{
    (void)ctx;
    const bulk *b = state;
    const rdsph_lattice *L = &b->sc->L;
    const rdsph_stencil *st = &L->st;
    const double dmax = b->dmax;
    if (dmax <= 0)
        return HUGE_VAL;
    const int M = 24, mz = L->dim == 3 ? M : 0;
    double best = 0;
    for (int a = 0; a <= M; a++)
        for (int bb = 0; bb <= M; bb++)
            for (int cz = 0; cz <= mz; cz++) {
                double q[3] = {M_PI * a / M / L->dx, M_PI * bb / M / L->dx,
                               M_PI * cz / (M ? M : 1) / L->dx};
                double sum = 0;
                for (int k = 0; k < st->n; k++)
                    sum += st->lap[k] *
                           (1 - cos(q[0] * st->e[k][0] + q[1] * st->e[k][1] + q[2] * st->e[k][2]));
                if (sum > best)
                    best = sum;
            }
    return 2.0 / (2 * L->V * dmax * best);
}

static void bulk_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    const bulk *b = state;
    snprintf(buf, len, "%s, %zu mixed-D particles, %zu Dirichlet corrections",
             sc->c->sp[b->sp].name, b->ngen, b->ndir);
}

const rdsph_effect_type rdsph_bulk_diffusion_type = {
    .name = "bulk-diffusion",
    .target = RDSPH_TARGET_SPECIES,
    .reads = "C",
    .writes = "C",
    .wants = rdsph_bulk_diffusion_wants,
    .alloc = rdsph_bulk_diffusion_alloc,
    .apply = bulk_apply,
    .dt_limit = rdsph_bulk_diffusion_dt_limit,
    .describe = bulk_describe,
    .free = rdsph_bulk_diffusion_free,
};
