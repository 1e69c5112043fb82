/* rdsph/model.h — the reaction-model plugin contract (version 2).
 *
 * This is the only header a reaction plugin includes.  A plugin is a shared
 * object exporting one symbol, RDSPH_MODEL_ENTRY_SYMBOL, that returns a
 * constant descriptor (struct rdsph_model).  The descriptor says which
 * species slots the model has, which parameters it takes, which inputs each
 * source depends on (the Jacobian's sparsity) and gives the interfacial
 * source term S of eq. (5) of Adami et al. together with its analytic
 * Jacobian, both evaluated over blocks of interface particles.
 *
 * Sign convention: S > 0 moves species from the bulk to the interface; the
 * bulk concentration C loses S*A*dt/V what the surface concentration Gamma
 * gains S*dt (eq. (3) and eq. (4)).  Neumann: S = q0.  Robin: S = K (C - Ceq).
 *
 * Units: rdsph is unit-agnostic; a model must be dimensionally consistent
 * with the case: C is mass per volume, Gamma mass per area, S mass per area
 * per time.  Each parameter declares its unit as a string for documentation.
 *
 * Thread safety: the core calls source() and jacobian() from several
 * threads at once on disjoint blocks.  They must keep no mutable global or
 * static state, must not modify their inputs, and must give results that
 * depend only on the inputs of each particle (block-size independence).
 *
 * Version 2 (RDSPH_MODEL_ABI 2) adds general chemistry: a model may
 * instead give rates(), which returns per slot the flux out of the bulk at
 * the wall J_a (mass/area/time) and the surface production R_a (dGamma_a/dt)
 * separately, so that a surface reaction converts adsorbed species, a
 * deposit accumulates, a product leaves as another species.  Each slot has
 * a role (bulk-and-surface, surface-only, bulk-only); the model declares
 * the sparsity of J and of R, its conserved combinations (weights over the
 * slots' bulk and surface amounts) and which slots lose mass to what the
 * model does not track (sinks).  A second kind of model, RDSPH_MODEL_BULK,
 * gives homogeneous reaction rates r_a = dC_a/dt inside a phase with the
 * same functions (G, J and the G columns unused).  A version-1 model (source
 * and jacobian, S = J = R) is loaded unchanged.
 *
 * ABI: the first two members are the ABI version and the struct size.  New
 * optional members are only ever appended; the core reads an optional
 * member only if the declared size covers it.  A plugin imports nothing from
 * the core: every helper here is static inline.
 */
#ifndef RDSPH_MODEL_H
#define RDSPH_MODEL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RDSPH_MODEL_ABI          2
#define RDSPH_MODEL_ABI_MIN      1 /* the oldest ABI this rdsph still loads */
#define RDSPH_MODEL_ENTRY_SYMBOL "rdsph_model_entry"

/* Limits a descriptor must respect (the loader refuses larger ones). */
#define RDSPH_MODEL_MAX_SLOTS  16 /* species slots of one model */
#define RDSPH_MODEL_MAX_PARAMS 64 /* parameters of one model */
#define RDSPH_MODEL_MAX_LAWS   8  /* conserved combinations of one model */

/* The kind of model (version 2). */
#define RDSPH_MODEL_WALL 0 /* at an interface: J and R per slot (default) */
#define RDSPH_MODEL_BULK 1 /* inside a phase: r_a = dC_a/dt per particle */

/* The role of a slot of a wall model (version 2). */
#define RDSPH_ROLE_BULK_SURFACE 0 /* C in the bulk and Gamma on the wall */
#define RDSPH_ROLE_SURFACE      1 /* Gamma only: an intermediate, a deposit, sites */
#define RDSPH_ROLE_BULK         2 /* C at the wall only (read or produced), no Gamma */

/* Optional inputs a version-2 model asks for (bit flags). */
#define RDSPH_INPUT_TIME     1u /* env->t */
#define RDSPH_INPUT_POSITION 2u /* env->x */

/* What a slot's source reads of its species (bit flags). */
#define RDSPH_READS_C 1u /* bulk concentration C next to the interface */
#define RDSPH_READS_G 2u /* surface concentration Gamma */

