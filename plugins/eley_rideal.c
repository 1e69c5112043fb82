/* eley_rideal.c — an Eley-Rideal reaction: A adsorbs (Langmuir, capacity
 * Gmax), gas-phase B reacts with adsorbed A* at the wall and the product P
 * leaves into the bulk:
 *   A + * <=> A*        J_a = ka C_a (Gmax - G_a) - kd G_a
 *   B + A* -> P + *     w = kr C_b G_a,  R_a = J_a - w,  J_b = w,  J_p = -w
 * Conserved: the A units (C_a, G_a, C_p) and the B units (C_b, C_p). */
#include <math.h>
#include <rdsph/model.h>

enum { ER_KA, ER_KD, ER_KR, ER_GMAX };
enum { A, B, P };

static const rdsph_model_slot er_slots[] = {
    {"a", RDSPH_READS_C | RDSPH_READS_G, "adsorbate A (gas and adsorbed)"},
    {"b", RDSPH_READS_C, "gas-phase reactant B (no surface form)"},
    {"p", 0, "product P, released into the bulk"},
};
static const unsigned char er_roles[] = {RDSPH_ROLE_BULK_SURFACE, RDSPH_ROLE_BULK, RDSPH_ROLE_BULK};
static const rdsph_model_param er_params[] = {
    {"ka", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "A adsorption rate"},
    {"kd", "1/time", 0.1, 0, 0.0, HUGE_VAL, "A desorption rate"},
    {"kr", "1/(conc*time)", 2.0, 0, 0.0, HUGE_VAL, "reaction rate B + A* -> P"},
    {"Gmax", "mass/area", 1.0, 0, 0.0, HUGE_VAL, "site capacity"},
};
/* columns C_a C_b C_p G_a G_b G_p */
static const unsigned char er_cj[] = {1, 0, 0, 1,      0, 0, /**/ 0, 1, 0,
                                      1, 0, 0, /**/ 0, 1, 0, 1,      0, 0};
static const unsigned char er_cr[] = {1, 1, 0, 1,      0, 0, /**/ 0, 0, 0,
                                      0, 0, 0, /**/ 0, 0, 0, 0,      0, 0};
static const double er_wc_a[] = {1, 0, 1}, er_wg_a[] = {1, 0, 0};
static const double er_wc_b[] = {0, 1, 1};
static const rdsph_model_law er_laws[] = {
    {"a_units", er_wc_a, er_wg_a, "A in the gas, adsorbed, and in P"},
    {"b_units", er_wc_b, NULL, "B in the gas and in P"},
};

static int er_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                    const double *G, double *J, double *R)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double ga = G[rdsph_idx(A, n, i)];
        const double ja = p[ER_KA] * C[rdsph_idx(A, n, i)] * (p[ER_GMAX] - ga) - p[ER_KD] * ga;
        const double w = p[ER_KR] * C[rdsph_idx(B, n, i)] * ga;
        J[rdsph_idx(A, n, i)] = ja;
        J[rdsph_idx(B, n, i)] = w;
        J[rdsph_idx(P, n, i)] = -w;
        R[rdsph_idx(A, n, i)] = ja - w;
    }
    return 0;
}

static int er_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                       const double *G, double *dJdC, double *dJdG, double *dRdC, double *dRdG)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double ca = C[rdsph_idx(A, n, i)], cb = C[rdsph_idx(B, n, i)];
        const double ga = G[rdsph_idx(A, n, i)];
        const double jac = p[ER_KA] * (p[ER_GMAX] - ga), jag = -p[ER_KA] * ca - p[ER_KD];
        const double wc = p[ER_KR] * ga, wg = p[ER_KR] * cb; /* dw/dC_b, dw/dG_a */
        dJdC[rdsph_jidx(A, A, 3, n, i)] = jac;
        dJdG[rdsph_jidx(A, A, 3, n, i)] = jag;
        dJdC[rdsph_jidx(B, B, 3, n, i)] = wc;
        dJdG[rdsph_jidx(B, A, 3, n, i)] = wg;
        dJdC[rdsph_jidx(P, B, 3, n, i)] = -wc;
        dJdG[rdsph_jidx(P, A, 3, n, i)] = -wg;
        dRdC[rdsph_jidx(A, A, 3, n, i)] = jac;
        dRdC[rdsph_jidx(A, B, 3, n, i)] = -wc;
        dRdG[rdsph_jidx(A, A, 3, n, i)] = jag - wg;
    }
    return 0;
}

static void er_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)slot;
    *cmax = 2.0;
    *gmax = p[ER_GMAX];
}

static const rdsph_model er_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "eley_rideal",
    .version = "1.0",
    .summary = "A adsorbs, gas-phase B reacts with A* at the wall, P released to the bulk",
    .nslots = 3,
    .slots = er_slots,
    .nparams = 4,
    .params = er_params,
    .domain = er_domain,
    .kind = RDSPH_MODEL_WALL,
    .roles = er_roles,
    .coupling_j = er_cj,
    .coupling_r = er_cr,
    .rates = er_rates,
    .rates_jacobian = er_jacobian,
    .nlaws = 2,
    .laws = er_laws,
};

RDSPH_MODEL_EXPORT(er_model)
