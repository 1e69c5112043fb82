/* restart.c — continuing a run from its output: the state snapshot an
 * interrupt writes between multirate steps, and rdsph_output_resume, which
 * reopens an output, keeps its complete outputs and loads the last one
 * (output.h). */
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "output.h"
#include "output_impl.h"

int rdsph_snapshot_take(rdsph_snapshot *q, const rdsph_sim *s)
{
    memset(q, 0, sizeof *q);
    for (int k = 0; k < s->c->nif; k++)
        for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k); a++) {
            const size_t n = s->sc.band[k]->nb + 1;
            q->m[k][a] = malloc(sizeof(double) * n);
            q->G[k][a] = malloc(sizeof(double) * n);
            if (!q->m[k][a] || !q->G[k][a]) {
                rdsph_snapshot_free(q);
                return -1;
            }
            memcpy(q->m[k][a], s->st.m[k][a], sizeof(double) * (n - 1));
            memcpy(q->G[k][a], s->st.G[k][a], sizeof(double) * (n - 1));
        }
    int open = 0;
    for (int i = 0; i < s->plan.n; i++) {
        q->due[i] = s->plan.e[i].due, q->pending[i] = s->plan.e[i].pending;
        q->win[i] = 2 * s->plan.e[i].win + s->plan.e[i].wsync;
        open |= s->plan.e[i].strang && s->plan.e[i].pending > 0;
    }
    for (int sp = 0; sp < s->c->nsp && open; sp++) {
        q->C[sp] = malloc(sizeof(double) * s->sc.L.np);
        if (!q->C[sp]) {
            rdsph_snapshot_free(q);
            return -1;
        }
        memcpy(q->C[sp] + s->sc.L.w0, s->st.C[sp] + s->sc.L.w0, /* the particles held */
               sizeof(double) * (s->sc.L.w1 - s->sc.L.w0));
    }
    return 0;
}

void rdsph_snapshot_restore(const rdsph_snapshot *q, rdsph_sim *s)
{
    for (int k = 0; k < s->c->nif; k++)
        for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k); a++)
            if (q->m[k][a]) {
                memcpy(s->st.m[k][a], q->m[k][a], sizeof(double) * s->sc.band[k]->nb);
                memcpy(s->st.G[k][a], q->G[k][a], sizeof(double) * s->sc.band[k]->nb);
            }
    for (int i = 0; i < s->plan.n; i++)
        s->plan.e[i].due = q->due[i], s->plan.e[i].pending = q->pending[i],
        s->plan.e[i].win = q->win[i] / 2, s->plan.e[i].wsync = q->win[i] % 2;
    for (int sp = 0; sp < s->c->nsp; sp++)
        if (q->C[sp])
            memcpy(s->st.C[sp] + s->sc.L.w0, q->C[sp] + s->sc.L.w0,
                   sizeof(double) * (s->sc.L.w1 - s->sc.L.w0));
}

void rdsph_snapshot_free(rdsph_snapshot *q)
{
    for (int k = 0; k < RDSPH_MAXIF; k++)
        for (int a = 0; a < RDSPH_MODEL_MAX_SLOTS; a++)
            free(q->m[k][a]), free(q->G[k][a]), q->m[k][a] = q->G[k][a] = NULL;
    for (int sp = 0; sp < RDSPH_MAXSP; sp++)
        free(q->C[sp]), q->C[sp] = NULL;
}

/* n doubles of dataset `name`, exactly n, or -1 */
/* The ledger: this layout, or the one before the round-off books
 * (RDSPH_LEDGER_V1 totals then their compensations; the new ones zero). */
