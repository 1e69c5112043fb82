/* exchange_commit.c — how the exchange's increments reach the fields:
 * the surface gains delta A at each band particle; the bulk gives delta Ah,
 * with Ah the band's sharp sink (band_wall.c) where the species diffuses.
 *
 * The band's areas A (eq. (7)) spread the wall's flux over some 3h of
 * particles.  The bulk operator of eq. (12) sees the wall where the
 * lattice blocks its pairs; the sharp sink As_i is the flux of the wall's
 * own field that the blocked pairs of particle i would have carried (a
 * unit gradient along the normal), so that a bulk losing delta As is in
 * step with the wall's flux particle by particle and the band keeps no
 * first-order lead of its own (docs/method.md, "the sharp sink"). */
#include <math.h>
#include <stdlib.h>

#include "exchange.h"

int rdsph_exchange_sink(exchange *x, const rdsph_scene *sc)
{
    const rdsph_case *c = sc->c;
    /* the bulk's sink: sharp where the band has one (band_wall.c) and the
     * slot's species diffuses, else the area */
    for (int a = 0; a < x->ns; a++)
        x->ah[a] = x->b->A;
    if (x->b->As && c->exchange_reads_wall) {
        const rdsph_band *b = x->b;
        x->g1 = x->ns > 1 ? malloc(sizeof(double) * (b->nbi + 1)) : NULL; /* a slot's deltas */
        x->g2 = malloc(sizeof(double) * (b->nbi + 1) * (size_t)x->ns);
        if ((x->ns > 1 && !x->g1) || !x->g2)
            return -1;
        for (int a = 0; a < x->ns; a++) {
            const double *D = sc->D[x->sp[a]];
            /* the species' bulk diffusion's, where it weights the wall's pairs */
            const double *As = sc->sink[x->sp[a]][x->k] ? sc->sink[x->sp[a]][x->k] : b->As;
            size_t e = 0;
            while (e < b->nbi && D[b->idx[e]] > 0)
                e++;
            x->ah[a] = As;
            if (e == b->nbi) /* diffuses all along the band */
                continue;
            double *ah = x->own_ah[a] = malloc(sizeof(double) * (b->nbi + 1));
            if (!ah)
                return -1;
            for (e = 0; e < b->nbi; e++)
                ah[e] = D[b->idx[e]] > 0 ? As[e] : b->A[e];
            x->ah[a] = ah;
        }
        /* the static parts of the commit's sums (held particles give nothing) */
        for (int a = 0; a < x->ns; a++) {
            const unsigned char *held = x->held[a];
            double *dA = x->dA[a] = malloc(sizeof(double) * (b->nbi + 1));
            if (!dA)
                return -1;
            long nheld = 0;
            for (size_t e = 0; e < b->nbi; e++) {
                dA[e] = held[b->idx[e]] ? 0.0 : b->A[e] - x->ah[a][e];
                nheld += held[b->idx[e]];
            }
            x->ahm[a] = x->ah[a];
            if (!nheld)
                continue;
            double *m = x->own_ahm[a] = malloc(sizeof(double) * (b->nbi + 1));
            if (!m)
                return -1;
            for (size_t e = 0; e < b->nbi; e++)
                m[e] = held[b->idx[e]] ? 0.0 : x->ah[a][e];
            x->ahm[a] = m;
        }
    }
    for (int a = 0; a < x->ns; a++) { /* the bulk's response per entry, once */
        const rdsph_band *b = x->b;
        double *h = x->hrs[a] = malloc(sizeof(double) * (b->nbi + 1));
        if (!h)
            return -1;
        for (size_t e = 0; e < b->nbi; e++) {
            const long i = b->idx[e];
            h[e] = x->held[a][i] ? 0.0 : x->ah[a][e] / (x->V * rdsph_vol(x->vol[a], i));
        }
    }
    return 0;
}

/* the volume of particle i for slot a */
static inline double vol_of(const exchange *x, int a, long i)
{
    return x->V * rdsph_vol(x->vol[a], i);
}

/* One slot's arrays for the commit's passes, read through restrict
 * pointers (each pass then loads them once, not at every entry through
 * x and S) */
