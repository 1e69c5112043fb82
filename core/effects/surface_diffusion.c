/* surface_diffusion.c — surface diffusion, eq. (8), eq. (9) and eq. (10) of Adami et al.
 *
 *   eq. (10): grad Gamma_i = n sum_j (Gamma_i - Gamma_j) grad W_ij / sum_j r_ij W'_ij
 *             over interface particles only (full support is missing at fringes);
 *   lambda_i = D_s |grad c_i| P_i grad Gamma_i;
 *   eq. (9):  dm_i/dt = sum_j (lambda_i V_i^2 + lambda_j V_j^2) . grad W_ij,
 * antisymmetric per pair, so surface mass is conserved to round-off.
 * Forward Euler, one instance per interface with a mobile slot species.
 *
 * P is the tangential projector I - n n of eq. (8) in `tangential` mode.
 * The default `diffuse` mode keeps P = I: the diffuse-interface form
 * div(|grad c| D_s grad Gamma)/|grad c| (Raetz & Voigt), which equals eq. (8)
 * for Gamma constant along normals but also relaxes Gamma across the band;
 * with the projection the band's layers decouple and a cos(theta) mode on a
 * circle decays 13 % too slowly (DESIGN, measured).  |grad c_i| is A_i/V_i.
 * The naive twin is surface_diffusion_naive.c. */
#include "surface_diffusion.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef __AVX512F__
#include <immintrin.h>
#endif

/* Eight doubles from p (unaligned) and to p (aligned). */
static inline rdsph_v8 ld8(const double *p)
{
    rdsph_v8 v;
    memcpy(&v, p, sizeof v);
    return v;
}

/* Row r of the pads at block k's lanes: its band entries' values expanded
 * into their lanes, zero in the others (the pads hold a row of nbi + 1
 * entries each, not a block's eight lanes: 4.7 of 8 lanes hold a band
 * entry in porous Case 1) */
static inline rdsph_v8 row8(const surfdiff *sd, long k, int r)
{
    const double *p = sd->pad + (size_t)r * (sd->b->nbi + 1) + sd->b->be0[k];
#ifdef __AVX512F__
    return (rdsph_v8)_mm512_maskz_expandloadu_pd((__mmask8)sd->b->bits[k], p);
#else
    rdsph_v8 v = {0};
    for (unsigned m = sd->b->bits[k]; m; m &= m - 1)
        v[__builtin_ctz(m)] = *p++;
    return v;
#endif
}

/* eq. (10) at block k, and lambda = D_s |grad c| P grad Gamma into the
 * fields.  The stencil is summed by its symmetric pairs (e_-q = -e_q, the
 * same lap): sum_q w_q f(x_i + e_q) = sum_pairs w_q (f(x_i + e_q) - f(x_i - e_q)).
 * Two partial sums a component: one chain is bound by the FMA latency. */
