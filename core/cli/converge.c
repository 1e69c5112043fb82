/* converge.c — `rdsph converge`: what accuracy costs for a case.  Runs the
 * case on a ladder of particle spacings, compares every level with the
 * finest on the level's own particles (the finest lattice interpolated to
 * them: tensor cubic Lagrange through the 4^d nearest fine particles, the
 * 2^d-point linear one next to walls and held particles; Gamma: the
 * area-weighted mean of the fine band particles inside the coarse
 * particle's cell), estimates the observed order and every level's error by
 * Richardson extrapolation, and predicts the spacing and run time for a
 * target error from the measured order and the measured cost scaling
 * (docs/accuracy-cost.md). */
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "../case/case.h"
#include "../io/output.h"
#include "cli.h"

#include "converge.h"

/* Capture the fields at every output after t = 0. */
static void capture(const rdsph_sim *s, void *arg)
{
    level *v = arg;
    if (s->st.t <= 0 || v->nt == MAXT)
        return;
    const rdsph_lattice *L = &s->sc.L;
    const rdsph_case *c = s->c;
    const int k = v->nt++;
    v->t[k] = s->st.t;
    for (int f = 0; f < v->nf; f++) {
        double *out = malloc(sizeof(double) * L->nint);
        const int first = v->ok[f] == NULL;
        if (first) {
            v->ok[f] = calloc(L->nint, 1);
            v->A[f] = calloc(L->nint, sizeof(double));
        }
        if (!out || !v->ok[f] || !v->A[f]) {
            free(out);
            continue;
        }
        const int sp = v->fl[f].sp;
        size_t q = 0;
        for (int z = L->g[2]; z < L->g[2] + L->n[2]; z++)
            for (int y = L->g[1]; y < L->g[1] + L->n[1]; y++)
                for (int x = L->g[0]; x < L->g[0] + L->n[0]; x++, q++) {
                    const size_t i = rdsph_lat_index(L, x, y, z);
                    if (v->fl[f].kind == 'C') {
                        out[q] = s->st.C[sp][i];
                        if (first)
                            v->ok[f][q] = c->sp[sp].soluble[L->phase[i]] &&
                                          !(s->sc.held[sp] && s->sc.held[sp][i]);
                        continue;
                    }
                    double g = 0, a = 0;
                    for (int ki = 0; ki < c->nif; ki++)
                        for (int sl = 0; s->sc.band[ki] && sl < rdsph_scene_slots(&s->sc, ki);
                             sl++) {
                            const rdsph_band *b = s->sc.band[ki];
                            const int e = b->map[i];
                            if (c->ifc[ki].slot_species[sl] != sp || e < 0)
                                continue;
                            g += s->st.G[ki][sl][e] * b->A[e], a += b->A[e];
                        }
                    out[q] = a > 0 ? g / a : 0;
                    if (first)
                        v->ok[f][q] = a > 0, v->A[f][q] = a;
                }
        v->F[k][f] = out;
    }
}

/* The hollow-cylinder reference at every output (when the output carries
 * one), read back from the level's file. */
static void read_reference(level *v, const char *path, const rdsph_case *c)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0)
        return;
    for (int k = 0; k < v->nt; k++) {
        char name[512];
        snprintf(name, sizeof name, "steps/%06d/reference/C/%s", k + 1, c->sp[0].name);
        if (H5Lexists(f, "steps", H5P_DEFAULT) <= 0 || H5Lexists(f, name, H5P_DEFAULT) <= 0)
            break;
        hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
        v->ref[k] = malloc(sizeof(double) * v->nint);
        if (d < 0 || !v->ref[k] ||
            H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v->ref[k]) < 0) {
            free(v->ref[k]);
            v->ref[k] = NULL;
        }
        if (d >= 0)
            H5Dclose(d);
    }
    H5Fclose(f);
}

/* Order p from the differences to the finest of two levels l (coarser, dl)
 * and m (dm): dl/dm = (hl/hm)^p (1 - (hf/hl)^p) / (1 - (hf/hm)^p). */
static double order_of(double dl, double dm, double hl, double hm, double hf)
{
    if (!(dl > 0 && dm > 0))
        return NAN;
    const double r = dl / dm;
    double a = 0.05, b = 12;
#define RATIO(p) (pow(hl / hm, p) * (1 - pow(hf / hl, p)) / (1 - pow(hf / hm, p)))
    if (r <= RATIO(a) || r >= RATIO(b))
        return NAN;
    for (int it = 0; it < 100; it++) {
        const double mid = 0.5 * (a + b);
        if (RATIO(mid) < r)
            a = mid;
        else
            b = mid;
    }
#undef RATIO
    return 0.5 * (a + b);
}

