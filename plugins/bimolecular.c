/* bimolecular.c — a bimolecular homogeneous reaction inside a phase (a
 * bulk model): A + B -> C with mass-action rate w = k C_a C_b,
 *   r_a = r_b = -w,  r_c = +w.
 * Conserved: the A units (C_a + C_c) and the B units (C_b + C_c). */
#include <math.h>
#include <rdsph/model.h>

enum { A, B, C_ };

static const rdsph_model_slot bm_slots[] = {
    {"a", RDSPH_READS_C, "first reactant A"},
    {"b", RDSPH_READS_C, "second reactant B"},
    {"c", 0, "product C"},
};
static const rdsph_model_param bm_params[] = {
    {"k", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "rate constant"},
};
/* columns C_a C_b C_c G_a G_b G_c */
static const unsigned char bm_cr[] = {1, 1, 0, 0,      0, 0, /**/ 1, 1, 0,
                                      0, 0, 0, /**/ 1, 1, 0, 0,      0, 0};
static const double bm_wa[] = {1, 0, 1}, bm_wb[] = {0, 1, 1};
static const rdsph_model_law bm_laws[] = {
    {"a_units", bm_wa, NULL, "A free and in C"},
    {"b_units", bm_wb, NULL, "B free and in C"},
};

static int bm_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                    const double *G, double *J, double *R)
{
    (void)env, (void)G, (void)J;
    for (size_t i = 0; i < n; i++) {
        const double w = p[0] * C[rdsph_idx(A, n, i)] * C[rdsph_idx(B, n, i)];
        R[rdsph_idx(A, n, i)] = -w;
        R[rdsph_idx(B, n, i)] = -w;
        R[rdsph_idx(C_, n, i)] = w;
    }
    return 0;
}

static int bm_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                       const double *G, double *dJdC, double *dJdG, double *dRdC, double *dRdG)
{
    (void)env, (void)G, (void)dJdC, (void)dJdG, (void)dRdG;
    for (size_t i = 0; i < n; i++) {
        const double wa = p[0] * C[rdsph_idx(B, n, i)], wb = p[0] * C[rdsph_idx(A, n, i)];
        for (int r = 0; r < 3; r++) {
            const double s = r == C_ ? 1.0 : -1.0;
            dRdC[rdsph_jidx(r, A, 3, n, i)] = s * wa;
            dRdC[rdsph_jidx(r, B, 3, n, i)] = s * wb;
        }
    }
    return 0;
}

static const rdsph_model bm_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "bimolecular",
    .version = "1.0",
    .summary = "bulk reaction A + B -> C, r = k C_a C_b",
    .nslots = 3,
    .slots = bm_slots,
    .nparams = 1,
    .params = bm_params,
    .kind = RDSPH_MODEL_BULK,
    .coupling_r = bm_cr,
    .rates = bm_rates,
    .rates_jacobian = bm_jacobian,
    .nlaws = 2,
    .laws = bm_laws,
};

RDSPH_MODEL_EXPORT(bm_model)
