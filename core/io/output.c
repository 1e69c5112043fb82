/* output.c — HDF5 files that describe themselves (resolved case, plugin
 * names and versions, units, rdsph version and revision as attributes) and
 * an XDMF file beside them that ParaView opens as a time series of points.
 *
 * Layout:
 *   /particles/position  [N][3]   interior particles, x fastest (z = 0 in 2D)
 *   /particles/phase     [N]      phase index (attribute names: /phases)
 *   /particles/surface_area/SPECIES [N]  interface area carrying the species
 *   /particles/volume/SPECIES [N]  particle volumes where walls cut cells
 *   /steps/NNNNNN        attribute time; C/SPECIES, G/SPECIES, m/SPECIES [N]
 * Attributes: case (the case with overrides), case_effective (every value
 * in force, defaults included), plugins, units, rdsph_version, ...
 * Every output is flushed, so a crash loses at most the current interval. */
#include "output.h"
#include "output_impl.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <errno.h>
#include <fcntl.h>

#include <rdsph/rdsph.h>

/* rdsph closes every HDF5 file it opens; HDF5's own exit handler would only
 * retry a close that failed (a full disk) and crash doing it (seen: SIGSEGV
 * in H5F__close_cb at exit).  Set when librdsph loads, before any HDF5 call
 * initialises the library (a GCC/clang constructor). */
__attribute__((constructor)) static void no_hdf5_atexit(void)
{
    H5dont_atexit();
}

/* The chemistry's named columns (ledger.c) on a step group: attribute
 * "chemistry" (values) with the file's "chemistry_columns" (names). */
static int rdsph_output_chemistry(hid_t g, const rdsph_sim *s)
{
    static char name[RDSPH_LEDGER_MAX][RDSPH_LEDGER_NAME];
    double val[RDSPH_LEDGER_MAX];
    const int n = rdsph_sim_ledger(s, name, val, RDSPH_LEDGER_MAX);
    if (n <= 0)
        return 0;
    int m = n < RDSPH_LEDGER_MAX ? n : RDSPH_LEDGER_MAX;
    hid_t fid = H5Iget_file_id(g);
    /* a file an earlier rdsph began has its columns: the ones added since
     * come last, so its steps keep the file's (a restart continues it) */
    if (fid >= 0 && H5Aexists(fid, "chemistry_columns") > 0) {
        hid_t a = H5Aopen(fid, "chemistry_columns", H5P_DEFAULT);
        hid_t sp = a >= 0 ? H5Aget_space(a) : -1;
        const hssize_t have = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
        if (have > 0 && have < m)
            m = (int)have;
        if (sp >= 0)
            H5Sclose(sp);
        if (a >= 0)
            H5Aclose(a);
    }
    int rc = rdsph_h5_attr_vec(g, "chemistry", H5T_NATIVE_DOUBLE, (hsize_t)m, val);
    if (fid >= 0 && H5Aexists(fid, "chemistry_columns") == 0) {
        const char *names[RDSPH_LEDGER_MAX];
        for (int i = 0; i < m; i++)
            names[i] = name[i];
        rc |= rdsph_h5_attr_strs(fid, "chemistry_columns", names, m);
    }
    if (fid >= 0)
        H5Fclose(fid);
    return rc;
}

/* Same file as an existing path a (1), not (0). */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return a && b && stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}

static int check_shape(const rdsph_shape *s, const char *p, const char *x)
{
    if (s->file && (same_file(s->file, p) || same_file(s->file, x)))
        return 1;
    for (int i = 0; i < s->nkids; i++)
        if (check_shape(&s->kids[i], p, x))
            return 1;
    return 0;
}

