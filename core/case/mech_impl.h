/* mech_impl.h — what mech.c (the mechanism's text), mech_model.c (its
 * rates, Jacobian and descriptor) and mech_emit.c (description, C source)
 * share.  Private to core/case. */
#ifndef RDSPH_MECH_IMPL_H
#define RDSPH_MECH_IMPL_H

#include "parse.h"
#include "mech.h"
#include "../chem/sym.h"

#define MECH_MAXRX   64 /* reactions of one mechanism */
#define MECH_MAXTERM 8  /* species on one side of an equation */
#define MECH_MAXEL   8  /* elements of one species' composition */
#define MECH_NS      RDSPH_MODEL_MAX_SLOTS
#define MECH_MAXVAR  (RDSPH_MODEL_MAX_PARAMS + 4 + 2 * MECH_NS)

enum { F_GAS, F_SURF, F_SITE };             /* a term's form */
enum { RATE_K, RATE_ARRHENIUS, RATE_EXPR }; /* a rate's kind */
enum { V_PARAM, V_TIME, V_C, V_G, V_X };    /* a variable's kind */
enum { MD_L, MD_N, MD_M, MD_T, MD_N_DIMS }; /* length, amount, mass, time */

typedef struct mech_dim {
    int e[MD_N_DIMS]; /* exponents */
    double f;         /* the unit in SI (m, mol, kg, s) */
} mech_dim;

typedef struct mech_term {
    int sp;       /* the mechanism's species (-1: an empty site) */
    int form;     /* F_GAS, F_SURF, F_SITE */
    double nu;    /* stoichiometric coefficient */
    double order; /* mass-action order (default nu) */
    int off;      /* offset in the equation's text */
} mech_term;

typedef struct mech_rate {
    int kind;
    double k, A, b, Ea;     /* Ea in J/mol */
    char *expr;             /* RATE_EXPR: the text (owned) */
    const rdsph_node *unit; /* k or A given with a unit: converted once the orders are known */
    const rdsph_node *at;
    int param; /* the model's parameter holding k (-1: an expression) */
} mech_rate;

typedef struct mech_rx {
    char *equation;       /* owned */
    const rdsph_node *at; /* during the build only: the document is freed after */
    int line;             /* the equation's line */
    char id[RDSPH_NAMELEN];
    const rdsph_node *idat; /* its 'id', during the build only */
    int nl, nr;
    mech_term l[MECH_MAXTERM], r[MECH_MAXTERM];
    int rev;
    mech_rate f, b;
    int qf, qb; /* sym nodes: forward and backward rates of progress */
} mech_rx;

typedef struct mech_sp {
    char name[RDSPH_NAMELEN]; /* the case's species */
    int species;              /* its index in the case */
    double sigma, charge;     /* sites an adsorbed one takes; charge */
    int nel;
    char el[MECH_MAXEL][RDSPH_NAMELEN];
    double cnt[MECH_MAXEL];
    int gas, surf; /* the forms the equations use */
    int declared;  /* listed under the mechanism's species */
} mech_sp;

