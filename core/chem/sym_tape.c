/* sym_tape.c — outputs of a sym DAG compiled to a tape: the uniform
 * operations once per call, then the varying ones over chunks of particles
 * (one loop per operation, registers reused after their last use, inputs
 * read in place), and the same program written out as C. */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "sym_impl.h"

enum { K_CONST, K_UVAR, K_UOP, K_VVAR, K_VOP };

typedef struct operand {
    int kind, id; /* id: the variable (K_*VAR) or the node (K_*OP) */
    int slot;     /* u[] index (uniform kinds) or pointer slot (varying) */
    double c;
} operand;

typedef struct inst {
    int op, k, node;
    operand a, b;
    int dst; /* u[] index (uniform) or register (varying) */
} inst;

struct rdsph_sym_tape {
    int nu; /* uniform scalars */
    int nconst, nuvar, nuop;
    int *cslot; /* constants: u[cslot[q]] = cval[q] */
    double *cval;
    int *uvslot, *uvvar; /* uniform variables */
    inst *uop;
    int nreg, nin; /* registers; varying inputs (pointer slots nreg + q) */
    int *invar;
    int nvop;
    inst *vop;
    int nout;
    operand *out; /* kind K_CONST with c == 0 and id -1: not written */
    int chunk;
};

void rdsph_sym_tape_free(rdsph_sym_tape *t)
{
    if (!t)
        return;
    free(t->cslot), free(t->cval), free(t->uvslot), free(t->uvvar), free(t->uop);
    free(t->invar), free(t->vop), free(t->out);
    free(t);
}

void rdsph_sym_tape_size(const rdsph_sym_tape *t, int *varying, int *uniform)
{
    *varying = t->nvop;
    *uniform = t->nuop;
}

typedef struct builder {
    const rdsph_sym *s;
    rdsph_sym_tape *t;
    int *uslot;  /* node -> u[] index or -1 */
    int *inslot; /* varying variable node -> input number or -1 */
    int *reg;    /* varying op node -> register or -1 */
} builder;

static operand operand_of(const builder *bd, int x)
{
    const sym_node *nd = &bd->s->v[x];
    operand o = {0, -1, -1, 0.0};
    if (nd->op == SYM_CONST) /* id 0: written; an output of 0 gets id -1 below */
        o.kind = K_CONST, o.id = 0, o.c = nd->c, o.slot = bd->uslot[x];
    else if (nd->op == SYM_VAR)
        o.kind = nd->uniform ? K_UVAR : K_VVAR, o.id = nd->k,
        o.slot = nd->uniform ? bd->uslot[x] : -1 - bd->inslot[x]; /* fixed up below */
    else
        o.kind = nd->uniform ? K_UOP : K_VOP, o.id = x,
        o.slot = nd->uniform ? bd->uslot[x] : bd->reg[x];
    return o;
}