static inline void grad_block(const surfdiff *sd, long k, double Ds, const int DIM)
{
    const long i = sd->b->blk[k];
    const double *restrict p = sd->glat + i;
    const long *restrict off = sd->poff;
    const double *restrict wx = sd->w[0], *restrict wy = sd->w[1], *restrict wz = sd->w[2];
    const int n = sd->npair;
    rdsph_v8 x0 = {0}, x1 = {0}, y0 = {0}, y1 = {0}, z0 = {0}, z1 = {0};
    int q = 0;
    for (; q + 2 <= n; q += 2) {
        const rdsph_v8 a = ld8(p + off[q]) - ld8(p - off[q]);
        const rdsph_v8 c = ld8(p + off[q + 1]) - ld8(p - off[q + 1]);
        x0 += wx[q] * a, x1 += wx[q + 1] * c;
        y0 += wy[q] * a, y1 += wy[q + 1] * c;
        if (DIM == 3)
            z0 += wz[q] * a, z1 += wz[q + 1] * c;
    }
    if (q < n) {
        const rdsph_v8 a = ld8(p + off[q]) - ld8(p - off[q]);
        x0 += wx[q] * a, y0 += wy[q] * a;
        if (DIM == 3)
            z0 += wz[q] * a;
    }
    const int t = sd->trow; /* Txx, Txy, Txz, Tyy, Tyz, Tzz */
    const rdsph_v8 Gi = ld8(p);
    const rdsph_v8 rx = x0 + x1 - Gi * row8(sd, k, 0), ry = y0 + y1 - Gi * row8(sd, k, 1);
    const rdsph_v8 txx = row8(sd, k, t), txy = row8(sd, k, t + 1), tyy = row8(sd, k, t + 3);
    rdsph_v8 gx, gy, gz = {0};
    if (DIM == 3) {
        const rdsph_v8 rz = z0 + z1 - Gi * row8(sd, k, 2);
        const rdsph_v8 txz = row8(sd, k, t + 2), tyz = row8(sd, k, t + 4), tzz = row8(sd, k, t + 5);
        gx = Ds * (txx * rx + txy * ry + txz * rz);
        gy = Ds * (txy * rx + tyy * ry + tyz * rz);
        gz = Ds * (txz * rx + tyz * ry + tzz * rz);
    } else {
        gx = Ds * (txx * rx + txy * ry);
        gy = Ds * (txy * rx + tyy * ry);
    }
    if (sd->tangential) {
        const rdsph_v8 nx = row8(sd, k, 3), ny = row8(sd, k, 4), nz = row8(sd, k, 5);
        const rdsph_v8 gn = gx * nx + gy * ny + gz * nz;
        gx -= gn * nx, gy -= gn * ny;
        if (DIM == 3)
            gz -= gn * nz;
    }
    /* the band's lanes only, into their entries (a block's band entries
     * are consecutive from be0, in lane order) */
    const size_t rs = sd->b->nb + 1;
    double *restrict fx = sd->lc + sd->b->be0[k], *restrict fy = fx + rs, *restrict fz = fy + rs;
#ifdef __AVX512F__
    const __mmask8 mk = sd->b->bits[k];
    const __mmask8 lo = (__mmask8)((1u << __builtin_popcount(mk)) - 1);
    _mm512_mask_storeu_pd(fx, lo, _mm512_maskz_compress_pd(mk, (__m512d)gx));
    _mm512_mask_storeu_pd(fy, lo, _mm512_maskz_compress_pd(mk, (__m512d)gy));
    if (DIM == 3)
        _mm512_mask_storeu_pd(fz, lo, _mm512_maskz_compress_pd(mk, (__m512d)gz));
#else
    int c = 0;
    for (unsigned m = sd->b->bits[k]; m; m &= m - 1, c++) {
        const int l = __builtin_ctz(m);
        fx[c] = gx[l], fy[c] = gy[l];
        if (DIM == 3)
            fz[c] = gz[l];
    }
#endif
}

/* sum over the pairs of component d whose weight is not zero (e_q,d = 0
 * for a quarter of the stencil) of w_q (f(x_i + e_q) - f(x_i - e_q)) */
static inline rdsph_v8 div_part(const surfdiff *sd, int d, const double *restrict f)
{
    const long *restrict off = sd->coff[d];
    const double *restrict w = sd->cw[d];
    const int n = sd->cn[d];
    rdsph_v8 s0 = {0}, s1 = {0};
    int q = 0;
    for (; q + 2 <= n; q += 2) {
        const long o = off[q], r = off[q + 1];
        s0 += w[q] * (ld8(f + o) - ld8(f - o)), s1 += w[q + 1] * (ld8(f + r) - ld8(f - r));
    }
    if (q < n)
        s0 += w[q] * (ld8(f + off[q]) - ld8(f - off[q]));
    return s0 + s1;
}

/* eq. (9) at block k, component d of lambda: its sum over the stencil
 * and its own part lambda_d S_d, into the band entries of the block's
 * lanes: the first component writes them, the next add theirs, the last
 * scales by V^2.  A component a sweep: the 25 rows of lines of one field
 * about a lattice row fit the first-level cache, three fields' did not
 * (the bench scene's divergence took 12.1-15.0 ms on one core, 14.4-17.1
 * ms with the three in one sweep; the whole rate 4 % less on one thread
 * and on two, alternated in one process); each lane's sum is associated
 * as it was, so the result is bitwise the same. */
