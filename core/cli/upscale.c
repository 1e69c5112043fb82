/* upscale.c — `rdsph upscale`: the effective properties of a structure
 * for a continuum model.  Per axis the case's species diffuses between
 * C = 1 held on the axis' low face and C = 0 on its high face, the other
 * faces mirrors (no flux), with the case's own geometry, diffusivities and
 * wall treatment and none of its chemistry; the steady state
 * (integrate/steady.c) gives the flux F across the box and
 *   D_eff = F L / (A (C_in - C_out)),  tau = eps D / D_eff
 * (TauFactor's tortuosity factor; eps the porosity, D the species' largest
 * diffusivity, L the box's length along the axis and A its cross-section).
 * Besides: the porosity, the parts of the pore space that reach both faces
 * (percolating), reach a face at all (closed pores reach none), and the
 * specific surface area of each interface from its band (eq. (7)).
 * docs/upscaling.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#ifdef __GLIBC__ /* (defined by the C library's headers, above) */
#include <malloc.h>
#endif
#include <string.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "../case/case.h"
#include "../integrate/steady.h"
#include "../io/output.h"
#include "cli.h"
#include "upscale.h"

#define UP_MAXSETS RDSPH_UPSCALE_MAXSETS

typedef struct upscale_opts {
    const char *file, *json, *species, *fields;
    const char *sets[UP_MAXSETS];
    int nsets, quiet, axes, surfaces, maxit, uptake, periodic;
    double rtol;
} upscale_opts;

/* What one axis' steady solve gave. */
typedef struct axis_result {
    int done;
    double flux, spread; /* mid-plane flux; largest relative difference over the quarter planes */
    double deff, tau, perc, reach; /* percolating and face-reaching fractions of the pore volume */
    rdsph_steady_stats st;
    double setup_seconds; /* the scene and the operator */
} axis_result;

typedef struct upscale_result {
    char species[RDSPH_NAMELEN];
    int dim, sp;
    double D, eps, box, pore; /* D, porosity, box volume, pore volume */
    double len[3];
    long parts, closed; /* parts of the pore space; closed ones (no face reached) */
    double closed_v;    /* their volume */
    axis_result ax[3];
    int nif;
    struct {
        char name[RDSPH_NAMELEN];
        double area;
    } ifc[RDSPH_MAXIF];
    rdsph_uptake up;
    double seconds;
} upscale_result;

static const char *const axis_name = "xyz";