/* An observed order that looks asymptotic. */
static int usable(double p)
{
    return isfinite(p) && p >= 0.8 && p <= 5;
}

static void level_free(level *v)
{
    for (int k = 0; k < MAXT; k++) {
        for (int f = 0; f < MAXF; f++)
            free(v->F[k][f]);
        free(v->ref[k]);
    }
    for (int f = 0; f < MAXF; f++)
        free(v->ok[f]), free(v->A[f]);
}

static int by_dx_desc(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? 1 : x > y ? -1 : 0;
}

/* Run one level: the case at spacing dx into DIR/dx-DX.h5. */
static int run_level(level *v, const char *file, const char *const *sets, int nsets,
                     const char *dir, int threads, field *fl, int *nf, char (*want)[80], int nwant,
                     rdsph_err *err)
{
    const char *all[MAXSETS + 1];
    char dxset[64];
    snprintf(dxset, sizeof dxset, "dx=%.17g", v->dx);
    for (int i = 0; i < nsets; i++)
        all[i] = sets[i];
    all[nsets] = dxset;
    rdsph_case c;
    int rc = rdsph_case_load(&c, file, NULL, all, nsets + 1, err);
    if (rc) {
        rdsph_case_fini(&c);
        return rc;
    }
    if (*nf < 0) { /* the fields, decided at the first level */
        *nf = 0;
        for (int sp = 0; sp < c.nsp && !nwant; sp++)
            for (int g = 0; g < 2 && *nf < MAXF; g++) {
                int on = g == 0 ? c.out_C : 0;
                for (int k = 0; g == 1 && k < c.nif; k++)
                    for (int a = 0; a < c.ifc[k].plugin->model.nslots; a++)
                        on |= c.ifc[k].slot_species[a] == sp;
                if (!on)
                    continue;
                fl[*nf].kind = g ? 'G' : 'C', fl[*nf].sp = sp;
                snprintf(fl[*nf].name, sizeof fl[*nf].name, "%c:%s", g ? 'G' : 'C', c.sp[sp].name);
                (*nf)++;
            }
        for (int i = 0; i < nwant; i++) {
            const int sp = rdsph_case_species_index(&c, want[i] + 2);
            if ((want[i][0] != 'C' && want[i][0] != 'G') || want[i][1] != ':' || sp < 0) {
                rdsph_case_fini(&c);
                return rdsph_err_set(err, RDSPH_EINPUT,
                                     "--field %s: give C:SPECIES or G:SPECIES of a species of "
                                     "the case",
                                     want[i]);
            }
            fl[*nf].kind = want[i][0], fl[*nf].sp = sp;
            snprintf(fl[*nf].name, sizeof fl[*nf].name, "%s", want[i]);
            (*nf)++;
        }
    }
#ifdef _OPENMP
    if (threads || c.threads)
        omp_set_num_threads(threads ? threads : c.threads);
#endif
    rdsph_sim s;
    rdsph_plugin_guard_install();
    rc = rdsph_sim_init(&s, &c, 0, err);
    if (!rc) {
        v->fl = fl, v->nf = *nf, v->dim = c.dim, v->nint = s.sc.L.nint;
        /* particles times steps: forward Euler's dt ~ dx^2; RKL2's stages a
         * step ~ 1/dx at a dt its accuracy sets; SDIRK2's multigrid
         * iterations about the same at any dx */
        v->cost_pow = c.dim + (c.bulk_implicit == RDSPH_BULK_RKL2     ? 1.0
                               : c.bulk_implicit == RDSPH_BULK_SDIRK2 ? 0.0
                                                                      : 2.0);
        for (int a = 0; a < 3; a++)
            v->n[a] = c.n[a], v->lo[a] = c.lo[a];
        char out[1200];
        snprintf(out, sizeof out, "%s/dx-%g.h5", dir, v->dx);
        rdsph_run_stats st;
        rc = rdsph_run_loop(&s, &c, out, 0, 1, &st, capture, v);
        v->wall = st.wall, v->steps = s.st.step;
        if (!rc && c.reference == RDSPH_REF_CYLINDER && *nf > 0)
            read_reference(v, out, &c);
    }
    rdsph_sim_fini(&s);
    rdsph_case_fini(&c);
    return rc;
}