int rdsph_output_check_path(const rdsph_case *c, const char *path, rdsph_err *err)
{
    if (!path || !path[0])
        return rdsph_err_set(err, RDSPH_EINPUT, "the output file name is empty");
    char xmf[1100];
    size_t l = strlen(path);
    if (l > 3 && strcmp(path + l - 3, ".h5") == 0)
        snprintf(xmf, sizeof xmf, "%.*s.xmf", (int)(l - 3), path);
    else
        snprintf(xmf, sizeof xmf, "%s.xmf", path);
    /* the names written beside it must fit the file system: the XDMF and
     * its temporary (OUT.xmf.tmp) are the longest */
    const char *base = strrchr(xmf, '/');
    base = base ? base + 1 : xmf;
    if (strlen(base) + 4 > 255 || strlen(path) >= 1000)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "the output file name is too long: its XDMF file's temporary '%.40s"
                            "...xmf.tmp' would be %zu characters, above the 255 a file name may "
                            "have (and the path at most 999): choose a shorter name (-o)",
                            base, strlen(base) + 4);
    const char *what = NULL;
    if (same_file(c->file, path) || same_file(c->file, xmf))
        what = "the case file";
    for (int k = 0; k < c->nif && !what; k++)
        if (same_file(c->ifc[k].plugin->path, path) || same_file(c->ifc[k].plugin->path, xmf))
            what = "a reaction plugin";
    int img = 0;
    for (int g = 0; g < c->ngeo && !img; g++)
        img = check_shape(&c->geo[g], path, xmf);
    for (int r = 0; r < c->nres && !img; r++)
        img = check_shape(&c->res[r].shape, path, xmf);
    for (int sp = 0; sp < c->nsp && !img; sp++)
        for (int r = 0; r < c->sp[sp].nreg && !img; r++)
            img = check_shape(&c->sp[sp].reg[r], path, xmf);
    if (img && !what)
        what = "a voxel image of the case";
    if (what)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "the output (or its XDMF file %s) would replace %s: choose another "
                            "output file (-o)",
                            xmf, what);
    return 0;
}

/* The directory of path ("." for a bare name, "/" for a file in /). */
static void dir_of(const char *path, char *dir, size_t len)
{
    snprintf(dir, len, "%s", path);
    char *slash = strrchr(dir, '/');
    if (!slash)
        snprintf(dir, len, ".");
    else if (slash == dir)
        dir[1] = 0;
    else
        *slash = 0;
}

hid_t rdsph_output_fapl_par(const rdsph_lattice *L)
{
    hid_t fapl = rdsph_output_fapl();
#ifdef H5_HAVE_PARALLEL
    if (rdsph_par_on(L)) /* one file, opened by every rank (MPI-IO) */
        H5Pset_fapl_mpio(fapl, *(const MPI_Comm *)L->par->comm, MPI_INFO_NULL);
#else
    (void)L;
#endif
    return fapl;
}

void rdsph_output_shared(const rdsph_output *o, const rdsph_sim *s)
{
    const rdsph_lattice *L = &s->sc.L;
    if (rdsph_par_on(L))
        rdsph_h5_share((long long)o->nint, (long long)o->q0, (long long)o->q1, L->par->rank);
    else
        rdsph_h5_share(0, 0, 0, 0);
}

hid_t rdsph_output_fapl(void)
{
    /* the 1.8 file format: groups index their links in a B-tree, so the
     * thousandth output is linked as fast as the first (HDF5 1.8 and later
     * read it) */
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    /* A small metadata cache: every flush walks the whole cache, so with
     * HDF5's default limits an output of a small scene cost 0.3 ms at
     * first and 0.68 ms after 1,500 (tools/bench).  rdsph writes each
     * object once and never reads it back, so nothing is lost.  32 KB: a
     * test that wrote each of the last 96 of 4,000 outputs of a small scene
     * in turn with an output of a file of four (both open, each output
     * after a sweep of 16 MB of other memory) timed the long file's at
     * 1.26-1.35x the short one's, 1.31-1.47x with 256 KB; 16 KB measured
     * alike (1.25-1.32x), 4-8 KB worse (1.41-1.44x), evicting each
     * object's entries as it closes worse still (1.98x).  (With one file
     * open, as in a run, tools/bench measures 0.91-1.07x.)  Porous Case
     * 2's outputs: 0.62-0.64 s, 0.65-0.69 s with 256 KB. */
    H5AC_cache_config_t mdc;
    mdc.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    if (H5Pget_mdc_config(fapl, &mdc) >= 0) {
        mdc.set_initial_size = 1;
        mdc.initial_size = 1 << 15;
        mdc.min_size = 1 << 14;
        mdc.max_size = 1 << 15;
        H5Pset_mdc_config(fapl, &mdc);
    }
    return fapl;
}