static const rdsph_cli_opt upscale_opts_table[] = {
    {"output", 'o', 1, "FILE", "the results as JSON"},
    {"species", 's', 0, "NAME", "the species (default: the first)"},
    {"axes", 'a', 0, "LETTERS", "the axes solved (default: all)"},
    {"tolerance", 'T', 0, "R", "relative residual of the solves (default 1e-7)"},
    {"iterations", 'i', 0, "N", "at most N iterations a solve (default 2000)"},
    {"field", 'f', 0, "DIR",
     "the steady states as DIR/upscale-x.h5 (and .xmf), with the\nflux density (flux_x, flux_y, "
     "flux_z, flux)"},
    {"periodic", 'p', 0, NULL,
     "the other faces periodic instead of mirrors (the case\nmust have no interfaces in these "
     "solves: they are\nremoved; the structure is taken as periodic)"},
    {"no-surfaces", 'n', 0, NULL, "skip the interfaces' areas (their bands' set-up)"},
    {"uptake", 'u', 0, NULL,
     "also run the case's chemistry as written to time.end and\nfit the volume-averaged uptake "
     "q_inf (1 - exp(-k t)):\nthe effective capacity and rate, with and without\nsurface "
     "diffusion"},
    {"set", 'S', 0, "KEY=VALUE", "override a case value first (as for run)"},
    {"threads", 't', 0, "N", "OpenMP threads, as for run"},
    {"quiet", 'q', 1, NULL, "print only errors (the JSON is written all the same)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_upscale_cmd = {
    "upscale",
    "effective properties of a structure: D_eff, tortuosity, areas",
    "CASE.yaml",
    "For each axis, the steady state of the species with C = 1 held on the\n"
    "axis' low face and C = 0 on its high face, mirrors (no flux) on the other\n"
    "faces, the case's geometry and diffusivities and none of its chemistry\n"
    "(conjugate gradients with a multigrid preconditioner, on the stepping\n"
    "operator itself).  Prints and writes the effective diffusivity\n"
    "D_eff = F L / A, the tortuosity factor tau = porosity D / D_eff\n"
    "(TauFactor's definition), the porosity, the percolating fraction of the\n"
    "pores, the closed pores (count, volume) and each interface's specific\n"
    "surface area from its band (eq. (7)).  docs/upscaling.md.\n",
    upscale_opts_table,
    "Exit codes: 0 ok, 1 I/O failure, 2 bad input, 3 a solve that did not\n"
    "converge, 5 out of memory.\n",
    rdsph_cli_upscale};

static int parse(int argc, char **argv, upscale_opts *o)
{
    memset(o, 0, sizeof *o);
    o->rtol = 1e-7, o->maxit = 2000, o->surfaces = 1;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_upscale_cmd, argc + 1, argv - 1)) != -1;) {
        long v;
        switch (ch) {
        case 'o':
            o->json = optarg;
            break;
        case 's':
            o->species = optarg;
            break;
        case 'T':
            if (rdsph_cli_double("upscale", "--tolerance", optarg, 1e-15, 1e-2, &o->rtol))
                return RDSPH_EINPUT;
            break;
        case 'i':
            if (rdsph_cli_long("upscale", "--iterations", optarg, 1, 1000000, &v))
                return RDSPH_EINPUT;
            o->maxit = (int)v;
            break;
        case 'a':
            for (const char *p = optarg; *p; p++) {
                const char *q = strchr(axis_name, *p);
                if (!q) {
                    return rdsph_cli_error("upscale", RDSPH_EINPUT,
                                           "--axes takes letters of 'xyz' (e.g. xy), "
                                           "got '%s'",
                                           optarg);
                }
                o->axes |= 1 << (q - axis_name);
            }
            if (!o->axes) {
                return rdsph_cli_error("upscale", RDSPH_EINPUT,
                                       "--axes needs at least one of x, y, z");
            }
            break;
        case 'f':
            o->fields = optarg;
            break;
        case 'S':
            if (o->nsets == UP_MAXSETS) {
                return rdsph_cli_error("upscale", RDSPH_EINPUT, "more than %d --set options",
                                       UP_MAXSETS);
            }
            o->sets[o->nsets++] = optarg;
            break;
        case 't':
            if (rdsph_cli_long("upscale", "--threads", optarg, 1, 1024, &v))
                return RDSPH_EINPUT;
#ifdef _OPENMP
            omp_set_num_threads((int)v);
#endif
            break;
        case 'n':
            o->surfaces = 0;
            break;
        case 'q':
            o->quiet = 1;
            break;
        case 'u':
            o->uptake = 1;
            break;
        case 'p':
            o->periodic = 1;
            break;
        default:
            return RDSPH_EINPUT;
        }
    }
    if (optind != argc) { /* argv[0] is the first argument: getopt saw argv - 1 */
        return rdsph_cli_error("upscale", RDSPH_EINPUT,
                               "give one case file (see 'rdsph help upscale')");
    }
    o->file = argv[optind - 1];
    return rdsph_cli_file("upscale", "case file", o->file) ? RDSPH_EINPUT : 0;
}

/* The case with the user's overrides, then axis ax's faces (ax < 0: the
 * case as it is) and no chemistry. */
static int load(const upscale_opts *o, int ax, int dim, const char *sp, rdsph_case *c,
                rdsph_err *err)
{
    const char *sets[UP_MAXSETS + 8];
    int n = 0;
    for (int i = 0; i < o->nsets; i++)
        sets[n++] = o->sets[i];
    char faces[1024];
    if (ax >= 0) {
        int w = snprintf(faces, sizeof faces, "domain.boundaries={");
        for (int f = 0; f < 2 * dim && w > 0 && (size_t)w < sizeof faces; f++) {
            const char *sep = f ? ", " : "";
            const int ch = axis_name[f / 2], side = f % 2 ? '+' : '-';
            if (f / 2 != ax)
                w += snprintf(faces + w, sizeof faces - (size_t)w, "%s%c%c: %s", sep, ch, side,
                              o->periodic ? "periodic" : "symmetry");
            else
                w += snprintf(faces + w, sizeof faces - (size_t)w, "%s%c%c: {fixed: {\"%s\": %d}}",
                              sep, ch, side, sp, f % 2 ? 0 : 1);
        }
        if (w > 0 && (size_t)w < sizeof faces)
            snprintf(faces + w, sizeof faces - (size_t)w, "}");
        sets[n++] = faces;
        sets[n++] = "interfaces=[]";
        sets[n++] = "reactions=[]";
        sets[n++] = "reservoirs=[]";
    }
    return rdsph_case_load(c, o->file, NULL, sets, n, err);
}