typedef struct slot_view {
    const double *restrict dl; /* the slot's surface increments, stride ns */
    const double *restrict dj; /* its bulk's (dl but for a version-2 model), stride ns */
    size_t ns;
    const double *restrict cb, *restrict ah, *restrict g2; /* g2 NULL without the sharp sink */
    const double *restrict A, *restrict vol;
    const unsigned char *restrict held;
    const long *restrict idx;
    double fix, V, lo, zlo; /* zlo: round-off below zero is [zlo, 0) (0: none) */
} slot_view;

static slot_view slot_of(const exchange *x, const double *fix, int a)
{
    const size_t nbi = x->b->nbi;
    return (slot_view){x->delta + a,  x->deltaj + a,
                       (size_t)x->ns, x->cband[a],
                       x->ah[a],      x->g2 ? x->g2 + (size_t)a * nbi : NULL,
                       x->b->A,       x->vol[a],
                       x->held[a],    x->b->idx,
                       fix[a],        x->V,
                       x->cmin[a],    isfinite(x->cmin[a]) ? x->cmin[a] : 0.0};
}

/* the volume of particle i */
static inline double view_vol(const slot_view *w, long i)
{
    return w->V * rdsph_vol(w->vol, i);
}

/* What entry e gives the bulk (mass): delta Ah, and with the sharp sink its
 * share of the areas' mismatch (commit). */
static inline double bulk_loss(const slot_view *w, long e, int v2)
{
    /* a version-1 model's bulk increment is its surface's: read as one
     * (the loads the compiler then shares keep its results bitwise those
     * of the single-increment code) */
    const double d = (v2 ? w->dj : w->dl)[(size_t)e * w->ns];
    return d * w->ah[e] + (w->g2 ? w->fix * w->g2[e] : 0.0);
}

/* The values entry e of one slot would take: C (v), and m (mn) of
 * Gamma = mn / A; whether C and Gamma are finite and C within its bound. */
static inline int slot_values(const slot_view *w, const double *m, long e, double *v, double *mn,
                              int v2)
{
    const long i = w->idx[e];
    const double d = w->dl[(size_t)e * w->ns], C0 = w->cb[e]; /* S->C at i, gathered */
    *v = w->held[i] ? C0 : C0 - bulk_loss(w, e, v2) / view_vol(w, i);
    *mn = m[e] + d * w->A[e];
    const double g = *mn / w->A[e];
    return isfinite(g) && isfinite(*v) && *v >= w->lo;
}

/* The commit of entry e of one slot, checked: m += delta A (its old value
 * to mold), and C -= the bulk's loss / V_i where C is not held (round-off
 * below zero set to zero, the mass added and the count to cl[0], cl[1]);
 * adds what a held particle took in to *in; returns slot_values'
 * verdict. */
static inline int slot_commit(const slot_view *w, double *restrict m, double *restrict mold,
                              double *restrict C, long e, double *in, double *cl, int v2)
{
    double v, mn;
    const int ok = slot_values(w, m, e, &v, &mn, v2);
    const long i = w->idx[e];
    mold[e] = m[e];
    m[e] = mn;
    if (!w->held[i]) {
        if (v < 0 && v >= w->zlo) /* round-off below zero: zero, and booked */
            cl[0] -= v * view_vol(w, i), cl[1]++, v = 0.0;
        C[i] = v;
    } else
        *in += (v2 ? w->dj : w->dl)[(size_t)e * w->ns] * w->A[e];
    return ok;
}

/* Put entry e of one slot back as it was before slot_commit. */
static inline void slot_restore(const slot_view *w, double *restrict m, const double *restrict mold,
                                double *restrict C, long e)
{
    const long i = w->idx[e];
    m[e] = mold[e];
    if (!w->held[i])
        C[i] = w->cb[e];
}

/* C at the band's entries, once: the lattice's lines of C are read once a
 * step instead of in each pass (the C of a band particle cost a cache line
 * from memory in each); where the wall is read, <C> from A C on the band's
 * lattice, written in the same pass (eq. (11) with m = A C).  own0, own1:
 * this rank's entries.  -1 if out of memory. */