/* o->path and o->xmf (OUT.h5 -> OUT.xmf) */
int rdsph_output_paths(rdsph_output *o, const char *path)
{
    o->path = rdsph_strdup(path);
    size_t l = strlen(path);
    o->xmf = malloc(l + 5);
    if (!o->path || !o->xmf)
        return -1;
    strcpy(o->xmf, path);
    if (l > 3 && strcmp(path + l - 3, ".h5") == 0)
        strcpy(o->xmf + l - 3, ".xmf");
    else
        strcat(o->xmf, ".xmf");
    return 0;
}

/* o->lat (interior particle -> lattice index) and the field buffer */
/* rows r0 .. r0 + nr - 1 of the particles' positions */
static void fill_positions(void *ctx, hsize_t r0, hsize_t nr, double *buf)
{
    const rdsph_output *o = ((void **)ctx)[0];
    const rdsph_lattice *L = ((void **)ctx)[1];
    for (hsize_t r = 0; r < nr; r++)
        rdsph_lat_pos(L, (size_t)o->lat[r0 + r], buf + 3 * r);
}

/* The XDMF topology's cells, one vertex a particle: row r is r. */
static void fill_vertex(void *ctx, hsize_t r0, hsize_t nr, double *buf)
{
    (void)ctx;
    long long *v = (long long *)(void *)buf;
    for (hsize_t r = 0; r < nr; r++)
        v[r] = (long long)(r0 + r);
}

/* The file, its free-space strategy set; < 0 with err set (the lock
 * released) when it cannot be created, the file system's reason given. */
static hid_t create_file(rdsph_output *o, const char *path, const rdsph_lattice *L, rdsph_err *err)
{
    hid_t fapl = rdsph_output_fapl_par(L);
    /* File space from the aggregators and the end of the file only: with
     * HDF5's free-space managers, the fragments that a group's growing
     * header and link index give back were searched and merged at every
     * allocation, and an output of a small scene cost 1.15x as much after
     * 4,000 outputs as at first (tools/bench).  Now it does not grow; the
     * file keeps those fragments (a 400-particle scene's 4,000 outputs:
     * 52.5 MB instead of 45.8 MB; a large scene's fields dwarf them).  The
     * strategy is a superblock message that a reader older than HDF5 1.10
     * may ignore. */
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_file_space_strategy(fcpl, H5F_FSPACE_STRATEGY_AGGR, 0, 1);
    hid_t fid = H5Fcreate(path, H5F_ACC_TRUNC, fcpl, fapl);
    H5Pclose(fcpl);
    H5Pclose(fapl);
    if (fid < 0) {
        /* HDF5 does not say why: ask the file system */
        char dir[1100];
        dir_of(path, dir, sizeof dir);
        struct stat sb;
        const int exists = stat(path, &sb) == 0;
        const char *why = access(dir, F_OK)               ? "the directory does not exist"
                          : access(dir, W_OK)             ? strerror(errno)
                          : exists && S_ISDIR(sb.st_mode) ? "it is a directory"
                          : exists && access(path, W_OK)  ? strerror(errno)
                          : exists ? "it is open elsewhere: another process writing it, or "
                                     "this one (an rdsph.read() or h5py.File left open on it: "
                                     "close it first)"
                                   : "HDF5 could not create it";
        rdsph_output_unlock(o);
        rdsph_err_at(err, RDSPH_EFAIL, path, 0, 0, "cannot create the output file: %s", why);
    }
    return fid;
}

/* The file's attributes and its provenance; -1 when the provenance could
 * not be written. */
