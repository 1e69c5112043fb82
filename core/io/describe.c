/* describe.c — what makes an output readable without its case file:
 * tables of phases, species and interfaces, units on every dataset, the
 * natural axis of the geometry, and the analytic or ODE reference the case
 * names (output.reference), evaluated at every output
 * (docs/output-format.md). */
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../reference/reference.h"
#include "output.h"
#include "output_impl.h"

/* Units of each dataset kind in dimension d (rdsph is unit-agnostic: the
 * case's length, time and mass units). */
const char *rdsph_output_units(char kind, int d)
{
    switch (kind) {
    case 'C':
        return d == 3 ? "mass/length^3" : "mass/length^2";
    case 'G':
        return d == 3 ? "mass/length^2" : "mass/length";
    case 'A':
        return d == 3 ? "length^2" : "length";
    case 'm':
        return "mass";
    case 'x':
        return "length";
    case 'V':
        return d == 3 ? "length^3" : "length^2";
    default:
        return "1";
    }
}

/* A 1-D attribute of n fixed-length strings. */
int rdsph_h5_attr_strs(hid_t obj, const char *name, const char *const *v, int n)
{
    size_t len = 1;
    for (int i = 0; i < n; i++)
        if (strlen(v[i]) + 1 > len)
            len = strlen(v[i]) + 1;
    char *buf = calloc(n > 0 ? (size_t)n : 1, len);
    if (!buf)
        return -1;
    for (int i = 0; i < n; i++)
        memcpy(buf + (size_t)i * len, v[i], strlen(v[i]));
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, len);
    H5Tset_strpad(t, H5T_STR_NULLTERM);
    hsize_t dn = (hsize_t)(n ? n : 1);
    hid_t sp = H5Screate_simple(1, &dn, NULL);
    hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    herr_t rc = a >= 0 ? H5Awrite(a, t, buf) : -1;
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(sp);
    H5Tclose(t);
    free(buf);
    return rc < 0 ? -1 : 0;
}

/* Shapes whose centre and kind say "radial": disks, annuli, spheres and
 * shells (kind 1), cylinders along z in 3D (kind 2); 0 otherwise. */
static int round_kind(const rdsph_shape *s, int dim)
{
    if (s->kind == RDSPH_SHAPE_SPHERE || s->kind == RDSPH_SHAPE_SHELL)
        return 1;
    if (s->kind == RDSPH_SHAPE_CYLINDER && dim == 3 && s->axis == 2)
        return 2;
    return 0;
}

/* The axis a profile of this geometry is drawn along: "r" (2D, about a
 * common centre of every disk and annulus), "rs" (3D spheres and shells),
 * "rc" (3D cylinders along z), else the axis of a fixed-value face (z, y,
 * x in that order of preference), else z in 3D and x in 2D. */
const char *rdsph_output_natural_axis(const rdsph_case *c, double centre[3])
{
    int kind = -1, n = 0;
    const rdsph_shape *list[RDSPH_MAXRES + 64];
    for (int g = 0; g < c->ngeo && n < 64; g++)
        list[n++] = &c->geo[g];
    for (int r = 0; r < c->nres; r++)
        if (c->res[r].shape.kind != RDSPH_SHAPE_ALL)
            list[n++] = &c->res[r].shape;
    for (int i = 0; i < n && kind != 0; i++) {
        const int k = round_kind(list[i], c->dim);
        const int nc = k == 2 ? 2 : c->dim;
        int same = 1;
        for (int a = 0; a < nc && i > 0; a++)
            same &= fabs(list[i]->c[a] - centre[a]) <= 1e-9 * (1 + fabs(centre[a]));
        if (k == 0 || (kind > 0 && (k != kind || !same)))
            kind = 0;
        else {
            kind = k;
            if (i == 0)
                for (int a = 0; a < 3; a++)
                    centre[a] = a < nc ? list[i]->c[a] : 0.5 * (c->lo[a] + c->hi[a]);
        }
    }
    if (kind > 0)
        return c->dim == 2 ? "r" : kind == 1 ? "rs" : "rc";
    for (int a = 0; a < 3; a++)
        centre[a] = a < c->dim ? 0.5 * (c->lo[a] + c->hi[a]) : 0;
    static const char *const names[] = {"x", "y", "z"};
    for (int a = c->dim - 1; a >= 0; a--)
        if (c->face[2 * a].kind == RDSPH_FACE_FIXED || c->face[2 * a + 1].kind == RDSPH_FACE_FIXED)
            return names[a];
    return c->dim == 3 ? "z" : "x";
}

