/* robin.c — linear exchange wall, S = K (C - Ceq) (eq. (14) of Adami et al.:
 * D grad C . n = K (C - Ceq)). */
#include <math.h>
#include <rdsph/model.h>

static const rdsph_model_slot robin_slots[] = {
    {"species", RDSPH_READS_C, "species exchanged with the wall"},
};
static const rdsph_model_param robin_params[] = {
    {"K", "length/time", 1.0, 1, 0.0, HUGE_VAL, "transfer coefficient"},
    {"Ceq", "conc", 0.0, 0, -HUGE_VAL, HUGE_VAL, "bulk concentration in equilibrium with the wall"},
};
static const unsigned char robin_coupling[] = {1, 0};

static int robin_source(const double *p, size_t n, const double *C, const double *G, double *S)
{
    (void)G;
    const double K = p[0], Ceq = p[1];
    for (size_t i = 0; i < n; i++)
        S[i] = K * (C[i] - Ceq);
    return 0;
}

static int robin_jacobian(const double *p, size_t n, const double *C, const double *G, double *dSdC,
                          double *dSdG)
{
    (void)C, (void)G;
    const double K = p[0];
    for (size_t i = 0; i < n; i++) {
        dSdC[i] = K;
        dSdG[i] = 0.0;
    }
    return 0;
}

static const rdsph_model robin_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "robin",
    .version = "1.0",
    .summary = "linear exchange wall, S = K (C - Ceq)",
    .nslots = 1,
    .slots = robin_slots,
    .nparams = 2,
    .params = robin_params,
    .coupling = robin_coupling,
    .source = robin_source,
    .jacobian = robin_jacobian,
};

RDSPH_MODEL_EXPORT(robin_model)
