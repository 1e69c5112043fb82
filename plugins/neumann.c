/* neumann.c — constant flux into the interface, S = q0 (eq. (13) of Adami et
 * al.: D grad C . n = q0 at the wall). */
#include <math.h>
#include <rdsph/model.h>

static const rdsph_model_slot neumann_slots[] = {
    {"species", 0u, "species removed from the bulk at rate q0 per area"},
};
static const rdsph_model_param neumann_params[] = {
    {"q0", "conc*length/time", 0.0, 1, -HUGE_VAL, HUGE_VAL,
     "flux from bulk to interface per unit area (S = q0)"},
};
static const unsigned char neumann_coupling[] = {0, 0};

static int neumann_source(const double *p, size_t n, const double *C, const double *G, double *S)
{
    (void)C, (void)G;
    const double q0 = p[0];
    for (size_t i = 0; i < n; i++)
        S[i] = q0;
    return 0;
}

static int neumann_jacobian(const double *p, size_t n, const double *C, const double *G,
                            double *dSdC, double *dSdG)
{
    (void)p, (void)C, (void)G;
    for (size_t i = 0; i < n; i++)
        dSdC[i] = dSdG[i] = 0.0;
    return 0;
}

static void neumann_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)p, (void)slot;
    *cmax = 2.0;
    *gmax = 1.0;
}

static const rdsph_model neumann_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "neumann",
    .version = "1.0",
    .summary = "constant flux wall, S = q0",
    .nslots = 1,
    .slots = neumann_slots,
    .nparams = 1,
    .params = neumann_params,
    .coupling = neumann_coupling,
    .source = neumann_source,
    .jacobian = neumann_jacobian,
    .domain = neumann_domain,
};

RDSPH_MODEL_EXPORT(neumann_model)