static int param(const rdsph_interface *f, const char *name, double *v)
{
    const rdsph_model *m = &f->plugin->model;
    for (int q = 0; q < m->nparams; q++)
        if (strcmp(m->params[q].name, name) == 0) {
            *v = f->params[q];
            return 0;
        }
    return -1;
}

static int ref_fail(rdsph_err *err, const rdsph_case *c, const char *what)
{
    return rdsph_err_at(
        err, RDSPH_EINPUT, c->file, c->ref_line, c->ref_col,
        "output.reference: %s does not apply: %s (allowed: none, "
        "hollow-cylinder, langmuir-kinetics; docs/output-format.md)",
        c->reference == RDSPH_REF_CYLINDER ? "hollow-cylinder" : "langmuir-kinetics", what);
}

/* The hollow cylinder's parameters from the case, or an error saying which
 * assumption it breaks: 2D, one species, C = 0 at t = 0, one disk a of
 * solid, a reservoir holding C0 outside a circle b > a about the same
 * centre, one interface whose model is noflux, neumann or robin (or none:
 * the species insoluble in the disk, an impermeable wall). */
static int cylinder_params(const rdsph_case *c, double p[9], rdsph_err *err)
{
    if (c->dim != 2 || c->nsp != 1 || c->nif > 1 || c->ngeo != 1 || c->nres != 1)
        return ref_fail(err, c,
                        "it needs a 2D case with one species, one disk, at most one interface "
                        "and one reservoir");
    const rdsph_shape *d = &c->geo[0], *o = &c->res[0].shape;
    if (d->kind != RDSPH_SHAPE_SPHERE || d->invert || o->kind != RDSPH_SHAPE_SPHERE || !o->invert ||
        o->r0 <= d->r0 || hypot(o->c[0] - d->c[0], o->c[1] - d->c[1]) > 1e-12)
        return ref_fail(err, c,
                        "it needs a disk r < a and a reservoir outside a circle r >= b > a "
                        "about the same centre");
    const rdsph_species *sp = &c->sp[0];
    if (sp->C0expr || sp->nreg || sp->C0[0] != 0 || !c->res[0].has[0])
        return ref_fail(err, c, "it needs C = 0 at t = 0 and C held by the reservoir");
    const rdsph_interface *f = &c->ifc[0];
    const char *model = c->nif ? f->plugin->model.name : "noflux"; /* none: impermeable */
    double K = 0, Ceq = 0, q0 = 0;
    if (strcmp(model, "robin") == 0) {
        if (param(f, "K", &K) || param(f, "Ceq", &Ceq))
            return ref_fail(err, c, "the robin model has no K and Ceq");
    } else if (strcmp(model, "neumann") == 0) {
        if (param(f, "q0", &q0))
            return ref_fail(err, c, "the neumann model has no q0");
    } else if (strcmp(model, "noflux") != 0)
        return ref_fail(err, c, "its wall is noflux, neumann or robin, this one is another model");
    const double v[9] = {d->r0, o->r0, c->res[0].value[0], sp->D[0], K, Ceq, q0, d->c[0], d->c[1]};
    memcpy(p, v, sizeof v);
    return 0;
}

/* Langmuir kinetics at a held bulk: every species held by a reservoir
 * covering everything, one interface of langmuir or competitive_langmuir,
 * Gamma = 0 at t = 0. */
