/* competitive_langmuir.c — competitive adsorption of two species on shared
 * sites, eq. (15) and eq. (16) of Adami et al.:
 *   S_oxy = k1_oxy C_oxy v^n_oxy - k2_oxy G_oxy^n_oxy
 *   S_chr = k1_chr C_chr v^n_chr - k2_chr G_chr^n_chr,  v = 1 - G_oxy - G_chr
 * with the paper's exponents n_oxy = 2, n_chr = 3 as defaults. */
#include <math.h>
#include <rdsph/model.h>

enum { CL_K1O, CL_K2O, CL_K1C, CL_K2C, CL_NO, CL_NC };
enum { OXY, CHR };

static const rdsph_model_slot cl_slots[] = {
    {"oxy", RDSPH_READS_C | RDSPH_READS_G, "first adsorbate (oxygen)"},
    {"chr", RDSPH_READS_C | RDSPH_READS_G, "second adsorbate (chromium)"},
};
static const rdsph_model_param cl_params[] = {
    {"k1_oxy", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "oxy adsorption rate"},
    {"k2_oxy", "1/time", 1.0, 0, 0.0, HUGE_VAL, "oxy desorption rate"},
    {"k1_chr", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "chr adsorption rate"},
    {"k2_chr", "1/time", 1.0, 0, 0.0, HUGE_VAL, "chr desorption rate"},
    {"n_oxy", "1", 2.0, 0, 1.0, 8.0, "oxy site exponent (integer)"},
    {"n_chr", "1", 3.0, 0, 1.0, 8.0, "chr site exponent (integer)"},
};
/* rows: S_oxy, S_chr; columns: C_oxy C_chr G_oxy G_chr */
static const unsigned char cl_coupling[] = {1, 0, 1, 1, 0, 1, 1, 1};

/* dx^k/dx for integer k >= 1 */
static double cl_dpow(double x, int k)
{
    return k * rdsph_powi(x, k - 1);
}

static int cl_source(const double *p, size_t n, const double *C, const double *G, double *S)
{
    const int no = (int)p[CL_NO], nc = (int)p[CL_NC];
    for (size_t i = 0; i < n; i++) {
        const double go = G[rdsph_idx(OXY, n, i)], gc = G[rdsph_idx(CHR, n, i)];
        const double v = 1.0 - go - gc;
        S[rdsph_idx(OXY, n, i)] = p[CL_K1O] * C[rdsph_idx(OXY, n, i)] * rdsph_powi(v, no) -
                                  p[CL_K2O] * rdsph_powi(go, no);
        S[rdsph_idx(CHR, n, i)] = p[CL_K1C] * C[rdsph_idx(CHR, n, i)] * rdsph_powi(v, nc) -
                                  p[CL_K2C] * rdsph_powi(gc, nc);
    }
    return 0;
}

static int cl_jacobian(const double *p, size_t n, const double *C, const double *G, double *dSdC,
                       double *dSdG)
{
    const int no = (int)p[CL_NO], nc = (int)p[CL_NC];
    for (size_t i = 0; i < n; i++) {
        const double co = C[rdsph_idx(OXY, n, i)], cc = C[rdsph_idx(CHR, n, i)];
        const double go = G[rdsph_idx(OXY, n, i)], gc = G[rdsph_idx(CHR, n, i)];
        const double v = 1.0 - go - gc;
        /* dv/dG_oxy = dv/dG_chr = -1 */
        const double ao = p[CL_K1O] * co * cl_dpow(v, no);
        const double ac = p[CL_K1C] * cc * cl_dpow(v, nc);
        dSdC[rdsph_jidx(OXY, OXY, 2, n, i)] = p[CL_K1O] * rdsph_powi(v, no);
        dSdC[rdsph_jidx(CHR, CHR, 2, n, i)] = p[CL_K1C] * rdsph_powi(v, nc);
        dSdG[rdsph_jidx(OXY, OXY, 2, n, i)] = -ao - p[CL_K2O] * cl_dpow(go, no);
        dSdG[rdsph_jidx(OXY, CHR, 2, n, i)] = -ao;
        dSdG[rdsph_jidx(CHR, OXY, 2, n, i)] = -ac;
        dSdG[rdsph_jidx(CHR, CHR, 2, n, i)] = -ac - p[CL_K2C] * cl_dpow(gc, nc);
    }
    return 0;
}

static int cl_validate(const double *p, char *msg, size_t len)
{
    if (p[CL_NO] != floor(p[CL_NO]) || p[CL_NC] != floor(p[CL_NC])) {
        rdsph_model_message(msg, len, "n_oxy and n_chr must be integers");
        return 1;
    }
    return 0;
}

static void cl_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)p, (void)slot;
    *cmax = 2.0;
    *gmax = 0.5; /* keeps G_oxy + G_chr <= 1 when drawn independently */
}

static const rdsph_model cl_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "competitive_langmuir",
    .version = "1.0",
    .summary = "competitive adsorption of oxy and chr on shared sites",
    .nslots = 2,
    .slots = cl_slots,
    .nparams = 6,
    .params = cl_params,
    .coupling = cl_coupling,
    .source = cl_source,
    .jacobian = cl_jacobian,
    .validate = cl_validate,
    .domain = cl_domain,
};

RDSPH_MODEL_EXPORT(cl_model)
