/* surface_average.c — the surface concentration, eq. (11) of Adami et al.:
 *   Gamma_i = sum_j m_j W_ij / sum_j A_j W_ij
 * over neighbouring interface particles (self included), summed along the
 * stencil's lines through a lattice field that holds m on the band and 0
 * elsewhere (the denominator is static: built with the band).  The surface mass
 * m is the conserved state; Gamma is derived from it by this average, which
 * keeps particles with tiny area at the band's fringes from producing
 * wild local concentrations (the paper's reason for the step).  The naive
 * twin is surface_average_naive.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "effect.h"
#include "par/balance.h"
#include "plugin/plugin.h"
#ifdef __AVX512F__
#include <immintrin.h>
#endif

/* Eight doubles from p, unaligned; and four. */
static inline rdsph_v8 ld8(const double *p)
{
    rdsph_v8 v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline rdsph_v4 ld4(const double *p)
{
    rdsph_v4 v;
    memcpy(&v, p, sizeof v);
    return v;
}

typedef struct average {
    const rdsph_scene *sc;
    int k, ns;
    rdsph_balance shares; /* the threads' shares of the band's blocks */
} average;

void rdsph_band_mirror(const rdsph_band *b, int ns, double *const *f)
{
    const long n0 = (long)b->nbi, n1 = (long)b->nb;
    for (int a = 0; a < ns; a++) {
        double *restrict fa = f[a];
#pragma omp parallel for schedule(static) if (n1 - n0 >= RDSPH_OMP_GRAIN)
        for (long e = n0; e < n1; e++)
            fa[e] = fa[b->src[e]];
    }
}

/* eq. (11) at band entry e with its cut pairs left out (cut its mask),
 * from ml in the lattice's layout (0 off the band) */
static double cut_average(const rdsph_band *b, const rdsph_stencil *st, long e, const uint64_t *cut,
                          const double *ml)
{
    const long i = b->idx[e];
    double s = st->W0 * ml[i];
    for (int q = 0; q < st->n; q++)
        if (!rdsph_cut(cut, q))
            s += st->W[q] * ml[i + st->off[q]];
    return s * b->avg[e];
}

/* The entries with cut pairs, again without them (the sweeps sum the
 * whole stencil): those this rank holds */
static void cut_entries(const rdsph_band *b, const rdsph_lattice *L, const double *ml, double *out)
{
    for (long c = 0; c < b->ncut; c++) {
        const long e = b->cut_e[c];
        if (rdsph_par_owns(L, b->idx[e]))
            out[e] = cut_average(b, &L->st, e, b->cut_m + 2 * c, ml);
    }
}

void rdsph_band_average_lattice(const rdsph_band *b, const rdsph_lattice *L, const long *list,
                                long n, const double *ml, double *out, rdsph_balance *bal)
{
    rdsph_lines ln;
    rdsph_stencil_lines(L, L->st.W, L->st.W0, &ln);
    /* the 3D stencil's 25 lines and the 2D one's 5 as constants
     * (rdsph_lines_sum unrolled): porous Case 1's 285,381 entries in 3.1
     * ms on one thread instead of 3.6-3.8 ms */
#pragma omp parallel if (n >= RDSPH_OMP_GRAIN / 2)
    {
        long r0, r1;
        rdsph_balance_share(bal, n, &r0, &r1);
        const double t0 = rdsph_wtime();
        if (ln.n == 25)
            for (long r = r0; r < r1; r++)
                out[r] = rdsph_lines_sum(ln.w, ln.off, ml + b->idx[list[r]], 25) * b->avg[list[r]];
        else if (ln.n == 5)
            for (long r = r0; r < r1; r++)
                out[r] = rdsph_lines_sum(ln.w, ln.off, ml + b->idx[list[r]], 5) * b->avg[list[r]];
        else
            for (long r = r0; r < r1; r++)
                out[r] = rdsph_lines_dot(&ln, ml + b->idx[list[r]]) * b->avg[list[r]];
        rdsph_balance_done(bal, t0);
    }
    for (long c = 0, r = 0; c < b->ncut && r < n; c++) { /* both ascend */
        const long e = b->cut_e[c];
        while (r < n && list[r] < e)
            r++;
        if (r < n && list[r] == e)
            out[r] = cut_average(b, &L->st, e, b->cut_m + 2 * c, ml);
    }
}

/* Eq. (11) at block k, VEC lanes wide, from p = ml at its first lane:
 * each pair of stencil entries (q, -q) (the same W) two vector loads and a
 * multiply-add, two partial sums (the FMA latency); into the band entries
 * of its lanes. */
#define AVERAGE_BLOCK(NAME, VEC, LD, STORE)                                                        \
    static inline void NAME(const rdsph_band *b, long k, const double *restrict p, int n,          \
                            const long *off, const double *w, double W0, double *restrict out)     \
    {                                                                                              \
        VEC s0 = W0 * LD(p), s1 = {0};                                                             \
        int q = 0;                                                                                 \
        for (; q + 2 <= n; q += 2) {                                                               \
            s0 += w[q] * (LD(p + off[q]) + LD(p - off[q]));                                        \
            s1 += w[q + 1] * (LD(p + off[q + 1]) + LD(p - off[q + 1]));                            \
        }                                                                                          \
        if (q < n)                                                                                 \
            s0 += w[q] * (LD(p + off[q]) + LD(p - off[q]));                                        \
        s0 += s1;                                                                                  \
        STORE(b, k, s0, out);                                                                      \
    }

/* The block's sums s into its band entries, each times its 1 / sum_j W_ij
 * A_j, in lane order; with AVX-512 the band lanes are compressed in a
 * register and written with a masked store (as surface diffusion's
 * divergence does), bitwise the same. */
#ifdef __AVX512F__
static inline void store8(const rdsph_band *b, long k, rdsph_v8 s, double *restrict out)
{
    const long e = b->be0[k];
    const unsigned m = b->bits[k];
    const __mmask8 lo = (__mmask8)((1u << __builtin_popcount(m)) - 1);
    const __m512d c = _mm512_maskz_compress_pd((__mmask8)m, (__m512d)s);
    _mm512_mask_storeu_pd(out + e, lo, _mm512_mul_pd(c, _mm512_maskz_loadu_pd(lo, b->avg + e)));
}
static inline void store4(const rdsph_band *b, long k, rdsph_v4 s, double *restrict out)
{
    const long e = b->be0[k];
    const unsigned m = b->bits[k];
    const __mmask8 lo = (__mmask8)((1u << __builtin_popcount(m)) - 1);
    const __m256d c = _mm256_maskz_compress_pd((__mmask8)m, (__m256d)s);
    _mm256_mask_storeu_pd(out + e, lo, _mm256_mul_pd(c, _mm256_maskz_loadu_pd(lo, b->avg + e)));
}
#else
static inline void store8(const rdsph_band *b, long k, rdsph_v8 s, double *restrict out)
{
    long e = b->be0[k];
    for (unsigned bits = b->bits[k]; bits; bits &= bits - 1, e++) /* in lane order */
        out[e] = s[__builtin_ctz(bits)] * b->avg[e];
}
static inline void store4(const rdsph_band *b, long k, rdsph_v4 s, double *restrict out)
{
    long e = b->be0[k];
    for (unsigned bits = b->bits[k]; bits; bits &= bits - 1, e++)
        out[e] = s[__builtin_ctz(bits)] * b->avg[e];
}
#endif

AVERAGE_BLOCK(average8, rdsph_v8, ld8, store8)
AVERAGE_BLOCK(average4, rdsph_v4, ld4, store4)

/* Eq. (11) over the whole band, row-vectorised over the band's blocks
 * (scene.h): eight particles at once, from ml, m in the lattice's layout
 * (0 off the band).  A block whose band lanes are its first four (46 % of
 * the bench scene's blocks) is summed four lanes wide, lane by lane the
 * same sums at half the vector work where the core splits eight-lane
 * operations in two: the averaging of the bench scene went from 5.9e7 to
 * 6.6e7 interface particle-steps/s on one core (medians of 9 timings,
 * alternated builds), bitwise the same. */
static void average_blocks(const rdsph_band *b, const rdsph_lattice *L, const double *ml,
                           double *restrict out, rdsph_balance *bal)
{
    const rdsph_stencil *st = &L->st;
    long off[RDSPH_MAXSTENCIL];
    double w[RDSPH_MAXSTENCIL];
    int n = 0;
    for (int q = 0; q < st->n; q++)
        if (st->off[q] > 0)
            off[n] = st->off[q], w[n++] = st->W[q];
    const long nblk = (long)b->nblk;
    const double W0 = st->W0;
    /* the threads' shares follow their cost: a four-lane block costs less
     * than an eight-lane one, and where they fall is the structure's (the
     * bench scene's even halves took 1.97 and 2.29 ms) */
#pragma omp parallel if (nblk >= RDSPH_OMP_GRAIN / 32)
    {
        long k0, k1;
        rdsph_balance_share(bal, nblk, &k0, &k1);
        const double t0 = rdsph_wtime();
        for (long k = k0; k < k1; k++) {
            if (!rdsph_par_block(L, b->blk[k])) /* another rank's */
                continue;
            if (b->bits[k] < 16)
                average4(b, k, ml + b->blk[k], n, off, w, W0, out);
            else
                average8(b, k, ml + b->blk[k], n, off, w, W0, out);
        }
        rdsph_balance_done(bal, t0);
    }
}

double *rdsph_ctx_lattice(rdsph_ctx *ctx, const rdsph_band *b)
{
    if (!ctx->lat) {
        ctx->lat = calloc(ctx->sc->L.np, sizeof(double));
        ctx->lat_band = NULL;
        if (!ctx->lat)
            return NULL;
    }
    if (ctx->lat_band && ctx->lat_band != b)
        for (size_t e = 0; e < ctx->lat_band->nb; e++)
            ctx->lat[ctx->lat_band->idx[e]] = 0;
    ctx->lat_band = b;
    return ctx->lat;
}

void rdsph_band_average_lines(const rdsph_band *b, const rdsph_lattice *L, int ns, double *const *m,
                              double *const *G, double *lat, rdsph_balance *bal)
{
    rdsph_band_mirror(b, ns, m); /* ghosts mirror the masses (outputs read them) */
    for (int a = 0; a < ns; a++) {
        const double *restrict ma = m[a];
#pragma omp parallel for schedule(static) if (b->nbi >= RDSPH_OMP_GRAIN)
        for (size_t e = 0; e < b->nb; e++)
            lat[b->idx[e]] = ma[e];
        average_blocks(b, L, lat, G[a], bal);
        if (b->ncut)
            cut_entries(b, L, lat, G[a]);
        rdsph_par_halo_list(L, b->idx, (long)b->nbi, G[a]); /* the neighbouring slabs' */
    }
    rdsph_band_mirror(b, ns, G);
}

int rdsph_band_average(const rdsph_band *b, const rdsph_lattice *L, int ns, double *const *m,
                       double *const *G)
{
    double *lat = calloc(L->np, sizeof(double));
    if (!lat)
        return -1;
    rdsph_band_average_lines(b, L, ns, m, G, lat, NULL);
    free(lat);
    return 0;
}

int rdsph_surface_average_interface(const void *state)
{
    return ((const average *)state)->k;
}

int rdsph_effect_every_interface(const rdsph_scene *sc, int k)
{
    return k < sc->c->nif;
}

int rdsph_surface_average_place(const rdsph_scene *sc, int k, int naive, rdsph_place *out)
{
    /* a derivation: the plan puts it where G is read after m changed
     * (before surface diffusion, before the explicit exchange, which reads
     * G; the implicit one reads m/A) and at outputs */
    if (sc->naive != naive || !rdsph_effect_every_interface(sc, k))
        return 0;
    return rdsph_place_at(out, RDSPH_STEP_DERIVED, 1, 0, 0);
}

static int average_place(const rdsph_scene *sc, int k, rdsph_place *out)
{
    return rdsph_surface_average_place(sc, k, 0, out);
}

void *rdsph_surface_average_alloc(const rdsph_scene *sc, int k, rdsph_err *err)
{
    average *a = calloc(1, sizeof *a);
    if (!a) {
        rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        return NULL;
    }
    a->sc = sc;
    a->k = k;
    a->ns = rdsph_scene_slots(sc, k);
    return a;
}

void rdsph_surface_average_free(void *state)
{
    free(state);
}

int rdsph_surface_floor(const rdsph_scene *sc, int k, rdsph_ctx *ctx, rdsph_err *err)
{
    const rdsph_band *b = sc->band[k];
    const rdsph_interface *f = &sc->c->ifc[k];
    const rdsph_lattice *L = &sc->L;
    int bad = 0;
    for (int a = 0; a < rdsph_scene_slots(sc, k); a++) {
        if (!rdsph_surface_capacity(sc, k, a))
            continue; /* no floor, or Gamma only a store the model does not read */
        const double lo = sc->gmin[k][a];
        double *restrict G = ctx->state->G[k][a];
        long zeroed = 0, worst = -1;
        /* every entry (mirror images and the neighbouring slabs' copies
         * decide alike); this rank's interior ones counted */
        for (size_t e = 0; e < b->nb; e++) {
            if (!(G[e] < 0))
                continue;
            const int own = e < b->nbi && rdsph_par_owns(L, b->idx[e]);
            if (G[e] >= lo) {
                G[e] = 0.0, zeroed += own;
                continue;
            }
            if (own && (worst < 0 || G[e] < G[worst]))
                worst = (long)e;
        }
        ctx->g_zeroed += zeroed;
        if (worst >= 0 && !sc->c->surf_refill) { /* counted, the lowest kept */
            for (size_t e = 0; e < b->nbi; e++)
                ctx->g_below += G[e] < lo && rdsph_par_owns(L, b->idx[e]);
            if (-G[worst] / sc->gscale[k][a] > ctx->g_worst_rel) {
                ctx->g_worst_rel = -G[worst] / sc->gscale[k][a], ctx->g_worst = G[worst];
                ctx->g_worst_k = k, ctx->g_worst_a = a, ctx->g_worst_i = b->idx[worst];
                ctx->g_worst_t = ctx->state->t;
            }
        } else if (worst >= 0 && !bad) {
            bad = 1;
            rdsph_err_numeric(err, RDSPH_ENUMERIC, f->slot_species[a], k, b->idx[worst],
                              "surface concentration below its floor",
                              "Gamma = %.6g, below its floor %.3g (scale %.3g; docs/method.md, "
                              "Positivity)",
                              G[worst], lo, sc->gscale[k][a]);
        }
    }
    return bad ? err->code : 0;
}

static int average_apply(void *state, rdsph_ctx *ctx, double dt, rdsph_err *err)
{
    (void)dt;
    average *a = state;
    const rdsph_band *b = a->sc->band[a->k];
    double *lat = rdsph_ctx_lattice(ctx, b);
    if (!lat)
        return rdsph_err_numeric(err, RDSPH_ENOMEM, -1, a->k, -1,
                                 "out of memory in the surface average", "%s", "");
    rdsph_band_average_lines(b, &a->sc->L, a->ns, ctx->state->m[a->k], ctx->state->G[a->k], lat,
                             &a->shares);
    return rdsph_surface_floor(a->sc, a->k, ctx, err);
}

const rdsph_effect_type rdsph_surface_average_type = {
    .name = "surface-average",
    .target = RDSPH_TARGET_INTERFACE,
    .reads = RDSPH_F_M | RDSPH_F_A,
    .writes = RDSPH_F_G,
    .place = average_place,
    .alloc = rdsph_surface_average_alloc,
    .apply = average_apply,
    .free = rdsph_surface_average_free,
};