static const rdsph_cli_opt converge_opts[] = {
    {"dx", 'd', 0, "LIST", "the spacings, e.g. 0.1,0.05,0.025 (at least three;\nor --levels)"},
    {"levels", 'l', 0, "N", "N halving levels (3..8) about the case's dx"},
    {"field", 'f', 0, "F", "C:SPECIES or G:SPECIES (default: every field);\nrepeatable"},
    {"target", 'T', 0, "ERR[%]",
     "predict dx and run time for this error (in the\nfield's units, or ERR% of its range)"},
    {"csv", 'c', 0, "FILE", "the CSV (default DIR/converge.csv)"},
    {"output", 'o', 1, "DIR", "outputs of the levels, CSV, picture (default\nCASE-converge)"},
    {"set", 's', 0, "KEY=VALUE", "override a case value first (as for run)"},
    {"threads", 't', 0, "N", "OpenMP threads, as for run"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_converge_cmd = {
    "converge",
    "what accuracy costs: the case on a ladder of dx",
    "CASE.yaml",
    "Runs the case at every spacing of the ladder (default: three levels,\n"
    "halving dx, the case's dx in the middle), compares each level with the\n"
    "finest on its own particles (the finest interpolated to them: cubic\n"
    "Lagrange, linear next to walls; Gamma: the area-weighted mean of the\n"
    "fine band in the coarse particle's cell), and estimates per field and\n"
    "output time the observed order and the error of every level by\n"
    "Richardson extrapolation (RMS over the particles that evolve; held\n"
    "particles and reservoirs excluded).  Prints a table, writes CSV rows\n"
    "dx,time,particles,steps,wall_s,error_estimate,observed_order,field,...\n"
    "and draws error against wall time.  Says when the ladder is not in the\n"
    "asymptotic range.  With an output.reference the true error is printed\n"
    "beside the estimate.\n",
    converge_opts,
    NULL,
    rdsph_cli_converge};

typedef struct converge_run {
    /* the options */
    const char *file, *dir, *csvname, *sets[MAXSETS];
    double dxs[MAXLEV], target;
    int ndx, levels, nsets, threads, nwant, target_pct;
    char want[MAXF][80], defdir[1100];
    /* the ladder: ndx levels, the finest lev[L]; nf fields at nt times,
     * each one's range over the finest level */
    level *lev;
    field fl[MAXF];
    int nf, nt, L, disagree;
    double range[MAXT][MAXF];
} converge_run;

static int converge_parse(int argc, char **argv, converge_run *o)
{
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_converge_cmd, argc + 1, argv - 1)) != -1;) {
        long n;
        switch (ch) {
        case 'd':
            if ((o->ndx = rdsph_cli_list("converge", "--dx", optarg, ',', 3, MAXLEV, o->dxs)) < 0)
                return RDSPH_EINPUT;
            break;
        case 'l':
            if (rdsph_cli_long("converge", "--levels", optarg, 3, MAXLEV, &n))
                return RDSPH_EINPUT;
            o->levels = (int)n;
            break;
        case 'f':
            if (o->nwant == MAXF) {
                return rdsph_cli_error("converge", RDSPH_EINPUT, "at most %d --field", MAXF);
            }
            snprintf(o->want[o->nwant++], sizeof o->want[0], "%s", optarg);
            break;
        case 'T': {
            char buf[64];
            snprintf(buf, sizeof buf, "%s", optarg);
            size_t l = strlen(buf);
            if (l && buf[l - 1] == '%')
                buf[l - 1] = 0, o->target_pct = 1;
            if (rdsph_cli_double("converge", "--target", buf, 1e-300, 1e300, &o->target))
                return RDSPH_EINPUT;
            break;
        }
        case 'c':
            o->csvname = optarg;
            break;
        case 'o':
            o->dir = optarg;
            break;
        case 's':
            if (o->nsets == MAXSETS) {
                return rdsph_cli_error("converge", RDSPH_EINPUT, "at most %d --set", MAXSETS);
            }
            o->sets[o->nsets++] = optarg;
            break;
        case 't':
            if (rdsph_cli_long("converge", "--threads", optarg, 1, 1024, &n))
                return RDSPH_EINPUT;
            o->threads = (int)n;
            break;
        default:
            return RDSPH_EINPUT;
        }
    }
    if (optind < argc + 1)
        o->file = argv[optind - 1];
    if (!o->file || optind + 1 < argc + 1) {
        return rdsph_cli_error("converge", RDSPH_EINPUT,
                               "give one case file: rdsph converge CASE.yaml");
    }
    if (rdsph_cli_file("converge", "case file", o->file))
        return RDSPH_EINPUT;
    return 0;
}