int rdsph_exchange_gather(exchange *x, rdsph_ctx *ctx, long own0, long own1)
{
    const rdsph_state *S = ctx->state;
    const rdsph_band *b = x->b;
    const int ns = x->ns;
    const long nbi = (long)b->nbi;
    double *restrict acl = x->wlist ? rdsph_ctx_lattice(ctx, b) : NULL;
    if (x->wlist && !acl)
        return -1;
    for (int a = 0; a < ns; a++) {
        const double *restrict C = S->C[x->sp[a]], *restrict A = b->A;
        double *restrict cb = x->cband[a];
        const long *restrict idx = b->idx;
        if (!acl) {
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
            for (long e = 0; e < nbi; e++)
                cb[e] = C[idx[e]];
            continue;
        }
#pragma omp parallel for schedule(static) if (nbi >= RDSPH_OMP_GRAIN)
        for (long e = 0; e < nbi; e++) {
            const double c = C[idx[e]];
            cb[e] = c;
            acl[idx[e]] = A[e] * c;
        }
        /* mirror images: their sources' (interior entries, so the copies
         * are independent) */
        const long m0 = (long)b->nbi, m1 = (long)b->nb;
#pragma omp parallel for schedule(static) if (m1 - m0 >= RDSPH_OMP_GRAIN / 4)
        for (long e = m0; e < m1; e++)
            acl[idx[e]] = acl[idx[b->src[e]]];
        const long w0 = rdsph_par_lower(x->wlist, x->nwlist, own0),
                   w1 = rdsph_par_lower(x->wlist, x->nwlist, own1);
        rdsph_band_average_lattice(b, &x->sc->L, x->wlist + w0, w1 - w0, acl, x->cbar[a] + w0,
                                   &x->wall_shares);
    }
    return 0;
}

/* The books of the commit are summed in fixed chunks of entries, each
 * chunk's partial sums stored and then added in chunk order: bitwise the
 * same whatever the threads (a reduction adds the threads' sums in the
 * order they finish: the series' last bits moved from run to run). */
#define BOOK_CHUNK 2048

/* Room for nch chunks of w sums each (kept in the exchange; NULL if out
 * of memory). */
static double *book_parts(exchange *x, long nch, int w)
{
    const size_t need = (size_t)(nch + 1) * (size_t)w;
    if (need > x->nbooks) {
        double *p = realloc(x->books, sizeof(double) * need);
        if (!p)
            return NULL;
        x->books = p, x->nbooks = need;
    }
    return x->books;
}

/* sum[0, w) of the nch chunks' partials, in chunk order */
static void book_sum(const double *part, long nch, int w, double *sum)
{
    for (int q = 0; q < w; q++)
        sum[q] = 0;
    for (long ch = 0; ch < nch; ch++)
        for (int q = 0; q < w; q++)
            sum[q] += part[(size_t)ch * (size_t)w + (size_t)q];
}

/* A version-2 model's commit of every slot of entries [e0, e1): the
 * first entry that fails its bounds, or nbi.  The version-1 loop stays in
 * rdsph_exchange_commit as it was: moved into a function, or given the
 * version as a run-time choice of pointer, the compiler no longer shares
 * its loads and contracts its products otherwise (its results moved in
 * the last bit). */
static long commit_slots_v2(const exchange *x, const slot_view *w, rdsph_state *S, long e0, long e1,
                            double *part, long nch)
{
    const int ns = x->ns, k = x->k;
    const long nbi = (long)x->b->nbi;
    long bad = nbi;
#pragma omp parallel for schedule(static) reduction(min : bad) if (e1 - e0 >= RDSPH_OMP_GRAIN)
    for (long ch = 0; ch < nch; ch++) {
        const long c0 = e0 + ch * BOOK_CHUNK, c1 = c0 + BOOK_CHUNK < e1 ? c0 + BOOK_CHUNK : e1;
        double held_in[NS] = {0}, clip[2 * NS] = {0};
        for (long e = c0; e < c1; e++)
            for (int a = 0; a < ns; a++)
                if (!slot_commit(&w[a], S->m[k][a], x->mold + (size_t)a * nbi, S->C[x->sp[a]], e,
                                 &held_in[a], clip + 2 * a, 1) &&
                    e < bad)
                    bad = e;
        double *q = part + (size_t)ch * 3 * NS;
        for (int a = 0; a < NS; a++)
            q[a] = held_in[a], q[NS + 2 * a] = clip[2 * a], q[NS + 2 * a + 1] = clip[2 * a + 1];
    }
    return bad;
}

