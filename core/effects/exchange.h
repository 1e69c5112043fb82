/* exchange.h — the interface exchange's state (exchange.c solves the
 * increments, exchange_commit.c applies them).  Private to the effect. */
#ifndef RDSPH_EXCHANGE_H
#define RDSPH_EXCHANGE_H

#include <float.h>

#include "effect.h"
#include "par/balance.h"

#define BLOCK 256
#define NS    RDSPH_MODEL_MAX_SLOTS
#define NS2   (RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS)
/* a Newton correction this small is converged (no relative precision
 * below the normal range) */
#define RDSPH_NEWTON_TINY (1e4 * DBL_MIN)

/* A thread's Newton workspace for one block of n <= BLOCK entries and the
 * ns slots of the model: arrays of ns n (a slot's n entries contiguous),
 * ns^2 n (the Jacobians) and n doubles, carved in turn from one buffer
 * sized for ns (ws_alloc, exchange.c).  Arrays sized for the most slots a
 * model may have (16) had put the first few KB of each at 32 KB strides,
 * so that one slot's block of them fell on the same L1 sets. */
typedef struct block_ws {
    double *C0, *G0, *C, *G, *S, *dSdC, *dSdG, *delta, *ratio, *iratio;
    double *hr;      /* Ah/V_i, or 0 where the species is held */
    double *r0, *d1; /* a stage's constant part; SDIRK2's first stage */
    double *wl;      /* ell/D: C_wall = C - (ell/D) S (band_wall.c) */
    double *a;       /* the stage's dC_wall/d(-delta): hb + wl/kappa */
    double *cw;      /* the stage's C_wall at delta = 0 */
    double *cb, *hb; /* <C>, <Ah/V_i> where the wall is read, else C0, hr */
    int *done;
    double *buf; /* what they are carved from */
    /* a version-2 model's (exchange_v2.c): J, R and their Jacobians, the
     * increments u (dj, then dg), the first stage's u1 and the stage's
     * constant part q0, carved from v2buf (NULL for a version-1 model) */
    double *J, *R, *dJdC, *dJdG, *dRdC, *dRdG, *u, *u1, *q0, *pos;
    double *v2buf;
} block_ws;

typedef struct exchange {
    const rdsph_scene *sc;
    const rdsph_band *b;
    int k, ns, implicit, sdirk2, newton_max;
    int reads_g[RDSPH_MODEL_MAX_SLOTS]; /* the model's source reads Gamma of the slot */
    int v2;                             /* a version-2 model: J and R apart (exchange_v2.c) */
    int coupled; /* time.exchange: coupled: a rate in bulk diffusion's stages (exchange_rate.c) */
    double *cx_tmp; /* coupled: a value per band entry (the sharp sink's mismatch) */
    int role[RDSPH_MODEL_MAX_SLOTS]; /* RDSPH_ROLE_* of each slot */
    double *deltaj;                  /* v2: the bulk's loss per area, as delta (else delta) */
    double *pos;                     /* v2 with RDSPH_INPUT_POSITION: 3 nbi positions */
    double newton_tol, V;
    const rdsph_model *model;
    const rdsph_plugin *pl; /* the model's plugin (its rates may take a context) */
    const double *params;
    int sp[NS];      /* species of each slot */
    double cmin[NS]; /* lower bound of C per slot */
    const unsigned char *held[NS];
    double *delta; /* ns nbi: surface gain per area, slot-major per particle */
    double *mold;  /* ns nbi: m before the commit wrote it, slot by slot (restore) */
    double *books; /* the commit's partial sums by chunk (exchange_commit.c) */
    size_t nbooks;
    /* where the wall is read (band_wall.c), at the nwlist band entries
     * wlist (ascending), or wlist NULL (each particle's own C): */
    long *wlist, nwlist;
    double *wl;        /* ns nwlist: <ell>/D of each entry and slot (0: its own C) */
    double *avr;       /* nwlist: <Ah/V_i>, the eq. (11) average of the bulk's response */
    double *cbar[NS];  /* nwlist: <C>, the eq. (11) average of C */
    double *cband[NS]; /* nbi: C at the band's entries, gathered once a step (the passes
                         of the step read it, not the lattice) */
    /* the bulk's sink area per slot and entry: the band's sharp sink As
     * (band_wall.c) where the species diffuses, else the area A; with
     * the sharp sink, g1 and g2 hold the commit's sums (nbi) */
    const double *ah[NS];
    const double *vol[NS]; /* the slot's species' cut-cell volumes over V, or NULL */
    double *own_ah[NS], *g1, *g2;
    double *dA[NS];        /* sharp sink: A - Ah, 0 where held (static) */
    const double *ahm[NS]; /* sharp sink: Ah, 0 where held */
    double *own_ahm[NS];
    double *hrs[NS]; /* Ah / (V vol_i), 0 where held: the bulk's response (static) */
    block_ws *ws;    /* one Newton workspace per thread, kept between steps */
    int nws;
    rdsph_balance newton_shares; /* the threads' shares of the blocks */
    rdsph_balance wall_shares;   /* and of <C>'s entries */
    /* the blocks of up to BLOCK band entries the Newton solves take at
     * once: block q is entries [bstart[q], bstart[q + 1]).  A block never
     * spans two slab groups (par.h): its backward-Euler fallback is
     * decided for the block, so that a distributed run's ranks, whose slabs
     * end between groups, solve the same blocks as a serial run. */
    long *bstart, nblocks;
} exchange;