/* the parts that reach the faces along axis ax (bit 0 low, bit 1 high) */
static void reach_faces(const rdsph_lattice *L, const long *label, unsigned char *fl, int ax)
{
    for (int z = 0; z < L->n[2]; z++)
        for (int y = 0; y < L->n[1]; y++)
            for (int x = 0; x < L->n[0]; x++) {
                const int at[3] = {x, y, z};
                const long p = label[rdsph_lat_index(L, L->g[0] + x, L->g[1] + y, L->g[2] + z)];
                if (p >= 0 && at[ax] == 0)
                    fl[p] |= 1;
                if (p >= 0 && at[ax] == L->n[ax] - 1)
                    fl[p] |= 2;
            }
}

/* The pore space: porosity, closed parts, and axis ax's percolating and
 * face-reaching fractions from the parts. */
static int pore_space(const rdsph_sim *s, int sp, const long *label, int ax, upscale_result *res)
{
    const rdsph_scene *sc = &s->sc;
    const rdsph_lattice *L = &sc->L;
    long np = -1;
    for (size_t i = 0; i < L->np; i++)
        np = label[i] > np ? label[i] : np;
    np++;
    unsigned char *fl = calloc((size_t)np + 1, 1), *all = calloc((size_t)np + 1, 1);
    double *vp = calloc((size_t)np + 1, sizeof(double));
    if (!fl || !all || !vp) {
        free(fl), free(all), free(vp);
        return -1;
    }
    double pore = 0;
    for (size_t i = 0; i < L->np; i++)
        if (label[i] >= 0) {
            const double v = rdsph_vol(sc->vol[sp], (long)i) * L->V;
            vp[label[i]] += v, pore += v;
        }
    reach_faces(L, label, fl, ax);
    for (int a = 0; a < L->dim; a++)
        reach_faces(L, label, all, a);
    double perc = 0, reach = 0, closed_v = 0;
    long closed = 0;
    for (long p = 0; p < np; p++) {
        perc += fl[p] == 3 ? vp[p] : 0.0;
        reach += fl[p] ? vp[p] : 0.0;
        closed += !all[p], closed_v += all[p] ? 0.0 : vp[p];
    }
    res->pore = pore, res->eps = pore / res->box;
    res->parts = np, res->closed = closed, res->closed_v = closed_v;
    res->ax[ax].perc = pore > 0 ? perc / pore : 0;
    res->ax[ax].reach = pore > 0 ? reach / pore : 0;
    free(fl), free(all), free(vp);
    return 0;
}

/* The steady state's map for ParaView: the output file DIR/upscale-A.h5
 * (and .xmf) of the solved case, C its steady field, with the flux density
 * -D grad C (flux_x, flux_y, flux_z and its magnitude flux). */
static int write_field(const upscale_opts *o, rdsph_sim *s, int sp, int ax, rdsph_err *err)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/upscale-%c.h5", o->fields, axis_name[ax]);
    rdsph_output out;
    double *f[4] = {NULL, NULL, NULL, NULL};
    for (int a = 0; a < 4; a++)
        if (!(f[a] = malloc(sizeof(double) * s->sc.L.np))) {
            for (int b = 0; b < a; b++)
                free(f[b]);
            return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the flux map");
        }
    rdsph_steady_flux_field(s, sp, f);
    int rc = rdsph_output_open(&out, path, s, err);
    static const char *const names[4] = {"flux_x", "flux_y", "flux_z", "flux"};
    for (int a = 0; a < 4 && !rc; a++)
        out.extra[a].name = names[a], out.extra[a].f = f[a],
        out.extra[a].units = s->c->dim == 3 ? "mass/length^2/time" : "mass/length/time";
    if (!rc)
        rc = rdsph_output_write(&out, s, err);
    const int rc2 = rdsph_output_close(&out);
    for (int a = 0; a < 4; a++)
        free(f[a]);
    if (!rc && rc2)
        rc = rdsph_err_set(err, RDSPH_EFAIL, "%s: could not close the file", path);
    if (!rc && !o->quiet)
        printf("  map of the steady state along %c: %s\n", axis_name[ax], path);
    return rc;
}

