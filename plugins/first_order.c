/* first_order.c — a first-order homogeneous reaction inside a phase (a
 * bulk model): A -> products that rdsph does not track,
 *   r_a = dC_a/dt = -k C_a.
 * The slot is a declared sink: the run reports how much went. */
#include <math.h>
#include <rdsph/model.h>

static const rdsph_model_slot fo_slots[] = {
    {"a", RDSPH_READS_C, "decaying species"},
};
static const rdsph_model_param fo_params[] = {
    {"k", "1/time", 1.0, 0, 0.0, HUGE_VAL, "rate constant"},
};
static const unsigned char fo_cr[] = {1, 0};
static const unsigned char fo_sinks[] = {1};

static int fo_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                    const double *G, double *J, double *R)
{
    (void)env, (void)G, (void)J;
    for (size_t i = 0; i < n; i++)
        R[i] = -p[0] * C[i];
    return 0;
}

static int fo_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                       const double *G, double *dJdC, double *dJdG, double *dRdC, double *dRdG)
{
    (void)env, (void)C, (void)G, (void)dJdC, (void)dJdG, (void)dRdG;
    for (size_t i = 0; i < n; i++)
        dRdC[i] = -p[0];
    return 0;
}

static const rdsph_model fo_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "first_order",
    .version = "1.0",
    .summary = "bulk reaction A -> products, r = -k C",
    .nslots = 1,
    .slots = fo_slots,
    .nparams = 1,
    .params = fo_params,
    .kind = RDSPH_MODEL_BULK,
    .coupling_r = fo_cr,
    .rates = fo_rates,
    .rates_jacobian = fo_jacobian,
    .sinks = fo_sinks,
};

RDSPH_MODEL_EXPORT(fo_model)