static int ledger_read(hid_t g, double *ledger)
{
    if (!rdsph_output_attr_read(g, "ledger", H5T_NATIVE_DOUBLE, (hsize_t)(2 * RDSPH_LEDGER_N),
                                ledger))
        return 0;
    double old[2 * RDSPH_LEDGER_V1];
    if (rdsph_output_attr_read(g, "ledger", H5T_NATIVE_DOUBLE, (hsize_t)(2 * RDSPH_LEDGER_V1), old))
        return -1;
    memset(ledger, 0, sizeof(double) * 2 * RDSPH_LEDGER_N);
    memcpy(ledger, old, sizeof(double) * RDSPH_LEDGER_V1);
    memcpy(ledger + RDSPH_LEDGER_N, old + RDSPH_LEDGER_V1, sizeof(double) * RDSPH_LEDGER_V1);
    return 0;
}

static int read_ds(hid_t loc, const char *name, hsize_t n, double *v)
{
    if (H5Lexists(loc, name, H5P_DEFAULT) <= 0)
        return -1;
    hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t sp = ds >= 0 ? H5Dget_space(ds) : -1;
    const hssize_t got = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    herr_t rc = got == (hssize_t)n
                    ? (n ? H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) : 0)
                    : -1;
    if (sp >= 0)
        H5Sclose(sp);
    if (ds >= 0)
        H5Dclose(ds);
    return rc < 0 ? -1 : 0;
}

/* The resolved case without the lines a restart may change (description,
 * time, output): the rest must match the file's. */
static char *case_core(const char *text)
{
    char *out = malloc(strlen(text) + 1), *w = out;
    if (!out)
        return NULL;
    int skip = 0; /* inside a top-level section a restart may change */
    for (const char *p = text; *p;) {
        const char *e = strchr(p, '\n');
        const size_t n = e ? (size_t)(e - p + 1) : strlen(p);
        if (*p != ' ' && *p != '-' && *p != '\n')
            skip = !strncmp(p, "time:", 5) || !strncmp(p, "output:", 7) ||
                   !strncmp(p, "description:", 12);
        if (!skip)
            memcpy(w, p, n), w += n;
        p += n;
    }
    *w = 0;
    return out;
}

/* Where two resolved cases first differ: that line of each (theirs, ours:
 * "(none)" past the end), and the top-level key it lies under. */
static void case_diff(const char *a, const char *b, char *key, char *la, char *lb, size_t len)
{
    const char *top = NULL;
    snprintf(key, len, "?");
    for (;;) {
        const char *ea = strchr(a, '\n'), *eb = strchr(b, '\n');
        const size_t na = ea ? (size_t)(ea - a) : strlen(a), nb = eb ? (size_t)(eb - b) : strlen(b);
        if (*a && *a != ' ' && *a != '-' && *a != '#')
            top = a;
        if (na != nb || strncmp(a, b, na) || !*a || !*b) {
            if (!*a && !*b)
                return;
            const size_t sa = strspn(a, " "), sb = strspn(b, " "); /* the indent */
            snprintf(la, len, "%.*s", *a ? (int)(na - sa) : 6, *a ? a + sa : "(none)");
            snprintf(lb, len, "%.*s", *b ? (int)(nb - sb) : 6, *b ? b + sb : "(none)");
            if (top)
                snprintf(key, len, "%.*s", (int)strcspn(top, ":\n"), top);
            return;
        }
        a += na + (ea != NULL), b += nb + (eb != NULL);
    }
}

static char *attr_read_str(hid_t obj, const char *name)
{
    if (H5Aexists(obj, name) <= 0)
        return NULL;
    hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
    hid_t t = a >= 0 ? H5Aget_type(a) : -1;
    const size_t n = t >= 0 ? H5Tget_size(t) : 0;
    char *v = n ? calloc(n + 1, 1) : NULL;
    if (v && H5Aread(a, t, v) < 0)
        free(v), v = NULL;
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    return v;
}