typedef struct rdsph_model_slot {
    const char *name; /* [a-z][a-z0-9_]*, unique within the model */
    unsigned reads;   /* RDSPH_READS_C | RDSPH_READS_G, or 0 */
    const char *doc;
} rdsph_model_slot;

typedef struct rdsph_model_param {
    const char *name; /* [a-zA-Z][a-zA-Z0-9_]* */
    const char *unit; /* e.g. "1/(conc*time)"; documentation only */
    double def;       /* default value (ignored when required) */
    int required;     /* nonzero: the case file must give it */
    double min, max;  /* closed bounds; use +-HUGE_VAL for none */
    const char *doc;
} rdsph_model_param;

/* Block functions.  n particles; per-slot arrays are slot-major:
 * C[a*n + i] is the bulk concentration of slot a at particle i, likewise G.
 * S[a*n + i] receives the source of slot a.  Jacobian entries are
 * dSdC[(a*nslots + b)*n + i] = dS_a/dC_b at particle i, and likewise dSdG.
 * p holds the parameters in declaration order.  Return 0 on success; any
 * other value is reported as a model failure.  Entries the coupling
 * declares zero need not be written (the core zeroes the arrays first). */
typedef int (*rdsph_model_source_fn)(const double *p, size_t n, const double *C, const double *G,
                                     double *S);
typedef int (*rdsph_model_jacobian_fn)(const double *p, size_t n, const double *C, const double *G,
                                       double *dSdC, double *dSdG);
/* Optional: the surface concentration at which S = 0 for given C. */
typedef int (*rdsph_model_equilibrium_fn)(const double *p, size_t n, const double *C, double *G);
/* Optional: extra checks on a parameter set beyond its bounds.  Writes a
 * message of at most len bytes and returns nonzero when p is not valid. */
typedef int (*rdsph_model_validate_fn)(const double *p, char *msg, size_t len);
/* Optional: the upper ends of the state domain for slot a, used by the
 * conformance battery to draw states (default: C in [0,2], G in [0,1]). */
typedef void (*rdsph_model_domain_fn)(const double *p, int slot, double *cmax, double *gmax);

/* Version 2.  What a block is evaluated at besides its state: the time,
 * and the particles' positions (x[3*i + d], d = 0..2; 0 beyond the case's
 * dimension) when the model declares RDSPH_INPUT_POSITION (else NULL). */
typedef struct rdsph_model_env {
    double t;
    const double *x;
} rdsph_model_env;

/* Version 2 block functions, slot-major as above.  A wall model writes
 * J[a*n + i] (the flux out of the bulk into the wall, mass/area/time; 0
 * for a surface-only slot) and R[a*n + i] (dGamma_a/dt; 0 for a bulk-only
 * slot).  A bulk model writes R[a*n + i] = dC_a/dt and gets G = J = NULL.
 * The Jacobian: dJdC[(a*nslots + b)*n + i] = dJ_a/dC_b, likewise dJdG,
 * dRdC, dRdG (a bulk model gets only dRdC; the others NULL).  The core
 * zeroes every array first. */
typedef int (*rdsph_model_rates_fn)(const double *p, const rdsph_model_env *env, size_t n,
                                    const double *C, const double *G, double *J, double *R);
typedef int (*rdsph_model_rates_jacobian_fn)(const double *p, const rdsph_model_env *env, size_t n,
                                             const double *C, const double *G, double *dJdC,
                                             double *dJdG, double *dRdC, double *dRdG);

/* A conserved combination: sum over slots of wc[a] times the slot's bulk
 * amount plus wg[a] times its surface amount does not change, i.e.
 *   sum_a (wg[a] R_a - wc[a] J_a) = 0   (a wall model),
 *   sum_a wc[a] r_a = 0                 (a bulk model),
 * at every state (the battery checks it to round-off).  NULL weights are
 * zero.  E.g. deposition: "chromium" with wc[cr] = 1, wg[dep] = 1. */
typedef struct rdsph_model_law {
    const char *name; /* [a-z][a-z0-9_]* */
    const double *wc; /* nslots weights on bulk amounts */
    const double *wg; /* nslots weights on surface amounts */
    const char *doc;
} rdsph_model_law;