static inline void div_block(const surfdiff *sd, long k, int d, int last, const double *lam,
                             double *restrict dm)
{
    const long i = sd->b->blk[k];
    const double *restrict f = lam + i;
    const rdsph_v8 t = div_part(sd, d, f) + ld8(f) * row8(sd, k, d);
    const double V2 = sd->sc->L.V * sd->sc->L.V;
    long e = sd->b->be0[k];
    unsigned m = sd->b->bits[k]; /* the block's band entries, in lane order */
#ifdef __AVX512F__
    /* the band lanes compressed in a register and written with a masked
     * store: 2-8 % of the rate on one thread and 6-8 % on two (3 A/Bs
     * alternated in one process, 21 rounds), bitwise the same */
    const __mmask8 lo = (__mmask8)((1u << __builtin_popcount(m)) - 1);
    const __m512d tc = _mm512_maskz_compress_pd((__mmask8)m, (__m512d)t);
    if (d == 0) {
        _mm512_mask_storeu_pd(dm + e, lo, tc);
        return;
    }
    __m512d o = _mm512_add_pd(_mm512_maskz_loadu_pd(lo, dm + e), tc);
    if (last)
        o = _mm512_mul_pd(_mm512_set1_pd(V2), o);
    _mm512_mask_storeu_pd(dm + e, lo, o);
#else
    if (d == 0)
        for (; m; m &= m - 1)
            dm[e++] = t[__builtin_ctz(m)];
    else if (!last)
        for (; m; m &= m - 1, e++)
            dm[e] = dm[e] + t[__builtin_ctz(m)];
    else
        for (; m; m &= m - 1, e++)
            dm[e] = V2 * (dm[e] + t[__builtin_ctz(m)]);
#endif
}

/* dm = L(G) for diffusivity Ds; G must be current (eq. (11)) on all
 * entries.  Row-vectorised over the blocks of eight lattice particles that
 * hold interior band entries (as bulk diffusion sweeps lattice rows): each
 * stencil pair is two vector loads and a multiply-add per component, for
 * eight particles at once.  The fields are lattice fields that are zero
 * off the band, so that a sum over the stencil sums only the band's
 * entries, as eq. (9) and eq. (10) ask:
 *   eq. (10): sum_j lap_j e_j (G_j - G_i) = sum_q lap_q e_q G(x_i + e_q) - G_i S_i
 *   eq. (9):  sum_j lap_j e_j . (lambda_i + lambda_j)
 *                                  = lambda_i . S_i + sum_q lap_q e_q . lambda(x_i + e_q)
 * with S_i = sum_j lap_j e_j over the band's neighbours of i (built with the
 * effect).  Mirror images are the ghost frame's entries of the band: G of
 * their source, and lambda of their source reflected.  The dimension is a
 * constant in each loop: the 2D sweeps carry two components. */
static void surface_rate(const surfdiff *sd, double Ds, const double *G, double *dm)
{
    const rdsph_band *b = sd->b;
    const rdsph_lattice *L = &sd->sc->L;
    const long nb = (long)b->nb, nbi = (long)b->nbi, nblk = (long)b->nblk;
    const long *restrict idx = b->idx;
    double *restrict g = sd->glat;
#pragma omp parallel for schedule(static) if (nb >= RDSPH_OMP_GRAIN)
    for (long e = 0; e < nb; e++)
        g[idx[e]] = G[e];
        /* each sweep in shares that follow the threads' times (par/balance.h):
         * the blocks cost alike, but the host's two cores at times do not (the
         * bench scene's even halves took 2.9 and 4.3 ms, and in the next
         * process 3.9 and 3.2) */
#pragma omp parallel if (nblk >= RDSPH_OMP_GRAIN / 32)
    {
        long k0, k1;
        rdsph_balance_share(&sd->shares[0], nblk, &k0, &k1);
        const double t0 = rdsph_wtime();
        if (L->dim == 3)
            for (long k = k0; k < k1; k++)
                if (rdsph_par_block(L, b->blk[k]))
                    grad_block(sd, k, Ds, 3);
        if (L->dim == 2)
            for (long k = k0; k < k1; k++)
                if (rdsph_par_block(L, b->blk[k]))
                    grad_block(sd, k, Ds, 2);
        rdsph_balance_done(&sd->shares[0], t0);
    }
    if (b->ncut)
        rdsph_sd_cut_lambda(sd, Ds);
    /* a component at a time: from the neighbouring slabs, into the mirror
     * images (their source's, reflected), spread into the lattice field G
     * was in (zero off the band; G is read) and its sweep */
    const size_t rs = nb + 1;
    for (int d = 0; d < L->dim; d++) {
        double *restrict ld = sd->lc + (size_t)d * rs;
        rdsph_par_halo_list(L, idx, nbi, ld);
#pragma omp parallel for schedule(static) if (nb - nbi >= RDSPH_OMP_GRAIN)
        for (long e = nbi; e < nb; e++)
            ld[e] = b->flip[e] >> d & 1 ? -ld[b->src[e]] : ld[b->src[e]];
#pragma omp parallel for schedule(static) if (nb >= RDSPH_OMP_GRAIN)
        for (long e = 0; e < nb; e++)
            g[idx[e]] = ld[e];
        /* a block writes its own entries only */
        const int last = d == L->dim - 1;
#pragma omp parallel if (nblk >= RDSPH_OMP_GRAIN / 32)
        {
            long k0, k1;
            rdsph_balance_share(&sd->shares[1], nblk, &k0, &k1);
            const double t0 = rdsph_wtime();
            for (long k = k0; k < k1; k++)
                if (rdsph_par_block(L, b->blk[k]))
                    div_block(sd, k, d, last, g, dm);
            rdsph_balance_done(&sd->shares[1], t0);
        }
        if (b->ncut)
            rdsph_sd_cut_divergence(sd, d, g, dm);
    }
}

