/* sim.c — the plan, the state and the time step.
 *
 * The plan comes from the scene alone: a species with no diffusivity
 * anywhere gets no bulk diffusion; an interface gets a band and surface
 * fields only for its model's slots; surface-diffusion scratch only if a
 * mapped species has D_s > 0; normals only for the tangential form.
 *
 * Time stepping is first-order Lie splitting, in this order each step:
 *   1. ghost frame (mirror / fixed faces);
 *   2. bulk diffusion, eq. (12), forward Euler, every species;
 *   3. surface diffusion, eqs. (8)-(10), forward Euler, then eq. (11);
 *   4. interface exchange, eq. (5): backward Euler with Newton on the
 *      plugin's Jacobian (default) or forward Euler; then eq. (11);
 *   5. reservoirs reset to their fixed concentrations.
 * Every sub-step conserves bulk + surface mass of each species exactly up
 * to round-off; the splitting error is O(dt). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../geometry/geometry.h"
#include "../sim.h"

const char *const rdsph_op_names[RDSPH_NOPS] = {
    "bulk-diffusion",    "interface-band",     "normals",   "surface-average",
    "surface-diffusion", "interface-exchange", "reservoir", "ghosts"};

static const char *const kernel_names[] = {"quintic", "wendland2", "wendland4", "cubic"};

static int face_of_ghost(unsigned char faces, const rdsph_case *c, int kind)
{
    for (int f = 0; f < 2 * c->dim; f++)
        if ((faces >> f & 1) && c->face[f].kind == kind)
            return f;
    return -1;
}

static int grow_fix(long **fix, double **val, int **src, size_t *cap)
{
    size_t nc = 2 * *cap;
    long *nf = realloc(*fix, sizeof(long) * nc);
    if (nf)
        *fix = nf;
    double *nv = realloc(*val, sizeof(double) * nc);
    if (nv)
        *val = nv;
    int *ns = realloc(*src, sizeof(int) * nc);
    if (ns)
        *src = ns;
    if (!nf || !nv || !ns)
        return 0;
    *cap = nc;
    return 1;
}

static int init_species(rdsph_sim *s, int sp, rdsph_err *err)
{
    rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->L;
    const rdsph_species *S = &c->sp[sp];
    double *C = s->C[sp] = calloc(L->np, sizeof(double));
    double *D = s->D[sp] = calloc(L->np, sizeof(double));
    if (!C || !D)
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory for species '%s'", S->name);
    for (size_t i = 0; i < L->np; i++) {
        int p = L->phase[i];
        D[i] = S->soluble[p] ? S->D[p] : 0.0;
        C[i] = S->soluble[p] ? S->C0[p] : 0.0;
        if (S->C0expr && S->soluble[p]) {
            double x[3];
            rdsph_lat_pos(L, i, x);
            C[i] = rdsph_expr_eval(S->C0expr, x, L->dim);
        }
    }
    unsigned char *mask = malloc(L->np);
    if (!mask)
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory");
    for (int r = 0; r < S->nreg; r++) {
        if (rdsph_geometry_mask(c, L, &S->reg[r], mask, err)) {
            free(mask);
            return RDSPH_EFAIL;
        }
        for (size_t i = 0; i < L->np; i++)
            if (mask[i] && S->soluble[L->phase[i]])
                C[i] = S->regval[r];
    }
    /* Dirichlet lists: interior reservoir particles first, then fixed-face ghosts */
    size_t cap = 1024, n = 0;
    long *fix = malloc(sizeof(long) * cap);
    double *val = malloc(sizeof(double) * cap);
    int *src = malloc(sizeof(int) * cap); /* reservoir r, or -1 - face */
    int ok = fix && val && src;
    for (int r = 0; r < c->nres && ok; r++) {
        if (!c->res[r].has[sp])
            continue;
        if (rdsph_geometry_mask(c, L, &c->res[r].shape, mask, err)) {
            ok = 0;
            break;
        }
        for (size_t i = 0; i < L->np && ok; i++) {
            if (!mask[i] || !rdsph_lat_interior(L, i) || !S->soluble[L->phase[i]])
                continue;
            if (n == cap && !(ok = grow_fix(&fix, &val, &src, &cap)))
                break;
            fix[n] = (long)i;
            src[n] = r;
            val[n++] = c->res[r].value[sp];
        }
    }
    s->nfix_interior[sp] = n;
    for (size_t q = 0; q < L->nghost && ok; q++) {
        const long g = L->ghost[q];
        D[g] = D[L->gsrc[q]];
        int f = face_of_ghost(L->gface[q], c, RDSPH_FACE_FIXED);
        if (face_of_ghost(L->gface[q], c, RDSPH_FACE_NOFLUX) >= 0) {
            D[g] = 0.0;
            continue;
        }
        if (f < 0 || !c->face[f].has[sp] || D[g] <= 0.0)
            continue; /* beyond an insoluble particle a fixed face holds nothing */
        s->open_faces = 1;
        if (n == cap && !(ok = grow_fix(&fix, &val, &src, &cap)))
            break;
        fix[n] = g;
        src[n] = -1 - f;
        val[n++] = c->face[f].value[sp];
    }
    free(mask);
    s->fix[sp] = fix;
    s->fixval[sp] = val;
    s->nfix[sp] = n;
    if (!ok) {
        free(src);
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory for reservoirs");
    }
    /* a particle in two reservoirs keeps the later one's value */
    s->held[sp] = calloc(L->np, 1);
    if (!s->held[sp]) {
        free(src);
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory for reservoirs");
    }
    for (size_t q = 0; q < s->nfix_interior[sp]; q++) {
        C[fix[q]] = val[q];
        s->held[sp][fix[q]] = 1;
    }
    int rc = rdsph_dirichlet_build(s, sp, src, err);
    free(src);
    if (rc)
        return rc;
    /* plan: bulk diffusion only if the species moves somewhere */
    s->bulk[sp] = 0;
    for (int p = 0; p < c->nph; p++)
        s->bulk[sp] |= S->soluble[p] && S->D[p] > 0 && s->nphase[p] > 0;
    if (!s->bulk[sp])
        return 0;
    /* Fast path: C is 0 wherever D is 0 and the particle is insoluble or a
     * ghost (boundaries.c keeps it so), so for a particle whose neighbours
     * have either its own D or such a zero, the harmonic-mean sum of eq. (12)
     * is 2 V D_i (sum_j lap_j C_j - C_i W_i), W_i = sum of lap_j over the
     * neighbours with D > 0: one vectorised stencil sweep, walls included.
     * The general path takes the rest: neighbours with another non-zero D,
     * or soluble but immobile (D = 0, C != 0). */
    double *W = s->W[sp] = calloc(L->np, sizeof(double));
    size_t ng = 0, gcap = 1024;
    long *gen = malloc(sizeof(long) * gcap);
    if (!gen || !W)
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory");
    for (size_t i = 0; i < L->np; i++) {
        if (!rdsph_lat_interior(L, i) || D[i] == 0.0)
            continue; /* D_i = 0: no flux either way, the fast path gives 0 */
        int mixed = 0;
        for (int q = 0; q < L->st.n; q++) {
            const long j = (long)i + L->st.off[q];
            if (D[j] > 0)
                W[i] += L->st.lap[q];
            int zero_c =
                D[j] == 0.0 && (!S->soluble[L->phase[j]] || !rdsph_lat_interior(L, (size_t)j));
            mixed |= D[j] != D[i] && !zero_c;
        }
        if (!mixed)
            continue;
        if (ng == gcap) {
            gcap *= 2;
            long *ngp = realloc(gen, sizeof(long) * gcap);
            if (!ngp) {
                free(gen);
                return rdsph_err_set(err, RDSPH_EFAIL, "out of memory");
            }
            gen = ngp;
        }
        gen[ng++] = (long)i;
    }
    s->gen[sp] = gen;
    s->ngen[sp] = ng;
    return 0;
}

