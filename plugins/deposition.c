/* deposition.c — adsorption followed by irreversible deposition with site
 * blocking (chromium poisoning): Cr adsorbs reversibly on the free sites,
 * adsorbed Cr* turns into a deposit that occupies beta sites each:
 *   Cr + * <=> Cr*      J_cr = ka C (Gmax - G_cr - beta G_dep) - kd G_cr
 *   Cr* -> deposit      w = kdep G_cr,  R_cr = J_cr - w,  R_dep = w
 * The free sites are clamped at zero (v = max(., 0)): a full wall adsorbs
 * nothing.  Conserved: chromium (C_cr, G_cr and the deposit). */
#include <math.h>
#include <rdsph/model.h>

enum { DP_KA, DP_KD, DP_KDEP, DP_GMAX, DP_BETA };
enum { CR, DEP };

static const rdsph_model_slot dp_slots[] = {
    {"cr", RDSPH_READS_C | RDSPH_READS_G, "depositing species (gas and adsorbed)"},
    {"dep", RDSPH_READS_G, "the deposit (surface-only)"},
};
static const unsigned char dp_roles[] = {RDSPH_ROLE_BULK_SURFACE, RDSPH_ROLE_SURFACE};
static const rdsph_model_param dp_params[] = {
    {"ka", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "adsorption rate"},
    {"kd", "1/time", 0.1, 0, 0.0, HUGE_VAL, "desorption rate"},
    {"kdep", "1/time", 0.5, 0, 0.0, HUGE_VAL, "deposition rate Cr* -> deposit"},
    {"Gmax", "mass/area", 1.0, 0, 0.0, HUGE_VAL, "site capacity"},
    {"beta", "1", 1.0, 0, 0.0, 1.0,
     "sites blocked per unit of deposit (<= 1: a Cr* that deposits frees its own site)"},
};
/* columns C_cr C_dep G_cr G_dep */
static const unsigned char dp_cj[] = {1, 0, 1, 1, /**/ 0, 0, 0, 0};
static const unsigned char dp_cr[] = {1, 0, 1, 1, /**/ 0, 0, 1, 0};
static const double dp_wc[] = {1, 0}, dp_wg[] = {1, 1};
static const rdsph_model_law dp_laws[] = {
    {"chromium", dp_wc, dp_wg, "gas, adsorbed and deposited chromium"},
};

static int dp_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                    const double *G, double *J, double *R)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double g = G[rdsph_idx(CR, n, i)], d = G[rdsph_idx(DEP, n, i)];
        const double v = fmax(p[DP_GMAX] - g - p[DP_BETA] * d, 0.0);
        const double j = p[DP_KA] * C[rdsph_idx(CR, n, i)] * v - p[DP_KD] * g;
        const double w = p[DP_KDEP] * g;
        J[rdsph_idx(CR, n, i)] = j;
        R[rdsph_idx(CR, n, i)] = j - w;
        R[rdsph_idx(DEP, n, i)] = w;
    }
    return 0;
}

static int dp_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                       const double *G, double *dJdC, double *dJdG, double *dRdC, double *dRdG)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double c = C[rdsph_idx(CR, n, i)];
        const double g = G[rdsph_idx(CR, n, i)], d = G[rdsph_idx(DEP, n, i)];
        const double v0 = p[DP_GMAX] - g - p[DP_BETA] * d;
        const double on = v0 > 0 ? 1.0 : 0.0, v = v0 > 0 ? v0 : 0.0;
        const double jc = p[DP_KA] * v, jg = -p[DP_KA] * c * on - p[DP_KD];
        const double jd = -p[DP_KA] * c * on * p[DP_BETA];
        dJdC[rdsph_jidx(CR, CR, 2, n, i)] = jc;
        dJdG[rdsph_jidx(CR, CR, 2, n, i)] = jg;
        dJdG[rdsph_jidx(CR, DEP, 2, n, i)] = jd;
        dRdC[rdsph_jidx(CR, CR, 2, n, i)] = jc;
        dRdG[rdsph_jidx(CR, CR, 2, n, i)] = jg - p[DP_KDEP];
        dRdG[rdsph_jidx(CR, DEP, 2, n, i)] = jd;
        dRdG[rdsph_jidx(DEP, CR, 2, n, i)] = p[DP_KDEP];
    }
    return 0;
}

static void dp_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)slot;
    *cmax = 2.0;
    *gmax = 0.4 * p[DP_GMAX] / (p[DP_BETA] > 1 ? p[DP_BETA] : 1); /* free sites stay > 0 */
}

static const rdsph_model dp_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "deposition",
    .version = "1.0",
    .summary = "adsorption, then irreversible deposition that blocks sites",
    .nslots = 2,
    .slots = dp_slots,
    .nparams = 5,
    .params = dp_params,
    .domain = dp_domain,
    .kind = RDSPH_MODEL_WALL,
    .roles = dp_roles,
    .coupling_j = dp_cj,
    .coupling_r = dp_cr,
    .rates = dp_rates,
    .rates_jacobian = dp_jacobian,
    .nlaws = 1,
    .laws = dp_laws,
};

RDSPH_MODEL_EXPORT(dp_model)
