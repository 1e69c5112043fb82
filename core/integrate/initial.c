/* initial.c — a simulation's initial data: the bulk fields, the species'
 * concentration scales and floors (positivity), and the surface fields. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

/* Initial bulk fields of species sp: per phase, or an expression, then the
 * regions in order, then the reservoirs' values. */
int rdsph_sim_init_bulk(rdsph_sim *s, int sp, unsigned char *mask, rdsph_err *err)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    const rdsph_species *S = &c->sp[sp];
    double *C = s->st.C[sp] = calloc(L->np, sizeof(double));
    if (!C)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for species '%s'", S->name);
    for (size_t i = L->w0; i < L->w1; i++) {
        int p = L->phase[i];
        C[i] = S->soluble[p] ? S->C0[p] : 0.0;
        if (S->C0expr && S->soluble[p]) {
            double x[3];
            rdsph_lat_pos(L, i, x);
            C[i] = rdsph_expr_eval(S->C0expr, x, L->dim);
        }
    }
    for (int r = 0; r < S->nreg; r++) {
        rdsph_geometry_mask(&s->sc.regions, L, &S->reg[r], mask);
        for (size_t i = L->w0; i < L->w1; i++)
            if (mask[i] && S->soluble[L->phase[i]])
                C[i] = S->regval[r];
    }
    for (size_t q = 0; q < s->sc.nfix_interior[sp]; q++)
        C[s->sc.fix[sp][q]] = s->sc.fixval[sp][q];
    return 0;
}

/* The concentration scale of every species (the largest magnitude of its
 * initial field and held values; a species that starts empty and is held
 * nowhere takes the largest over the species, else 1) and its floor: the
 * given min_concentration, -inf with allow_negative, else -RDSPH_ROUNDOFF
 * times the scale.  Collective in a distributed run. */
void rdsph_sim_floors(rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    double top = 0.0;
    for (int sp = 0; sp < c->nsp; sp++) {
        const double *C = s->st.C[sp];
        double m = 0.0;
        for (size_t i = L->w0; i < L->w1; i++)
            if (rdsph_lat_interior(L, i) && c->sp[sp].soluble[L->phase[i]] && isfinite(C[i]))
                m = fmax(m, fabs(C[i]));
        for (size_t q = 0; q < s->sc.nfix[sp]; q++)
            if (isfinite(s->sc.fixval[sp][q]))
                m = fmax(m, fabs(s->sc.fixval[sp][q]));
        s->sc.cscale[sp] = rdsph_par_max(L, m, NULL);
        top = fmax(top, s->sc.cscale[sp]);
    }
    for (int sp = 0; sp < c->nsp; sp++) {
        if (!(s->sc.cscale[sp] > 0))
            s->sc.cscale[sp] = top > 0 ? top : 1.0;
        const double given = c->sp[sp].cmin;
        s->sc.cmin[sp] = isnan(given) ? -RDSPH_ROUNDOFF * s->sc.cscale[sp] : given;
    }
}

/* The initial field of species sp must be a state the run accepts: finite,
 * and not below the species' floor. */
int rdsph_sim_check_bulk(const rdsph_sim *s, int sp, rdsph_err *err)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    const rdsph_species *S = &c->sp[sp];
    const double *C = s->st.C[sp], lo = s->sc.cmin[sp];
    for (size_t i = L->w0; i < L->w1; i++) {
        double x[3];
        if (rdsph_lat_pos(L, i, x) || !S->soluble[L->phase[i]] || (isfinite(C[i]) && C[i] >= lo))
            continue;
        return rdsph_err_at(err, RDSPH_EINPUT, S->C0file ? S->C0file : c->file, S->C0line, S->C0col,
                            "the initial concentration of species '%s' is %g at x = (%g, %g, %g): "
                            "it must be finite and >= %g (min_concentration, by default -%g "
                            "times the species' scale %g; allow_negative: true permits negative "
                            "values)",
                            S->name, C[i], x[0], x[1], L->dim == 3 ? x[2] : 0.0, lo, RDSPH_ROUNDOFF,
                            s->sc.cscale[sp]);
    }
    for (size_t q = 0; q < s->sc.nfix[sp]; q++)
        if (!(isfinite(s->sc.fixval[sp][q]) && s->sc.fixval[sp][q] >= lo))
            return rdsph_err_at(err, RDSPH_EINPUT, c->file, 0, 0,
                                "species '%s' is held at %g by a %s: it must be finite and >= %g",
                                S->name, s->sc.fixval[sp][q],
                                q < s->sc.nfix_interior[sp] ? "reservoir" : "fixed face", lo);
    return 0;
}

/* Surface fields of interface k on its band: m = Gamma0 A, then eq. (11). */
int rdsph_sim_init_surface(rdsph_sim *s, int k, rdsph_err *err)
{
    const rdsph_band *b = s->sc.band[k];
    const rdsph_interface *f = &s->c->ifc[k];
    const int ns = rdsph_scene_slots(&s->sc, k);
    /* Gamma's floors first (collective): relative to the larger of its
     * largest initial value and the species' concentration scale times dx */
    for (int a = 0; a < ns; a++) {
        const int sp = f->slot_species[a];
        const rdsph_species *S = &s->c->sp[sp];
        double top = 0.0;
        for (size_t e = 0; e < b->nbi; e++) {
            double g = S->G0[k], x[3];
            if (S->G0expr[k]) {
                rdsph_lat_pos(&s->sc.L, (size_t)b->idx[e], x);
                g = rdsph_expr_eval(S->G0expr[k], x, s->sc.L.dim);
            }
            if (isfinite(g) && rdsph_par_owns(&s->sc.L, b->idx[e]))
                top = fmax(top, fabs(g));
        }
        top = fmax(rdsph_par_max(&s->sc.L, top, NULL), s->sc.cscale[sp] * s->sc.L.dx);
        s->sc.gscale[k][a] = top;
        s->sc.gmin[k][a] = isnan(S->cmin) ? -RDSPH_ROUNDOFF * top : fmin(S->cmin, 0);
    }
    for (int a = 0; a < ns; a++) {
        const rdsph_species *S = &s->c->sp[f->slot_species[a]];
        const double lo = s->sc.gmin[k][a];
        double *m = s->st.m[k][a] = malloc(sizeof(double) * (b->nb + 1));
        double *G = s->st.G[k][a] = malloc(sizeof(double) * (b->nb + 1));
        if (!m || !G)
            return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the surface of '%s'",
                                 f->name);
        for (size_t e = 0; e < b->nb; e++) {
            double g = S->G0[k], x[3];
            if (S->G0expr[k]) {
                rdsph_lat_pos(&s->sc.L, (size_t)b->idx[e], x);
                g = rdsph_expr_eval(S->G0expr[k], x, s->sc.L.dim);
            }
            if (!(isfinite(g) && g >= lo) && e < b->nbi) {
                double x[3];
                rdsph_lat_pos(&s->sc.L, (size_t)b->idx[e], x);
                return rdsph_err_at(
                    err, RDSPH_EINPUT, S->G0file ? S->G0file : s->c->file, S->G0line, S->G0col,
                    "the initial surface concentration of species '%s' on '%s' "
                    "is %g at x = (%g, %g, %g): it must be finite and >= %g",
                    S->name, f->name, g, x[0], x[1], s->sc.L.dim == 3 ? x[2] : 0.0, lo);
            }
            m[e] = g * b->A[e];
            G[e] = g;
        }
    }
    if (rdsph_band_average(b, &s->sc.L, ns, s->st.m[k], s->st.G[k]))
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the surface concentrations");
    return 0;
}