void rdsph_surface_diffusion_update(surfdiff *sd, double *m, int a, double dt)
{
    double *restrict old = sd->old + (size_t)a * sd->b->nb;
    const double *restrict dm = sd->dm;
    long e0, n; /* this rank's entries */
    rdsph_par_span(&sd->sc->L, sd->b->idx, (long)sd->b->nbi, &e0, &n);
#pragma omp parallel for schedule(static) if (n - e0 >= RDSPH_OMP_GRAIN)
    for (long e = e0; e < n; e++) {
        old[e] = m[e];
        m[e] += dt * dm[e];
    }
}

int rdsph_surface_diffusion_check(surfdiff *sd, rdsph_ctx *ctx, rdsph_err *err)
{
    const rdsph_band *b = sd->b;
    for (int a = 0; a < sd->ns; a++) {
        if (!sd->diffuse[a])
            continue;
        const double *m = ctx->state->m[sd->k][a];
        long e0, n; /* this rank's entries */
        rdsph_par_span(&sd->sc->L, b->idx, (long)b->nbi, &e0, &n);
        int bad = 0; /* one pass over the band, then the search */
#pragma omp parallel for schedule(static) reduction(| : bad) if (n - e0 >= RDSPH_OMP_GRAIN)
        for (long e = e0; e < n; e++)
            bad |= !isfinite(m[e]);
        for (long e = e0; bad && e < n; e++) {
            if (isfinite(m[e]))
                continue;
            const double g = m[e] / b->A[e];
            for (int c = 0; c < sd->ns; c++)
                if (sd->diffuse[c])
                    memcpy(ctx->state->m[sd->k][c] + e0, sd->old + (size_t)c * b->nb + e0,
                           sizeof(double) * (size_t)(n - e0));
            return rdsph_err_numeric(err, RDSPH_ENUMERIC, sd->sp[a], sd->k, b->idx[e],
                                     "non-finite surface concentration", "Gamma = %g", g);
        }
    }
    return 0;
}

/* G of a stage's masses y (the interior entries): the neighbouring slabs'
 * first, then eq. (11) (mirror images inside) */
static void stage_average(surfdiff *sd, double *y)
{
    rdsph_par_halo_list(&sd->sc->L, sd->b->idx, (long)sd->b->nbi, y);
    rdsph_band_average_lines(sd->b, &sd->sc->L, 1, &y, &sd->gstar, sd->glat, &sd->shares[2]);
}

/* RKL2 (Meyer, Balsara & Aslam 2014): b_j = (j^2 + j - 2) / (2 j (j + 1)),
 * b_0 = b_1 = 1/3; w1 = 4 / (s^2 + s - 2) */
static double rkl2_b(int j)
{
    return j < 2 ? 1.0 / 3 : (double)(j * j + j - 2) / (2.0 * j * (j + 1));
}

double rdsph_rkl2_reach(int s)
{
    return s < 3 ? 1.0 : (s * s + s - 2) / 4.0;
}

/* s stages over dt from y0 = m with its rate l0 (= sd->dm):
 *   y1 = y0 + mu~_1 dt L(y0),
 *   yj = mu_j y(j-1) + nu_j y(j-2) + (1 - mu_j - nu_j) y0
 *        + mu~_j dt L(y(j-1)) + gamma~_j dt L(y0),
 * mu~_1 = b_1 w1, mu_j = (2j - 1)/j b_j/b(j-1), nu_j = -(j - 1)/j b_j/b(j-2),
 * mu~_j = mu_j w1, gamma~_j = -(1 - b(j-1)) mu~_j; m = y_s.  Each stage is an
 * affine combination of states plus rates that conserve mass, so the
 * surface mass is conserved to round-off. */