static int species_index(const rdsph_case *c, const char *name, rdsph_err *err)
{
    if (!name && c->nsp > 0)
        return 0;
    if (!name) {
        rdsph_err_set(err, RDSPH_EINPUT, "%s: the case has no species", c->file);
        return -1;
    }
    for (int i = 0; i < c->nsp; i++)
        if (strcmp(c->sp[i].name, name) == 0)
            return i;
    char list[512] = "";
    for (int i = 0; i < c->nsp; i++)
        snprintf(list + strlen(list), sizeof list - strlen(list), "%s'%s'", i ? ", " : "",
                 c->sp[i].name);
    rdsph_err_set(err, RDSPH_EINPUT, "--species '%s': the case has no such species (it has %s)",
                  name, list);
    return -1;
}

/* Axis ax: the solve, the fluxes over three planes, D_eff and tau. */
static int solve_axis(const upscale_opts *o, int ax, upscale_result *res, rdsph_err *err)
{
    const double t0 = rdsph_wtime();
    rdsph_case c;
    int rc = load(o, ax, res->dim, res->species, &c, err);
    rdsph_sim s;
    memset(&s, 0, sizeof s);
    long *label = NULL;
    if (rc)
        goto out;
    if (c.n[ax] < 2 * RDSPH_GHOST) {
        rc = rdsph_err_set(err, RDSPH_EINPUT,
                           "%s: %d particles along %c: the fluxes need at least %d (a plane "
                           "%d particles from both held faces; lower dx)",
                           o->file, c.n[ax], axis_name[ax], 2 * RDSPH_GHOST, RDSPH_GHOST);
        goto out;
    }
    if ((rc = rdsph_sim_init(&s, &c, 0, err)))
        goto out;
    axis_result *r = &res->ax[ax];
    r->setup_seconds = rdsph_wtime() - t0;
    const rdsph_lattice *L = &s.sc.L;
    if (!(label = malloc(sizeof(long) * L->np))) {
        rc = rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        goto out;
    }
    if ((rc = rdsph_steady_solve(&s, res->sp, o->rtol, o->maxit, !o->quiet, label, &r->st, err)))
        goto out;
    if (pore_space(&s, res->sp, label, ax, res)) {
        rc = rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        goto out;
    }
    /* planes at a quarter, a half and three quarters, no nearer a held
     * face than the kernel reaches (no pair with a held particle crosses) */
    const int n = L->n[ax];
    double F[3];
    for (int q = 0; q < 3; q++) {
        int m = n * (q + 1) / 4;
        m = m < RDSPH_GHOST ? RDSPH_GHOST : m > n - RDSPH_GHOST ? n - RDSPH_GHOST : m;
        if (!isfinite(F[q] = rdsph_steady_plane_flux(&s, res->sp, ax, m))) {
            rc = rdsph_err_set(err, RDSPH_ENOMEM,
                               "out of memory for the flux through plane %d along %c (or a flux "
                               "that is not finite)",
                               m, axis_name[ax]);
            goto out;
        }
    }
    r->flux = F[1];
    r->spread = 0;
    for (int q = 0; q < 3; q++)
        if (F[1] != 0 && fabs(F[q] - F[1]) / fabs(F[1]) > r->spread)
            r->spread = fabs(F[q] - F[1]) / fabs(F[1]);
    double area = 1;
    for (int a = 0; a < res->dim; a++)
        area *= a == ax ? 1.0 : res->len[a];
    /* C_in - C_out = 1; no part reaching both faces: no flux but round-off */
    r->deff = r->perc > 0 ? F[1] * res->len[ax] / area : 0.0;
    r->tau = r->deff > 0 ? res->eps * res->D / r->deff : HUGE_VAL;
    r->done = 1;
    if (o->fields)
        rc = write_field(o, &s, res->sp, ax, err);
out:
    free(label);
    rdsph_sim_fini(&s);
    rdsph_case_fini(&c);
    return rc;
}