static int kinetics_params(const rdsph_case *c, rdsph_err *err)
{
    if (c->nif != 1 || c->nres != 1 || c->res[0].shape.kind != RDSPH_SHAPE_ALL ||
        c->res[0].shape.invert)
        return ref_fail(err, c, "it needs one interface and one reservoir holding all the bulk");
    for (int sp = 0; sp < c->nsp; sp++)
        if (!c->res[0].has[sp] || c->sp[sp].G0[0] != 0 || c->sp[sp].G0expr[0])
            return ref_fail(err, c, "it needs every species held and Gamma = 0 at t = 0");
    const char *model = c->ifc[0].plugin->model.name;
    if (strcmp(model, "langmuir") && strcmp(model, "competitive_langmuir"))
        return ref_fail(err, c,
                        "its model is langmuir or competitive_langmuir, this one is another");
    return 0;
}

int rdsph_output_reference_check(const rdsph_case *c, rdsph_err *err)
{
    double p[9];
    if (c->reference == RDSPH_REF_CYLINDER)
        return cylinder_params(c, p, err);
    if (c->reference == RDSPH_REF_KINETICS)
        return kinetics_params(c, err);
    return 0;
}

int rdsph_output_describe(hid_t fid, const rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    int rc = 0;
    const char *names[RDSPH_MAXSP > RDSPH_MAXPH ? RDSPH_MAXSP : RDSPH_MAXPH];
    for (int p = 0; p < c->nph; p++)
        names[p] = c->phase[p];
    rc |= rdsph_h5_attr_strs(fid, "phases", names, c->nph);
    for (int sp = 0; sp < c->nsp; sp++)
        names[sp] = c->sp[sp].name;
    rc |= rdsph_h5_attr_strs(fid, "species", names, c->nsp);
    double centre[3];
    const char *axis = rdsph_output_natural_axis(c, centre);
    rdsph_h5_attr_str(fid, "natural_axis", axis);
    rc |= rdsph_h5_attr_vec(fid, "natural_axis_centre", H5T_NATIVE_DOUBLE, 3, centre);
    rc |= rdsph_h5_attr_vec(fid, "n", H5T_NATIVE_INT, 3, c->n);
    rc |= rdsph_h5_attr_vec(fid, "domain_min", H5T_NATIVE_DOUBLE, 3, c->lo);
    rc |= rdsph_h5_attr_vec(fid, "domain_max", H5T_NATIVE_DOUBLE, 3, c->hi);
    rdsph_h5_attr_num(fid, "dt", s->dt);
    rdsph_h5_attr_str(fid, "dt_limit", s->dt_limit ? s->dt_limit : "");
    rdsph_h5_attr_num(fid, "t_end", c->t_end);
    char path[512];
    for (int sp = 0; sp < c->nsp; sp++) {
        snprintf(path, sizeof path, "species/%s", c->sp[sp].name);
        hid_t g = H5Gopen2(fid, path, H5P_DEFAULT);
        if (g < 0)
            return -1;
        rdsph_h5_attr_int(g, "index", sp);
        rc |= rdsph_h5_attr_vec(g, "diffusivity", H5T_NATIVE_DOUBLE, (hsize_t)c->nph, c->sp[sp].D);
        rc |= rdsph_h5_attr_vec(g, "surface_diffusivity", H5T_NATIVE_DOUBLE,
                                (hsize_t)(c->nif ? c->nif : 0), c->sp[sp].Ds);
        H5Gclose(g);
    }
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    for (int k = 0; k < c->nif; k++) {
        const rdsph_interface *f = &c->ifc[k];
        const rdsph_model *m = &f->plugin->model;
        snprintf(path, sizeof path, "interfaces/%s", f->name);
        hid_t g = H5Gcreate2(fid, path, lcpl, H5P_DEFAULT, H5P_DEFAULT);
        if (g < 0) {
            rc = -1;
            continue;
        }
        rdsph_h5_attr_int(g, "index", k);
        rdsph_h5_attr_str(g, "model", m->name);
        rdsph_h5_attr_str(g, "model_version", m->version ? m->version : "");
        rdsph_h5_attr_str(g, "plugin", f->plugin->path);
        rc |= rdsph_h5_attr_vec(g, "phases", H5T_NATIVE_INT, 2, f->ph);
        const char *pn[2] = {c->phase[f->ph[0]], c->phase[f->ph[1]]};
        rc |= rdsph_h5_attr_strs(g, "phase_names", pn, 2);
        const char *sl[RDSPH_MODEL_MAX_SLOTS], *ss[RDSPH_MODEL_MAX_SLOTS];
        const char *pnames[RDSPH_MODEL_MAX_PARAMS];
        for (int a = 0; a < m->nslots; a++)
            sl[a] = m->slots[a].name, ss[a] = c->sp[f->slot_species[a]].name;
        rc |= rdsph_h5_attr_strs(g, "slots", sl, m->nslots);
        rc |= rdsph_h5_attr_strs(g, "slot_species", ss, m->nslots);
        for (int q = 0; q < m->nparams; q++)
            pnames[q] = m->params[q].name;
        if (m->nparams) {
            rc |= rdsph_h5_attr_strs(g, "parameter_names", pnames, m->nparams);
            rc |= rdsph_h5_attr_vec(g, "parameters", H5T_NATIVE_DOUBLE, (hsize_t)m->nparams,
                                    f->params);
        }
        H5Gclose(g);
    }
    if (c->reference != RDSPH_REF_NONE) {
        hid_t g = H5Gcreate2(fid, "reference", lcpl, H5P_DEFAULT, H5P_DEFAULT);
        if (g < 0)
            rc = -1;
        else {
            if (c->reference == RDSPH_REF_CYLINDER) {
                double p[9];
                rdsph_err e;
                if (cylinder_params(c, p, &e) == 0) {
                    static const char *const pn[] = {"a", "b", "C0", "D", "K", "Ceq", "q0"};
                    for (int i = 0; i < 7; i++)
                        rdsph_h5_attr_num(g, pn[i], p[i]);
                    rc |= rdsph_h5_attr_vec(g, "centre", H5T_NATIVE_DOUBLE, 2, p + 7);
                }
                rdsph_h5_attr_str(g, "kind", "hollow-cylinder");
                rdsph_h5_attr_str(g, "what",
                                  "C(r, t) of diffusion in a < r < b, C(b) = C0, C(r, 0) = 0, "
                                  "D dC/dr = K (C - Ceq) + q0 at r = a (Carslaw & Jaeger); "
                                  "steps/N/reference/C/SPECIES at every particle, NaN outside");
            } else {
                rdsph_h5_attr_str(g, "kind", "langmuir-kinetics");
                rdsph_h5_attr_str(g, "what",
                                  "the interface-mean Gamma of each species at the held bulk "
                                  "concentrations (ODE, GSL rk8pd, rtol 1e-12): attribute "
                                  "steps/N/reference/G_mean, in species order");
            }
            H5Gclose(g);
        }
    }
    H5Pclose(lcpl);
    return rc;
}