void rdsph_sim_mass(const rdsph_sim *s, int sp, double *bulk, double *surf, double *area)
{
    const rdsph_lattice *L = &s->L;
    double mb = 0, ms = 0, ar = 0;
    const double *C = s->C[sp];
    for (int z = L->g[2]; z < L->g[2] + L->n[2]; z++)
        for (int y = L->g[1]; y < L->g[1] + L->n[1]; y++) {
            const size_t base = rdsph_lat_index(L, L->g[0], y, z);
            for (int x = 0; x < L->n[0]; x++)
                mb += C[base + (size_t)x];
        }
    mb *= L->V;
    for (int k = 0; k < s->c->nif; k++) {
        if (!s->has_band[k])
            continue;
        const rdsph_band *b = &s->band[k];
        for (int a = 0; a < b->ns; a++) {
            if (s->c->ifc[k].slot_species[a] != sp)
                continue;
            for (size_t e = 0; e < b->nbi; e++) {
                ms += b->m[a][e];
                ar += b->A[e];
            }
        }
    }
    *bulk = mb;
    *surf = ms;
    if (area)
        *area = ar;
}

double rdsph_sim_memory(const rdsph_case *c, const rdsph_sim *s)
{
    double np = 1;
    for (int d = 0; d < c->dim; d++)
        np *= c->n[d] + 2 * RDSPH_GHOST;
    double bytes = np * (1 + 8 + 24.0 * c->nsp); /* phase, scratch; C, D, W per species */
    if (!s) { /* before the geometry exists: assume a band of up to 1/4 */
        for (int k = 0; k < c->nif; k++)
            bytes += np * 4 + 0.25 * np * (16 + 16.0 * c->ifc[k].plugin->model.nslots + 56);
        return bytes;
    }
    for (int k = 0; k < c->nif; k++) {
        if (!s->has_band[k])
            continue;
        const rdsph_band *b = &s->band[k];
        bytes += np * 4 + (double)b->nb * (8 + 8 + 1 + 8 + 16.0 * b->ns);
        if (b->grad)
            bytes += (double)b->nb * (24 + 24 + 8);
        if (b->nrm)
            bytes += (double)b->nb * 24;
    }
    return bytes;
}

