/* series.c — the time series of an output (/series): a row of scalars
 * every output.series_every of time (every step with 0), independent of
 * the field outputs: per species the bulk and surface mass and the inflow;
 * per interface and slot the surface mass and what the ledger books there
 * (uptake, release, the surface's gain, what was converted); and the
 * inflow through each source of held values (a fixed face, a flux face, a
 * reservoir).  The booked inflow of a species is exact; each source's
 * share is its flux (eq. 12's pair fluxes out of its held particles, or a
 * flux face's given flux) integrated by the trapezoidal rule between
 * rows, and what that leaves of the booked inflow is spread over the
 * sources in proportion to what each carried, so the shares sum to the
 * booked inflow exactly (with one source the share is the booking).  Rows are recorded between
 * steps without synchronising multirate effects (the totals it records do not depend on them) and
 * written at each output; a restart keeps the rows up to its time.  docs/output-format.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../effects/bulk_diffusion.h"
#include "../effects/effect.h"
#include "output_impl.h"

extern const char *const rdsph_case_face_names[6];

/* the sources of species sp: faces 0..5 (fixed or flux) then reservoirs */
static int source_has(const rdsph_case *c, int src, int sp)
{
    if (src < 6)
        return src < 2 * c->dim &&
               (c->face[src].kind == RDSPH_FACE_FIXED || c->face[src].kind == RDSPH_FACE_FLUX) &&
               c->face[src].has[sp];
    return c->res[src - 6].has[sp];
}

static int nsources(const rdsph_case *c)
{
    return 6 + c->nres;
}

int rdsph_series_init(rdsph_series *q, const rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    memset(q, 0, sizeof *q);
    q->every = c->series_every;
    q->next = s->st.t;
    char(*nm)[RDSPH_LEDGER_NAME] = malloc(sizeof *nm * RDSPH_SERIES_MAX);
    double *v = malloc(sizeof(double) * RDSPH_LEDGER_MAX);
    char(*led)[RDSPH_LEDGER_NAME] = malloc(sizeof *led * RDSPH_LEDGER_MAX);
    if (!nm || !v || !led) {
        free(nm), free(v), free(led);
        return -1;
    }
    int n = 0;
#define NAME(...) snprintf(nm[n++], RDSPH_LEDGER_NAME, __VA_ARGS__)
    NAME("time"), NAME("step");
    for (int sp = 0; sp < c->nsp; sp++)
        NAME("bulk:%s", c->sp[sp].name), NAME("surface:%s", c->sp[sp].name),
            NAME("inflow:%s", c->sp[sp].name);
    for (int k = 0; k < c->nif; k++)
        for (int a = 0; a < c->ifc[k].plugin->model.nslots && s->sc.band[k]; a++)
            NAME("surface:%s:%s", c->ifc[k].name, c->sp[c->ifc[k].slot_species[a]].name);
    q->nled = rdsph_sim_ledger(s, led, v, RDSPH_LEDGER_MAX);
    for (int j = 0; j < q->nled && n < RDSPH_SERIES_MAX; j++)
        snprintf(nm[n++], RDSPH_LEDGER_NAME, "%s", led[j]);
    for (int src = 0; src < nsources(c); src++)
        for (int sp = 0; sp < c->nsp && n < RDSPH_SERIES_MAX; sp++)
            if (source_has(c, src, sp))
                NAME("inflow:%s:%s", src < 6 ? rdsph_case_face_names[src] : c->res[src - 6].name,
                     c->sp[sp].name);
#undef NAME
    free(v), free(led);
    q->name = nm, q->ncol = n;
    return 0;
}

void rdsph_series_fini(rdsph_series *q)
{
    for (int sp = 0; sp < RDSPH_MAXSP; sp++)
        free(q->pi[sp]), free(q->pj[sp]), free(q->pc[sp]), free(q->ps[sp]);
    free(q->name), free(q->rows);
    memset(q, 0, sizeof *q);
}

/* the instantaneous flux (mass per time) out of the held particles of
 * each source into the rest (eq. 12's pair fluxes 2 V^2 D_ij lap_ij
 * (C_i - C_j), the harmonic D_ij, without the wall corrections), and the
 * flux faces' given fluxes */
/* the pairs of a held particle of species sp and a free one, with eq.
 * (12)'s coefficient 2 V^2 D_ij lap_ij (once per run: the geometry and the
 * diffusivities do not change) */
