/* template.c — a bulk reaction model for rdsph (contract version 2): the
 * skeleton that `rdsph new-plugin template --kind bulk` wrote.
 *
 * Worked example: a reversible reaction A <=> B inside a phase,
 *     r_a = -kf C_a + kb C_b,   r_b = -r_a          (dC/dt)
 * Conserved: C_a + C_b.  Replace the rates, their Jacobian, the coupling
 * and the conservation law with your own, then run
 *     make && rdsph check-plugin ./template.so
 * and name it in a case file under `reactions:` with the phase it runs in:
 *     reactions: [{name: r1, phase: gas, model: ./template.so, slots: {a: A, b: B}}] */
#include <math.h>
#include <rdsph/model.h>

enum { P_KF, P_KB };
enum { A, B };

static const rdsph_model_slot template_slots[] = {
    {"a", RDSPH_READS_C, "reactant A"},
    {"b", RDSPH_READS_C, "product B"},
};
static const rdsph_model_param template_params[] = {
    {"kf", "1/time", 1.0, 0, 0.0, HUGE_VAL, "forward rate"},
    {"kb", "1/time", 0.2, 0, 0.0, HUGE_VAL, "backward rate"},
};
/* rows r_a, r_b; columns C_a C_b, then the Gamma columns (always 0 in a bulk model) */
static const unsigned char template_cr[] = {1, 1, 0, 0, /**/ 1, 1, 0, 0};
static const double template_w[] = {1, 1};
static const rdsph_model_law template_laws[] = {
    {"total", template_w, NULL, "A and B together"},
};

static int template_rates(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                          const double *G, double *J, double *R)
{
    (void)env, (void)G, (void)J;
    for (size_t i = 0; i < n; i++) {
        const double w = p[P_KF] * C[rdsph_idx(A, n, i)] - p[P_KB] * C[rdsph_idx(B, n, i)];
        R[rdsph_idx(A, n, i)] = -w;
        R[rdsph_idx(B, n, i)] = w;
    }
    return 0;
}

static int template_jacobian(const double *p, const rdsph_model_env *env, size_t n, const double *C,
                             const double *G, double *dJdC, double *dJdG, double *dRdC,
                             double *dRdG)
{
    (void)env, (void)C, (void)G, (void)dJdC, (void)dJdG, (void)dRdG;
    for (size_t i = 0; i < n; i++) {
        dRdC[rdsph_jidx(A, A, 2, n, i)] = -p[P_KF];
        dRdC[rdsph_jidx(A, B, 2, n, i)] = p[P_KB];
        dRdC[rdsph_jidx(B, A, 2, n, i)] = p[P_KF];
        dRdC[rdsph_jidx(B, B, 2, n, i)] = -p[P_KB];
    }
    return 0;
}

static const rdsph_model template_model = {
    .abi = RDSPH_MODEL_ABI,
    .struct_size = sizeof(rdsph_model),
    .name = "template",
    .version = "0.1",
    .summary = "reversible bulk reaction A <=> B",
    .nslots = 2,
    .slots = template_slots,
    .nparams = 2,
    .params = template_params,
    .kind = RDSPH_MODEL_BULK,
    .coupling_r = template_cr,
    .rates = template_rates,
    .rates_jacobian = template_jacobian,
    .nlaws = 1,
    .laws = template_laws,
};

RDSPH_MODEL_EXPORT(template_model)