static int write_attrs(hid_t fid, const rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    rdsph_h5_attr_str(fid, "rdsph_version", rdsph_version());
    rdsph_h5_attr_str(fid, "rdsph_revision", rdsph_revision());
    rdsph_h5_attr_str(fid, "case_file", c->file);
    /* provenance in full as datasets; the attributes (read by older
     * tools) only while they fit HDF5's compact attribute storage */
    int prc = rdsph_h5_text_ds(fid, "provenance/case", c->resolved ? c->resolved : "");
    prc |= rdsph_h5_text_ds(fid, "provenance/case_effective", c->effective ? c->effective : "");
    prc |= rdsph_h5_text_ds(fid, "provenance/case_file", c->file);
    char *inputs = rdsph_inputs_manifest(c); /* what a restart checks */
    prc |= !inputs || rdsph_h5_text_ds(fid, "provenance/inputs", inputs);
    free(inputs);
    if (prc)
        return -1;
    if (!c->resolved || strlen(c->resolved) < 60000)
        rdsph_h5_attr_str(fid, "case", c->resolved ? c->resolved : "");
    rdsph_h5_attr_vec(fid, "mass0", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, s->mass0);
    if (!c->effective || strlen(c->effective) < 60000)
        rdsph_h5_attr_str(fid, "case_effective", c->effective ? c->effective : "");
    rdsph_h5_attr_str(fid, "description", c->description);
    rdsph_h5_attr_str(
        fid, "units",
        "rdsph is unit-agnostic: lengths in the case's length unit, C in mass/length^dim, "
        "Gamma in mass/length^(dim-1), time in the case's time unit");
    rdsph_h5_attr_int(fid, "dimension", c->dim);
    rdsph_h5_attr_num(fid, "dx", c->dx);
    rdsph_h5_attr_num(fid, "volume", L->V);
    char buf[4096];
    size_t u = 0;
    buf[0] = 0;
    for (int k = 0; k < c->nif; k++) {
        const rdsph_plugin *p = c->ifc[k].plugin;
        u += (size_t)snprintf(buf + u, sizeof buf - u, "%s%s: %s %s (%s)", k ? "; " : "",
                              c->ifc[k].name, p->model.name,
                              p->model.version ? p->model.version : "", p->path);
        if (u >= sizeof buf)
            break;
    }
    rdsph_h5_attr_str(fid, "plugins", buf);
    return 0;
}

/* The particles' positions, phases (ph, this rank's rows), cells, and per
 * species the solubility, the surface area and the cut cells' volumes;
 * nonzero when a write failed. */
static int write_particles(rdsph_output *o, const rdsph_sim *s, const unsigned char *ph)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    const hid_t fid = (hid_t)o->fid;
    char buf[4096];
    int rc;
    hsize_t d2[2] = {L->nint, 3}, d1[1] = {L->nint};
    (void)d1;
    (void)d2;
    void *pctx[2] = {o, (void *)L};
    rc = rdsph_h5_write_rows(fid, "particles/position", L->nint, 3, fill_positions, pctx, o->buf,
                             L->nint, rdsph_output_units('x', c->dim), c->zlevel);
    rc |= rdsph_h5_write_z(fid, "particles/phase", H5T_NATIVE_UCHAR, 1, d1, ph,
                           "1 (an index into the attribute phases)", c->zlevel);
    /* the XDMF topology's connectivity: viewers that read cells (ParaView's
     * Xdmf3 readers, meshio) need it written out */
    rc |= rdsph_h5_write_rows_as(
        fid, "particles/vertex", H5T_NATIVE_LLONG, L->nint, 1, fill_vertex, NULL, o->buf, L->nint,
        "1 (the XDMF Polyvertex cells: particle r is vertex r)", c->zlevel);
    o->vertex = 1;
    for (int sp = 0; sp < c->nsp; sp++) {
        unsigned char sol[RDSPH_MAXPH] = {0};
        for (int p = 0; p < c->nph && p < RDSPH_MAXPH; p++)
            sol[p] = (unsigned char)c->sp[sp].soluble[p];
        hsize_t dp[1] = {(hsize_t)c->nph};
        snprintf(buf, sizeof buf, "species/%s/soluble", c->sp[sp].name);
        rc |= rdsph_h5_write_z(fid, buf, H5T_NATIVE_UCHAR, 1, dp, sol,
                               "1 (per phase, in the order of the attribute phases: 1 soluble)", 0);
        if (rdsph_output_surface_area(o, s, sp)) {
            snprintf(buf, sizeof buf, "particles/surface_area/%s", c->sp[sp].name);
            rc |= rdsph_h5_field(fid, buf, o->buf, L->nint, rdsph_output_units('A', c->dim),
                                 c->zlevel);
        }
        if (s->sc.vol[sp]) { /* cut cells (domain.walls: cut): the volumes masses weigh by */
            for (size_t q = o->q0; q < o->q1; q++)
                o->buf[q] = L->V * s->sc.vol[sp][o->lat[q]];
            snprintf(buf, sizeof buf, "particles/volume/%s", c->sp[sp].name);
            rc |= rdsph_h5_field(fid, buf, o->buf, L->nint, rdsph_output_units('V', c->dim),
                                 c->zlevel);
        }
    }
    rc |= rdsph_output_describe(fid, s);
    return rc;
}