static double mem_available(void)
{
    FILE *f = fopen("/proc/meminfo", "r");
    if (!f)
        return HUGE_VAL;
    char line[256];
    double kb = HUGE_VAL;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "MemAvailable: %lf kB", &kb) == 1)
            break;
    fclose(f);
    return kb * 1024;
}

int rdsph_sim_init(rdsph_sim *s, rdsph_case *c, rdsph_err *err)
{
    memset(s, 0, sizeof *s);
    s->c = c;
    s->nsp = c->nsp;
    s->implicit = c->implicit;
    double need = rdsph_sim_memory(c, NULL), avail = mem_available();
    if (need > 0.9 * avail)
        return rdsph_err_set(err, RDSPH_EINPUT,
                             "%s: error: the case needs about %.3g GiB (estimate) but %.3g GiB "
                             "are available: increase dx or shrink the domain",
                             c->file, need / 1073741824.0, avail / 1073741824.0);
    if (rdsph_lattice_init(&s->L, c->dim, c->n, c->dx, c->lo, c->kernel))
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory for the lattice");
    int rc = rdsph_geometry_rasterise(c, &s->L, err);
    if (rc)
        return rc;
    for (size_t i = 0; i < s->L.np; i++)
        if (rdsph_lat_interior(&s->L, i))
            s->nphase[s->L.phase[i]]++;
    s->scratch = calloc(s->L.np, sizeof(double));
    if (!s->scratch)
        return rdsph_err_set(err, RDSPH_EFAIL, "out of memory");
    for (int sp = 0; sp < s->nsp; sp++)
        if ((rc = init_species(s, sp, err)))
            return rc;
    rdsph_boundaries_fill(s);
    for (int k = 0; k < c->nif; k++) {
        if ((rc = rdsph_interface_band_build(s, k, err)))
            return rc;
        s->has_band[k] = 1;
        s->need_normals |= s->band[k].nrm != NULL;
        rdsph_surface_average(s, k);
    }
    /* time step from the operators' stability limits */
    s->dt_bulk = rdsph_bulk_dt_limit(s);
    s->dt_surf = HUGE_VAL;
    s->dt_exch = HUGE_VAL;
    for (int k = 0; k < c->nif; k++) {
        double d = rdsph_surface_dt_limit(s, k);
        if (d < s->dt_surf)
            s->dt_surf = d;
        if (!s->implicit) {
            d = rdsph_exchange_dt_limit(s, k);
            if (d < s->dt_exch)
                s->dt_exch = d;
        }
    }
    double lim = s->dt_bulk;
    s->dt_limit = "bulk diffusion";
    if (s->dt_surf < lim)
        lim = s->dt_surf, s->dt_limit = "surface diffusion";
    if (s->dt_exch < lim) {
        /* explicit exchange is what limits: refuse, or switch if allowed */
        double other = s->dt_bulk < s->dt_surf ? s->dt_bulk : s->dt_surf;
        if (c->allow_switch) {
            fprintf(stderr,
                    "rdsph: note: explicit exchange needs dt < %.3g (stiffness estimate), "
                    "diffusion allows %.3g: switching to implicit exchange "
                    "(time.allow_switch)\n",
                    s->dt_exch, other);
            s->implicit = 1;
            s->dt_exch = HUGE_VAL;
        } else if (c->dt_auto || c->dt > s->dt_exch) {
            return rdsph_err_set(err, RDSPH_EINPUT,
                                 "%s: error: the explicit interface exchange is stiff: it is "
                                 "stable only for dt < %.3g (Jacobian estimate) while diffusion "
                                 "allows %.3g; set time.exchange: implicit (the default), or "
                                 "time.dt below %.3g, or time.allow_switch: true",
                                 c->file, s->dt_exch, other, s->dt_exch);
        }
        if (s->dt_exch < lim)
            lim = s->dt_exch, s->dt_limit = "explicit exchange";
    }
    if (c->dt_auto) {
        s->dt = isfinite(lim) ? c->safety * lim : c->t_end / 100;
        if (!isfinite(lim))
            s->dt_limit = "end time / 100 (no stability limit)";
    } else {
        if (c->dt > lim)
            return rdsph_err_set(err, RDSPH_EINPUT,
                                 "%s: error: time.dt = %g exceeds the stable limit %.4g of %s: "
                                 "reduce dt below %.4g or use dt: auto",
                                 c->file, c->dt, lim, s->dt_limit, lim);
        s->dt = c->dt;
        s->dt_limit = "given";
    }
    if (s->dt > c->t_end)
        s->dt = c->t_end;
    for (int sp = 0; sp < s->nsp; sp++) {
        double b, m;
        rdsph_sim_mass(s, sp, &b, &m, NULL);
        s->mass0[sp] = b + m;
    }
    return 0;
}