/* A scalar string dataset, or NULL. */
static char *text_read(hid_t loc, const char *name)
{
    if (H5Lexists(loc, "provenance", H5P_DEFAULT) <= 0 || H5Lexists(loc, name, H5P_DEFAULT) <= 0)
        return NULL;
    hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
    hid_t t = ds >= 0 ? H5Dget_type(ds) : -1;
    const size_t n = t >= 0 ? H5Tget_size(t) : 0;
    char *v = n ? calloc(n + 1, 1) : NULL;
    if (v && H5Dread(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0)
        free(v), v = NULL;
    if (t >= 0)
        H5Tclose(t);
    if (ds >= 0)
        H5Dclose(ds);
    return v;
}

/* The first value a restart read that is not finite or not in range, as
 * "attribute 'time' is nan (...)", or NULL: written into why. */
static const char *bad_value(const rdsph_output *o, const rdsph_sim *s, double t, double step,
                             const double *pend, const int *idue, const int *iwin, char *why,
                             size_t len)
{
    const rdsph_case *c = s->c;
    if (!isfinite(t) || t < 0)
        snprintf(why, len, "attribute 'time' is %g (a finite time >= 0)", t);
    else if (!isfinite(step) || step < 0 || step > 1e15 || step != floor(step))
        snprintf(why, len, "attribute 'step' is %g (a whole number >= 0)", step);
    else
        why[0] = 0;
    for (int k = 0; k < o->nsteps && !why[0]; k++)
        if (!isfinite(o->times[k]) || (k && o->times[k] < o->times[k - 1]))
            snprintf(why, len, "the time of output %d is %g (finite, not before output %d's)", k,
                     o->times[k], k - 1);
    for (int sp = 0; sp < c->nsp && !why[0]; sp++)
        if (!isfinite(s->inflow[sp]) || !isfinite(s->inflow[RDSPH_MAXSP + sp]) ||
            !isfinite(s->mass0[sp]))
            snprintf(why, len, "the inflow or initial mass of species '%s' is not finite",
                     c->sp[sp].name);
    for (int q = 0; q < 2 * RDSPH_LEDGER_N && !why[0]; q++)
        if (!isfinite(s->ledger[q]))
            snprintf(why, len, "entry %d of attribute 'ledger' is not finite", q);
    for (int i = 0; i < s->plan.n && !why[0]; i++)
        if (!isfinite(pend[i]) || idue[i] < 0 || idue[i] > 1000000000 || iwin[i] < 0)
            snprintf(why, len,
                     "the multirate counters of effect %d are out of range (due %d, window %d, "
                     "pending %g)",
                     i, idue[i], iwin[i], pend[i]);
    return why[0] ? why : NULL;
}

/* Open path to restart: an HDF5 file that this case (the same resolved
 * case, the same inputs) wrote; its id, or -1 with err set (and o closed). */
static hid_t open_same(rdsph_output *o, const char *path, const rdsph_case *c, rdsph_err *err)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    struct stat sb;
    if (stat(path, &sb) != 0) {
        rdsph_output_unlock(o);
        rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0, "cannot restart from it: %s", strerror(errno));
        return -1;
    }
    if (!S_ISREG(sb.st_mode) || H5Fis_hdf5(path) <= 0) {
        rdsph_output_unlock(o);
        rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                     "cannot restart from it: not an HDF5 file rdsph wrote");
        return -1;
    }
    hid_t fapl = rdsph_output_fapl();
    hid_t fid = H5Fopen(path, H5F_ACC_RDWR, fapl);
    H5Pclose(fapl);
    if (fid < 0) {
        rdsph_output_unlock(o);
        rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0, "cannot open it to restart: %s",
                     access(path, W_OK) ? strerror(errno)
                                        : "HDF5 could not open it (is it open elsewhere: "
                                          "an rdsph.read() or h5py.File left open on it "
                                          "in this process, or another process?)");
        return -1;
    }
    o->fid = fid;
    o->vertex = H5Lexists(fid, "particles", H5P_DEFAULT) > 0 &&
                H5Lexists(fid, "particles/vertex", H5P_DEFAULT) > 0;
    char *theirs = text_read(fid, "provenance/case");
    if (!theirs)
        theirs = attr_read_str(fid, "case");
    char *a = theirs ? case_core(theirs) : NULL, *b = case_core(c->resolved ? c->resolved : "");
    const int same = a && b && !strcmp(a, b);
    char key[160] = "?", la[160] = "", lb[160] = ""; /* case_diff's, each of one size */
    if (!same && a && b)
        case_diff(a, b, key, la, lb, sizeof la);
    free(theirs), free(a), free(b);
    if (!same) {
        rdsph_output_close(o);
        if (la[0])
            rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                         "was not written by this case: beyond time and output, their "
                         "resolved cases first differ under '%s', where the file's has "
                         "'%s' and this one '%s' (restart with the case and the --set "
                         "overrides that wrote it; 'rdsph run CASE --dry-run' prints a "
                         "case resolved)",
                         key, la, lb);
        else
            rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                         "was not written by this case (its resolved case differs beyond "
                         "time and output): restart with the case that wrote it");
        return -1;
    }
    char *then = text_read(fid, "provenance/inputs"); /* (older outputs: none) */
    char *now = then ? rdsph_inputs_manifest(c) : NULL, why[1600] = "out of memory";
    const int changed = then && (!now || rdsph_inputs_differ(then, now, why, sizeof why));
    free(then), free(now);
    if (changed) {
        rdsph_output_close(o);
        rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                     "cannot restart from it: %s: restart with the inputs that wrote it, "
                     "or start a new run",
                     why);
        return -1;
    }
    return fid;
}