static void rkl2_step(surfdiff *sd, double *m, int a, double dt, rdsph_surface_rate L)
{
    const size_t n = sd->b->nbi;
    const int s = sd->stages;
    const double w1 = 4.0 / (s * s + s - 2); /* 1 / rdsph_rkl2_reach(s) */
    double *restrict y0 = sd->old + (size_t)a * sd->b->nb, *restrict l0 = sd->l0;
    double *yp = sd->mprev, *yc = sd->mstar; /* y(j-2), y(j-1) */
    memcpy(y0, m, sizeof(double) * n);
    memcpy(l0, sd->dm, sizeof(double) * n);
    const double mt1 = rkl2_b(1) * w1 * dt;
    for (size_t e = 0; e < n; e++)
        yp[e] = y0[e], yc[e] = y0[e] + mt1 * l0[e];
    for (int j = 2; j <= s; j++) {
        stage_average(sd, yc);
        L(sd, sd->Ds[a], sd->gstar, sd->dm2);
        const double bj = rkl2_b(j), mu = (2.0 * j - 1) / j * bj / rkl2_b(j - 1);
        const double nu = -(j - 1.0) / j * bj / rkl2_b(j - 2), c0 = 1 - mu - nu;
        const double mt = mu * w1 * dt, gt = -(1 - rkl2_b(j - 1)) * mu * w1 * dt;
        double *out = j == s ? m : yp; /* over y(j-2), read at the same entry first */
        const double *ym2 = yp, *restrict ym1 = yc, *restrict dj = sd->dm2;
        for (size_t e = 0; e < n; e++)
            out[e] = mu * ym1[e] + nu * ym2[e] + c0 * y0[e] + mt * dj[e] + gt * l0[e];
        yp = yc, yc = out;
    }
}

int rdsph_surface_diffusion_slot(surfdiff *sd, rdsph_ctx *ctx, int a, double dt,
                                 rdsph_surface_rate L)
{
    const rdsph_band *b = sd->b;
    double *m = ctx->state->m[sd->k][a];
    sd->glat = rdsph_ctx_lattice(ctx, b); /* the fast sweeps' field of G */
    if (!sd->glat)
        return -1;
    L(sd, sd->Ds[a], ctx->state->G[sd->k][a], sd->dm);
    if (sd->stages >= 2 && !sd->mstar) {
        sd->mstar = calloc(b->nb + 1, sizeof(double));
        sd->gstar = calloc(b->nb + 1, sizeof(double));
        sd->dm2 = calloc(b->nb + 1, sizeof(double));
        if (!sd->mstar || !sd->gstar || !sd->dm2)
            return -1;
    }
    if (sd->stages >= 3) {
        if (!sd->mprev) {
            sd->mprev = calloc(b->nb + 1, sizeof(double));
            sd->l0 = calloc(b->nb + 1, sizeof(double));
            if (!sd->mprev || !sd->l0)
                return -1;
        }
        rkl2_step(sd, m, a, dt, L);
        return 0;
    }
    if (sd->stages == 2) {
        for (size_t e = 0; e < b->nbi; e++)
            sd->mstar[e] = m[e] + dt * sd->dm[e];
        stage_average(sd, sd->mstar);
        L(sd, sd->Ds[a], sd->gstar, sd->dm2);
        for (size_t e = 0; e < b->nbi; e++)
            sd->dm[e] = 0.5 * (sd->dm[e] + sd->dm2[e]);
    }
    rdsph_surface_diffusion_update(sd, m, a, dt);
    return 0;
}

static int sd_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    surfdiff *sd = state;
    for (int a = 0; a < sd->ns; a++) {
        if (!sd->diffuse[a])
            continue;
        if (rdsph_surface_diffusion_slot(sd, ctx, a, dt,
                                         sd->pw ? rdsph_sd_pairs_rate : surface_rate))
            return rdsph_err_numeric(err, RDSPH_ENOMEM, sd->sp[a], sd->k, -1,
                                     "out of memory in the surface diffusion", "%s", "");
        if (rdsph_surface_positive(sd, ctx, a, err))
            return err->code;
    }
    return rdsph_surface_diffusion_check(sd, ctx, err);
}