/* The interfaces' areas: the case as it is (its bands, eq. (7)). */
static int surfaces(const upscale_opts *o, upscale_result *res, rdsph_err *err)
{
    rdsph_case c;
    int rc = load(o, -1, res->dim, res->species, &c, err);
    rdsph_sim s;
    memset(&s, 0, sizeof s);
    if (!rc && c.nif > 0)
        rc = rdsph_sim_init(&s, &c, 0, err);
    for (int k = 0; !rc && k < c.nif; k++) {
        const rdsph_band *b = s.sc.band[k];
        double a = 0;
        for (size_t q = 0; b && q < b->nbi; q++)
            a += b->A[q];
        snprintf(res->ifc[k].name, sizeof res->ifc[k].name, "%s", c.ifc[k].name);
        res->ifc[k].area = a;
        res->nif = k + 1;
    }
    if (c.nif > 0)
        rdsph_sim_fini(&s);
    rdsph_case_fini(&c);
    return rc;
}

static void print_table(const upscale_opts *o, const upscale_result *r)
{
    (void)o;
    printf("upscale: %s, species %s (D = %g)\n", o->file, r->species, r->D);
    printf("  porosity %.6f (pore volume %.6g of %.6g); %ld connected parts, %ld closed "
           "(volume %.4g, %.3g %% of the pores)\n",
           r->eps, r->pore, r->box, r->parts, r->closed, r->closed_v,
           r->pore > 0 ? 100 * r->closed_v / r->pore : 0.0);
    printf("  %-4s %12s %10s %11s %10s %10s %6s %10s %8s %8s\n", "axis", "D_eff", "tau", "D_eff/D",
           "percolat.", "flux spr.", "iters", "residual", "set-up s", "solve s");
    for (int a = 0; a < r->dim; a++) {
        const axis_result *x = &r->ax[a];
        if (!x->done)
            continue;
        printf("  %-4c %12.6g %10.6f %11.6f %10.6f %10.1e %6d %10.1e %8.2f %8.2f\n", axis_name[a],
               x->deff, x->tau, x->deff / r->D, x->perc, x->spread, x->st.iterations,
               x->st.residual, x->setup_seconds, x->st.seconds);
    }
    for (int k = 0; k < r->nif; k++)
        printf("  interface %s: area %.6g, specific area %.6g per volume (%.6g per pore "
               "volume)\n",
               r->ifc[k].name, r->ifc[k].area, r->ifc[k].area / r->box,
               r->pore > 0 ? r->ifc[k].area / r->pore : 0.0);
    const rdsph_uptake *u = &r->up;
    if (u->done) {
        const rdsph_uptake_run *w = &u->with;
        printf("  uptake (the case's chemistry to t = %g, per volume of the box): surface %.6g, "
               "bulk %.6g, mean rate %.6g\n",
               w->t[w->n - 1], w->surf[w->n - 1], w->bulk[w->n - 1],
               w->surf[w->n - 1] / w->t[w->n - 1]);
        if (isfinite(w->rate))
            printf("    fitted q_inf (1 - exp(-k t)): capacity q_inf %.6g, rate k %.6g (misfit "
                   "%.2g of q at the end)\n",
                   w->capacity, w->rate, w->misfit);
        else
            printf("    not saturating by the end (k T < 1 in q_inf (1 - exp(-k t))): the capacity "
                   "needs a longer run (time.end)\n");
        if (u->has_sd) {
            const rdsph_uptake_run *o2 = &u->without;
            printf("    without surface diffusion: surface %.6g at the end, rate k %.6g: surface "
                   "diffusion adds %+.3g %% to the uptake, %+.3g %% to its rate\n",
                   o2->surf[o2->n - 1], o2->rate,
                   100 * (w->surf[w->n - 1] / o2->surf[o2->n - 1] - 1),
                   100 * (w->rate / o2->rate - 1));
        }
    }
    printf("  (tau = porosity D / D_eff, the tortuosity factor; fixed faces C = 1 and 0 along "
           "the axis, %s on the others; %.2f s)\n",
           o->periodic ? "periodic" : "mirrors", r->seconds);
}