static void build_pairs(rdsph_series *q, const rdsph_sim *s, int sp)
{
    const rdsph_scene *sc = &s->sc;
    const rdsph_lattice *L = &sc->L;
    const double *D = sc->D[sp];
    size_t cap = 0, n = 0;
    q->built[sp] = 1;
    for (size_t h = 0; h < sc->nfix[sp]; h++) {
        const long i = sc->fix[sp][h];
        const int src = sc->fixsrc[sp][h] >= 0 ? 6 + sc->fixsrc[sp][h] : -1 - sc->fixsrc[sp][h];
        if (!rdsph_par_owns(L, i) && rdsph_lat_interior(L, (size_t)i))
            continue;
        for (int k = 0; k < L->st.n; k++) {
            const long j = i + L->st.off[k];
            if (j < 0 || (size_t)j >= L->np || !rdsph_lat_interior(L, (size_t)j) || !(D[j] > 0) ||
                (sc->held[sp] && sc->held[sp][j]))
                continue;
            if (n == cap) {
                cap = cap ? 2 * cap : 1024;
                if (rdsph_grow(&q->pi[sp], cap, sizeof(long)) ||
                    rdsph_grow(&q->pj[sp], cap, sizeof(long)) ||
                    rdsph_grow(&q->pc[sp], cap, sizeof(double)) ||
                    rdsph_grow(&q->ps[sp], cap, sizeof(int))) {
                    q->npairs[sp] = 0;
                    return; /* (out of memory: the split falls back to equal shares) */
                }
            }
            q->pi[sp][n] = i, q->pj[sp][n] = j, q->ps[sp][n] = src;
            q->pc[sp][n] = 2 * L->V * L->V * L->st.lap[k] * 2 * D[i] * D[j] / (D[i] + D[j]);
            n++;
        }
    }
    q->npairs[sp] = n;
}

static void source_fluxes(rdsph_series *q, const rdsph_sim *s, int sp, double *F)
{
    const rdsph_case *c = s->c;
    const rdsph_scene *sc = &s->sc;
    const rdsph_lattice *L = &sc->L;
    const double *C = s->st.C[sp];
    for (int src = 0; src < nsources(c); src++)
        F[src] = 0;
    if (!q->built[sp])
        build_pairs(q, s, sp);
    for (size_t p = 0; p < q->npairs[sp]; p++)
        F[q->ps[sp][p]] += q->pc[sp][p] * (C[q->pi[sp][p]] - C[q->pj[sp][p]]);
    /* the Dirichlet corrections' flux (bulk_dirichlet.c), each entry to
     * the source of its first pair */
    for (int e = 0; e < s->plan.n; e++) {
        const rdsph_effect *ef = &s->plan.e[e];
        if (ef->type->held_flux && ef->target == sp && ef->state)
            ef->type->held_flux(ef->state, C, F);
    }
    if (rdsph_par_on(L)) {
        double all[6 + RDSPH_MAXRES];
        rdsph_par_sum(L, F, all, nsources(c));
        memcpy(F, all, sizeof(double) * (size_t)nsources(c));
    }
    for (int f = 0; f < 2 * c->dim; f++) /* a flux face: its flux, over its area */
        if (c->face[f].kind == RDSPH_FACE_FLUX && c->face[f].has[sp]) {
            double area = 1;
            for (int d = 0; d < c->dim; d++)
                if (d != f / 2)
                    area *= c->hi[d] - c->lo[d];
            F[f] = c->face[f].value[sp] * area;
        }
}