int rdsph_output_open(rdsph_output *o, const char *path, const rdsph_sim *s, rdsph_err *err)
{
    memset(o, 0, sizeof *o);
    const rdsph_lattice *L = &s->sc.L;
    const rdsph_case *c = s->c;
    o->root = !rdsph_par_on(L) || L->par->rank == 0;
    o->fid = -1;
    /* every rank: its share of the particles (all of them in a serial run) */
    const int lrc = rdsph_par_agree(L, rdsph_output_lattice(o, s), NULL, 0, NULL, 0);
    /* the checks see the same file system on every rank */
    int rc = rdsph_output_check_path(c, path, err);
    if (!rc)
        rc = rdsph_output_reference_check(c, err);
    if (!rc && o->root)
        rc = rdsph_output_lock(o, path, err);
    rc = rdsph_par_agree(L, rc, (char *)err, sizeof *err, NULL, 0);
    if (rc)
        return rc;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    const hid_t fid = create_file(o, path, L, err);
    if (fid < 0)
        return RDSPH_EFAIL;
    o->fid = fid;
    if (rdsph_series_init(&o->ser, s)) /* (the caller closes o, its lock with it) */
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for the series");
    unsigned char *ph = malloc(L->nint);
    if (rdsph_par_agree(L, rdsph_output_paths(o, path) || lrc || !ph, NULL, 0, NULL, 0)) {
        free(ph);
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for output");
    }
    rdsph_output_shared(o, s); /* a distributed run's file: each rank its particles' rows */
    for (size_t n = o->q0; n < o->q1; n++)
        ph[n] = L->phase[o->lat[n]];
    if (write_attrs(fid, s)) {
        free(ph);
        return rdsph_err_at(err, RDSPH_EFAIL, path, 0, 0, "writing the provenance failed");
    }
    rc = write_particles(o, s, ph);
    free(ph);
    if (rc)
        return rdsph_err_at(err, RDSPH_EFAIL, path, 0, 0, "writing the particles failed");
    o->opened = rdsph_wtime();
    H5Fflush(fid, H5F_SCOPE_GLOBAL);
    return 0;
}

/* Free bytes on the file system of path's directory, or HUGE_VAL. */
static double free_bytes(const char *path)
{
    char dir[1100];
    dir_of(path, dir, sizeof dir);
    struct statvfs v;
    if (statvfs(dir, &v) != 0)
        return HUGE_VAL;
    return (double)v.f_bavail * (double)v.f_frsize;
}

/* Rank 0's checks before an output: the count, and room on the disk (a
 * write that runs out of space part-way leaves HDF5's metadata half-written
 * and can damage the outputs before it, so an output that would not fit is
 * not started; the earlier ones stay whole and readable). */
static int room_check(rdsph_output *o, const rdsph_sim *s, rdsph_err *err)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    int rc = 0;
    if (o->nsteps >= RDSPH_MAX_OUTPUTS)
        rc = rdsph_err_at(err, RDSPH_EINPUT, o->path, 0, 0, "more than %d outputs",
                          RDSPH_MAX_OUTPUTS);
    double need = 65536 + 4096.0 * c->nsp;
    for (int sp = 0; sp < c->nsp; sp++)
        need += (c->out_C ? 8.0 : 0) * (double)o->nint + (c->out_G ? 16.0 : 0) * (double)o->nint;
    for (int k = 0; k < c->nif; k++) /* a rank's band times the ranks: an estimate */
        if (s->sc.band[k])
            need += 8.0 * (double)s->sc.band[k]->nbi * rdsph_scene_slots(&s->sc, k) *
                    (rdsph_par_on(L) ? L->par->size : 1);
    const double avail = free_bytes(o->path);
    if (!rc && 1.25 * need > avail)
        rc = rdsph_err_at(err, RDSPH_EFAIL, o->path, 0, 0,
                          "output %d not written: No space left on device (it needs about "
                          "%.3g MB, %.3g MB are free); outputs 0 to %d are complete",
                          o->nsteps, 1.25 * need / 1e6, avail / 1e6, o->nsteps - 1);
    return rc;
}

