/* unit_balance.c — the threads' shares of an uneven loop (par/balance.h):
 * the update's fixed point, its convergence on a cost with a front, and,
 * on real threads, that every item is computed exactly once a call
 * whatever the shares, so that results cannot depend on them. */
#include <omp.h>
#include <stdlib.h>

#include "par/balance.h"
#include "tap.h"

/* a cost density: 1 an item, 12 past a front at 70 % */
static double cost(long i, long n)
{
    return i >= n * 7 / 10 ? 12.0 : 1.0;
}

/* the shares' times under cost, the largest over the smallest */
static double spread(rdsph_shares *s, int nt)
{
    double lo = HUGE_VAL, hi = 0;
    for (int t = 0; t < nt; t++) {
        double c = 0;
        for (long i = s->cut[t]; i < s->cut[t + 1]; i++)
            c += cost(i, s->n);
        s->sec[t] = c;
        lo = c < lo ? c : lo, hi = c > hi ? c : hi;
    }
    return hi / lo;
}

static int ordered(const rdsph_shares *s, int nt)
{
    int ok = s->cut[0] == 0 && s->cut[nt] == s->n;
    for (int t = 0; t < nt; t++)
        ok &= s->cut[t] <= s->cut[t + 1];
    return ok;
}

int main(void)
{
    tap_plan(9);
    const long n = 10000;
    for (int nt = 2; nt <= 4; nt++) {
        rdsph_shares s = {.n = n};
        for (int t = 0; t <= nt; t++)
            s.cut[t] = n * t / nt;
        const double first = spread(&s, nt);
        double last = first;
        int ok = 1;
        for (int it = 0; it < 24; it++) {
            rdsph_balance_update(&s, nt);
            ok &= ordered(&s, nt);
            last = spread(&s, nt);
        }
        tap_ok(ok && last < 1.006,
               "%d threads, a front at 70 %% (12x the cost): the shares' times from %.2fx to "
               "%.4fx of each other in 24 updates, boundaries in order",
               nt, first, last);
    }
    { /* equal costs: even shares stay */
        rdsph_shares s = {.n = 9}, t0;
        s.cut[0] = 0, s.cut[1] = 3, s.cut[2] = 6, s.cut[3] = 9;
        s.sec[0] = s.sec[1] = s.sec[2] = 0.5;
        t0 = s;
        rdsph_balance_update(&s, 3);
        tap_ok(s.cut[1] == t0.cut[1] && s.cut[2] == t0.cut[2],
               "equal times leave the shares as they are (%ld, %ld)", s.cut[1], s.cut[2]);
        s.sec[1] = -1; /* a thread that did not time its share */
        s.sec[0] = 9;
        rdsph_balance_update(&s, 3);
        tap_ok(s.cut[1] == t0.cut[1] && s.cut[2] == t0.cut[2],
               "a missing time leaves the shares as they are");
    }
    { /* halfway: one step moves the boundary half the way to balance */
        rdsph_shares s = {.n = 100};
        s.cut[0] = 0, s.cut[1] = 50, s.cut[2] = 100;
        s.sec[0] = 1, s.sec[1] = 3; /* balance at 25 + ... : cost 1/50 then 3/50 an item */
        rdsph_balance_update(&s, 2);
        /* equal halves of 4: 2 = 1 + (x - 50) 3/50, x = 66.7; halfway 58 */
        tap_ok(s.cut[1] == 58, "one update moves the boundary halfway (50 -> %ld, balance at 66.7)",
               s.cut[1]);
    }
    /* real threads: each item exactly once a call, the sums as on one */
    omp_set_num_threads(2);
    static rdsph_balance b;
    const long m = 200000;
    int *seen = calloc((size_t)m, sizeof(int));
    double *val = calloc((size_t)m, sizeof(double));
    int once = seen && val, calls = 40;
    int team = 1;
    long cut_last = -1;
    for (int c = 0; c < calls && once; c++) {
#pragma omp parallel
        {
            long lo, hi;
            rdsph_balance_share(&b, m, &lo, &hi);
            const double t0 = omp_get_wtime();
            for (long i = lo; i < hi; i++) {
                double v = 0; /* uneven work: the last 30 % cost 12x */
                for (int k = 0; k < (i >= m * 7 / 10 ? 48 : 4); k++)
                    v += 1.0 / (double)(i + k + 1);
                val[i] = v;
                seen[i]++;
            }
            rdsph_balance_done(&b, t0);
#pragma omp single
            team = omp_get_num_threads();
        }
        for (long i = 0; i < m; i++)
            once &= seen[i] == c + 1;
    }
    if (team == 2)
        cut_last = b.s[2].cut[1];
    double sum = 0, ref = 0;
    for (long i = 0; i < m && once; i++) {
        double v = 0;
        for (int k = 0; k < (i >= m * 7 / 10 ? 48 : 4); k++)
            v += 1.0 / (double)(i + k + 1);
        ref += v, sum += val[i];
    }
    tap_ok(once, "on %d threads, %d calls: every item computed exactly once a call", team, calls);
    tap_ok(once && sum == ref, "the items' values bitwise as on one thread (sum %.17g)", sum);
    tap_ok(team != 2 || (cut_last > 0 && cut_last < m),
           "the boundary stays inside the loop (%ld of %ld; even: %ld)", cut_last, m, m / 2);
    free(seen), free(val);
    return tap_done();
}