/* the row at s's time into row */
static void row_of(rdsph_series *q, const rdsph_sim *s, double *row)
{
    const rdsph_case *c = s->c;
    int n = 0;
    row[n++] = s->st.t, row[n++] = (double)s->st.step;
    for (int sp = 0; sp < c->nsp; sp++) {
        double b, m;
        rdsph_sim_mass(s, sp, &b, &m, NULL);
        row[n++] = b, row[n++] = m, row[n++] = s->inflow[sp];
    }
    for (int k = 0; k < c->nif; k++)
        for (int a = 0; a < c->ifc[k].plugin->model.nslots && s->sc.band[k]; a++)
            row[n++] = rdsph_par_psum(&s->sc.L, s->sc.band[k]->idx, (long)s->sc.band[k]->nbi,
                                      s->st.m[k][a], NULL);
    char(*led)[RDSPH_LEDGER_NAME] = malloc(sizeof *led * RDSPH_LEDGER_MAX);
    double *v = malloc(sizeof(double) * RDSPH_LEDGER_MAX);
    const int nl = led && v ? rdsph_sim_ledger(s, led, v, RDSPH_LEDGER_MAX) : 0;
    for (int j = 0; j < q->nled; j++)
        row[n++] = j < nl ? v[j] : NAN;
    free(led), free(v);
    /* the inflow since the last row, split over the sources */
    const double dt = q->started ? s->st.t - q->last_t : 0;
    for (int sp = 0; sp < c->nsp; sp++) {
        double F[6 + RDSPH_MAXRES] = {0}, dI[6 + RDSPH_MAXRES], sum = 0, mag = 0;
        int ns = 0;
        for (int src = 0; src < nsources(c); src++)
            ns += source_has(c, src, sp);
        if (ns > 1) /* (one source takes the booking itself: no fluxes needed) */
            source_fluxes(q, s, sp, F);
        ns = 0;
        for (int src = 0; src < nsources(c); src++)
            if (source_has(c, src, sp)) {
                dI[src] = q->started ? 0.5 * (F[src] + q->flux[src][sp]) * dt : 0;
                sum += dI[src], mag += fabs(dI[src]), ns++;
                q->flux[src][sp] = F[src];
            }
        const double d_in = s->inflow[sp] - q->last_inflow[sp], rest = d_in - sum;
        for (int src = 0; src < nsources(c); src++)
            if (source_has(c, src, sp))
                q->src_in[src][sp] +=
                    ns == 1 ? d_in : dI[src] + rest * (mag > 0 ? fabs(dI[src]) / mag : 1.0 / ns);
        q->last_inflow[sp] = s->inflow[sp];
    }
    q->last_t = s->st.t;
    q->started = 1;
    for (int src = 0; src < nsources(c); src++)
        for (int sp = 0; sp < c->nsp && n < q->ncol; sp++)
            if (source_has(c, src, sp))
                row[n++] = q->src_in[src][sp];
}

int rdsph_series_record(rdsph_series *q, rdsph_sim *s, int force)
{
    if (!q->ncol || (!force && s->st.t < q->next * (1 - 1e-12)))
        return 0;
    if (q->nrows == q->cap) {
        const size_t cap = q->cap ? 2 * q->cap : 64;
        double *r = realloc(q->rows, sizeof(double) * cap * (size_t)q->ncol);
        if (!r)
            return -1;
        q->rows = r, q->cap = cap;
    }
    if (q->nrows && q->rows[(q->nrows - 1) * (size_t)q->ncol] >= s->st.t)
        return 0;         /* this time is recorded */
    rdsph_sim_collect(s); /* the inflow and the ledger over the ranks */
    row_of(q, s, q->rows + q->nrows * (size_t)q->ncol);
    q->nrows++;
    if (q->every > 0)
        while (q->next <= s->st.t * (1 + 1e-12))
            q->next += q->every;
    return 0;
}

/* /series: [rows, ncol] doubles, extendible, its column names and the
 * split's state as attributes */
