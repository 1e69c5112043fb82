/* promoted.c — two species competing for sites, where adsorbed b promotes a
 * (a desorbs more slowly the more b is on the surface):
 *   theta = 1 - G_a - G_b                       (free sites)
 *   S_a = ka C_a theta - kd G_a / (1 + K G_b)
 *   S_b = kb C_b theta - kbd G_b
 * S > 0 moves a species from the bulk to the surface. */
#include <math.h>
#include <rdsph/model.h>

enum { KA, KD, K, KB, KBD }; /* parameter order */
enum { A, B };               /* slot order */

static const rdsph_model_slot pr_slots[] = {
    {"a", RDSPH_READS_C | RDSPH_READS_G, "promoted adsorbate"},
    {"b", RDSPH_READS_C | RDSPH_READS_G, "promoter"},
};
static const rdsph_model_param pr_params[] = {
    {"ka", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "adsorption rate of a"},
    {"kd", "1/time", 0.5, 0, 0.0, HUGE_VAL, "desorption rate of a on a bare surface"},
    {"K", "area/mass", 4.0, 0, 0.0, HUGE_VAL, "promotion strength"},
    {"kb", "1/(conc*time)", 0.5, 0, 0.0, HUGE_VAL, "adsorption rate of b"},
    {"kbd", "1/time", 0.2, 0, 0.0, HUGE_VAL, "desorption rate of b"},
};
/* rows: S_a, S_b; columns: C_a C_b G_a G_b */
static const unsigned char pr_coupling[] = {
    1, 0, 1, 1, 0, 1, 1, 1,
};

static int pr_source(const double *p, size_t n, const double *C, const double *G, double *S)
{
    for (size_t i = 0; i < n; i++) {
        const double ga = G[rdsph_idx(A, n, i)], gb = G[rdsph_idx(B, n, i)];
        const double theta = 1 - ga - gb;
        S[rdsph_idx(A, n, i)] =
            p[KA] * C[rdsph_idx(A, n, i)] * theta - p[KD] * ga / (1 + p[K] * gb);
        S[rdsph_idx(B, n, i)] = p[KB] * C[rdsph_idx(B, n, i)] * theta - p[KBD] * gb;
    }
    return 0;
}

static int pr_jacobian(const double *p, size_t n, const double *C, const double *G, double *dSdC,
                       double *dSdG)
{
    for (size_t i = 0; i < n; i++) {
        const double ca = C[rdsph_idx(A, n, i)], cb = C[rdsph_idx(B, n, i)];
        const double ga = G[rdsph_idx(A, n, i)], gb = G[rdsph_idx(B, n, i)];
        const double theta = 1 - ga - gb, q = 1 + p[K] * gb;
        dSdC[rdsph_jidx(A, A, 2, n, i)] = p[KA] * theta;
        dSdC[rdsph_jidx(B, B, 2, n, i)] = p[KB] * theta;
        dSdG[rdsph_jidx(A, A, 2, n, i)] = -p[KA] * ca - p[KD] / q;
        dSdG[rdsph_jidx(A, B, 2, n, i)] = -p[KA] * ca + p[KD] * ga * p[K] / (q * q);
        dSdG[rdsph_jidx(B, A, 2, n, i)] = -p[KB] * cb;
        dSdG[rdsph_jidx(B, B, 2, n, i)] = -p[KB] * cb - p[KBD];
    }
    return 0;
}

static void pr_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)p, (void)slot;
    *cmax = 2.0; /* bulk concentrations the battery draws from [0, 2] */
    *gmax = 0.5; /* so that G_a + G_b <= 1 */
}

static const rdsph_model pr_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "promoted",
    .version = "1.0",
    .summary = "competitive adsorption with b promoting a",
    .nslots = 2,
    .slots = pr_slots,
    .nparams = 5,
    .params = pr_params,
    .coupling = pr_coupling,
    .source = pr_source,
    .jacobian = pr_jacobian,
    .domain = pr_domain,
};

RDSPH_MODEL_EXPORT(pr_model)
