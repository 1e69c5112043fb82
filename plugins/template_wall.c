/* template.c — a wall reaction model for rdsph (contract version 2): the
 * skeleton that `rdsph new-plugin template --kind wall` wrote.
 *
 * Worked example: species A adsorbs on free sites and the adsorbed A*
 * turns irreversibly into a surface-only product B* (a deposit) that keeps
 * its site:
 *     J_a = ka C_a (Gmax - G_a - G_b) - kd G_a     flux out of the bulk
 *     R_a = J_a - kc G_a                           dGamma_a/dt
 *     R_b = kc G_a                                 dGamma_b/dt
 * Conserved: A in the bulk, adsorbed and converted (C_a, G_a, G_b).
 * Replace the rates, their Jacobian, the couplings, the roles and the
 * conservation law with your own, then run
 *     make && rdsph check-plugin ./template.so
 * and name the model in a case file: `model: ./template.so`. */
#include <math.h>
#include <rdsph/model.h>

enum { P_KA, P_KD, P_KC, P_GMAX }; /* parameter order, as declared below */
enum { A, B };                     /* slot order */

static const rdsph_model_slot template_slots[] = {
    {"a", RDSPH_READS_C | RDSPH_READS_G, "the adsorbing species"},
    {"b", RDSPH_READS_G, "its surface-only product"},
};
static const unsigned char template_roles[] = {RDSPH_ROLE_BULK_SURFACE, RDSPH_ROLE_SURFACE};

static const rdsph_model_param template_params[] = {
    /* name, unit, default, required, min, max, doc */
    {"ka", "1/(conc*time)", 1.0, 0, 0.0, HUGE_VAL, "adsorption rate"},
    {"kd", "1/time", 0.1, 0, 0.0, HUGE_VAL, "desorption rate"},
    {"kc", "1/time", 0.5, 0, 0.0, HUGE_VAL, "conversion rate A* -> B*"},
    {"Gmax", "mass/area", 1.0, 0, 0.0, HUGE_VAL, "site capacity"},
};

/* One row per slot, columns C_a C_b G_a G_b: what J (and R) depend on. */
static const unsigned char template_cj[] = {1, 0, 1, 1, /* J_a */ 0, 0, 0, 0 /* J_b = 0 */};
static const unsigned char template_cr[] = {1, 0, 1, 1, /* R_a */ 0, 0, 1, 0 /* R_b */};

/* Conserved: 1 C_a + 1 G_a + 1 G_b (the weights on bulk and surface amounts). */
static const double template_wc[] = {1, 0}, template_wg[] = {1, 1};
static const rdsph_model_law template_laws[] = {
    {"a_total", template_wc, template_wg, "A in the bulk, adsorbed and converted"},
};

static int template_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                          const double *G, double *J, double *R)
{
    (void)env; /* env->t, and env->x with .inputs = RDSPH_INPUT_POSITION */
    for (size_t i = 0; i < n; i++) {
        const double ga = G[rdsph_idx(A, n, i)], gb = G[rdsph_idx(B, n, i)];
        const double ja = p[P_KA] * C[rdsph_idx(A, n, i)] * (p[P_GMAX] - ga - gb) - p[P_KD] * ga;
        J[rdsph_idx(A, n, i)] = ja;
        R[rdsph_idx(A, n, i)] = ja - p[P_KC] * ga;
        R[rdsph_idx(B, n, i)] = p[P_KC] * ga;
    }
    return 0;
}

static int template_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                             const double *G, double *dJdC, double *dJdG, double *dRdC,
                             double *dRdG)
{
    (void)env;
    for (size_t i = 0; i < n; i++) {
        const double ca = C[rdsph_idx(A, n, i)];
        const double ga = G[rdsph_idx(A, n, i)], gb = G[rdsph_idx(B, n, i)];
        const double jc = p[P_KA] * (p[P_GMAX] - ga - gb);
        dJdC[rdsph_jidx(A, A, 2, n, i)] = jc;
        dJdG[rdsph_jidx(A, A, 2, n, i)] = -p[P_KA] * ca - p[P_KD];
        dJdG[rdsph_jidx(A, B, 2, n, i)] = -p[P_KA] * ca;
        dRdC[rdsph_jidx(A, A, 2, n, i)] = jc;
        dRdG[rdsph_jidx(A, A, 2, n, i)] = -p[P_KA] * ca - p[P_KD] - p[P_KC];
        dRdG[rdsph_jidx(A, B, 2, n, i)] = -p[P_KA] * ca;
        dRdG[rdsph_jidx(B, A, 2, n, i)] = p[P_KC];
    }
    return 0;
}

/* The battery draws states C in [0, cmax], G in [0, gmax]: keep the sites free. */
static void template_domain(const double *p, int slot, double *cmax, double *gmax)
{
    (void)slot;
    *cmax = 2.0;
    *gmax = 0.45 * p[P_GMAX];
}

static const rdsph_model template_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "template",
    .version = "0.1",
    .summary = "adsorption and conversion to a surface-only product",
    .nslots = 2,
    .slots = template_slots,
    .nparams = 4,
    .params = template_params,
    .domain = template_domain,
    .kind = RDSPH_MODEL_WALL,
    .roles = template_roles,
    .coupling_j = template_cj,
    .coupling_r = template_cr,
    .rates = template_rates,
    .rates_jacobian = template_jacobian,
    .nlaws = 1,
    .laws = template_laws,
};

RDSPH_MODEL_EXPORT(template_model)