/* The commit's books, per slot: what held particles let in, the clipped
 * round-off, the uptake from the bulk and the release into it, the
 * surface's gain, and for a version-2 model what its chemistry converted
 * (the bulk's loss less the surface's gain; a version-1 model converts
 * nothing: its gain is its net uptake); part: room for nch chunks' sums. */
static void commit_books(const exchange *x, rdsph_ctx *ctx, long e0, long e1, double *part,
                         long nch, const double *held_in, const double *clip)
{
    const rdsph_band *b = x->b;
    const int ns = x->ns, k = x->k;
    for (int a = 0; a < ns; a++)
        rdsph_book(ctx->inflow, RDSPH_MAXSP, x->sp[a], held_in[a]);
    for (int a = 0; a < ns; a++) {
#pragma omp parallel for schedule(static) if (e1 - e0 >= RDSPH_OMP_GRAIN)
        for (long ch = 0; ch < nch; ch++) {
            const long a0 = e0 + ch * BOOK_CHUNK, a1 = a0 + BOOK_CHUNK < e1 ? a0 + BOOK_CHUNK : e1;
            double u = 0, r = 0, g = 0;
            for (long e = a0; e < a1; e++) {
                const size_t q = (size_t)e * (size_t)ns + (size_t)a;
                const double j = x->deltaj[q] * b->A[e];
                u += j > 0 ? j : 0, r += j < 0 ? -j : 0;
                g += x->delta[q] * b->A[e];
            }
            part[3 * ch] = u, part[3 * ch + 1] = r, part[3 * ch + 2] = g;
        }
        double urg[3];
        book_sum(part, nch, 3, urg);
        const double up = urg[0], rel = urg[1], gain = urg[2];
        rdsph_clip_book(ctx, x->sp[a], clip[2 * a], clip[2 * a + 1]);
        rdsph_book(ctx->ledger, RDSPH_LEDGER_N, RDSPH_LEDGER_UP(k, a), up);
        rdsph_book(ctx->ledger, RDSPH_LEDGER_N, RDSPH_LEDGER_UP(k, a) + 1, rel);
        rdsph_book(ctx->ledger, RDSPH_LEDGER_N, RDSPH_LEDGER_UP(k, a) + 2, gain);
        if (x->v2)
            rdsph_book(ctx->ledger, RDSPH_LEDGER_N, RDSPH_LEDGER_CONV(x->sp[a]), up - rel - gain);
    }
}

/* With the sharp sink, the mismatch per unit weight of each slot (fix):
 * what the bulk gives beyond the surface's gain, over the weights it is
 * spread by (|delta| Ah, within what each particle holds above its floor
 * where C has one); collective.  Entries [e0, e1) are this rank's. */
static void commit_fix(exchange *x, long e0, long e1, double *fix)
{
    const rdsph_band *b = x->b;
    const int ns = x->ns;
    const rdsph_lattice *L = &x->sc->L;
    const long nbi = (long)b->nbi;
    for (int a = 0; a < ns && x->g2; a++) {
        const double *restrict ah = x->ah[a], *restrict cb = x->cband[a];
        const double *restrict ahm = x->ahm[a];
        double *restrict g2 = x->g2 + (size_t)a * (size_t)nbi;
        const double *restrict dl = x->deltaj; /* slot a's bulk increments, contiguous */
        if (ns > 1) {
            double *restrict g1 = x->g1;
            for (long e = e0; e < e1; e++)
                g1[e] = x->deltaj[(size_t)e * (size_t)ns + (size_t)a];
            dl = g1;
        }
        const double M = rdsph_par_psum(L, b->idx, nbi, dl, x->dA[a]);
        /* where the bulk gives more (M > 0) and C has a floor, no particle
         * beyond what it holds above it */
        const double lo = x->cmin[a];
        const int bound = M > 0 && isfinite(lo);
        double W = 0;
        if (bound) {
#pragma omp parallel for schedule(static) if (e1 - e0 >= RDSPH_OMP_GRAIN)
            for (long e = e0; e < e1; e++) {
                const long i = b->idx[e];
                const double Vi = vol_of(x, a, i);
                const double left = cb[e] - dl[e] * ah[e] / Vi - lo;
                const double room = Vi * (left > 0 ? left : 0),
                             wt = fabs(dl[e]) * (ahm[e] > 0 ? ahm[e] : 0);
                g2[e] = wt < room ? wt : room;
            }
            W = rdsph_par_psum(L, b->idx, nbi, g2, NULL);
        }
        if (!(W > 0)) { /* in proportion to |delta| Ah (where none has room, all the
                         * same: the bound check below reports the particle that fails;
                         * a weighted wall's sink below 0 gives none, bulk_curved.c) */
#pragma omp parallel for simd schedule(static) if (e1 - e0 >= RDSPH_OMP_GRAIN)
            for (long e = e0; e < e1; e++)
                g2[e] = fabs(dl[e]) * (ahm[e] > 0 ? ahm[e] : 0);
            W = rdsph_par_psum(L, b->idx, nbi, g2, NULL);
        }
        fix[a] = W > 0 ? M / W : 0;
    }
}