/* The spacings (the case's dx in the middle unless given), distinct, and
 * the output directory. */
static int converge_ladder(converge_run *o)
{
    rdsph_err err;
    rdsph_case c0;
    int rc = rdsph_case_load(&c0, o->file, NULL, o->sets, o->nsets, &err);
    if (rc) {
        rdsph_err_print(&err);
        rdsph_case_fini(&c0);
        return rc;
    }
    const double dx0 = c0.dx;
    rdsph_case_fini(&c0);
    if (o->ndx == 0) { /* halving, the case's dx in the middle */
        o->ndx = o->levels;
        for (int i = 0; i < o->ndx; i++)
            o->dxs[i] = dx0 * pow(2.0, (double)((o->ndx - 1) / 2 - i));
    }
    qsort(o->dxs, (size_t)o->ndx, sizeof *o->dxs, by_dx_desc);
    for (int i = 1; i < o->ndx; i++)
        if (!(o->dxs[i] < o->dxs[i - 1] * (1 - 1e-9))) {
            return rdsph_cli_error("converge", RDSPH_EINPUT,
                                   "--dx needs distinct spacings, got %g twice", o->dxs[i]);
        }
    if ((rc = rdsph_converge_pin_scheme(o->file, o->sets, &o->nsets, o->dxs[o->ndx - 1])))
        return rc;
    if (!o->dir) {
        const char *base = strrchr(o->file, '/');
        base = base ? base + 1 : o->file;
        snprintf(o->defdir, sizeof o->defdir, "%.*s-converge", (int)strcspn(base, "."), base);
        o->dir = o->defdir;
    }
    if (mkdir(o->dir, 0755) && errno != EEXIST) {
        return rdsph_cli_error("converge", RDSPH_EFAIL, "cannot create %s: %s", o->dir,
                               strerror(errno));
    }
    return 0;
}

/* Every level run; the same outputs from each. */
static int converge_levels(converge_run *o)
{
    level *lev = o->lev;
    rdsph_err err;
    int rc = 0;
    for (int l = 0; l < o->ndx && !rc; l++) {
        lev[l].dx = o->dxs[l];
        fprintf(stderr, "rdsph converge: level %d of %d, dx = %g ...", l + 1, o->ndx, o->dxs[l]);
        rdsph_err_set(&err, RDSPH_OK, "%s", "");
        rc = run_level(&lev[l], o->file, o->sets, o->nsets, o->dir, o->threads, o->fl, &o->nf,
                       o->want, o->nwant, &err);
        if (rc) { /* err's when it was set there; the run's own it printed */
            fputc('\n', stderr);
            if (err.code != RDSPH_OK)
                rdsph_err_print(&err);
        } else
            fprintf(stderr, " %zu particles, %ld steps, %.2f s\n", lev[l].nint, lev[l].steps,
                    lev[l].wall);
    }
    const int L = o->ndx - 1; /* the finest */
    for (int l = 0; l < o->ndx && !rc; l++)
        if (lev[l].nt != lev[L].nt || lev[l].nt == 0) {
            rc = rdsph_cli_error("converge", RDSPH_EFAIL, "the levels wrote different outputs");
        }
    o->L = L, o->nt = lev[L].nt;
    return rc;
}

/* Each field's range over the finest level; each level's RMS difference
 * from the finest on its own particles, and the true errors where a
 * reference exists. */
