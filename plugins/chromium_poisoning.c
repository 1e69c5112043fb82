/* chromium_poisoning.c — oxygen and chromium compete for the cathode's
 * sites; adsorbed chromium deposits irreversibly, promoted by oxygen, and
 * the deposit blocks beta sites each (the paper's next step, section 6):
 *   v   = max(Gmax - G_o - G_c - beta G_d, 0)           free sites
 *   J_o = k1o C_o v - k2o G_o,  R_o = J_o               O2 adsorption
 *   J_c = k1c C_c v - k2c G_c                           Cr adsorption
 *   w   = kdep G_c C_o / (Ko + C_o)                     deposition
 *   R_c = J_c - w,  R_d = w                             (deposit: surface-only)
 * Conserved: oxygen (C_o, G_o) and chromium (C_c, G_c and the deposit). */
#include <math.h>
#include <rdsph/model.h>

enum { K1O, K2O, K1C, K2C, KDEP, KO, GMAX, BETA };
enum { O, CR, D };

static const rdsph_model_slot cp_slots[] = {
    {"oxy", 0, "oxygen (gas and adsorbed)"},
    {"chr", 0, "chromium vapour (gas and adsorbed)"},
    {"dep", 0, "the chromium deposit (surface-only)"},
};
static const unsigned char cp_roles[] = {RDSPH_ROLE_BULK_SURFACE, RDSPH_ROLE_BULK_SURFACE,
                                         RDSPH_ROLE_SURFACE};
static const rdsph_model_param cp_params[] = {
    {"k1o", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "oxygen adsorption rate"},
    {"k2o", "1/time", 1.0, 0, 0.0, HUGE_VAL, "oxygen desorption rate"},
    {"k1c", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "chromium adsorption rate"},
    {"k2c", "1/time", 0.2, 0, 0.0, HUGE_VAL, "chromium desorption rate"},
    {"kdep", "1/time", 0.5, 0, 0.0, HUGE_VAL, "deposition rate at saturating oxygen"},
    {"Ko", "conc", 0.5, 0, 1e-12, HUGE_VAL, "oxygen concentration of half the deposition rate"},
    {"Gmax", "mass/area", 1.0, 0, 0.0, HUGE_VAL, "site capacity"},
    {"beta", "1", 1.0, 0, 0.0, 1.0, "sites blocked per unit of deposit (<= 1)"},
};
/* columns C_o C_c C_d G_o G_c G_d */
static const unsigned char cp_cj[] = {1, 0, 0, 1,      1, 1, /**/ 0, 1, 0,
                                      1, 1, 1, /**/ 0, 0, 0, 0,      0, 0};
static const unsigned char cp_cr[] = {1, 0, 0, 1,      1, 1, /**/ 1, 1, 0,
                                      1, 1, 1, /**/ 1, 0, 0, 0,      1, 0};
static const double cp_wo[] = {1, 0, 0}, cp_wgo[] = {1, 0, 0};
static const double cp_wc[] = {0, 1, 0}, cp_wgc[] = {0, 1, 1};
static const rdsph_model_law cp_laws[] = {
    {"oxygen", cp_wo, cp_wgo, "gas and adsorbed oxygen"},
    {"chromium", cp_wc, cp_wgc, "gas, adsorbed and deposited chromium"},
};

static int cp_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                    const double *G, double *J, double *R)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double co = C[rdsph_idx(O, n, i)], cc = C[rdsph_idx(CR, n, i)];
        const double go = G[rdsph_idx(O, n, i)], gc = G[rdsph_idx(CR, n, i)];
        const double gd = G[rdsph_idx(D, n, i)];
        const double v = fmax(p[GMAX] - go - gc - p[BETA] * gd, 0.0);
        const double jo = p[K1O] * co * v - p[K2O] * go;
        const double jc = p[K1C] * cc * v - p[K2C] * gc;
        const double w = p[KDEP] * gc * co / (p[KO] + co);
        J[rdsph_idx(O, n, i)] = jo;
        J[rdsph_idx(CR, n, i)] = jc;
        R[rdsph_idx(O, n, i)] = jo;
        R[rdsph_idx(CR, n, i)] = jc - w;
        R[rdsph_idx(D, n, i)] = w;
    }
    return 0;
}