/* The file's complete outputs (a cut one after them deleted) and its
 * index of outputs rewritten for them: their count, or minus the error
 * code with err set (and o closed). */
static int complete_outputs(rdsph_output *o, hid_t fid, const char *path, rdsph_err *err)
{
    /* the complete outputs; a cut one after them goes */
    char name[512];
    int K = 0;
    long long *steps = malloc(sizeof(long long) * RDSPH_MAX_OUTPUTS);
    if (!steps) {
        rdsph_output_close(o);
        return -rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for output");
    }
    for (;; K++) {
        snprintf(name, sizeof name, "steps/%06d", K);
        if (K >= RDSPH_MAX_OUTPUTS || H5Lexists(fid, "steps", H5P_DEFAULT) <= 0 ||
            H5Lexists(fid, name, H5P_DEFAULT) <= 0)
            break;
        hid_t g = H5Gopen2(fid, name, H5P_DEFAULT);
        const int whole =
            g >= 0 && H5Aexists(g, "complete") > 0 &&
            rdsph_output_attr_read(g, "time", H5T_NATIVE_DOUBLE, 1, &o->times[K]) == 0 &&
            rdsph_output_attr_read(g, "step", H5T_NATIVE_LLONG, 1, &steps[K]) == 0;
        if (g >= 0)
            H5Gclose(g);
        if (!whole) {
            H5Ldelete(fid, name, H5P_DEFAULT);
            break;
        }
    }
    /* the index of outputs rewritten for the complete ones */
    const int irc = rdsph_output_index_rewrite(fid, o->times, steps, (hsize_t)K);
    free(steps);
    if (K == 0 || irc) {
        rdsph_output_close(o);
        if (irc)
            return -rdsph_err_at(err, RDSPH_EFAIL, path, 0, 0, "cannot rewrite its output index");
        return -rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                             "holds no complete output to restart from");
    }
    return K;
}

/* The effects' step counters (multirate due, pending, window; what they
 * carry) of output group g into the current plan's order: by each
 * effect's key (rdsph_plan_key) and its count among equal keys where the
 * output names its plan's order (attribute "plan", one key a line: plans
 * of other versions may order effects otherwise), else by position.  An
 * effect the output did not have starts synchronised. */
