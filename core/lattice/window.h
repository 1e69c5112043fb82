/* window.h — the stencil's window about a particle, 7 x 7 (x 7) lattice
 * cells (the reach of r_c = 3h either side), as a set of 343 bits: cell
 * (x, y, z) of the window is bit (z * 7 + y) * 7 + x.  A face-connected
 * flood of a set through another is then a few word operations a step
 * (shifts by 1, 7 and 49 bits, masked where a shift would wrap around a
 * row or a plane) instead of a search cell by cell: the thin walls' cut
 * pairs (bulk_walls.c) and the band's split stencils (band_split.c) flood
 * such windows at every particle beside a wall.  In 2D the window is the
 * plane z = 0 (bits below 49). */
#ifndef RDSPH_WINDOW_H
#define RDSPH_WINDOW_H

#include <stdint.h>

#define RDSPH_WIN_WORDS 6

typedef struct rdsph_win {
    uint64_t w[RDSPH_WIN_WORDS];
} rdsph_win;

/* the cells with x = 0, x = 6, y = 0 and y = 6 */
static const uint64_t rdsph_win_x0[RDSPH_WIN_WORDS] = {0x8102040810204081u, 0x4081020408102040u,
                                                       0x2040810204081020u, 0x1020408102040810u,
                                                       0x0810204081020408u, 0x0000000000010204u};
static const uint64_t rdsph_win_x6[RDSPH_WIN_WORDS] = {0x4081020408102040u, 0x2040810204081020u,
                                                       0x1020408102040810u, 0x0810204081020408u,
                                                       0x0408102040810204u, 0x0000000000408102u};
static const uint64_t rdsph_win_y0[RDSPH_WIN_WORDS] = {0x00fe00000000007fu, 0x000001fc00000000u,
                                                       0x0000000003f80000u, 0x0fe00000000007f0u,
                                                       0x00001fc000000000u, 0x0000000000000000u};
static const uint64_t rdsph_win_y6[RDSPH_WIN_WORDS] = {0x0001fc0000000000u, 0x00000003f8000000u,
                                                       0xe00000000007f000u, 0x001fc0000000000fu,
                                                       0x0000003f80000000u, 0x00000000007f0000u};

static inline void rdsph_win_clear(rdsph_win *s)
{
    for (int w = 0; w < RDSPH_WIN_WORDS; w++)
        s->w[w] = 0;
}

static inline void rdsph_win_set(rdsph_win *s, int bit)
{
    s->w[bit >> 6] |= (uint64_t)1 << (bit & 63);
}

static inline int rdsph_win_has(const rdsph_win *s, int bit)
{
    return (int)(s->w[bit >> 6] >> (bit & 63) & 1u);
}

/* row k (7 bits, k = z * 7 + y) of s set to the low 7 bits of v (rows
 * start cleared) */
static inline void rdsph_win_put_row(rdsph_win *s, int k, unsigned v)
{
    const int p = 7 * k, o = p & 63;
    v &= 0x7fu;
    s->w[p >> 6] |= (uint64_t)v << o;
    if (o > 57)
        s->w[(p >> 6) + 1] |= (uint64_t)v >> (64 - o);
}

/* row k of s, 7 bits */
static inline unsigned rdsph_win_row(const rdsph_win *s, int k)
{
    const int p = 7 * k, o = p & 63;
    uint64_t v = s->w[p >> 6] >> o;
    if (o > 57)
        v |= s->w[(p >> 6) + 1] << (64 - o);
    return (unsigned)(v & 0x7fu);
}

/* r grown face-connected through pass until it no longer changes: the
 * cells of pass that r's cells reach by steps within pass (r within pass) */
static inline void rdsph_win_flood(const rdsph_win *pass, rdsph_win *r)
{
    enum { N = RDSPH_WIN_WORDS };
    for (;;) {
        uint64_t n[N];
        int same = 1;
        for (int w = 0; w < N; w++) {
            const uint64_t lo = w > 0 ? r->w[w - 1] : 0, hi = w < N - 1 ? r->w[w + 1] : 0,
                           v = r->w[w];
            uint64_t g = v;
            g |= (v << 1 | lo >> 63) & ~rdsph_win_x0[w]; /* x + 1 */
            g |= (v >> 1 | hi << 63) & ~rdsph_win_x6[w]; /* x - 1 */
            g |= (v << 7 | lo >> 57) & ~rdsph_win_y0[w]; /* y + 1 */
            g |= (v >> 7 | hi << 57) & ~rdsph_win_y6[w]; /* y - 1 */
            g |= v << 49 | lo >> 15;                     /* z + 1 */
            g |= v >> 49 | hi << 15;                     /* z - 1 */
            n[w] = g & pass->w[w];
            same &= n[w] == v;
        }
        if (same)
            return;
        for (int w = 0; w < N; w++)
            r->w[w] = n[w];
    }
}

#endif
