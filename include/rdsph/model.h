/* rdsph/model.h — the reaction-model plugin contract.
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

#define RDSPH_MODEL_ABI          1
#define RDSPH_MODEL_ENTRY_SYMBOL "rdsph_model_entry"

/* Limits a descriptor must respect (the loader refuses larger ones). */
#define RDSPH_MODEL_MAX_SLOTS  16 /* species slots of one model */
#define RDSPH_MODEL_MAX_PARAMS 64 /* parameters of one model */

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
} rdsph_model;

/* Size a descriptor must at least have: everything up to jacobian. */
#define RDSPH_MODEL_REQUIRED_SIZE                                                                  \
    (offsetof(rdsph_model, jacobian) + sizeof(rdsph_model_jacobian_fn))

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