double rdsph_surface_diffusion_bytes(const void *state, const rdsph_scene *sc, int k, double np)
{
    (void)np;
    const surfdiff *sd = state;
    const rdsph_band *b = sc->band[k];
    const double nb = (double)b->nb + 1;
    /* lambda (a row a component), the rate, the old masses, the blocks'
     * pads, the cut entries' moments and sums; the stages' masses, G and
     * rate (Heun), the stage before and the first rate (RKL2); the refill's
     * deficits, holdings and marks */
    double bytes = 8 * nb * (sc->L.dim + 1 + sd->ns) + 8.0 * sd->npad * ((double)b->nbi + 1) +
                   8 * 13.0 * (double)b->ncut;
    if (sd->pw) { /* the consistent operator: its set-up's peak (the row entries' columns,
                   * pairs, conditions' functions and final weights, the pairs' ends and
                   * weights, the solve's vectors and blocks: surface_pairs.c) */
        const double nc = sc->L.dim == 2 ? 2 : 5, ent = (double)sd->p_ent;
        bytes = 8 * nb * (1 + sd->ns) + 8 * (double)b->nbi + ent * (24 + 8 * nc) +
                64 * (double)sd->p_pairs + 8 * nc * (9 + nc) * nb;
    }
    if (sd->stages >= 2)
        bytes += 8 * 3 * nb;
    if (sd->stages >= 3)
        bytes += 8 * 2 * nb;
    if (sc->c->surf_refill)
        bytes += 17 * nb;
    return bytes;
}

void rdsph_surface_diffusion_stages(void *state, int stages)
{
    ((surfdiff *)state)->stages = stages;
}

int rdsph_surface_diffusion_order(const void *state)
{
    return ((const surfdiff *)state)->stages >= 2 ? 2 : 1;
}

int rdsph_surface_diffusion_wants(const rdsph_scene *sc, int k)
{
    return k < sc->c->nif && rdsph_scene_surface_diffusion(sc, k);
}

int rdsph_surface_diffusion_place(const rdsph_scene *sc, int k, int naive, rdsph_place *out)
{
    return sc->naive == naive && rdsph_effect_every_interface(sc, k) &&
                   rdsph_surface_diffusion_wants(sc, k)
               ? rdsph_place_at(out, RDSPH_STEP_SURFACE, 1, 1, 0)
               : 0;
}

static int sd_place(const rdsph_scene *sc, int k, rdsph_place *out)
{
    return rdsph_surface_diffusion_place(sc, k, 0, out);
}

void rdsph_surface_diffusion_free(void *state)
{
    surfdiff *sd = state;
    if (!sd)
        return;
    free(sd->lam), free(sd->dm), free(sd->old), free(sd->lc), free(sd->cutacc);
    free(sd->pad), free(sd->shares);
    free(sd->mstar), free(sd->gstar), free(sd->dm2), free(sd->mprev), free(sd->l0);
    free(sd->cutst);
    free(sd->pos_d), free(sd->pos_s), free(sd->pos_near);
    free(sd->prow), free(sd->pcol), free(sd->pw);
    free(sd);
}

const double *rdsph_surface_normal(const surfdiff *sd, long e, double *buf)
{
    double x[3];
    rdsph_lat_pos(&sd->sc->L, (size_t)sd->b->idx[e], x);
    if (rdsph_geometry_analytic(&sd->sc->geo) &&
        !rdsph_geometry_normal(&sd->sc->geo, sd->sc->c->ifc[sd->k].ph[0], x, buf))
        return buf;
    const double *n = sd->b->nrm ? sd->b->nrm + 3 * e : NULL;
    /* (an averaged normal whose gradients cancelled is no normal: M's) */
    return n && n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0.25 ? n : NULL;
}

/* The pads of the band's interior entries: S_i, (for the tangential mode
 * the normals,) and T_i of eq. (10) (surface_norm.c); the sweeps expand
 * them into their blocks' lanes (row8) */
