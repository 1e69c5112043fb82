/* balance.h — the threads' shares of a loop whose items cost unevenly,
 * as the exchange's Newton blocks do (more iterations where a front is)
 * and its reading of the wall (bench scene: 0.173 s on one thread against
 * 0.132 s on the other, with equal counts).
 *
 * Each call of the loop times every thread's share; the next call moves
 * the boundaries halfway to where the threads' predicted times are equal,
 * each share's cost taken as spread evenly over its items.  Only which
 * thread computes an item moves: the items are independent, so results
 * are bitwise the same whatever the shares.  Shares are kept for each
 * team size up to RDSPH_BALANCE_NT (a run that changes its thread count
 * keeps what it learnt); larger teams split evenly.  Private to the core. */
#ifndef RDSPH_BALANCE_H
#define RDSPH_BALANCE_H

#define RDSPH_BALANCE_NT 8

typedef struct rdsph_shares {
    long n;                         /* items the boundaries were made for */
    long cut[RDSPH_BALANCE_NT + 1]; /* thread t: [cut[t], cut[t + 1]) */
    double sec[RDSPH_BALANCE_NT];   /* the last call's seconds, each thread */
} rdsph_shares;

typedef struct rdsph_balance {
    rdsph_shares s[RDSPH_BALANCE_NT + 1]; /* by team size */
} rdsph_balance;

/* In a parallel region (every thread calls it, once, before the loop):
 * thread t's share [*lo, *hi) of the n items [0, n); b NULL, or a team
 * larger than RDSPH_BALANCE_NT: even shares.  Every thread of the team
 * calls it: it may hold them at a barrier. */
void rdsph_balance_share(rdsph_balance *b, long n, long *lo, long *hi);
/* After the thread's share: its seconds (from rdsph_wtime() before the
 * share), for the next call. */
void rdsph_balance_done(rdsph_balance *b, double t0);
/* The step between calls, for nt threads: s->cut moved halfway to equal
 * predicted times from s->sec (unchanged if a thread's time is missing,
 * negative, or all are 0).  rdsph_balance_share calls it. */
void rdsph_balance_update(rdsph_shares *s, int nt);

#endif