static int cp_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                       const double *G, double *dJdC, double *dJdG, double *dRdC, double *dRdG)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double co = C[rdsph_idx(O, n, i)], cc = C[rdsph_idx(CR, n, i)];
        const double go = G[rdsph_idx(O, n, i)], gc = G[rdsph_idx(CR, n, i)];
        const double gd = G[rdsph_idx(D, n, i)];
        const double v0 = p[GMAX] - go - gc - p[BETA] * gd;
        const double on = v0 > 0 ? 1.0 : 0.0, v = v0 > 0 ? v0 : 0.0;
        const double f = co / (p[KO] + co), df = p[KO] / ((p[KO] + co) * (p[KO] + co));
        const double ao = p[K1O] * co * on, ac = p[K1C] * cc * on;
        /* oxygen: J = R */
        const double jo_co = p[K1O] * v, jo_go = -ao - p[K2O], jo_gc = -ao, jo_gd = -ao * p[BETA];
        /* chromium */
        const double jc_cc = p[K1C] * v, jc_go = -ac, jc_gc = -ac - p[K2C], jc_gd = -ac * p[BETA];
        dJdC[rdsph_jidx(O, O, 3, n, i)] = jo_co;
        dJdG[rdsph_jidx(O, O, 3, n, i)] = jo_go;
        dJdG[rdsph_jidx(O, CR, 3, n, i)] = jo_gc;
        dJdG[rdsph_jidx(O, D, 3, n, i)] = jo_gd;
        dJdC[rdsph_jidx(CR, CR, 3, n, i)] = jc_cc;
        dJdG[rdsph_jidx(CR, O, 3, n, i)] = jc_go;
        dJdG[rdsph_jidx(CR, CR, 3, n, i)] = jc_gc;
        dJdG[rdsph_jidx(CR, D, 3, n, i)] = jc_gd;
        dRdC[rdsph_jidx(O, O, 3, n, i)] = jo_co;
        dRdG[rdsph_jidx(O, O, 3, n, i)] = jo_go;
        dRdG[rdsph_jidx(O, CR, 3, n, i)] = jo_gc;
        dRdG[rdsph_jidx(O, D, 3, n, i)] = jo_gd;
        dRdC[rdsph_jidx(CR, O, 3, n, i)] = -p[KDEP] * gc * df;
        dRdC[rdsph_jidx(CR, CR, 3, n, i)] = jc_cc;
        dRdG[rdsph_jidx(CR, O, 3, n, i)] = jc_go;
        dRdG[rdsph_jidx(CR, CR, 3, n, i)] = jc_gc - p[KDEP] * f;
        dRdG[rdsph_jidx(CR, D, 3, n, i)] = jc_gd;
        dRdC[rdsph_jidx(D, O, 3, n, i)] = p[KDEP] * gc * df;
        dRdG[rdsph_jidx(D, CR, 3, n, i)] = p[KDEP] * f;
    }
    return 0;
}

static void cp_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)slot;
    *cmax = 2.0;
    *gmax = 0.3 * p[GMAX]; /* the free sites stay > 0 when drawn independently */
}

static const rdsph_model cp_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "chromium_poisoning",
    .version = "1.0",
    .summary = "O2 and Cr compete for sites; Cr deposits, promoted by O2, and blocks sites",
    .nslots = 3,
    .slots = cp_slots,
    .nparams = 8,
    .params = cp_params,
    .domain = cp_domain,
    .kind = RDSPH_MODEL_WALL,
    .roles = cp_roles,
    .coupling_j = cp_cj,
    .coupling_r = cp_cr,
    .rates = cp_rates,
    .rates_jacobian = cp_jacobian,
    .nlaws = 2,
    .laws = cp_laws,
};

RDSPH_MODEL_EXPORT(cp_model)