struct rdsph_refcache {
    double p[9];
    rdsph_cylinder_ref ref;
    int ready;
    double *r;     /* radius of each particle */
    size_t *order; /* particles by radius */
};

static const double *sort_r; /* qsort has no context argument in C11 */

static int by_r(const void *a, const void *b)
{
    const double x = sort_r[*(const size_t *)a], y = sort_r[*(const size_t *)b];
    return x < y ? -1 : x > y;
}

void rdsph_output_reference_free(rdsph_output *o)
{
    rdsph_refcache *q = o->refc;
    if (!q)
        return;
    if (q->ready)
        rdsph_cylinder_ref_fini(&q->ref);
    free(q->r);
    free(q->order);
    free(q);
    o->refc = NULL;
}

/* The reference at output group g (time t). */
int rdsph_output_reference_step(hid_t g, rdsph_output *o, const rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    const double t = s->st.t;
    if (c->reference == RDSPH_REF_CYLINDER) {
        rdsph_refcache *q = o->refc;
        if (!q) { /* once per output file: the series and the particles by radius */
            double p[9];
            rdsph_err e;
            q = o->refc = calloc(1, sizeof *q);
            if (!q || cylinder_params(c, p, &e))
                return -1;
            memcpy(q->p, p, sizeof p);
            q->r = malloc(sizeof(double) * o->nint);
            q->order = malloc(sizeof(size_t) * o->nint);
            if (!q->r || !q->order ||
                rdsph_cylinder_ref_init(&q->ref, p[0], p[1], p[2], p[3], p[4], p[5], p[6], 400))
                return -1;
            q->ready = 1;
            const rdsph_lattice *L = &s->sc.L;
            for (size_t i = o->q0; i < o->q1; i++) { /* this rank's particles */
                double x[3];
                rdsph_lat_pos(L, (size_t)o->lat[i], x);
                q->r[i] = hypot(x[0] - p[7], x[1] - p[8]);
                q->order[i - o->q0] = i;
            }
            sort_r = q->r;
            qsort(q->order, o->q1 - o->q0, sizeof *q->order, by_r);
        }
        /* one series evaluation per distinct radius (a lattice repeats
         * each radius up to eight times) */
        double last_r = -1, last_v = 0;
        for (size_t k = 0; k < o->q1 - o->q0; k++) {
            const size_t i = q->order[k];
            const double r = q->r[i];
            if (r < q->p[0] || r > q->p[1])
                o->buf[i] = NAN;
            else {
                if (r != last_r)
                    last_v = t > 0 ? rdsph_cylinder_ref_eval(&q->ref, r, t) : 0, last_r = r;
                o->buf[i] = last_v;
            }
        }
        char name[256];
        snprintf(name, sizeof name, "reference/C/%s", c->sp[0].name);
        return rdsph_h5_field(g, name, o->buf, o->nint, rdsph_output_units('C', c->dim), c->zlevel);
    }
    if (c->reference == RDSPH_REF_KINETICS) {
        const rdsph_interface *f = &c->ifc[0];
        double G[RDSPH_MAXSP] = {0}, held[RDSPH_MAXSP];
        for (int sp = 0; sp < c->nsp; sp++)
            held[sp] = c->res[0].value[sp];
        if (strcmp(f->plugin->model.name, "langmuir") == 0) {
            double k1 = 1, k2 = 1, gmax = 1;
            param(f, "k1", &k1), param(f, "k2", &k2), param(f, "Gmax", &gmax);
            const int sp = f->slot_species[0];
            const double lam = k1 * held[sp] + k2;
            G[sp] = lam > 0 ? k1 * held[sp] * gmax / lam * -expm1(-lam * t) : 0;
        } else {
            double k[4] = {1, 1, 1, 1}, no = 2, nc = 3, g2[2];
            param(f, "k1_oxy", &k[0]), param(f, "k2_oxy", &k[1]);
            param(f, "k1_chr", &k[2]), param(f, "k2_chr", &k[3]);
            param(f, "n_oxy", &no), param(f, "n_chr", &nc);
            const int so = f->slot_species[0], sc = f->slot_species[1];
            if (rdsph_ref_competitive(k, (int)no, (int)nc, held[so], held[sc], t, g2))
                return -1;
            G[so] = g2[0], G[sc] = g2[1];
        }
        hid_t sub = H5Gcreate2(g, "reference", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (sub < 0)
            return -1;
        const int rc = rdsph_h5_attr_vec(sub, "G_mean", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, G);
        rdsph_h5_attr_str(sub, "units", rdsph_output_units('G', c->dim));
        H5Gclose(sub);
        return rc;
    }
    return 0;
}
