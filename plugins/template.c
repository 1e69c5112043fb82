/* template.c — a reaction model for rdsph: the skeleton that
 * `rdsph new-plugin template` wrote.
 *
 * Worked single-species example: saturable (Michaelis-Menten) uptake with
 * first-order release,
 *     S = vmax C / (Km + C) - kr G,
 * S > 0 moves species from the bulk to the interface.  Replace the formula,
 * its Jacobian and the coupling table below with your own model, then run
 *     make && rdsph check-plugin ./template.so
 * and name the model in a case file: `model: ./template.so`. */
#include <math.h>
#include <rdsph/model.h>

enum { P_VMAX, P_KM, P_KR }; /* parameter order, as declared below */

static const rdsph_model_slot template_slots[] = {
    {"species", RDSPH_READS_C | RDSPH_READS_G, "the species taken up"},
};

static const rdsph_model_param template_params[] = {
    /* name, unit, default, required, min, max, doc */
    {"vmax", "mass/(area*time)", 1.0, 0, 0.0, HUGE_VAL, "maximum uptake rate"},
    {"Km", "conc", 0.5, 0, 1e-12, HUGE_VAL, "half-saturation concentration"},
    {"kr", "1/time", 0.1, 0, 0.0, HUGE_VAL, "release rate"},
};

/* One row per slot: which of C_species, G_species S_species depends on. */
static const unsigned char template_coupling[] = {1, 1};

static int template_source(const double *p, size_t n, const double *C, const double *G, double *S)
{
    const double vmax = p[P_VMAX], km = p[P_KM], kr = p[P_KR];
    for (size_t i = 0; i < n; i++)
        S[i] = vmax * C[i] / (km + C[i]) - kr * G[i];
    return 0;
}

static int template_jacobian(const double *p, size_t n, const double *C, const double *G,
                             double *dSdC, double *dSdG)
{
    (void)G;
    const double vmax = p[P_VMAX], km = p[P_KM], kr = p[P_KR];
    for (size_t i = 0; i < n; i++) {
        const double d = km + C[i];
        dSdC[i] = vmax * km / (d * d);
        dSdG[i] = -kr;
    }
    return 0;
}

static const rdsph_model template_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "template",
    .version = "0.1",
    .summary = "saturable uptake with first-order release",
    .nslots = 1,
    .slots = template_slots,
    .nparams = 3,
    .params = template_params,
    .coupling = template_coupling,
    .source = template_source,
    .jacobian = template_jacobian,
};

RDSPH_MODEL_EXPORT(template_model)