rdsph_sym_tape *rdsph_sym_compile(const rdsph_sym *s, const int *outs, int nout)
{
    const int n = s->n;
    rdsph_sym_tape *t = calloc(1, sizeof *t);
    unsigned char *mark = malloc((size_t)n + 1);
    int *uslot = malloc(sizeof(int) * (size_t)n), *inslot = malloc(sizeof(int) * (size_t)n);
    int *reg = malloc(sizeof(int) * (size_t)n), *last = malloc(sizeof(int) * (size_t)n);
    int *freel = malloc(sizeof(int) * (size_t)n);
    builder bd = {s, t, uslot, inslot, reg};
    int ok = t && mark && uslot && inslot && reg && last && freel &&
             !rdsph_sym_reach(s, outs, nout, mark);
    if (ok) {
        t->cslot = malloc(sizeof(int) * (size_t)n), t->cval = malloc(sizeof(double) * (size_t)n);
        t->uvslot = malloc(sizeof(int) * (size_t)n), t->uvvar = malloc(sizeof(int) * (size_t)n);
        t->uop = malloc(sizeof(inst) * (size_t)n), t->vop = malloc(sizeof(inst) * (size_t)n);
        t->invar = malloc(sizeof(int) * (size_t)n);
        t->out = malloc(sizeof(operand) * (size_t)(nout > 0 ? nout : 1));
        ok = t->cslot && t->cval && t->uvslot && t->uvvar && t->uop && t->vop && t->invar && t->out;
    }
    if (!ok)
        goto fail;
    /* uniform slots and inputs, in node order (children first) */
    for (int x = 0; x < n; x++) {
        uslot[x] = inslot[x] = reg[x] = -1, last[x] = -1;
        if (!mark[x])
            continue;
        const sym_node *nd = &s->v[x];
        if (nd->uniform) {
            uslot[x] = t->nu++;
            if (nd->op == SYM_CONST)
                t->cslot[t->nconst] = uslot[x], t->cval[t->nconst++] = nd->c;
            else if (nd->op == SYM_VAR)
                t->uvslot[t->nuvar] = uslot[x], t->uvvar[t->nuvar++] = nd->k;
        } else if (nd->op == SYM_VAR)
            inslot[x] = t->nin, t->invar[t->nin++] = nd->k;
    }
    /* last use of each varying op, in the order of the varying program */
    int nv = 0;
    for (int x = 0; x < n; x++) {
        const sym_node *nd = &s->v[x];
        if (!mark[x] || nd->uniform || nd->op == SYM_VAR)
            continue;
        last[nd->a] = nv;
        if (sym_binary(nd->op))
            last[nd->b] = nv;
        nv++;
    }
    for (int o = 0; o < nout; o++)
        if (outs[o] >= 0)
            last[outs[o]] = INT_MAX;
    /* the programs */
    int nfree = 0;
    nv = 0;
    for (int x = 0; x < n; x++) {
        const sym_node *nd = &s->v[x];
        if (!mark[x] || nd->op == SYM_CONST || nd->op == SYM_VAR)
            continue;
        inst in = {nd->op, nd->k, x, operand_of(&bd, nd->a), {0, -1, -1, 0.0}, -1};
        if (sym_binary(nd->op))
            in.b = operand_of(&bd, nd->b);
        if (nd->uniform) {
            in.dst = uslot[x];
            t->uop[t->nuop++] = in;
            continue;
        }
        /* free the operands' registers that die here, then take one */
        const int ops[2] = {nd->a, sym_binary(nd->op) ? nd->b : -1};
        for (int q = 0; q < 2; q++) {
            const int y = ops[q];
            if (y >= 0 && reg[y] >= 0 && last[y] == nv && (q == 0 || y != ops[0]))
                freel[nfree++] = reg[y];
        }
        reg[x] = nfree ? freel[--nfree] : t->nreg++;
        in.dst = reg[x];
        t->vop[t->nvop++] = in;
        nv++;
    }
    for (int o = 0; o < nout; o++) {
        if (outs[o] < 0) {
            t->out[o] = (operand){K_CONST, -1, -1, 0.0};
            continue;
        }
        t->out[o] = operand_of(&bd, outs[o]);
        if (t->out[o].kind == K_CONST && t->out[o].c == 0.0)
            t->out[o].id = -1;
    }
    t->nout = nout;
    /* inputs' pointer slots follow the registers */
    for (int i = 0; i < t->nvop; i++) {
        operand *p[2] = {&t->vop[i].a, &t->vop[i].b};
        for (int q = 0; q < 2; q++)
            if (p[q]->kind == K_VVAR)
                p[q]->slot = t->nreg + (-1 - p[q]->slot);
    }
    for (int o = 0; o < nout; o++)
        if (t->out[o].kind == K_VVAR)
            t->out[o].slot = t->nreg + (-1 - t->out[o].slot);
    const int width = t->nreg + t->nin;
    /* the longest chunk whose workspace fits the stack's share, 1 to 64 */
    const long room = 4096 - t->nu - 2 - width;
    long ch = width > 0 && room > 0 ? room / width : 1;
    ch = ch > 64 ? 64 : ch < 1 ? 1 : ch;
    t->chunk = (int)ch;
    free(mark), free(uslot), free(inslot), free(reg), free(last), free(freel);
    return t;
fail:
    free(mark), free(uslot), free(inslot), free(reg), free(last), free(freel);
    rdsph_sym_tape_free(t);
    return NULL;
}

#define E_ADD(x, y) ((x) + (y))
#define E_SUB(x, y) ((x) - (y))
#define E_MUL(x, y) ((x) * (y))
#define E_DIV(x, y) ((x) / (y))
#define LOOP2(E)                                                                                   \
    do {                                                                                           \
        if (in->a.kind >= K_VVAR && in->b.kind >= K_VVAR)                                          \
            for (size_t j = 0; j < m; j++)                                                         \
                d[j] = E(A[j], B[j]);                                                              \
        else if (in->a.kind >= K_VVAR) {                                                           \
            const double y = u[in->b.slot];                                                        \
            for (size_t j = 0; j < m; j++)                                                         \
                d[j] = E(A[j], y);                                                                 \
        } else {                                                                                   \
            const double x = u[in->a.slot];                                                        \
            for (size_t j = 0; j < m; j++)                                                         \
                d[j] = E(x, B[j]);                                                                 \
        }                                                                                          \
    } while (0)