void rdsph_sim_fini(rdsph_sim *s)
{
    for (int sp = 0; sp < s->nsp; sp++) {
        free(s->C[sp]), free(s->D[sp]), free(s->gen[sp]), free(s->W[sp]);
        free(s->fix[sp]), free(s->fixval[sp]);
        free(s->dir_i[sp]), free(s->dir_w[sp]), free(s->dir_c0[sp]), free(s->held[sp]);
    }
    for (int k = 0; k < RDSPH_MAXIF; k++) {
        rdsph_band *b = &s->band[k];
        free(b->idx), free(b->src), free(b->flip), free(b->map), free(b->A), free(b->nrm);
        for (int a = 0; a < 16; a++)
            free(b->m[a]), free(b->G[a]);
        free(b->grad), free(b->lam), free(b->dm);
    }
    free(s->scratch);
    rdsph_lattice_fini(&s->L);
    memset(s, 0, sizeof *s);
}

void rdsph_sim_print_plan(const rdsph_sim *s, FILE *f)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->L;
    fprintf(f,
            "plan: %dD, %d x %d%s%.0d particles (%zu), dx = %g, kernel %s (r_c = 3h, %d "
            "neighbours)\n",
            c->dim, c->n[0], c->n[1], c->dim == 3 ? " x " : "", c->dim == 3 ? c->n[2] : 0, L->nint,
            c->dx, kernel_names[c->kernel], L->st.n);
    fprintf(f, "  phases:");
    for (int p = 0; p < c->nph; p++)
        fprintf(f, " %s %zu", c->phase[p], s->nphase[p]);
    fprintf(f, "\n  effects:");
    int first = 1;
    for (int sp = 0; sp < s->nsp; sp++)
        if (s->bulk[sp]) {
            fprintf(f, "%s%s", first ? " bulk-diffusion[" : ",", c->sp[sp].name);
            first = 0;
        }
    fprintf(f, "%s", first ? " bulk-diffusion:off" : "]");
    int anysd = 0;
    for (int k = 0; k < c->nif; k++) {
        const rdsph_band *b = &s->band[k];
        const rdsph_model *m = &c->ifc[k].plugin->model;
        fprintf(f, " interface-band[%s: %zu particles, %s] interface-exchange[%s: %s %s, %s]",
                c->ifc[k].name, b->nbi, b->onesided > 1 ? "one-sided" : "two-sided", c->ifc[k].name,
                m->name, m->version ? m->version : "", s->implicit ? "implicit" : "explicit");
        for (int a = 0; a < b->ns; a++)
            if (b->diffuse[a]) {
                fprintf(f, " surface-diffusion[%s:%s D_s=%g, %s]", c->ifc[k].name,
                        c->sp[c->ifc[k].slot_species[a]].name, b->Ds[a],
                        b->nrm ? "tangential" : "diffuse");
                anysd = 1;
            }
        fprintf(f, " surface-average[%s]", c->ifc[k].name);
    }
    if (c->nif == 0)
        fprintf(f, " interface-band:off interface-exchange:off");
    if (!anysd)
        fprintf(f, " surface-diffusion:off");
    if (!s->need_normals)
        fprintf(f, " normals:off");
    for (int r = 0; r < c->nres; r++)
        fprintf(f, " reservoir[%s]", c->res[r].name);
    for (int fc = 0; fc < 2 * c->dim; fc++)
        if (c->face[fc].kind == RDSPH_FACE_FIXED)
            fprintf(f, " fixed-face[%s]", (const char *[]){"x-", "x+", "y-", "y+", "z-", "z+"}[fc]);
    fprintf(f, "\n  fields: C,D[");
    for (int sp = 0; sp < s->nsp; sp++)
        fprintf(f, "%s%s", sp ? "," : "", c->sp[sp].name);
    fprintf(f, "]");
    for (int k = 0; k < c->nif; k++) {
        const rdsph_band *b = &s->band[k];
        fprintf(f, " A[%s] m,G[%s:", c->ifc[k].name, c->ifc[k].name);
        for (int a = 0; a < b->ns; a++)
            fprintf(f, "%s%s", a ? "," : "", c->sp[c->ifc[k].slot_species[a]].name);
        fprintf(f, "]%s%s", b->grad ? " grad,lambda" : "", b->nrm ? " normals" : "");
    }
    fprintf(f, "\n  memory: %.3g MiB\n", rdsph_sim_memory(c, s) / 1048576.0);
    double dmax = 0;
    for (int sp = 0; sp < s->nsp; sp++)
        for (int p = 0; p < c->nph; p++)
            if (s->bulk[sp] && c->sp[sp].D[p] > dmax)
                dmax = c->sp[sp].D[p];
    fprintf(f, "  dt = %.6g (limited by %s", s->dt, s->dt_limit);
    if (isfinite(s->dt_bulk))
        fprintf(f, "; bulk limit %.4g = %.3f h^2/D_max", s->dt_bulk,
                s->dt_bulk * dmax / (L->h * L->h));
    if (isfinite(s->dt_surf))
        fprintf(f, "; surface limit %.4g", s->dt_surf);
    if (isfinite(s->dt_exch))
        fprintf(f, "; explicit-exchange limit %.4g", s->dt_exch);
    if (c->dt_auto)
        fprintf(f, "; safety %g", c->safety);
    fprintf(f, "), %ld steps to t = %g\n", (long)ceil(c->t_end / s->dt - 1e-9), c->t_end);
}

