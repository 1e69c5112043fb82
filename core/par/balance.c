/* balance.c — the threads' shares of a loop of uneven items (balance.h). */
#include "balance.h"

#include <math.h>
#include <omp.h>

#include "../util.h"

static void even(rdsph_shares *s, long n, int nt)
{
    for (int t = 0; t <= nt; t++)
        s->cut[t] = (long)((double)n * t / nt + 0.5);
    s->cut[0] = 0, s->cut[nt] = n;
}

/* The boundaries halfway to where the last call's times, each spread
 * evenly over its share's items, add up to the same for every thread. */
void rdsph_balance_update(rdsph_shares *s, int nt)
{
    double total = 0;
    for (int t = 0; t < nt; t++) {
        if (!(s->sec[t] >= 0) || !isfinite(s->sec[t]))
            return; /* a thread did not time its share */
        total += s->sec[t];
    }
    if (!(total > 0))
        return;
    long cut[RDSPH_BALANCE_NT + 1];
    cut[0] = 0, cut[nt] = s->n;
    int t = 0;
    double acc = 0; /* the cost before share t */
    for (int k = 1; k < nt; k++) {
        const double goal = total * k / nt;
        while (t < nt - 1 && acc + s->sec[t] < goal)
            acc += s->sec[t++];
        const long m = s->cut[t + 1] - s->cut[t];
        double pos = s->sec[t] > 0 ? s->cut[t] + (goal - acc) / s->sec[t] * (double)m
                                   : (double)s->cut[t + 1];
        pos = fmin(fmax(pos, (double)s->cut[t]), (double)s->cut[t + 1]);
        const long target = lround(pos);
        cut[k] = s->cut[k] + (target - s->cut[k]) / 2;
    }
    for (int k = 1; k < nt; k++) /* in order, within [0, n] */
        cut[k] = cut[k] < cut[k - 1] ? cut[k - 1] : cut[k] > s->n ? s->n : cut[k];
    for (int k = 0; k <= nt; k++)
        s->cut[k] = cut[k];
}

void rdsph_balance_share(rdsph_balance *b, long n, long *lo, long *hi)
{
    const int nt = omp_get_num_threads(), t = omp_get_thread_num();
    if (!b || nt < 2 || nt > RDSPH_BALANCE_NT) {
        *lo = (long)((double)n * t / nt + 0.5), *hi = (long)((double)n * (t + 1) / nt + 0.5);
        if (t == 0)
            *lo = 0;
        if (t == nt - 1)
            *hi = n;
        return;
    }
    rdsph_shares *s = &b->s[nt];
#pragma omp single
    {
        if (s->n != n || s->cut[nt] != n)
            s->n = n, even(s, n, nt);
        else
            rdsph_balance_update(s, nt);
        for (int k = 0; k < nt; k++)
            s->sec[k] = -1;
    }
    *lo = s->cut[t], *hi = s->cut[t + 1];
}

void rdsph_balance_done(rdsph_balance *b, double t0)
{
    const int nt = omp_get_num_threads();
    if (b && nt >= 2 && nt <= RDSPH_BALANCE_NT)
        b->s[nt].sec[omp_get_thread_num()] = rdsph_wtime() - t0;
}