static void json_run(FILE *f, const char *key, const rdsph_uptake_run *u)
{
    fprintf(f, ",\n    \"%s\": {\"capacity\": ", key);
    rdsph_cli_json_num(f, u->capacity);
    fputs(", \"rate\": ", f);
    rdsph_cli_json_num(f, u->rate);
    fputs(", \"misfit\": ", f);
    rdsph_cli_json_num(f, u->misfit);
    fputs(", \"t\": [", f);
    for (int i = 0; i < u->n; i++)
        fputs(i ? ", " : "", f), rdsph_cli_json_num(f, u->t[i]);
    fputs("], \"surface\": [", f);
    for (int i = 0; i < u->n; i++)
        fputs(i ? ", " : "", f), rdsph_cli_json_num(f, u->surf[i]);
    fputs("], \"bulk\": [", f);
    for (int i = 0; i < u->n; i++)
        fputs(i ? ", " : "", f), rdsph_cli_json_num(f, u->bulk[i]);
    fputs("]}", f);
}

static void json_uptake(FILE *f, const rdsph_uptake *u)
{
    fputs(",\n  \"uptake\": {\"model\": \"q_inf (1 - exp(-k t)) per volume of the box\"", f);
    json_run(f, "with_surface_diffusion", &u->with);
    if (u->has_sd)
        json_run(f, "without_surface_diffusion", &u->without);
    fputs("\n  }", f);
}

static int write_json(const upscale_opts *o, const upscale_result *r, rdsph_err *err)
{
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.part", o->json);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return rdsph_err_set(err, RDSPH_EFAIL, "%s: cannot write it", o->json);
    fputs("{\n  \"case\": ", f);
    rdsph_cli_json_str(f, o->file);
    fputs(",\n  \"species\": ", f);
    rdsph_cli_json_str(f, r->species);
    fprintf(f, ",\n  \"dimension\": %d,\n  \"sides\": \"%s\",\n  \"diffusivity\": ", r->dim,
            o->periodic ? "periodic" : "symmetry");
    rdsph_cli_json_num(f, r->D);
    fputs(",\n  \"porosity\": ", f);
    rdsph_cli_json_num(f, r->eps);
    fputs(",\n  \"box_volume\": ", f);
    rdsph_cli_json_num(f, r->box);
    fputs(",\n  \"pore_volume\": ", f);
    rdsph_cli_json_num(f, r->pore);
    fprintf(f, ",\n  \"parts\": %ld,\n  \"closed_pores\": {\"count\": %ld, \"volume\": ", r->parts,
            r->closed);
    rdsph_cli_json_num(f, r->closed_v);
    fputs("},\n  \"axes\": {", f);
    int first = 1;
    for (int a = 0; a < r->dim; a++) {
        const axis_result *x = &r->ax[a];
        if (!x->done)
            continue;
        fprintf(f, "%s\n    \"%c\": {\"D_eff\": ", first ? "" : ",", axis_name[a]);
        rdsph_cli_json_num(f, x->deff);
        fputs(", \"tortuosity_factor\": ", f);
        rdsph_cli_json_num(f, x->tau);
        fputs(", \"flux\": ", f);
        rdsph_cli_json_num(f, x->flux);
        fputs(", \"flux_spread\": ", f);
        rdsph_cli_json_num(f, x->spread);
        fputs(", \"percolating_fraction\": ", f);
        rdsph_cli_json_num(f, x->perc);
        fputs(", \"face_connected_fraction\": ", f);
        rdsph_cli_json_num(f, x->reach);
        fprintf(f, ", \"iterations\": %d, \"residual\": ", x->st.iterations);
        rdsph_cli_json_num(f, x->st.residual);
        fprintf(f, ", \"unknowns\": %ld, \"levels\": %d, \"seconds\": ", x->st.unknowns,
                x->st.levels);
        rdsph_cli_json_num(f, x->setup_seconds + x->st.seconds);
        fputs(", \"seconds_scene\": ", f);
        rdsph_cli_json_num(f, x->setup_seconds);
        fputs(", \"seconds_solver_setup\": ", f);
        rdsph_cli_json_num(f, x->st.setup_seconds);
        fputs("}", f);
        first = 0;
    }
    fputs("\n  },\n  \"interfaces\": [", f);
    for (int k = 0; k < r->nif; k++) {
        fprintf(f, "%s\n    {\"name\": ", k ? "," : "");
        rdsph_cli_json_str(f, r->ifc[k].name);
        fputs(", \"area\": ", f);
        rdsph_cli_json_num(f, r->ifc[k].area);
        fputs(", \"specific_area\": ", f);
        rdsph_cli_json_num(f, r->ifc[k].area / r->box);
        fputs(", \"area_per_pore_volume\": ", f);
        rdsph_cli_json_num(f, r->pore > 0 ? r->ifc[k].area / r->pore : NAN);
        fputs("}", f);
    }
    fputs(r->nif ? "\n  ]" : "]", f);
    if (r->up.done)
        json_uptake(f, &r->up);
    fputs("\n}\n", f);
    if (fclose(f) || rename(tmp, o->json)) {
        remove(tmp);
        return rdsph_err_set(err, RDSPH_EFAIL, "%s: could not write it", o->json);
    }
    return 0;
}