/* Species sp's G (area-weighted over the interfaces carrying it, their
 * areas in a second field only where more than one does) and m (mass) */
static int write_surface(rdsph_output *o, const rdsph_sim *s, hid_t g, int sp)
{
    const rdsph_case *c = s->c;
    char name[512];
    int rc = 0;
    int carriers = 0;
    for (int k = 0; k < c->nif; k++)
        for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k); a++)
            carriers += c->ifc[k].slot_species[a] == sp;
    if (!carriers)
        return 0;
    double *Gs = o->buf, *As = carriers > 1 ? malloc(sizeof(double) * o->nint) : NULL;
    if (carriers > 1 && !As)
        exit(rdsph_par_abort(RDSPH_EFAIL));
    for (int pass = 0; pass < 2; pass++) {
        for (size_t q = o->q0; q < o->q1; q++)
            Gs[q] = 0;
        for (size_t q = o->q0; As && pass == 0 && q < o->q1; q++)
            As[q] = 0;
        for (int k = 0; k < c->nif; k++)
            for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k); a++) {
                if (c->ifc[k].slot_species[a] != sp)
                    continue;
                const rdsph_band *b = s->sc.band[k];
                for (size_t q = o->q0; q < o->q1; q++) {
                    int e = b->map[o->lat[q]];
                    if (e < 0)
                        continue;
                    if (pass == 1)
                        Gs[q] += s->st.m[k][a][e]; /* the mass */
                    else if (As)
                        Gs[q] += s->st.G[k][a][e] * b->A[e], As[q] += b->A[e];
                    else
                        Gs[q] = b->A[e] > 0 ? s->st.G[k][a][e] * b->A[e] / b->A[e] : 0;
                }
            }
        if (pass == 0) {
            for (size_t q = o->q0; As && q < o->q1; q++)
                Gs[q] = As[q] > 0 ? Gs[q] / As[q] : 0;
            snprintf(name, sizeof name, "G/%s", c->sp[sp].name);
            rc |= rdsph_h5_field(g, name, Gs, o->nint, rdsph_output_units('G', c->dim), c->zlevel);
        } else {
            snprintf(name, sizeof name, "m/%s", c->sp[sp].name);
            rc |= rdsph_h5_field(g, name, Gs, o->nint, "mass", c->zlevel);
        }
    }
    free(As);
    return rc;
}

/* The state a restart reads: surface masses in band order, the run's own
 * bulk between the halves of a Strang step, the inflow book, the ledger,
 * the multirate counters */