/* One varying operation over m particles. */
static void run_op(const inst *in, size_t m, const double *u, double *d, const double *A,
                   const double *B)
{
    switch (in->op) {
    case SYM_ADD:
        LOOP2(E_ADD);
        break;
    case SYM_SUB:
        LOOP2(E_SUB);
        break;
    case SYM_MUL:
        LOOP2(E_MUL);
        break;
    case SYM_DIV:
        LOOP2(E_DIV);
        break;
    case SYM_NEG:
        for (size_t j = 0; j < m; j++)
            d[j] = -A[j];
        break;
    case SYM_POWI: {
        const int k = in->k;
        if (k == 2)
            for (size_t j = 0; j < m; j++)
                d[j] = rdsph_powi(A[j], 2);
        else
            for (size_t j = 0; j < m; j++)
                d[j] = sym_apply(SYM_POWI, A[j], 0, k);
        break;
    }
    default: {
        const int bin = sym_binary(in->op);
        for (size_t j = 0; j < m; j++) {
            const double x = in->a.kind >= K_VVAR ? A[j] : u[in->a.slot];
            const double y = !bin ? 0 : in->b.kind >= K_VVAR ? B[j] : u[in->b.slot];
            d[j] = sym_apply(in->op, x, y, in->k);
        }
        break;
    }
    }
}

/* Workspaces up to this many doubles live on the stack; a larger tape
 * (a mechanism of thousands of live values) takes them from the heap, so
 * that no thread's stack is at risk. */
#define STACK_DOUBLES 4096 /* rdsph_sym_compile sizes chunks to it */

int rdsph_sym_tape_eval(const rdsph_sym_tape *t, size_t n, const double *uvals,
                        const double *const *vin, const size_t *vstride, double *const *out)
{
    const size_t ch = (size_t)t->chunk, width = (size_t)(t->nreg + t->nin);
    const size_t need = (size_t)t->nu + 1 + width * ch + width + 1; /* u, ws, P */
    double local[STACK_DOUBLES];
    double *mem = need <= STACK_DOUBLES ? local : malloc(sizeof(double) * need);
    if (!mem)
        return -1;
    double *u = mem, *ws = mem + t->nu + 1;
    const double **P = (const double **)(void *)(ws + width * ch); /* pointers fit a double */
    for (int q = 0; q < t->nconst; q++)
        u[t->cslot[q]] = t->cval[q];
    for (int q = 0; q < t->nuvar; q++)
        u[t->uvslot[q]] = uvals[t->uvvar[q]];
    for (int q = 0; q < t->nuop; q++) {
        const inst *in = &t->uop[q];
        u[in->dst] = sym_apply(in->op, u[in->a.slot], in->b.slot >= 0 ? u[in->b.slot] : 0, in->k);
    }
    for (int o = 0; o < t->nout; o++) {
        const operand *p = &t->out[o];
        if (!out[o] || p->kind >= K_VVAR || (p->kind == K_CONST && p->id == -1))
            continue;
        const double v = u[p->slot];
        for (size_t i = 0; i < n; i++)
            out[o][i] = v;
    }
    for (size_t r = 0; r < (size_t)t->nreg; r++)
        P[r] = ws + r * ch;
    for (size_t off = 0; off < n; off += ch) {
        const size_t m = n - off < ch ? n - off : ch;
        for (int q = 0; q < t->nin; q++) {
            const int v = t->invar[q];
            const size_t st = vstride[v];
            if (st == 1)
                P[t->nreg + q] = vin[v] + off;
            else {
                double *g = ws + (size_t)(t->nreg + q) * ch;
                for (size_t j = 0; j < m; j++)
                    g[j] = vin[v][(off + j) * st];
                P[t->nreg + q] = g;
            }
        }
        for (int q = 0; q < t->nvop; q++) {
            const inst *in = &t->vop[q];
            run_op(in, m, u, ws + (size_t)in->dst * ch, in->a.kind >= K_VVAR ? P[in->a.slot] : NULL,
                   in->b.kind >= K_VVAR ? P[in->b.slot] : NULL);
        }
        for (int o = 0; o < t->nout; o++)
            if (out[o] && t->out[o].kind >= K_VVAR)
                memcpy(out[o] + off, P[t->out[o].slot], sizeof(double) * m);
    }
    if (mem != local)
        free(mem);
    return 0;
}