static hid_t series_create(rdsph_series *q, hid_t fid)
{
    hsize_t dims[2] = {0, (hsize_t)q->ncol}, maxd[2] = {H5S_UNLIMITED, (hsize_t)q->ncol};
    hsize_t chunk[2] = {64, (hsize_t)q->ncol};
    hid_t sp = H5Screate_simple(2, dims, maxd), pl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(pl, 2, chunk);
    hid_t ds = H5Dcreate2(fid, "series", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
    H5Pclose(pl), H5Sclose(sp);
    if (ds < 0)
        return -1;
    const char **names = malloc(sizeof *names * (size_t)q->ncol);
    for (int j = 0; names && j < q->ncol; j++)
        names[j] = q->name[j];
    const int rc = names ? rdsph_h5_attr_strs(ds, "columns", names, q->ncol) : -1;
    free(names);
    const double every = q->every;
    hsize_t one = 1;
    hid_t as = H5Screate_simple(1, &one, NULL);
    hid_t a = H5Acreate2(ds, "every", H5T_NATIVE_DOUBLE, as, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0)
        H5Awrite(a, H5T_NATIVE_DOUBLE, &every), H5Aclose(a);
    H5Sclose(as);
    if (rc) {
        H5Dclose(ds);
        return -1;
    }
    return ds;
}

/* the split's state (so a restart continues it exactly) */
static void state_write(const rdsph_series *q, hid_t ds)
{
    double st[2 * (6 + RDSPH_MAXRES) * RDSPH_MAXSP + RDSPH_MAXSP + 2];
    size_t n = 0;
    memcpy(st, q->flux, sizeof q->flux), n += sizeof q->flux / sizeof(double);
    memcpy(st + n, q->src_in, sizeof q->src_in), n += sizeof q->src_in / sizeof(double);
    memcpy(st + n, q->last_inflow, sizeof q->last_inflow), n += RDSPH_MAXSP;
    st[n++] = q->next;
    st[n++] = q->last_t;
    if (H5Aexists(ds, "state") > 0)
        H5Adelete(ds, "state");
    hsize_t dn = n;
    hid_t as = H5Screate_simple(1, &dn, NULL);
    hid_t a = H5Acreate2(ds, "state", H5T_NATIVE_DOUBLE, as, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0)
        H5Awrite(a, H5T_NATIVE_DOUBLE, st), H5Aclose(a);
    H5Sclose(as);
}

int rdsph_series_write(rdsph_series *q, long long fid, const rdsph_sim *s)
{
    if (!q->ncol)
        return 0;
    const int root = !rdsph_par_on(&s->sc.L) || s->sc.L.par->rank == 0;
    hid_t ds = H5Lexists(fid, "series", H5P_DEFAULT) > 0 ? H5Dopen2(fid, "series", H5P_DEFAULT)
                                                         : series_create(q, fid);
    if (ds < 0)
        return -1;
    int rc = 0;
    const hsize_t add = q->nrows - q->written;
    if (add) {
        hsize_t dims[2] = {q->nrows, (hsize_t)q->ncol}, start[2] = {q->written, 0},
                cnt[2] = {add, (hsize_t)q->ncol};
        rc = H5Dset_extent(ds, dims) < 0;
        hid_t fs = rc ? -1 : H5Dget_space(ds), ms = H5Screate_simple(2, cnt, NULL);
        if (fs >= 0 && root)
            rc |= H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0;
        else if (fs >= 0)
            H5Sselect_none(fs), H5Sselect_none(ms); /* one rank writes the rows */
        if (fs >= 0)
            rc |= H5Dwrite(ds, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT,
                           q->rows + q->written * (size_t)q->ncol) < 0;
        if (fs >= 0)
            H5Sclose(fs);
        H5Sclose(ms);
    }
    if (!rc) {
        state_write(q, ds);
        q->written = q->nrows;
    }
    H5Dclose(ds);
    return rc ? -1 : 0;
}

int rdsph_series_resume(rdsph_series *q, long long fid, double t)
{
    if (!q->ncol || H5Lexists(fid, "series", H5P_DEFAULT) <= 0)
        return 0; /* (an output of an older rdsph: the series starts here) */
    hid_t ds = H5Dopen2(fid, "series", H5P_DEFAULT), fs = ds >= 0 ? H5Dget_space(ds) : -1;
    hsize_t dims[2] = {0, 0};
    int rc = fs < 0 || H5Sget_simple_extent_ndims(fs) != 2 ||
             H5Sget_simple_extent_dims(fs, dims, NULL) < 0 || dims[1] != (hsize_t)q->ncol;
    double *rows = rc ? NULL : malloc(sizeof(double) * (dims[0] ? dims[0] : 1) * dims[1]);
    if (!rc)
        rc = !rows ||
             (dims[0] && H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows) < 0);
    size_t keep = 0;
    while (!rc && keep < dims[0] && rows[keep * dims[1]] <= t * (1 + 1e-12))
        keep++;
    double st[2 * (6 + RDSPH_MAXRES) * RDSPH_MAXSP + RDSPH_MAXSP + 2];
    if (!rc &&
        rdsph_output_attr_read(ds, "state", H5T_NATIVE_DOUBLE, sizeof st / sizeof st[0], st) == 0) {
        size_t n = 0;
        memcpy(q->flux, st, sizeof q->flux), n += sizeof q->flux / sizeof(double);
        memcpy(q->src_in, st + n, sizeof q->src_in), n += sizeof q->src_in / sizeof(double);
        memcpy(q->last_inflow, st + n, sizeof q->last_inflow), n += RDSPH_MAXSP;
        q->next = st[n], q->last_t = st[n + 1];
        q->started = keep > 0;
    }
    if (!rc && keep < dims[0]) { /* rows after the restart's time go */
        hsize_t nd[2] = {keep, dims[1]};
        rc = H5Dset_extent(ds, nd) < 0;
    }
    if (!rc) {
        free(q->rows);
        q->rows = rows, rows = NULL;
        q->nrows = q->written = keep, q->cap = dims[0] ? dims[0] : 1;
    }
    free(rows);
    if (fs >= 0)
        H5Sclose(fs);
    if (ds >= 0)
        H5Dclose(ds);
    return rc ? -1 : 0;
}