static int plan_counters(hid_t g, const rdsph_sim *s, int *idue, double *pend, int *iwin,
                         double *carried)
{
    int due0[RDSPH_PLAN_MAX], win0[RDSPH_PLAN_MAX] = {0}, from[RDSPH_PLAN_MAX];
    double pend0[RDSPH_PLAN_MAX], car0[RDSPH_PLAN_MAX] = {0};
    char keys[RDSPH_PLAN_MAX][160], *old = attr_read_str(g, "plan");
    int n0 = s->plan.n;
    for (int i = 0; i < s->plan.n; i++) {
        rdsph_plan_key(&s->plan, i, &s->sc, keys[i], sizeof keys[i]);
        from[i] = i;
    }
    if (old) { /* the output's order: each effect from its namesake */
        char *line[RDSPH_PLAN_MAX + 1], *save = NULL;
        n0 = 0;
        for (char *l = strtok_r(old, "\n", &save); l && n0 <= RDSPH_PLAN_MAX;
             l = strtok_r(NULL, "\n", &save))
            line[n0++] = l;
        for (int i = 0; i < s->plan.n && n0 <= RDSPH_PLAN_MAX; i++) {
            int nth = 0;
            for (int j = 0; j < i; j++)
                nth += !strcmp(keys[j], keys[i]);
            from[i] = -1;
            for (int j = 0; j < n0 && from[i] < 0; j++)
                if (!strcmp(line[j], keys[i]) && nth-- == 0)
                    from[i] = j;
        }
    }
    free(old);
    if (n0 > RDSPH_PLAN_MAX)
        return 1;
    int bad = rdsph_output_attr_read(g, "multirate_due", H5T_NATIVE_INT, (hsize_t)n0, due0) ||
              rdsph_output_attr_read(g, "multirate_pending", H5T_NATIVE_DOUBLE, (hsize_t)n0, pend0);
    if (H5Aexists(g, "multirate_window") > 0) /* (older outputs: no window open) */
        bad |= rdsph_output_attr_read(g, "multirate_window", H5T_NATIVE_INT, (hsize_t)n0, win0);
    if (H5Aexists(g, "carried") > 0) /* (older outputs: nothing carried) */
        bad |= rdsph_output_attr_read(g, "carried", H5T_NATIVE_DOUBLE, (hsize_t)n0, car0);
    for (int i = 0; i < s->plan.n; i++) {
        const int j = from[i];
        idue[i] = j >= 0 ? due0[j] : 0, pend[i] = j >= 0 ? pend0[j] : 0;
        iwin[i] = j >= 0 ? win0[j] : 0, carried[i] = j >= 0 ? car0[j] : 0;
    }
    return bad;
}

/* The resume of rdsph_output_resume; with cb (a distributed run's rank
 * 0), the bulk fields go to cb[sp] in the serial order and the surface
 * masses of interface k, mcount[k] of them in band order, to mb[k][a],
 * for the ranks to take their shares (rdsph_output_resume_par). */