static int sd_blocks(surfdiff *sd, const rdsph_band *b, const rdsph_lattice *L)
{
    sd->trow = sd->tangential ? 6 : 3;
    sd->npad = sd->trow + 6;
    const size_t w = b->nbi + 1; /* a row of the pads */
    sd->pad = calloc(w * (size_t)sd->npad, sizeof(double));
    if (!sd->pad)
        return -1;
    const long nk = (long)b->nblk;
#pragma omp parallel for schedule(dynamic, 1024)
    for (long k = 0; k < nk; k++) {
        long e = b->be0[k];
        for (int l = 0; l < 8; l++) {
            if (!(b->bits[k] >> l & 1))
                continue;
            double S[3], M[3][3], T[3][3];
            rdsph_sd_moments(sd, e, rdsph_band_cut_mask(b, e), S, M);
            double *P = sd->pad + e;
            for (int d = 0; d < 3; d++)
                P[d * w] = S[d];
            double nb_[3];
            rdsph_surface_norm(L, M, b->A[e] / L->V, rdsph_surface_normal(sd, e, nb_),
                               T); /* eq. (10) and lambda */
            double *R = P + (size_t)sd->trow * w;
            R[0] = T[0][0], R[w] = T[0][1], R[2 * w] = T[0][2];
            R[3 * w] = T[1][1], R[4 * w] = T[1][2], R[5 * w] = T[2][2];
            if (sd->tangential)
                for (int d = 0; d < 3; d++)
                    P[(3 + (size_t)d) * w] = b->nrm[3 * e + d];
            e++;
        }
    }
    return 0;
}

void *rdsph_surface_diffusion_alloc(const rdsph_scene *sc, int k, rdsph_err *err)
{
    const rdsph_interface *f = &sc->c->ifc[k];
    surfdiff *sd = calloc(1, sizeof *sd);
    if (!sd)
        goto oom;
    sd->sc = sc;
    sd->b = sc->band[k];
    sd->k = k;
    sd->ns = rdsph_scene_slots(sc, k);
    const int mode = sc->c->surfdiff_mode;
    sd->tangential = mode == RDSPH_SURFDIFF_TANGENTIAL && sd->b->nrm;
    for (int a = 0; a < sd->ns; a++) {
        sd->sp[a] = f->slot_species[a];
        sd->Ds[a] = sc->c->sp[f->slot_species[a]].Ds[k];
        sd->diffuse[a] = sd->Ds[a] > 0;
    }
    const size_t nb = sd->b->nb + 1;
    const rdsph_lattice *L = &sc->L;
    const rdsph_band *b = sd->b;
    const rdsph_stencil *st = &L->st;
    sd->lam = sc->naive ? malloc(sizeof(double) * 3 * nb) : NULL; /* the naive twin's */
    sd->dm = malloc(sizeof(double) * nb);
    sd->old = malloc(sizeof(double) * nb * (size_t)sd->ns);
    sd->shares = calloc(3, sizeof *sd->shares);
    if ((sc->naive && !sd->lam) || !sd->dm || !sd->old || !sd->shares)
        goto oom;
    if (mode == RDSPH_SURFDIFF_CONSISTENT) { /* surface_pairs.c: its rows instead of the sweeps' */
        if (rdsph_sd_pairs_build(sd, err)) {
            rdsph_surface_diffusion_free(sd);
            return NULL;
        }
        return sd;
    }
    sd->lc = calloc(nb * (size_t)L->dim, sizeof(double));
    sd->cutacc = calloc((size_t)b->ncut + 1, sizeof(double));
    if (!sd->lc || !sd->cutacc || sd_blocks(sd, b, L) || rdsph_sd_cut_build(sd))
        goto oom;
    /* the stencil's pairs (q, -q): the entry of each with the larger offset */
    sd->npair = 0;
    for (int q = 0; q < st->n; q++) {
        if (st->off[q] < 0)
            continue;
        sd->poff[sd->npair] = st->off[q];
        for (int d = 0; d < 3; d++)
            sd->w[d][sd->npair] = st->lap[q] * st->e[q][d];
        for (int d = 0; d < 3; d++)
            if (st->e[q][d] != 0) {
                sd->coff[d][sd->cn[d]] = st->off[q];
                sd->cw[d][sd->cn[d]++] = st->lap[q] * st->e[q][d];
            }
        sd->npair++;
    }
    return sd;
oom:
    rdsph_surface_diffusion_free(sd);
    rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the surface diffusion on '%s'", f->name);
    return NULL;
}

/* Power iteration on the linear map m -> dm/dt (eq. (11) then eq. (9) and eq. (10))
 * for the most mobile slot, on private copies: its spectral radius rho
 * gives the forward-Euler limit dt < 2/rho. */