/* First particle of species sp violating the bounds, for the report. */
static int locate(rdsph_sim *s, int sp, const char *effect, double dt)
{
    const rdsph_lattice *L = &s->L;
    const double cmin = s->c->sp[sp].cmin;
    for (size_t i = 0; i < L->np; i++) {
        double v = s->C[sp][i];
        if (isfinite(v) && v >= cmin)
            continue;
        double x[3];
        if (rdsph_lat_pos(L, i, x))
            continue;
        snprintf(s->fail, sizeof s->fail,
                 "%s concentration of species '%s' at particle %zu (x = (%g, %g, %g)), t = %.9g, "
                 "dt = %.6g, effect %s: C = %g",
                 isfinite(v) ? "negative" : "non-finite", s->c->sp[sp].name, i, x[0], x[1], x[2],
                 s->t + dt, dt, effect, v);
        return RDSPH_ENUMERIC;
    }
    s->fail[0] = 0;
    return 0;
}

static int check_band(rdsph_sim *s, int k, const char *effect, double dt)
{
    const rdsph_band *b = &s->band[k];
    const rdsph_interface *f = &s->c->ifc[k];
    for (int a = 0; a < b->ns; a++) {
        int sp = f->slot_species[a];
        const double cmin = s->c->sp[sp].cmin;
        for (size_t e = 0; e < b->nbi; e++) {
            double g = b->m[a][e] / b->A[e], v = s->C[sp][b->idx[e]];
            if (isfinite(g) && isfinite(v) && v >= cmin)
                continue;
            double x[3];
            rdsph_lat_pos(&s->L, (size_t)b->idx[e], x);
            snprintf(s->fail, sizeof s->fail,
                     "%s of species '%s' at particle %ld (x = (%g, %g, %g)) on interface '%s', "
                     "t = %.9g, dt = %.6g, effect %s: C = %g, Gamma = %g",
                     !isfinite(g)   ? "non-finite surface concentration"
                     : !isfinite(v) ? "non-finite concentration"
                                    : "negative concentration",
                     s->c->sp[sp].name, b->idx[e], x[0], x[1], x[2], f->name, s->t + dt, dt, effect,
                     v, g);
            return RDSPH_ENUMERIC;
        }
    }
    return 0;
}