/* Apply the solved increments: m += delta A, C -= delta Ah/V (held C
 * stays, its share is inflow).  With the sharp sink the bulk gives delta
 * Ah where the surface gains delta A; what the two differ by over the band
 * (parts in 1e4 on a smooth wall) is taken from the bulk in proportion to
 * |delta| Ah, no more than a particle holds, so that mass moves exactly.
 * One pass writes the values and checks their bounds, keeping m's old
 * values (a species fills one slot of an interface at most, so each
 * slot's C is independent, and its old C is the gathered cb); a violation
 * anywhere puts every entry back, so the fields are bitwise as they were
 * (a separate checking pass before the writes cost 4 % of porous Case 1's
 * samples).
 * Collective in a distributed run (the mismatch is a sum over the band). */
int rdsph_exchange_commit(exchange *x, rdsph_ctx *ctx, rdsph_err *err)
{
    const rdsph_band *b = x->b;
    const int ns = x->ns, k = x->k;
    rdsph_state *S = ctx->state;
    const rdsph_lattice *L = &x->sc->L;
    const long nbi = (long)b->nbi;
    long e0, e1; /* this rank's entries */
    rdsph_par_span(L, b->idx, nbi, &e0, &e1);
    double fix[NS] = {0}; /* the mismatch per unit weight, per slot */
    commit_fix(x, e0, e1, fix);
    slot_view w[NS];
    for (int a = 0; a < ns; a++)
        w[a] = slot_of(x, fix, a);
    /* one pass writes and checks; where any entry fails its bounds, a
     * second puts every entry back (m from mold, C from the gathered cb) */
    long bad = nbi;
    double held_in[NS] = {0}, clip[2 * NS] = {0}; /* clip: per slot the mass and count set */
    const long nch = (e1 - e0 + BOOK_CHUNK - 1) / BOOK_CHUNK;
    double *restrict part = book_parts(x, nch, 3 * NS); /* per chunk: held_in[NS], clip[2 NS] */
    if (!part)
        return rdsph_err_numeric(err, RDSPH_ENOMEM, x->sp[0], k, -1,
                                 "out of memory in the exchange", "%s", "");
    if (ns == 1 && !x->v2) { /* one slot: the arrays in registers for the whole pass */
        const slot_view w0 = w[0];
        double *restrict m0 = S->m[k][0], *restrict C0 = S->C[x->sp[0]];
        double *restrict mold = x->mold;
#pragma omp parallel for schedule(static) reduction(min : bad) if (e1 - e0 >= RDSPH_OMP_GRAIN)
        for (long ch = 0; ch < nch; ch++) {
            const long a0 = e0 + ch * BOOK_CHUNK, a1 = a0 + BOOK_CHUNK < e1 ? a0 + BOOK_CHUNK : e1;
            double in = 0, c0[2] = {0, 0};
            for (long e = a0; e < a1; e++)
                if (!slot_commit(&w0, m0, mold, C0, e, &in, c0, 0) && e < bad)
                    bad = e;
            double *q = part + (size_t)ch * 3 * NS;
            for (int a = 0; a < 3 * NS; a++)
                q[a] = 0;
            q[0] = in, q[NS] = c0[0], q[NS + 1] = c0[1];
        }
    } else if (!x->v2) {
#pragma omp parallel for schedule(static) reduction(min : bad) if (e1 - e0 >= RDSPH_OMP_GRAIN)
        for (long ch = 0; ch < nch; ch++) {
            const long a0 = e0 + ch * BOOK_CHUNK, a1 = a0 + BOOK_CHUNK < e1 ? a0 + BOOK_CHUNK : e1;
            double hin[NS] = {0}, cl[2 * NS] = {0}, unused[NS] = {0};
            /* the held particles' inflow in a pass of its own: summed in the
             * commit's pass, the product delta A it shares with m's update
             * was computed once and m += delta A no longer contracted to the
             * one rounding it had (m moved in its last bit) */
            for (long e = a0; e < a1; e++)
                for (int a = 0; a < ns; a++)
                    if (!slot_commit(&w[a], S->m[k][a], x->mold + (size_t)a * nbi, S->C[x->sp[a]],
                                     e, &unused[a], cl + 2 * a, 0) &&
                        e < bad)
                        bad = e;
            for (long e = a0; e < a1; e++)
                for (int a = 0; a < ns; a++)
                    if (w[a].held[w[a].idx[e]])
                        hin[a] += w[a].dl[(size_t)e * (size_t)w[a].ns] * w[a].A[e];
            double *q = part + (size_t)ch * 3 * NS;
            for (int a = 0; a < NS; a++)
                q[a] = hin[a], q[NS + 2 * a] = cl[2 * a], q[NS + 2 * a + 1] = cl[2 * a + 1];
        }
    } else
        bad = commit_slots_v2(x, w, S, e0, e1, part, nch);
    double sum[3 * NS];
    book_sum(part, nch, 3 * NS, sum);
    for (int a = 0; a < NS; a++)
        held_in[a] = sum[a], clip[2 * a] = sum[NS + 2 * a], clip[2 * a + 1] = sum[NS + 2 * a + 1];
    if (bad < nbi) { /* back as they were; the first violating particle, its first slot */
#pragma omp parallel for schedule(static) if (e1 - e0 >= RDSPH_OMP_GRAIN)
        for (long e = e0; e < e1; e++)
            for (int a = 0; a < ns; a++)
                slot_restore(&w[a], S->m[k][a], x->mold + (size_t)a * nbi, S->C[x->sp[a]], e);
        const long e = bad;
        int a = 0;
        double v = 0, mn = 0;
        while (a < ns - 1 && slot_values(&w[a], S->m[k][a], e, &v, &mn, x->v2))
            a++;
        if (a == ns - 1)
            slot_values(&w[a], S->m[k][a], e, &v, &mn, x->v2);
        const double g = mn / b->A[e];
        return rdsph_err_numeric(err, RDSPH_ENUMERIC, x->sp[a], k, b->idx[e],
                                 !isfinite(g)   ? "non-finite surface concentration"
                                 : !isfinite(v) ? "non-finite concentration"
                                                : "negative concentration",
                                 "C = %g, Gamma = %g", v, g);
    }
    commit_books(x, ctx, e0, e1, part, nch, held_in, clip);
    return 0;
}