struct rdsph_mech {
    int kind; /* RDSPH_MODEL_WALL or RDSPH_MODEL_BULK */
    char where[1200];
    const rdsph_node *node; /* during the build only */
    int nsp;
    mech_sp sp[MECH_NS];
    int nrx;
    mech_rx rx[MECH_MAXRX];
    int sites;  /* an equation uses adsorbed species or sites */
    int p_site; /* the parameter site_density, or -1 */
    int np;
    rdsph_model_param par[RDSPH_MODEL_MAX_PARAMS];
    char pname[RDSPH_MODEL_MAX_PARAMS][RDSPH_NAMELEN], pdoc[RDSPH_MODEL_MAX_PARAMS][320];
    char punit[RDSPH_MODEL_MAX_PARAMS][96];
    int nuser; /* the first nuser parameters after site_density are the user's */
    double T;
    int has_units, cu_mass; /* the case's units are given; its quantity is a mass */
    double cu[MD_N_DIMS];   /* the case's units in SI */
    /* the expressions */
    rdsph_sym *s;
    int nvar, vkind[MECH_MAXVAR], vidx[MECH_MAXVAR];
    int var_p[RDSPH_MODEL_MAX_PARAMS], var_t, var_C[MECH_NS], var_G[MECH_NS], var_x[3];
    int vac;                          /* node: the empty sites' concentration */
    int outJ[MECH_NS], outR[MECH_NS]; /* nodes */
    int jac[4][MECH_NS * MECH_NS];    /* dJ/dC, dJ/dG, dR/dC, dR/dG nodes (0: zero) */
    rdsph_sym_tape *tr, *tj;
    /* the descriptor's storage */
    char name[RDSPH_NAMELEN], summary[200];
    rdsph_model_slot slots[MECH_NS];
    char slotname[MECH_NS][RDSPH_NAMELEN], slotdoc[MECH_NS][96];
    unsigned char roles[MECH_NS], cj[MECH_NS * 2 * MECH_NS], cr[MECH_NS * 2 * MECH_NS];
    int nlaws;
    rdsph_model_law laws[RDSPH_MODEL_MAX_LAWS];
    double wc[RDSPH_MODEL_MAX_LAWS][MECH_NS], wg[RDSPH_MODEL_MAX_LAWS][MECH_NS];
    char lawname[RDSPH_MODEL_MAX_LAWS][RDSPH_NAMELEN], lawdoc[RDSPH_MODEL_MAX_LAWS][200];
    unsigned inputs;
    int v1; /* J = R for every slot: given as a version-1 model (S) */
};

/* An error at offset off of the scalar n's text (an equation). */
int rdsph_mech_at(rdsph_err *e, const rdsph_node *n, int off, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* The rates, their derivatives, the tapes and the descriptor of a parsed
 * mechanism (mech_model.c); errors at the reactions. */
int rdsph_mech_compile(rdsph_mech *m, rdsph_err *e);
/* The rates and the model's functions (mech_model.c). */
void rdsph_mech_free_ctx(void *ctx);
int rdsph_mech_ops_rates(const void *ctx, const double *p, const rdsph_model_env *env, size_t n,
                         const double *C, const double *G, double *J, double *R);
int rdsph_mech_ops_jacobian(const void *ctx, const double *p, const rdsph_model_env *env, size_t n,
                            const double *C, const double *G, double *dJdC, double *dJdG,
                            double *dRdC, double *dRdG);
int rdsph_mech_ops_source(const void *ctx, const double *p, size_t n, const double *C,
                          const double *G, double *S);
int rdsph_mech_ops_jacobian1(const void *ctx, const double *p, size_t n, const double *C,
                             const double *G, double *dSdC, double *dSdG);
void rdsph_mech_ops_domain(const void *ctx, const double *p, int slot, double *cmax, double *gmax);
/* Units (mech_units.c): parse one; its dimension as text; a number or
 * "VALUE UNIT" in the case's units with dimension want (NULL: any); the
 * mechanism's 'units' section. */
int rdsph_mech_unit_parse(const char *s, mech_dim *d, char *msg, size_t len);
void rdsph_mech_dim_text(const mech_dim *d, char *buf, size_t len);
int rdsph_mech_value(const rdsph_mech *m, rdsph_err *e, const rdsph_node *n, const char *what,
                     const mech_dim *want, double *out);
int rdsph_mech_units(rdsph_mech *m, rdsph_err *e, const rdsph_node *v, char *eaunit, size_t len);
/* Whether a value is "NUMBER UNIT"; a rate constant given with a unit in
 * the case's units once its reaction's orders (terms t) are known. */
int rdsph_mech_has_unit(const char *s);
int rdsph_mech_rate_units(const rdsph_mech *m, rdsph_err *e, mech_rate *r, const mech_term *t,
                          int nt);

/* The text of a term ("2 A(s)"), of an equation's side. */
void rdsph_mech_term_text(const rdsph_mech *m, const mech_term *t, char *buf, size_t len);

#endif