#define SD2_G RDSPH_SD2_G /* effect.h */
/* Record a block's failure, the first one's entry and message, in the
 * caller's fail, fail_e and fail_what (threads may fail at once). */
#define SET_FAIL(E, ...)                                                                           \
    do {                                                                                           \
        _Pragma("omp critical(rdsph_exchange_fail)") if (fail_e < 0)                               \
        {                                                                                          \
            fail_e = (E);                                                                          \
            snprintf(fail_what, sizeof fail_what, __VA_ARGS__);                                    \
        }                                                                                          \
        fail = 1;                                                                                  \
    } while (0)
/* A version-2 model's part of a workspace; -1 when out of memory. */
int rdsph_exchange_ws_v2(block_ws *w, int ns);
/* A block's increments under a version-2 model into w->u (exchange_v2.c),
 * the workspace prepared as for the version-1 path; 0, or -1 with the
 * block's entry in *bad and what failed. */
int rdsph_exchange_block_v2(const exchange *x, block_ws *w, size_t n, double dt, int implicit,
                            int wall, const rdsph_model_env *env, int *iters, long *bad, char *what,
                            size_t len);

/* Keep a solved block's increments u in x->deltaj and x->delta, limited
 * where the wall is read (wall-list entries [wp0, wp1)); the count limited. */
long rdsph_exchange_keep_v2(exchange *x, block_ws *w, size_t n, long e0, long wp0, long wp1);

/* The bulk's sink areas x->ah (and the commit's sums); 0 or -1 (memory). */
int rdsph_exchange_sink(exchange *x, const rdsph_scene *sc);
/* The wall's concentration for a one-sided band that reads it: x->wlist,
 * wl, avr, cbar (exchange_commit.c); 0 or -1 (memory). */
int rdsph_exchange_wall(exchange *x, const rdsph_scene *sc);
/* One Newton update of a block's n entries for one and for two slots
 * (exchange_newton.c): the number of entries converged now; *sing set
 * where an entry's matrix is singular. */
int rdsph_exchange_newton1(block_ws *w, size_t n, double kappa, double gmul, double tol, int *sing);
int rdsph_exchange_newton2(block_ws *w, size_t n, double kappa, double gmul, double tol, int *sing);

/* The plan's memory figure of an instance: a value per band particle and
 * slot (exchange_commit.c). */
double rdsph_exchange_bytes(const void *state, const rdsph_scene *sc, int k, double np);

/* C at the band's entries for the step (and <C> where the wall is read),
 * this rank's entries [own0, own1) (exchange_commit.c); -1 if out of
 * memory. */
int rdsph_exchange_gather(exchange *x, rdsph_ctx *ctx, long own0, long own1);
/* Apply the solved increments x->delta; collective with the sharp sink. */
int rdsph_exchange_commit(exchange *x, rdsph_ctx *ctx, rdsph_err *err);

/* A failure in a block: its first entry that failed and what happened. */
typedef struct block_fail {
    int failed;
    long e;
    char what[160];
} block_fail;
__attribute__((format(printf, 3, 4))) void rdsph_exchange_block_failed(block_fail *bf, long e,
                                                                       const char *fmt, ...);
/* nt Newton workspaces for ns slots (with a version-2 model's part where
 * v2), or NULL; and their release (exchange.c) */
block_ws *rdsph_exchange_ws_alloc(int nt, int ns, int v2);
void rdsph_exchange_ws_free(block_ws *ws, int nt);
/* Block [e0, e0 + n) into w: its C and Gamma at the start, A/V, and where
 * the wall is read the band's averages (the block's entries of the wall
 * list are [*wp0, *wp1)); 1 if any particle of it reads the wall. */
int rdsph_exchange_block_load(const exchange *x, block_ws *w, const rdsph_state *S, long e0,
                              size_t n, long *wp0p, long *wp1p);
/* Newton on one stage of a block (delta = kappa S(C_w, G0 + gmul delta) +
 * r0; newton 0: one forward-Euler evaluation, delta = dt S); *left: the
 * entries not yet converged.  Returns the iterations taken. */
int rdsph_exchange_newton_stage(const exchange *x, block_ws *w, size_t n, long e0, double kappa,
                                double gmul, int newton, double dt, int *leftp, block_fail *bf);
/* A Newton workspace for each thread (more threads than at plan time) and
 * C gathered at the band's entries [own0, own1) (rdsph_exchange_gather);
 * -1 if out of memory. */
int rdsph_exchange_ready(exchange *x, rdsph_ctx *ctx, long own0, long own1);
/* The largest stable dt of the explicit exchange (exchange_rate.c). */
double rdsph_exchange_dt_limit(const void *state, const rdsph_ctx *ctx);
/* time.exchange: coupled: S at ctx's state into x->delta, and with rho
 * the largest row sum of the local Jacobian (exchange_rate.c). */
int rdsph_exchange_rate_blocks(exchange *x, rdsph_ctx *ctx, double *rho, rdsph_err *err);
/* time.exchange: coupled: whether interface x's exchange can be coupled
 * (0, or an input error naming what it cannot take), and its publication
 * in sc->couple for the bulk diffusion of its species (exchange_rate.c) */
int rdsph_exchange_coupled_check(exchange *x, const rdsph_scene *sc, rdsph_err *err);
void rdsph_exchange_publish(const void *state, rdsph_scene *sc, int k);

#endif
