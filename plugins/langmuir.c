/* langmuir.c — Langmuir adsorption-desorption, eq. (18) of Adami et al.:
 * S = k1 C (Gmax - G) - k2 G, with equilibrium eq. (19):
 * G_eq = k1 Gmax C / (k1 C + k2). */
#include <math.h>
#include <rdsph/model.h>

enum { LANGMUIR_K1, LANGMUIR_K2, LANGMUIR_GMAX };

static const rdsph_model_slot langmuir_slots[] = {
    {"species", RDSPH_READS_C | RDSPH_READS_G, "adsorbing species"},
};
static const rdsph_model_param langmuir_params[] = {
    {"k1", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "adsorption rate"},
    {"k2", "1/time", 0.2, 0, 0.0, HUGE_VAL, "desorption rate"},
    {"Gmax", "mass/area", 1.0, 0, 0.0, HUGE_VAL, "surface capacity"},
};
static const unsigned char langmuir_coupling[] = {1, 1};

static int langmuir_source(const double *p, size_t n, const double *C, const double *G, double *S)
{
    const double k1 = p[LANGMUIR_K1], k2 = p[LANGMUIR_K2];
    const double gmax = p[LANGMUIR_GMAX];
    for (size_t i = 0; i < n; i++)
        S[i] = k1 * C[i] * (gmax - G[i]) - k2 * G[i];
    return 0;
}

static int langmuir_jacobian(const double *p, size_t n, const double *C, const double *G,
                             double *dSdC, double *dSdG)
{
    const double k1 = p[LANGMUIR_K1], k2 = p[LANGMUIR_K2];
    const double gmax = p[LANGMUIR_GMAX];
    for (size_t i = 0; i < n; i++) {
        dSdC[i] = k1 * (gmax - G[i]);
        dSdG[i] = -k1 * C[i] - k2;
    }
    return 0;
}

static int langmuir_equilibrium(const double *p, size_t n, const double *C, double *G)
{
    const double k1 = p[LANGMUIR_K1], k2 = p[LANGMUIR_K2];
    const double gmax = p[LANGMUIR_GMAX];
    for (size_t i = 0; i < n; i++) {
        const double d = k1 * C[i] + k2;
        G[i] = d > 0.0 ? k1 * gmax * C[i] / d : 0.0;
    }
    return 0;
}

static int langmuir_validate(const double *p, char *msg, size_t len)
{
    if (!(p[LANGMUIR_GMAX] > 0.0)) {
        rdsph_model_message(msg, len, "Gmax must be > 0");
        return 1;
    }
    return 0;
}

static void langmuir_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)slot;
    *cmax = 2.0;
    *gmax = p[LANGMUIR_GMAX];
}

static const rdsph_model langmuir_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "langmuir",
    .version = "1.0",
    .summary = "Langmuir adsorption, S = k1 C (Gmax - G) - k2 G",
    .nslots = 1,
    .slots = langmuir_slots,
    .nparams = 3,
    .params = langmuir_params,
    .coupling = langmuir_coupling,
    .source = langmuir_source,
    .jacobian = langmuir_jacobian,
    .equilibrium = langmuir_equilibrium,
    .validate = langmuir_validate,
    .domain = langmuir_domain,
};

RDSPH_MODEL_EXPORT(langmuir_model)