int rdsph_sim_step(rdsph_sim *s, double dt)
{
    const rdsph_case *c = s->c;
    rdsph_boundaries_fill(s);
    for (int sp = 0; sp < s->nsp; sp++) {
        if (!s->bulk[sp])
            continue;
        s->fail[0] = 0;
        if (s->use_naive)
            rdsph_bulk_diffusion_naive(s, sp, dt);
        else
            rdsph_bulk_diffusion(s, sp, dt);
        if (s->fail[0] && locate(s, sp, "bulk-diffusion", dt))
            return RDSPH_ENUMERIC;
    }
    for (int k = 0; k < c->nif; k++) {
        rdsph_band *b = &s->band[k];
        int any = 0;
        for (int a = 0; a < b->ns; a++)
            any |= b->diffuse[a];
        if (any) {
            if (s->use_naive)
                rdsph_surface_diffusion_naive(s, k, dt);
            else
                rdsph_surface_diffusion(s, k, dt);
            /* the implicit exchange reads m/A; only the explicit one needs
             * the eq. (11) average of the diffused masses first */
            if (!s->implicit) {
                if (s->use_naive)
                    rdsph_surface_average_naive(s, k);
                else
                    rdsph_surface_average(s, k);
            }
            if (check_band(s, k, "surface-diffusion", dt))
                return RDSPH_ENUMERIC;
        }
        int rc = rdsph_exchange(s, k, dt, s->implicit);
        if (rc)
            return rc;
        if (s->use_naive)
            rdsph_surface_average_naive(s, k);
        else
            rdsph_surface_average(s, k);
        if (check_band(s, k, "interface-exchange", dt))
            return RDSPH_ENUMERIC;
    }
    rdsph_reservoirs_apply(s);
    s->t += dt;
    s->step++;
    return 0;
}