static int write_state(rdsph_output *o, const rdsph_sim *s, hid_t g)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    char name[512];
    int rc = 0;
    for (int k = 0; k < c->nif; k++)
        for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k); a++) {
            const double *m = o->raw ? o->raw->m[k][a] : s->st.m[k][a];
            const double *mb = m;
            if (rdsph_par_on(L)) { /* the ranks' own entries, in rank order: the band's order */
                long off, n;
                const long total = rdsph_output_band_share(s, s->sc.band[k], &off, &n);
                snprintf(name, sizeof name, "state/m/%d/%d", k, a);
                long e0, e1;
                rdsph_par_span(L, s->sc.band[k]->idx, (long)s->sc.band[k]->nbi, &e0, &e1);
                rc |= rdsph_h5_write_part(g, name, (hsize_t)total, (hsize_t)off, (hsize_t)n,
                                          n ? m + e0 : (const double[1]){0});
                continue;
            }
            hsize_t db[1] = {s->sc.band[k]->nbi};
            snprintf(name, sizeof name, "state/m/%d/%d", k, a);
            /* band order: dense, incompressible, stored as is */
            rc |= rdsph_h5_write_ds(g, name, H5T_NATIVE_DOUBLE, 1, db,
                                    db[0] ? mb : (const double[1]){0});
        }
    for (int sp = 0; o->raw && sp < c->nsp; sp++)
        if (o->raw->C[sp]) { /* the run's own bulk, between the halves of a Strang step */
            for (size_t q = o->q0; q < o->q1; q++)
                o->buf[q] = o->raw->C[sp][o->lat[q]];
            snprintf(name, sizeof name, "state/C/%s", c->sp[sp].name);
            rc |= rdsph_h5_field(g, name, o->buf, o->nint, rdsph_output_units('C', c->dim),
                                 c->zlevel);
        }
    int due[RDSPH_PLAN_MAX], win[RDSPH_PLAN_MAX];
    double pending[RDSPH_PLAN_MAX];
    for (int i = 0; i < s->plan.n; i++) {
        due[i] = o->raw ? o->raw->due[i] : s->plan.e[i].due;
        pending[i] = o->raw ? o->raw->pending[i] : s->plan.e[i].pending;
        win[i] = o->raw ? o->raw->win[i] : 2 * s->plan.e[i].win + s->plan.e[i].wsync;
    }
    rc |= rdsph_h5_attr_vec(g, "inflow", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, s->inflow);
    rc |= rdsph_h5_attr_vec(g, "inflow_compensation", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp,
                            s->inflow + RDSPH_MAXSP);
    rc |=
        rdsph_h5_attr_vec(g, "ledger", H5T_NATIVE_DOUBLE, (hsize_t)(2 * RDSPH_LEDGER_N), s->ledger);
    rc |= rdsph_output_chemistry(g, s);
    rc |= rdsph_h5_attr_vec(g, "multirate_due", H5T_NATIVE_INT, (hsize_t)s->plan.n, due);
    rc |= rdsph_h5_attr_vec(g, "multirate_pending", H5T_NATIVE_DOUBLE, (hsize_t)s->plan.n, pending);
    rc |= rdsph_h5_attr_vec(g, "multirate_window", H5T_NATIVE_INT, (hsize_t)s->plan.n, win);
    char plan[RDSPH_PLAN_MAX * 160]; /* the order of these counters (restart.c) */
    size_t pl = 0;
    plan[0] = 0;
    for (int i = 0; i < s->plan.n && pl + 160 < sizeof plan; i++) {
        rdsph_plan_key(&s->plan, i, &s->sc, plan + pl, 160);
        pl += strlen(plan + pl);
        plan[pl++] = '\n', plan[pl] = 0;
    }
    rdsph_h5_attr_str(g, "plan", plan);
    double carried[RDSPH_PLAN_MAX]; /* what effects carry between steps */
    for (int i = 0; i < s->plan.n; i++)
        carried[i] = s->plan.e[i].type->carry && s->plan.e[i].state
                         ? s->plan.e[i].type->carry(s->plan.e[i].state)
                         : 0.0;
    rc |= rdsph_h5_attr_vec(g, "carried", H5T_NATIVE_DOUBLE, (hsize_t)s->plan.n, carried);
    return rc;
}