double rdsph_exchange_bytes(const void *state, const rdsph_scene *sc, int k, double np)
{
    (void)sc, (void)k, (void)np;
    const exchange *x = state;
    const double e1 = (double)x->b->nbi + 1, n = e1 * x->ns, w = (double)x->nwlist;
    /* the increments (and a version-2 model's bulk share), m before the
     * commit, the blocks, the chunks' books, the wall's list and weights,
     * the Newton workspaces */
    double bytes = 8 * n * (x->deltaj != x->delta ? 2 : 1) + 8 * n + 8 * (e1 + 1) +
                   8.0 * (double)x->nbooks + (x->pos ? 24 * e1 : 0) +
                   (x->wlist ? 8 * w * (2 + x->ns) : 0) + (x->g1 ? 8 * e1 : 0) +
                   (x->g2 ? 8 * n : 0);
    for (int a = 0; a < x->ns; a++) /* C at the band, the sink's static parts, <C> */
        bytes += 8 * e1 *
                     ((x->cband[a] != NULL) + (x->own_ah[a] != NULL) + (x->dA[a] != NULL) +
                      (x->own_ahm[a] != NULL) + (x->hrs[a] != NULL)) +
                 (x->cbar[a] ? 8 * w : 0);
    const double v = (double)x->ns * BLOCK, j = v * x->ns;
    bytes += x->nws * 8 * (14 * v + 2 * j + 3.0 * BLOCK);
    return bytes + (x->v2 ? x->nws * 8 * (8 * v + 4 * j + 3.0 * BLOCK) : 0); /* exchange_v2.c */
}

