/* langmuir_hinshelwood.c — a Langmuir-Hinshelwood surface reaction:
 * A and B adsorb competitively on one site type (capacity Gmax), the
 * adsorbed A* and B* react and the product P leaves into the bulk:
 *   A + *  <=> A*      J_a = ka_a C_a v - kd_a G_a,  v = Gmax - G_a - G_b
 *   B + *  <=> B*      J_b = ka_b C_b v - kd_b G_b
 *   A* + B* -> P + 2*  w = kr G_a G_b
 *   R_a = J_a - w,  R_b = J_b - w,  J_p = -w  (P released at the wall)
 * Conserved: the A units (C_a, G_a and C_p) and the B units (C_b, G_b and
 * C_p).  Units: C mass/volume, G mass/area, ka length/time per unit of
 * capacity (1/(conc*time) with G as a coverage), kd and kr G in 1/time. */
#include <math.h>
#include <rdsph/model.h>

enum { LH_KAA, LH_KDA, LH_KAB, LH_KDB, LH_KR, LH_GMAX };
enum { A, B, P };

static const rdsph_model_slot lh_slots[] = {
    {"a", RDSPH_READS_C | RDSPH_READS_G, "first adsorbate A (gas and adsorbed)"},
    {"b", RDSPH_READS_C | RDSPH_READS_G, "second adsorbate B (gas and adsorbed)"},
    {"p", 0, "product P, released into the bulk"},
};
static const unsigned char lh_roles[] = {RDSPH_ROLE_BULK_SURFACE, RDSPH_ROLE_BULK_SURFACE,
                                         RDSPH_ROLE_BULK};
static const rdsph_model_param lh_params[] = {
    {"ka_a", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "A adsorption rate"},
    {"kd_a", "1/time", 0.1, 0, 0.0, HUGE_VAL, "A desorption rate"},
    {"ka_b", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "B adsorption rate"},
    {"kd_b", "1/time", 0.1, 0, 0.0, HUGE_VAL, "B desorption rate"},
    {"kr", "area/(mass*time)", 5.0, 0, 0.0, HUGE_VAL, "surface reaction rate A* + B* -> P"},
    {"Gmax", "mass/area", 1.0, 0, 0.0, HUGE_VAL, "site capacity"},
};
/* columns C_a C_b C_p G_a G_b G_p */
static const unsigned char lh_cj[] = {1, 0, 0, 1,      1, 0, /**/ 0, 1, 0,
                                      1, 1, 0, /**/ 0, 0, 0, 1,      1, 0};
static const unsigned char lh_cr[] = {1, 0, 0, 1,      1, 0, /**/ 0, 1, 0,
                                      1, 1, 0, /**/ 0, 0, 0, 0,      0, 0};
static const double lh_wc_a[] = {1, 0, 1}, lh_wg_a[] = {1, 0, 0};
static const double lh_wc_b[] = {0, 1, 1}, lh_wg_b[] = {0, 1, 0};
static const rdsph_model_law lh_laws[] = {
    {"a_units", lh_wc_a, lh_wg_a, "A in the gas, adsorbed, and in P"},
    {"b_units", lh_wc_b, lh_wg_b, "B in the gas, adsorbed, and in P"},
};

static int lh_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                    const double *G, double *J, double *R)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double ga = G[rdsph_idx(A, n, i)], gb = G[rdsph_idx(B, n, i)];
        const double v = p[LH_GMAX] - ga - gb, w = p[LH_KR] * ga * gb;
        const double ja = p[LH_KAA] * C[rdsph_idx(A, n, i)] * v - p[LH_KDA] * ga;
        const double jb = p[LH_KAB] * C[rdsph_idx(B, n, i)] * v - p[LH_KDB] * gb;
        J[rdsph_idx(A, n, i)] = ja;
        J[rdsph_idx(B, n, i)] = jb;
        J[rdsph_idx(P, n, i)] = -w;
        R[rdsph_idx(A, n, i)] = ja - w;
        R[rdsph_idx(B, n, i)] = jb - w;
    }
    return 0;
}

static int lh_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                       const double *G, double *dJdC, double *dJdG, double *dRdC, double *dRdG)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double ca = C[rdsph_idx(A, n, i)], cb = C[rdsph_idx(B, n, i)];
        const double ga = G[rdsph_idx(A, n, i)], gb = G[rdsph_idx(B, n, i)];
        const double v = p[LH_GMAX] - ga - gb;
        const double wa = p[LH_KR] * gb, wb = p[LH_KR] * ga; /* dw/dG_a, dw/dG_b */
        const double jac = p[LH_KAA] * v, jbc = p[LH_KAB] * v;
        const double jaa = -p[LH_KAA] * ca - p[LH_KDA], jab = -p[LH_KAA] * ca;
        const double jba = -p[LH_KAB] * cb, jbb = -p[LH_KAB] * cb - p[LH_KDB];
        dJdC[rdsph_jidx(A, A, 3, n, i)] = jac;
        dJdC[rdsph_jidx(B, B, 3, n, i)] = jbc;
        dJdG[rdsph_jidx(A, A, 3, n, i)] = jaa;
        dJdG[rdsph_jidx(A, B, 3, n, i)] = jab;
        dJdG[rdsph_jidx(B, A, 3, n, i)] = jba;
        dJdG[rdsph_jidx(B, B, 3, n, i)] = jbb;
        dJdG[rdsph_jidx(P, A, 3, n, i)] = -wa;
        dJdG[rdsph_jidx(P, B, 3, n, i)] = -wb;
        dRdC[rdsph_jidx(A, A, 3, n, i)] = jac;
        dRdC[rdsph_jidx(B, B, 3, n, i)] = jbc;
        dRdG[rdsph_jidx(A, A, 3, n, i)] = jaa - wa;
        dRdG[rdsph_jidx(A, B, 3, n, i)] = jab - wb;
        dRdG[rdsph_jidx(B, A, 3, n, i)] = jba - wa;
        dRdG[rdsph_jidx(B, B, 3, n, i)] = jbb - wb;
    }
    return 0;
}

static void lh_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)slot;
    *cmax = 2.0;
    *gmax = 0.5 * p[LH_GMAX]; /* keeps G_a + G_b <= Gmax when drawn independently */
}

static const rdsph_model lh_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "langmuir_hinshelwood",
    .version = "1.0",
    .summary = "A and B adsorb on shared sites, A* + B* -> P released to the bulk",
    .nslots = 3,
    .slots = lh_slots,
    .nparams = 6,
    .params = lh_params,
    .domain = lh_domain,
    .kind = RDSPH_MODEL_WALL,
    .roles = lh_roles,
    .coupling_j = lh_cj,
    .coupling_r = lh_cr,
    .rates = lh_rates,
    .rates_jacobian = lh_jacobian,
    .nlaws = 2,
    .laws = lh_laws,
};

RDSPH_MODEL_EXPORT(lh_model)