static void converge_differences(converge_run *o)
{
    level *lev = o->lev;
    const int L = o->L, nt = o->nt, nf = o->nf;
    const field *fl = o->fl;
    double(*range)[MAXF] = o->range;
    for (int k = 0; k < nt; k++)
        for (int f = 0; f < nf; f++) { /* the field's range over the finest level */
            double lo = HUGE_VAL, hi = -HUGE_VAL;
            for (size_t q = 0; q < lev[L].nint; q++)
                if (lev[L].ok[f][q] && lev[L].F[k][f])
                    lo = fmin(lo, lev[L].F[k][f][q]), hi = fmax(hi, lev[L].F[k][f][q]);
            const double mag = fmax(fabs(lo), fabs(hi));
            range[k][f] = hi - lo > 1e-6 * mag ? hi - lo : mag > 0 ? mag : 1;
        }
    /* differences to the finest, on each level's particles */
    for (int l = 0; l < L; l++)
        for (int f = 0; f < nf; f++) {
            interp I;
            if (rdsph_converge_interp_build(&I, &lev[l], &lev[L], f)) {
                rdsph_converge_interp_free(&I);
                continue;
            }
            for (int k = 0; k < nt; k++) {
                double s2 = 0, t2 = 0;
                size_t nref = 0;
                for (size_t r = 0; r < I.n; r++) {
                    double v = 0;
                    for (size_t e = I.row[r]; e < I.row[r + 1]; e++)
                        v += I.w[e] * lev[L].F[k][f][I.col[e]];
                    const size_t q = I.pt[r];
                    const double d = lev[l].F[k][f][q] - v;
                    s2 += d * d;
                    const double *ref = lev[l].ref[k];
                    if (ref && fl[f].kind == 'C' && fl[f].sp == 0 && isfinite(ref[q])) {
                        const double e = lev[l].F[k][f][q] - ref[q];
                        t2 += e * e, nref++;
                    }
                }
                lev[l].d[k][f] = I.n ? sqrt(s2 / (double)I.n) : NAN;
                lev[l].truth[k][f] = nref ? sqrt(t2 / (double)nref) : NAN;
            }
            rdsph_converge_interp_free(&I);
        }
    /* true errors of the finest, where a reference exists */
    for (int k = 0; k < nt; k++)
        for (int f = 0; f < nf; f++) {
            double t2 = 0;
            size_t nref = 0;
            const double *ref = lev[L].ref[k];
            for (size_t q = 0; ref && q < lev[L].nint; q++)
                if (lev[L].ok[f][q] && fl[f].kind == 'C' && fl[f].sp == 0 && isfinite(ref[q])) {
                    const double e = lev[L].F[k][f][q] - ref[q];
                    t2 += e * e, nref++;
                }
            lev[L].truth[k][f] = nref ? sqrt(t2 / (double)nref) : NAN;
        }
}

/* The observed orders and the Richardson estimates; whether the ladder
 * looks asymptotic (o->disagree 0). */
static void converge_orders(converge_run *o)
{
    level *lev = o->lev;
    const int L = o->L, nt = o->nt, nf = o->nf;
    double(*range)[MAXF] = o->range;
    const double hf = lev[L].dx;
    int disagree = 0;
    /* orders and Richardson estimates */
    for (int k = 0; k < nt; k++)
        for (int f = 0; f < nf; f++) {
            for (int l = 0; l < L; l++) {
                const int m = l + 1 < L ? l + 1 : l - 1; /* the neighbour pair */
                const int a = l < m ? l : m, b = l < m ? m : l;
                const double p = m >= 0 && m < L ? order_of(lev[a].d[k][f], lev[b].d[k][f],
                                                            lev[a].dx, lev[b].dx, hf)
                                                 : NAN;
                lev[l].p[k][f] = p;
                /* the order the estimate uses: the observed one within
                 * [1.4, 4].  On a short ladder an order below 1.4 is as
                 * often a finest level better than the trend as a true
                 * first-order error; with 1.4 the estimate is within a
                 * factor 1.6 of the truth for any true order >= 1 (and for
                 * an exact finest level) — docs/accuracy-cost.md */
                const double pu = isfinite(p) ? fmin(fmax(p, 1.4), 4) : 1.4;
                lev[l].pu[k][f] = pu;
                lev[l].e[k][f] = lev[l].d[k][f] / (1 - pow(hf / lev[l].dx, pu));
            }
            const double p = lev[L - 1].p[k][f], pu = lev[L - 1].pu[k][f];
            lev[L].p[k][f] = p, lev[L].pu[k][f] = pu;
            lev[L].e[k][f] = lev[L - 1].e[k][f] * pow(hf / lev[L - 1].dx, pu);
            for (int l = 0; l + 1 < L; l++) /* orders of successive pairs */
                if (l + 2 < L && isfinite(lev[l].p[k][f]) && isfinite(lev[l + 1].p[k][f]) &&
                    fabs(lev[l].p[k][f] - lev[l + 1].p[k][f]) >
                        0.25 * fmax(lev[l].p[k][f], lev[l + 1].p[k][f]))
                    disagree = 1;
            if (!usable(p) && lev[L - 1].d[k][f] > 1e-12 * range[k][f])
                disagree = 1;
            for (int k2 = 0; k2 < k; k2++) /* the same field at another time */
                if (usable(p) && usable(lev[L - 1].p[k2][f]) &&
                    fabs(p - lev[L - 1].p[k2][f]) > 0.5 * fmax(p, lev[L - 1].p[k2][f]))
                    disagree = 1;
        }
    o->disagree = disagree;
}