static int resume(rdsph_output *o, const char *path, rdsph_sim *s, double **cb,
                  double *(*mb)[RDSPH_MODEL_MAX_SLOTS], const long *mcount, rdsph_err *err)
{
    const rdsph_case *c = s->c;
    if (!cb) { /* a distributed run's rank 0 has its particles' share already */
        memset(o, 0, sizeof *o);
        o->root = 1;
    }
    int rc = rdsph_output_check_path(c, path, err);
    if (!rc)
        rc = rdsph_output_lock(o, path, err);
    if (rc)
        return rc;
    const hid_t fid = open_same(o, path, c, err);
    if (fid < 0) /* (all its refusals are bad input) */
        return RDSPH_EINPUT;
    if (rdsph_output_paths(o, path) || (!cb && rdsph_output_lattice(o, s))) {
        rdsph_output_close(o);
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory for output");
    }
    char name[512], why[1600];
    const int K = complete_outputs(o, fid, path, err);
    if (K < 0) /* -code */
        return -K;
    o->nsteps = K;
    snprintf(name, sizeof name, "steps/%06d", K - 1);
    hid_t g = H5Gopen2(fid, name, H5P_DEFAULT);
    double t = 0, step = 0, pend[RDSPH_PLAN_MAX], carried[RDSPH_PLAN_MAX] = {0};
    int idue[RDSPH_PLAN_MAX], iwin[RDSPH_PLAN_MAX] = {0};
    int bad = g < 0 || rdsph_output_attr_read(g, "time", H5T_NATIVE_DOUBLE, 1, &t) ||
              rdsph_output_attr_read(g, "step", H5T_NATIVE_DOUBLE, 1, &step) ||
              rdsph_output_attr_read(g, "inflow", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, s->inflow) ||
              (H5Aexists(g, "inflow_compensation") > 0 &&
               rdsph_output_attr_read(g, "inflow_compensation", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp,
                                      s->inflow + RDSPH_MAXSP)) ||
              (H5Aexists(g, "ledger") > 0 && ledger_read(g, s->ledger)) ||
              plan_counters(g, s, idue, pend, iwin, carried) ||
              rdsph_output_attr_read(fid, "mass0", H5T_NATIVE_DOUBLE, (hsize_t)c->nsp, s->mass0);
    for (int sp = 0; sp < c->nsp && !bad; sp++) {
        /* the run's own bulk when it differs from the synchronised one */
        snprintf(name, sizeof name, "state/C/%s", c->sp[sp].name);
        if (H5Lexists(g, "state", H5P_DEFAULT) <= 0 || H5Lexists(g, "state/C", H5P_DEFAULT) <= 0 ||
            H5Lexists(g, name, H5P_DEFAULT) <= 0)
            snprintf(name, sizeof name, "C/%s", c->sp[sp].name);
        bad = read_ds(g, name, o->nint, cb ? cb[sp] : o->buf);
        for (size_t q = 0; q < o->nint && !bad && !cb; q++)
            s->st.C[sp][o->lat[q]] = o->buf[q];
    }
    for (int k = 0; k < c->nif && !bad; k++)
        for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k) && !bad; a++) {
            snprintf(name, sizeof name, "state/m/%d/%d", k, a);
            bad = read_ds(g, name, mb ? (hsize_t)mcount[k] : s->sc.band[k]->nbi,
                          mb ? mb[k][a] : s->st.m[k][a]);
        }
    o->wall0 = 0;
    if (g >= 0)
        rdsph_output_attr_read(g, "wall_seconds", H5T_NATIVE_DOUBLE, 1, &o->wall0);
    for (int i = 0; i < s->plan.n && !bad; i++)
        if (s->plan.e[i].type->carry_set && s->plan.e[i].state) {
            bad |= !isfinite(carried[i]) || carried[i] < 0;
            s->plan.e[i].type->carry_set(s->plan.e[i].state, carried[i]);
        }
    o->opened = rdsph_wtime();
    if (!isfinite(o->wall0) || o->wall0 < 0)
        o->wall0 = 0; /* a statistic only */
    if (g >= 0)
        H5Gclose(g);
    if (!bad && bad_value(o, s, t, step, pend, idue, iwin, why, sizeof why)) {
        rdsph_output_close(o);
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "cannot restart from output %d: its %s: the file is damaged or was "
                            "not written by rdsph",
                            K - 1, why);
    }
    if (bad) {
        rdsph_output_close(o);
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "output %d does not hold the state a restart needs (bulk fields, "
                            "surface masses, counters): was it written with output.fields "
                            "limited, or by another version of rdsph?",
                            K - 1);
    }
    s->st.t = t;
    s->st.step = (long)step;
    if (rdsph_series_init(&o->ser, s) || rdsph_series_resume(&o->ser, fid, t)) {
        rdsph_output_close(o);
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "its /series cannot be read back (a damaged file?)");
    }
    for (int i = 0; i < s->plan.n; i++)
        s->plan.e[i].due = idue[i], s->plan.e[i].pending = pend[i], s->plan.e[i].win = iwin[i] / 2,
        s->plan.e[i].wsync = iwin[i] % 2;
    for (int k = 0; k < c->nif && !cb; k++)
        if (s->sc.band[k])
            if (rdsph_band_average(s->sc.band[k], &s->sc.L, rdsph_scene_slots(&s->sc, k),
                                   s->st.m[k], s->st.G[k]))
                return rdsph_err_set(err, RDSPH_ENOMEM,
                                     "out of memory for the surface concentrations");
    return rdsph_output_xmf(o, s, err);
}