double rdsph_surface_diffusion_dt_limit(const void *state, const rdsph_ctx *ctx)
{
    (void)ctx;
    const surfdiff *sd = state;
    const rdsph_band *b = sd->b;
    double dsmax = 0;
    for (int a = 0; a < sd->ns; a++)
        if (sd->diffuse[a] && sd->Ds[a] > dsmax)
            dsmax = sd->Ds[a];
    if (!(dsmax > 0) || !rdsph_par_any(&sd->sc->L, b->nbi > 0)) /* an empty band on every rank */
        return HUGE_VAL;
    double *x = calloc(b->nb + 1, sizeof(double)), *g = calloc(b->nb + 1, sizeof(double));
    double *dm = calloc(b->nb + 1, sizeof(double));
    surfdiff tmp = *sd; /* the lambda fields are rewritten on the band by each rate */
    double *lat = calloc(sd->sc->L.np, sizeof(double)); /* for the averages and G */
    tmp.glat = lat;
    if (!x || !g || !dm || !lat) {
        free(x), free(g), free(dm), free(lat);
        return HUGE_VAL;
    }
    for (size_t e = 0; e < b->nbi; e++) { /* a hash of the particle: the same on any rank */
        unsigned long long r = (unsigned long long)b->idx[e] * 0x9e3779b97f4a7c15ULL + 1;
        r ^= r >> 30, r *= 0xbf58476d1ce4e5b9ULL, r ^= r >> 27, r *= 0x94d049bb133111ebULL;
        r ^= r >> 31;
        x[e] = ((double)(r >> 11) * 0x1.0p-53 - 0.5) * b->A[e];
    }
    double rho = 0;
    for (int it = 0; it < 24; it++) {
        rdsph_band_average_lines(b, &sd->sc->L, 1, &x, &g, lat, NULL);
        (sd->pw ? rdsph_sd_pairs_rate : surface_rate)(&tmp, dsmax, g, dm);
        const double nx = rdsph_par_psum(&sd->sc->L, b->idx, (long)b->nbi, x, x);
        const double ny = rdsph_par_psum(&sd->sc->L, b->idx, (long)b->nbi, dm, dm);
        if (!(nx > 0) || !(ny > 0))
            break;
        rho = fmax(rho, sqrt(ny / nx));
        double sc = 1 / sqrt(ny);
        for (size_t e = 0; e < b->nbi; e++)
            x[e] = dm[e] * sc;
        rdsph_par_halo_list(&sd->sc->L, b->idx, (long)b->nbi, x); /* the neighbouring slabs' */
    }
    free(x), free(g), free(dm), free(lat);
    /* the estimate approaches rho from below: 25 % margin */
    return rho > 0 ? 2.0 / (1.25 * rho) : HUGE_VAL;
}

static void sd_describe(const void *state, const rdsph_scene *sc, char *buf, size_t len)
{
    const surfdiff *sd = state;
    const rdsph_interface *f = &sc->c->ifc[sd->k];
    size_t n = sd->pw ? (size_t)snprintf(buf, len,
                                         "consistent: %ld pairs, %ld CG iterations, %ld damped, "
                                         "moments to %.1e, %ld particles with them unmet "
                                         "beyond 1e-2 (first order there: corners, edges), "
                                         "%ld lone pairs",
                                         sd->p_pairs, sd->p_iters, sd->p_damped, sd->p_resid,
                                         sd->p_unmet, sd->p_lone)
                      : (size_t)snprintf(buf, len, "%s", sd->tangential ? "tangential" : "diffuse");
    if (sd->stages == 2)
        n += (size_t)snprintf(buf + n, len - n, ", Heun");
    else if (sd->stages >= 3)
        n += (size_t)snprintf(buf + n, len - n, ", RKL2 %d stages", sd->stages);
    for (int a = 0; a < sd->ns && n < len; a++)
        if (sd->diffuse[a])
            n += (size_t)snprintf(buf + n, len - n, ", %s D_s = %g",
                                  sc->c->sp[f->slot_species[a]].name, sd->Ds[a]);
}

const rdsph_effect_type rdsph_surface_diffusion_type = {
    .name = "surface-diffusion",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = RDSPH_F_G | RDSPH_F_A,
    .writes = RDSPH_F_M,
    .place = sd_place,
    .alloc = rdsph_surface_diffusion_alloc,
    .apply = sd_apply,
    .dt_limit = rdsph_surface_diffusion_dt_limit,
    .describe = sd_describe,
    .free = rdsph_surface_diffusion_free,
    .dt_class = RDSPH_DT_SURFACE,
    .bytes = rdsph_surface_diffusion_bytes,
    .stages = rdsph_surface_diffusion_stages,
    .order = rdsph_surface_diffusion_order,
};