/* The wall's concentration (one-sided bands that read it): ell/D per
 * particle and slot, the entries that read the wall and their weights; a
 * held particle, or one whose species does not diffuse there, reads its
 * own C.  -1 if out of memory. */
int rdsph_exchange_wall(exchange *x, const rdsph_scene *sc)
{
    const rdsph_interface *f = &sc->c->ifc[x->k];
    const size_t n = (x->b->nbi + 1) * (size_t)x->ns;
    const rdsph_band *b = x->b;
    const size_t nb = b->nb + 1;
    double *wl = malloc(sizeof(double) * n), *avr = malloc(sizeof(double) * nb);
    double *t = malloc(sizeof(double) * nb), *lbar = malloc(sizeof(double) * nb);
    if (!wl || !avr || !t || !lbar) {
        free(wl), free(avr), free(t), free(lbar);
        return -1;
    }
    /* <Ah/V_i> and <ell>: static */
    for (size_t e = 0; e < b->nbi; e++) /* the bulk's response, the sink's Ah/V_i */
        t[e] = b->A[e] * x->ah[0][e] / (x->V * rdsph_vol(x->vol[0], b->idx[e]));
    int rc = rdsph_band_average(b, &sc->L, 1, &t, &avr);
    for (size_t e = 0; e < b->nbi; e++)
        t[e] = b->A[e] * b->ell[e];
    if (rc || rdsph_band_average(b, &sc->L, 1, &t, &lbar)) {
        free(wl), free(avr), free(t), free(lbar);
        return -1;
    }
    for (size_t e = 0; e < b->nbi; e++)
        for (int a = 0; a < x->ns; a++) {
            const long i = b->idx[e];
            const double D = sc->D[x->sp[a]][i];
            const double l = lbar[e] > 0 ? lbar[e] : 0;
            const int reads_c = (rdsph_model_reads(f->plugin, a) & RDSPH_READS_C) != 0;
            wl[e * (size_t)x->ns + (size_t)a] = x->held[a][i] || !(D > 0) || !reads_c ? 0.0 : l / D;
        }
    free(t), free(lbar);
    /* the entries that read the wall (none where a held or immobile
     * bulk reads its own C everywhere), and theirs alone kept */
    long nw = 0;
    for (size_t e = 0; e < b->nbi; e++) {
        int r = 0;
        for (int a = 0; a < x->ns; a++)
            r |= wl[e * (size_t)x->ns + (size_t)a] > 0;
        nw += r;
    }
    int ok = 1;
    if (nw > 0) {
        x->wlist = malloc(sizeof(long) * (size_t)nw);
        x->wl = malloc(sizeof(double) * (size_t)nw * (size_t)x->ns);
        x->avr = malloc(sizeof(double) * (size_t)nw);
        ok = x->wlist && x->wl && x->avr;
        for (int a = 0; a < x->ns && ok; a++)
            ok = (x->cbar[a] = malloc(sizeof(double) * (size_t)nw)) != NULL;
        for (size_t e = 0; e < b->nbi && ok; e++) {
            int r = 0;
            for (int a = 0; a < x->ns; a++)
                r |= wl[e * (size_t)x->ns + (size_t)a] > 0;
            if (!r)
                continue;
            const long q = x->nwlist++;
            x->wlist[q] = (long)e, x->avr[q] = avr[e];
            for (int a = 0; a < x->ns; a++)
                x->wl[q * x->ns + a] = wl[e * (size_t)x->ns + (size_t)a];
        }
    }
    free(wl), free(avr);
    if (!ok)
        return -1;
    return 0;
}