int rdsph_output_resume(rdsph_output *o, const char *path, rdsph_sim *s, rdsph_err *err)
{
    return resume(o, path, s, NULL, NULL, NULL, err);
}

int rdsph_output_resume_par(rdsph_output *o, const char *path, rdsph_sim *s, rdsph_err *err)
{
    const rdsph_lattice *L = &s->sc.L;
    if (!rdsph_par_on(L))
        return rdsph_output_resume(o, path, s, err);
    const rdsph_case *c = s->c;
    const int root = L->par->rank == 0, nr = L->par->size;
    /* every rank's share of each band, in rank order: the band's order */
    long *ba = malloc(sizeof(long) * (size_t)(nr + 1) * RDSPH_MAXIF), mcount[RDSPH_MAXIF] = {0};
    long own[RDSPH_MAXIF][2] = {{0}};
    double *cb[RDSPH_MAXSP] = {0}, *mb[RDSPH_MAXIF][RDSPH_MODEL_MAX_SLOTS] = {{0}};
    int rc = ba ? 0 : RDSPH_EFAIL;
    for (int k = 0; k < c->nif && ba; k++) {
        const rdsph_band *b = s->sc.band[k];
        if (b)
            rdsph_par_span(L, b->idx, (long)b->nbi, &own[k][0], &own[k][1]);
        rdsph_par_ranges(L, own[k][1] - own[k][0], ba + (size_t)k * (size_t)(nr + 1));
        mcount[k] = ba[(size_t)k * (size_t)(nr + 1) + (size_t)nr];
    }
    for (int sp = 0; sp < c->nsp && !rc; sp++)
        rc = !(cb[sp] = malloc(sizeof(double) * L->nint)) ? RDSPH_EFAIL : 0;
    for (int k = 0; k < c->nif && !rc; k++)
        for (int a = 0; s->sc.band[k] && a < rdsph_scene_slots(&s->sc, k) && !rc; a++)
            rc = !(mb[k][a] = malloc(sizeof(double) * ((size_t)mcount[k] + 1))) ? RDSPH_EFAIL : 0;
    memset(o, 0, sizeof *o);
    o->fid = -1, o->root = root;
    if (rdsph_output_lattice(o, s) || (!root && rdsph_output_paths(o, path)))
        rc = RDSPH_EFAIL; /* every rank: its share of the particles */
    if (!rc && root)      /* rank 0 reads the file as a serial run would */
        rc = resume(o, path, s, cb, mb, mcount, err);
    rc = rdsph_par_agree(L, rc, (char *)err, sizeof *err, NULL, 0);
    if (!rc) { /* the counters to all, then each rank's particles and band entries */
        rdsph_par_bcast(L, &s->st.t, sizeof s->st.t);
        rdsph_par_bcast(L, &s->st.step, sizeof s->st.step);
        rdsph_par_bcast(L, s->mass0, sizeof(double) * (size_t)c->nsp);
        rdsph_par_bcast(L, s->inflow, sizeof(double) * 2 * RDSPH_MAXSP);
        rdsph_par_bcast(L, s->ledger, sizeof(double) * 2 * RDSPH_LEDGER_N);
        rdsph_par_bcast(L, &o->nsteps, sizeof o->nsteps);
        rdsph_par_bcast(L, &o->wall0, sizeof o->wall0);
        /* the series: rank 0 read it back; every rank records and writes */
        rdsph_series *q = &o->ser;
        if (!root && rdsph_series_init(q, s))
            rc = RDSPH_EFAIL;
        rdsph_par_bcast(L, &q->nrows, sizeof q->nrows);
        rdsph_par_bcast(L, &q->written, sizeof q->written);
        rdsph_par_bcast(L, &q->started, sizeof q->started);
        rdsph_par_bcast(L, &q->next, sizeof q->next);
        rdsph_par_bcast(L, &q->last_t, sizeof q->last_t);
        rdsph_par_bcast(L, q->last_inflow, sizeof q->last_inflow);
        rdsph_par_bcast(L, q->flux, sizeof q->flux);
        rdsph_par_bcast(L, q->src_in, sizeof q->src_in);
        if (!root && q->nrows) {
            free(q->rows);
            q->rows = malloc(sizeof(double) * q->nrows * (size_t)q->ncol);
            q->cap = q->rows ? q->nrows : 0;
            if (!q->rows)
                rc = RDSPH_EFAIL; /* (the bcast below needs the buffer on every rank) */
        }
        if (q->nrows && q->rows)
            rdsph_par_bcast(L, q->rows, sizeof(double) * q->nrows * (size_t)q->ncol);
        for (int i = 0; i < s->plan.n; i++) {
            rdsph_par_bcast(L, &s->plan.e[i].due, sizeof s->plan.e[i].due);
            rdsph_par_bcast(L, &s->plan.e[i].pending, sizeof s->plan.e[i].pending);
            rdsph_par_bcast(L, &s->plan.e[i].win, sizeof s->plan.e[i].win);
            rdsph_par_bcast(L, &s->plan.e[i].wsync, sizeof s->plan.e[i].wsync);
        }
        for (int sp = 0; sp < c->nsp; sp++) {
            rdsph_par_scatter(L, cb[sp], o->qa, sizeof(double));
            for (size_t q = o->q0; q < o->q1; q++)
                s->st.C[sp][o->lat[q]] = cb[sp][q];
            rdsph_par_halo(L, s->st.C[sp], 1, 0);
        }
        for (int k = 0; k < c->nif; k++) {
            const rdsph_band *b = s->sc.band[k];
            const long *a0 = ba + (size_t)k * (size_t)(nr + 1);
            for (int a = 0; b && a < rdsph_scene_slots(&s->sc, k); a++) {
                rdsph_par_scatter(L, mb[k][a], a0, sizeof(double));
                memcpy(s->st.m[k][a] + own[k][0], mb[k][a] + a0[L->par->rank],
                       sizeof(double) * (size_t)(own[k][1] - own[k][0]));
                rdsph_par_halo_list(L, b->idx, (long)b->nbi, s->st.m[k][a]);
            }
            if (b && rdsph_band_average(b, L, rdsph_scene_slots(&s->sc, k), s->st.m[k], s->st.G[k]))
                rc = rdsph_err_set(err, RDSPH_ENOMEM,
                                   "out of memory for the surface concentrations");
        }
        /* the inflow so far is rank 0's share */
        for (int sp = 0; sp < c->nsp; sp++)
            s->inflow_part[sp] = root ? s->inflow[sp] : 0.0,
            s->inflow_part[RDSPH_MAXSP + sp] = root ? s->inflow[RDSPH_MAXSP + sp] : 0.0;
        for (int q = 0; q < RDSPH_LEDGER_N; q++)
            s->ledger_part[q] = root ? s->ledger[q] : 0.0,
            s->ledger_part[RDSPH_LEDGER_N + q] = root ? s->ledger[RDSPH_LEDGER_N + q] : 0.0;
        /* rank 0 read it alone: now every rank opens it, to write together */
        if (root && o->fid > 0)
            H5Fclose(o->fid);
        hid_t fapl = rdsph_output_fapl_par(L);
        o->fid = H5Fopen(path, H5F_ACC_RDWR, fapl);
        H5Pclose(fapl);
        if (rdsph_par_agree(L, o->fid < 0 ? RDSPH_EFAIL : 0, NULL, 0, NULL, 0))
            rc = rdsph_err_at(err, RDSPH_EFAIL, path, 0, 0, "cannot reopen it on every rank");
        rdsph_output_shared(o, s);
    }
    for (int sp = 0; sp < RDSPH_MAXSP; sp++)
        free(cb[sp]);
    for (int k = 0; k < RDSPH_MAXIF; k++)
        for (int a = 0; a < RDSPH_MODEL_MAX_SLOTS; a++)
            free(mb[k][a]);
    free(ba);
    return rc;
}