static void converge_table(const converge_run *o)
{
    const level *lev = o->lev;
    const int L = o->L, nt = o->nt, nf = o->nf, disagree = o->disagree;
    const field *fl = o->fl;
    const double(*range)[MAXF] = o->range;
    const double hf = lev[L].dx;
    /* the table */
    printf("rdsph converge: %s, %d levels, errors estimated against dx = %g (Richardson)\n",
           o->file, o->ndx, hf);
    for (int f = 0; f < nf; f++)
        for (int k = 0; k < nt; k++) {
            printf("\n%s at t = %g (range %.4g):\n", fl[f].name, lev[L].t[k], range[k][f]);
            printf("  %-10s %10s %8s %9s %13s %9s %7s %6s%s\n", "dx", "particles", "steps",
                   "wall s", "error est.", "% range", "order", "used",
                   lev[0].ref[k] ? "   true error" : "");
            for (int l = 0; l <= L; l++) {
                printf("  %-10g %10zu %8ld %9.2f %13.4g %9.4f %7.2f %6.2f", lev[l].dx, lev[l].nint,
                       lev[l].steps, lev[l].wall, lev[l].e[k][f],
                       100 * lev[l].e[k][f] / range[k][f], lev[l].p[k][f], lev[l].pu[k][f]);
                if (lev[0].ref[k])
                    printf("   %.4g", lev[l].truth[k][f]);
                printf("\n");
            }
        }
    if (disagree)
        printf("\nwarning: the ladder is not in the asymptotic range: an observed order is "
               "undefined, outside [0.8, 5] or disagrees by more than 25 %% between level pairs; "
               "or orders at different times disagree by more than half; the estimates (with the "
               "order in column 'used') may be off by a factor 2 or more; add a finer level (--dx) "
               "or see docs/accuracy-cost.md\n");
}

/* The --target prediction, and the answer in a line per field. */
static void converge_predict(const converge_run *o)
{
    const level *lev = o->lev;
    const int L = o->L, nt = o->nt, nf = o->nf, disagree = o->disagree;
    const field *fl = o->fl;
    const double(*range)[MAXF] = o->range;
    const double hf = lev[L].dx;
    /* cost scaling from the two finest levels */
    const double q = log(lev[L].wall / lev[L - 1].wall) / log(lev[L - 1].dx / lev[L].dx);
    if (isfinite(o->target))
        for (int f = 0; f < nf; f++) {
            const int k = nt - 1;
            const double err = o->target_pct ? o->target / 100 * range[k][f] : o->target;
            const double p = lev[L].pu[k][f], ef = lev[L].e[k][f];
            if (!isfinite(p) || !(ef > 0)) {
                printf("target on %s: no prediction (no order measured)\n", fl[f].name);
                continue;
            }
            /* consistent with the table: between the coarsest level whose
             * estimate meets the target and the next coarser (log-log),
             * beyond the coarsest or the finest from its own estimate */
            int l = 0;
            while (l < L && !(lev[l].e[k][f] <= err))
                l++;
            double dxt;
            const char *how;
            if (l == L) /* only the finest meets it, or none does */
                dxt = hf * pow(err / ef, 1 / p), how = ef <= err ? "between the finest two levels"
                                                                 : "extrapolated beyond the finest";
            else if (l == 0)
                dxt = lev[0].dx * pow(err / lev[0].e[k][f], 1 / lev[0].pu[k][f]),
                how = "the coarsest level meets it already: extrapolated beyond it";
            else {
                const double e1 = lev[l - 1].e[k][f], e0 = lev[l].e[k][f];
                dxt = exp(log(lev[l].dx) + (log(err) - log(e0)) *
                                               (log(lev[l - 1].dx) - log(lev[l].dx)) /
                                               (log(e1) - log(e0)));
                how = "between the table's levels";
            }
            if (l == L && ef <= err && L > 0) /* the finest meets, the next coarser not */
                dxt = exp(log(hf) + (log(err) - log(ef)) * (log(lev[L - 1].dx) - log(hf)) /
                                        (log(lev[L - 1].e[k][f]) - log(ef)));
            const double tt = lev[L].wall * pow(hf / dxt, isfinite(q) ? q : lev[L].cost_pow);
            printf("target %.4g%s on %s at t = %g: dx = %.4g (%s), about %.3g s "
                   "(cost ~ dx^-%.2f measured; %.2f s at dx = %g)\n",
                   o->target, o->target_pct ? " %" : "", fl[f].name, lev[L].t[k], dxt, how, tt,
                   isfinite(q) ? q : lev[L].cost_pow, lev[L].wall, hf);
        }
    /* the answer in a line per field: the finest level's error, its
     * uncertainty, and what halving it costs */
    printf("\n");
    for (int f = 0; f < nf; f++) {
        const int k = nt - 1;
        const double p = lev[L].pu[k][f], ef = lev[L].e[k][f];
        if (!(ef > 0) || !isfinite(p))
            continue;
        const double dxh = hf * pow(0.5, 1 / p);
        const double th = lev[L].wall * pow(hf / dxh, isfinite(q) ? q : lev[L].cost_pow);
        printf("%s at t = %g: dx = %g has an error of about %.3g (%.3g %% of the range; the "
               "coarser levels' estimates are within a factor 2 when the ladder is asymptotic%s); "
               "halving it takes dx = %.4g, about %.3g s\n",
               fl[f].name, lev[L].t[k], hf, ef, 100 * ef / range[k][f],
               disagree ? ", which it is not here" : "", dxh, th);
    }
}