int rdsph_output_write(rdsph_output *o, const rdsph_sim *s, rdsph_err *err)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    const int root = o->root;
    int rc = 0;
    hid_t g = -1;
    char name[512];
    if (root) /* the checks: rank 0's */
        rc = room_check(o, s, err);
    /* every rank goes on, or none (the writes below are collective) */
    rc = rdsph_par_agree(L, rc, NULL, 0, NULL, 0);
    if (rc) {
        if (!root)
            rdsph_err_set(err, rc, "rank 0 could not write output %d", o->nsteps);
        return rc;
    }
    snprintf(name, sizeof name, "steps/%06d", o->nsteps);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    g = H5Gcreate2(o->fid, name, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Pclose(lcpl);
    if (g < 0)
        return rdsph_err_at(err, RDSPH_EFAIL, o->path, 0, 0, "cannot write output");
    /* the mass balance: bulk + surface - initial - inflow, relative
     * (sums by lattice planes: every rank takes part) */
    double bulk[RDSPH_MAXSP], surf[RDSPH_MAXSP], bal[RDSPH_MAXSP];
    for (int sp = 0; sp < c->nsp; sp++) {
        rdsph_sim_mass(s, sp, &bulk[sp], &surf[sp], NULL);
        const double ref = fmax(fabs(s->mass0[sp]), fabs(bulk[sp]) + fabs(surf[sp]));
        const double d = bulk[sp] + surf[sp] - s->mass0[sp] - s->inflow[sp] +
                         s->ledger[RDSPH_LEDGER_CONV(sp)] - s->ledger[RDSPH_LEDGER_CLIP(sp)];
        bal[sp] = ref > 0 ? d / ref : 0;
    }
    const long long step = s->st.step;
    rdsph_h5_attr_num(g, "time", s->st.t);
    rdsph_h5_attr_int(g, "step", step);
    rdsph_h5_attr_num(g, "dt", s->dt);
    double wall = o->wall0 + (o->opened > 0 ? rdsph_wtime() - o->opened : 0);
    rdsph_par_bcast(L, &wall, sizeof wall); /* attributes: the same on every rank */
    rdsph_h5_attr_num(g, "wall_seconds", wall);
    rdsph_h5_attr_vec(g, "bulk_mass", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, bulk);
    rdsph_h5_attr_vec(g, "surface_mass", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, surf);
    rdsph_h5_attr_vec(g, "balance_error", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, bal);
    for (int e = 0; e < 4 && o->extra[e].name; e++) {
        for (size_t q = o->q0; q < o->q1; q++)
            o->buf[q] = o->extra[e].f[o->lat[q]];
        rc |= rdsph_h5_field(g, o->extra[e].name, o->buf, o->nint,
                             o->extra[e].units ? o->extra[e].units : "1", c->zlevel);
    }
    for (int sp = 0; sp < c->nsp; sp++) {
        if (c->out_C) {
            for (size_t q = o->q0; q < o->q1; q++)
                o->buf[q] = s->st.C[sp][o->lat[q]];
            snprintf(name, sizeof name, "C/%s", c->sp[sp].name);
            rc |= rdsph_h5_field(g, name, o->buf, o->nint, rdsph_output_units('C', c->dim),
                                 c->zlevel);
        }
        if (c->out_G)
            rc |= write_surface(o, s, g, sp);
    }
    rc |= write_state(o, s, g);
    rc |= rdsph_output_reference_step(g, o, s);
    rc |= rdsph_series_write(&o->ser, o->fid, s); /* the rows since the last output */
    if (!rc)
        rdsph_h5_attr_num(g, "complete", 1);
    H5Gclose(g);
    if (rc)
        return rdsph_err_at(err, RDSPH_EFAIL, o->path, 0, 0, "writing step %d failed", o->nsteps);
    rc = rdsph_h5_append1(o->fid, "output_times", H5T_NATIVE_DOUBLE, &s->st.t, (hsize_t)o->nsteps,
                          "time");
    rc |=
        rdsph_h5_append1(o->fid, "output_steps", H5T_NATIVE_LLONG, &step, (hsize_t)o->nsteps, "1");
    if (rc)
        return rdsph_err_at(err, RDSPH_EFAIL, o->path, 0, 0, "writing step %d failed", o->nsteps);
    o->times[o->nsteps++] = s->st.t;
    if (H5Fflush(o->fid, H5F_SCOPE_GLOBAL) < 0)
        return rdsph_err_at(err, RDSPH_EFAIL, o->path, 0, 0, "writing step %d failed on flush (%s)",
                            o->nsteps - 1, errno ? strerror(errno) : "HDF5 flush error");
    return rdsph_output_xmf(o, s, err);
}

int rdsph_output_close(rdsph_output *o)
{
    int rc = 0;
    if (o->fid > 0 && H5Fclose(o->fid) < 0)
        rc = -1;
    rdsph_output_unlock(o);
    rdsph_series_fini(&o->ser);
    rdsph_output_reference_free(o);
    free(o->path);
    free(o->xmf);
    free(o->lat);
    free(o->buf);
    free(o->qa);
    memset(o, 0, sizeof *o);
    return rc;
}