int rdsph_cli_upscale(int argc, char **argv)
{
    upscale_opts o;
    int rc = parse(argc, argv, &o);
    if (rc)
        return rc;
    const double t0 = rdsph_wtime();
    /* the axes' solves free and allocate again the same large arrays, far
     * more than rdsph_malloc_setup's trim threshold (util.c): here the heap
     * keeps them to the end instead of giving them back to the system and
     * faulting them in again (1.8 -> 1.4 s an axis at 128^3) */
#ifdef __GLIBC__
    if (!getenv("MALLOC_MMAP_THRESHOLD_")) /* the user's choice stands */
        mallopt(M_MMAP_THRESHOLD, 1 << 30);
    if (!getenv("MALLOC_TRIM_THRESHOLD_"))
        mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
    upscale_result *res = calloc(1, sizeof *res);
    rdsph_case c;
    rdsph_err err;
    if (!res) {
        return rdsph_cli_error("upscale", RDSPH_ENOMEM, "out of memory");
    }
    rc = rdsph_case_load(&c, o.file, NULL, o.sets, o.nsets, &err);
    if (!rc && (res->sp = species_index(&c, o.species, &err)) < 0)
        rc = RDSPH_EINPUT;
    if (!rc) {
        const rdsph_species *S = &c.sp[res->sp];
        snprintf(res->species, sizeof res->species, "%s", S->name);
        res->dim = c.dim, res->box = 1;
        for (int a = 0; a < c.dim; a++)
            res->len[a] = c.hi[a] - c.lo[a], res->box *= res->len[a];
        for (int p = 0; p < c.nph; p++)
            if (S->soluble[p] && S->D[p] > res->D)
                res->D = S->D[p];
        if (!o.axes)
            o.axes = (1 << c.dim) - 1;
        if (!(res->D > 0))
            rc = rdsph_err_set(&err, RDSPH_EINPUT,
                               "%s: species '%s' does not diffuse (upscale needs a positive "
                               "diffusivity in some phase; choose another with --species)",
                               o.file, S->name);
        else if (o.axes >> c.dim)
            rc =
                rdsph_err_set(&err, RDSPH_EINPUT, "--axes: a %dD case has no %c axis (allowed: %s)",
                              c.dim, axis_name[c.dim], c.dim == 3 ? "x, y, z" : "x, y");
    }
    rdsph_case_fini(&c);
    for (int a = 0; a < res->dim && !rc; a++) {
        if (!(o.axes >> a & 1))
            continue;
        if (!o.quiet)
            fprintf(stderr, "  axis %c: set-up and steady solve\n", axis_name[a]);
        rc = solve_axis(&o, a, res, &err);
    }
    if (!rc && o.surfaces)
        rc = surfaces(&o, res, &err);
    if (!rc && o.uptake)
        rc = rdsph_upscale_uptake(o.file, o.sets, o.nsets, res->species, o.quiet, &res->up, &err);
    res->seconds = rdsph_wtime() - t0;
    if (!rc && !o.quiet)
        print_table(&o, res);
    if (!rc && o.json)
        rc = write_json(&o, res, &err);
    if (rc)
        rdsph_err_print(&err);
    free(res);
    return rc;
}