/* The CSV and the picture. */
static int converge_csv(const converge_run *o)
{
    const level *lev = o->lev;
    const int L = o->L, nt = o->nt, nf = o->nf;
    const field *fl = o->fl;
    const double(*range)[MAXF] = o->range;
    /* CSV and the picture */
    char csvdef[1200], png[1200];
    snprintf(csvdef, sizeof csvdef, "%s/converge.csv", o->dir);
    snprintf(png, sizeof png, "%s/converge.png", o->dir);
    const char *csv = o->csvname ? o->csvname : csvdef;
    FILE *out = fopen(csv, "w");
    if (!out)
        return rdsph_cli_error("converge", RDSPH_EFAIL, "%s: %s", csv, strerror(errno));
    fprintf(out, "dx,time,particles,steps,wall_s,error_estimate,observed_order,field,"
                 "error_percent_of_range,true_error,order_used\n");
    for (int f = 0; f < nf; f++)
        for (int k = 0; k < nt; k++)
            for (int l = 0; l <= L; l++)
                fprintf(out, "%.9g,%.9g,%zu,%ld,%.4f,%.6g,%.4f,%s,%.6g,%.6g,%.4f\n", lev[l].dx,
                        lev[l].t[k], lev[l].nint, lev[l].steps, lev[l].wall, lev[l].e[k][f],
                        lev[l].p[k][f], fl[f].name, 100 * lev[l].e[k][f] / range[k][f],
                        lev[l].truth[k][f], lev[l].pu[k][f]);
    fclose(out);
    printf("\nwrote %s, the levels' outputs in %s/dx-*.h5\n", csv, o->dir);
    char *const args[] = {"converge", (char *)csv, png, NULL};
    if (rdsph_cli_python("converge", "rdsph.figures", args))
        fprintf(stderr, "rdsph converge: the picture %s was not drawn\n", png);
    else
        printf("wrote %s (error estimates against dx, per field and time)\n", png);
    return 0;
}

int rdsph_cli_converge(int argc, char **argv)
{
    static converge_run o;
    static level lev[MAXLEV];
    memset(&o, 0, sizeof o);
    memset(lev, 0, sizeof lev);
    o.target = NAN, o.levels = 3, o.nf = -1, o.lev = lev;
    int rc = converge_parse(argc, argv, &o);
    if (rc || (rc = converge_ladder(&o)))
        return rc;
    rdsph_run_catch_interrupt();
    if (!(rc = converge_levels(&o))) {
        converge_differences(&o);
        converge_orders(&o);
        converge_table(&o);
        converge_predict(&o);
        rc = converge_csv(&o);
    }
    for (int l = 0; l < o.ndx; l++)
        level_free(&lev[l]);
    return rc;
}