typedef struct rdsph_model {
    unsigned abi;       /* RDSPH_MODEL_ABI the plugin was built against */
    size_t struct_size; /* sizeof(rdsph_model) as the plugin saw it */
    const char *name;   /* [a-z][a-z0-9_]*, the name case files use */
    const char *version;
    const char *summary; /* one line */

    int nslots;
    const rdsph_model_slot *slots;
    int nparams;
    const rdsph_model_param *params;

    /* Sparsity of the Jacobian: nslots rows of 2*nslots entries; entry
     * [a*2*nslots + b] is nonzero if S_a depends on C_b (b < nslots) or on
     * Gamma_(b - nslots).  Must be exact: the battery checks both ways. */
    const unsigned char *coupling;

    rdsph_model_source_fn source;     /* required */
    rdsph_model_jacobian_fn jacobian; /* required */

    /* ---- optional members, appended only ---- */
    rdsph_model_equilibrium_fn equilibrium;
    rdsph_model_validate_fn validate;
    rdsph_model_domain_fn domain;

    /* ---- version 2: general chemistry (source/jacobian may then be NULL) ---- */
    int kind;                   /* RDSPH_MODEL_WALL (0) or RDSPH_MODEL_BULK */
    const unsigned char *roles; /* nslots RDSPH_ROLE_*; NULL: all bulk-and-surface */
    /* sparsity of J and of R: nslots rows of 2*nslots entries, as coupling
     * (columns C_b, then Gamma_b); exact, the battery checks both ways.  A
     * bulk model gives coupling_r alone, its Gamma columns zero. */
    const unsigned char *coupling_j;
    const unsigned char *coupling_r;
    rdsph_model_rates_fn rates;                   /* replaces source */
    rdsph_model_rates_jacobian_fn rates_jacobian; /* replaces jacobian */
    int nlaws;
    const rdsph_model_law *laws;
    /* nslots flags: the slot loses mass to what the model does not track
     * (a product that leaves, a sink); NULL: none.  The core reports what
     * went there; what is neither a law nor a sink the battery flags. */
    const unsigned char *sinks;
    unsigned inputs; /* RDSPH_INPUT_TIME | RDSPH_INPUT_POSITION */
} rdsph_model;

/* Size a version-1 descriptor must at least have: everything up to jacobian. */
#define RDSPH_MODEL_REQUIRED_SIZE                                                                  \
    (offsetof(rdsph_model, jacobian) + sizeof(rdsph_model_jacobian_fn))
/* Size a descriptor that gives rates() must at least have. */
#define RDSPH_MODEL_V2_SIZE (offsetof(rdsph_model, inputs) + sizeof(unsigned))

/* Index helpers for the slot-major block arrays. */
static inline size_t rdsph_idx(int a, size_t n, size_t i)
{
    return (size_t)a * n + i;
}
static inline size_t rdsph_jidx(int a, int b, int nslots, size_t n, size_t i)
{
    return ((size_t)a * (size_t)nslots + (size_t)b) * n + i;
}

/* Integer power for small exponents (vacancy kinetics). */
static inline double rdsph_powi(double x, int k)
{
    double r = 1.0;
    for (int i = 0; i < k; i++)
        r *= x;
    return r;
}

/* Copy text into a validator's message buffer. */
static inline void rdsph_model_message(char *msg, size_t len, const char *text)
{
    size_t i = 0;
    if (len == 0)
        return;
    for (; text[i] && i + 1 < len; i++)
        msg[i] = text[i];
    msg[i] = 0;
}

#if defined(__GNUC__)
#define RDSPH_MODEL_VISIBLE __attribute__((visibility("default")))
#else
#define RDSPH_MODEL_VISIBLE
#endif

/* Define the entry symbol of a plugin: RDSPH_MODEL_EXPORT(my_descriptor).
 * The entry is a data symbol (a pointer to the descriptor), so the core can
 * check ABI, size and required members before any plugin code runs. */
#define RDSPH_MODEL_EXPORT(desc)                                                                   \
    RDSPH_MODEL_VISIBLE extern const rdsph_model *const rdsph_model_entry;                         \
    const rdsph_model *const rdsph_model_entry = &(desc);

#ifdef __cplusplus
}
#endif
#endif /* RDSPH_MODEL_H */