/* ---- the C writer ---- */

static const char *literal(double c, char *buf, size_t len)
{
    if (c != c)
        return "NAN";
    if (c == HUGE_VAL || c == -HUGE_VAL)
        return c > 0 ? "HUGE_VAL" : "(-HUGE_VAL)";
    char tmp[40];
    snprintf(tmp, sizeof tmp, "%.17g", c);
    const int plain = strpbrk(tmp, ".en") == NULL;
    snprintf(buf, len, c < 0 ? "(%s%s)" : "%s%s", tmp, plain ? ".0" : "");
    return buf;
}

static const char *name_of(const operand *p, char *buf, size_t len,
                           const char *(*vname)(void *u, int v), void *u)
{
    switch (p->kind) {
    case K_CONST:
        return literal(p->c, buf, len);
    case K_UVAR:
    case K_VVAR:
        snprintf(buf, len, "%s", vname(u, p->id));
        return buf;
    case K_UOP:
        snprintf(buf, len, "u%d", p->id);
        return buf;
    default:
        snprintf(buf, len, "v%d", p->id);
        return buf;
    }
}

static void emit_inst(FILE *f, const char *ind, char pre, const inst *in,
                      const char *(*vname)(void *u, int v), void *u)
{
    char a[160], b[160];
    name_of(&in->a, a, sizeof a, vname, u);
    if (sym_binary(in->op))
        name_of(&in->b, b, sizeof b, vname, u);
    fprintf(f, "%sconst double %c%d = ", ind, pre, in->node);
    static const char *const fn[SYM_NOPS] = {
        [SYM_POW] = "pow", [SYM_EXP] = "exp",   [SYM_LOG] = "log", [SYM_SQRT] = "sqrt",
        [SYM_SIN] = "sin", [SYM_COS] = "cos",   [SYM_TAN] = "tan", [SYM_TANH] = "tanh",
        [SYM_ERF] = "erf", [SYM_ERFC] = "erfc", [SYM_ABS] = "fabs"};
    switch (in->op) {
    case SYM_ADD:
    case SYM_SUB:
    case SYM_MUL:
    case SYM_DIV:
        fprintf(f, "%s %c %s;\n", a, "+-*/"[in->op - SYM_ADD], b);
        break;
    case SYM_NEG:
        fprintf(f, "-%s;\n", a);
        break;
    case SYM_POWI:
        if (in->k >= 0)
            fprintf(f, "rdsph_powi(%s, %d);\n", a, in->k);
        else
            fprintf(f, "1.0 / rdsph_powi(%s, %d);\n", a, -in->k);
        break;
    case SYM_POW:
        fprintf(f, "pow(%s, %s);\n", a, b);
        break;
    case SYM_SIGN:
        fprintf(f, "(double)((%s > 0) - (%s < 0));\n", a, a);
        break;
    case SYM_MIN:
        fprintf(f, "%s < %s ? %s : %s;\n", a, b, a, b);
        break;
    case SYM_MAX:
        fprintf(f, "%s > %s ? %s : %s;\n", a, b, a, b);
        break;
    case SYM_LT:
        fprintf(f, "%s < %s ? 1.0 : 0.0;\n", a, b);
        break;
    default:
        fprintf(f, "%s(%s);\n", fn[in->op] ? fn[in->op] : "NAN_OP", a);
        break;
    }
}

void rdsph_sym_tape_emit(const rdsph_sym_tape *t, FILE *f, int pass, const char *ind,
                         const char *(*vname)(void *u, int v), const char *(*oname)(void *u, int o),
                         void *u)
{
    if (pass == 0) {
        for (int q = 0; q < t->nuop; q++)
            emit_inst(f, ind, 'u', &t->uop[q], vname, u);
        return;
    }
    for (int q = 0; q < t->nvop; q++)
        emit_inst(f, ind, 'v', &t->vop[q], vname, u);
    for (int o = 0; o < t->nout; o++) {
        const operand *p = &t->out[o];
        const char *lv = p->kind == K_CONST && p->id == -1 ? NULL : oname(u, o);
        if (!lv)
            continue;
        char buf[160];
        fprintf(f, "%s%s = %s;\n", ind, lv, name_of(p, buf, sizeof buf, vname, u));
    }
}
