/* noflux.c — impermeable interface: S = 0 (paper section 4.1 with q0 = 0).
 * Useful to carry surface diffusion on an interface with no exchange. */
#include <math.h>
#include <rdsph/model.h>

static const rdsph_model_slot noflux_slots[] = {
    {"species", 0u, "species carried on the interface; nothing is exchanged"},
};
static const unsigned char noflux_coupling[] = {0, 0};

static int noflux_source(const double *p, size_t n, const double *C, const double *G, double *S)
{
    (void)p, (void)C, (void)G;
    for (size_t i = 0; i < n; i++)
        S[i] = 0.0;
    return 0;
}

static int noflux_jacobian(const double *p, size_t n, const double *C, const double *G,
                           double *dSdC, double *dSdG)
{
    (void)p, (void)C, (void)G;
    for (size_t i = 0; i < n; i++)
        dSdC[i] = dSdG[i] = 0.0;
    return 0;
}

static int noflux_equilibrium(const double *p, size_t n, const double *C, double *G)
{
    (void)p, (void)C;
    for (size_t i = 0; i < n; i++)
        G[i] = 0.0; /* any Gamma is an equilibrium; 0 is one */
    return 0;
}

static const rdsph_model noflux_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "noflux",
    .version = "1.0",
    .summary = "impermeable interface, S = 0",
    .nslots = 1,
    .slots = noflux_slots,
    .nparams = 0,
    .params = NULL,
    .coupling = noflux_coupling,
    .source = noflux_source,
    .jacobian = noflux_jacobian,
    .equilibrium = noflux_equilibrium,
};

RDSPH_MODEL_EXPORT(noflux_model)
