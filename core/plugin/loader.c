/* loader.c — find, open and check reaction-model plugins.
 *
 * The order of checks follows GStreamer and weston: the file opens; the
 * entry symbol exists; the ABI matches; the descriptor is large enough for
 * the required members; the required functions are present; names are well
 * formed.  The entry is a data symbol, so none of this runs plugin code. */
#define _GNU_SOURCE
#define _XOPEN_SOURCE 700 /* realpath */
#include "plugin.h"

#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef RDSPH_PLUGIN_DIR
#define RDSPH_PLUGIN_DIR "/usr/local/lib/rdsph/plugins"
#endif
#ifndef RDSPH_PLUGIN_RELDIR
#define RDSPH_PLUGIN_RELDIR "../lib/rdsph/plugins"
#endif
#ifndef RDSPH_BUILD_ROOT
#define RDSPH_BUILD_ROOT ""
#endif

static int exe_dir(char *buf, size_t len)
{
    ssize_t n = readlink("/proc/self/exe", buf, len - 1);
    if (n <= 0)
        return -1;
    buf[n] = 0;
    char *slash = strrchr(buf, '/');
    if (!slash)
        return -1;
    *slash = 0;
    return 0;
}

_Thread_local const rdsph_registry *rdsph_plugin_registry;

/* the directories of a colon-separated list into dirs[n ...] */
static int add_dirs(char dirs[][1024], int n, int max, const char *list)
{
    if (list && *list) {
        const char *s = list;
        while (*s && n < max) {
            const char *e = strchr(s, ':');
            size_t l = e ? (size_t)(e - s) : strlen(s);
            if (l > 0 && l < 1024) {
                memcpy(dirs[n], s, l);
                dirs[n++][l] = 0;
            }
            s = e ? e + 1 : s + l;
        }
    }
    return n;
}

int rdsph_plugin_search_dirs(char dirs[][1024], int max)
{
    int n = 0;
    if (rdsph_plugin_registry)
        n = add_dirs(dirs, n, max, rdsph_plugin_registry->path);
    n = add_dirs(dirs, n, max, getenv("RDSPH_PLUGIN_PATH"));
    /* the user's own plugins (rdsph new-plugin's `make install PLUGINDIR=`) */
    const char *home = getenv("HOME");
    if (home && *home && n < max && strlen(home) < 990)
        snprintf(dirs[n++], 1024, "%s/.local/lib/rdsph/plugins", home);
    char ed[1024];
    const size_t bl = strlen(RDSPH_BUILD_ROOT);
    if (exe_dir(ed, sizeof ed) == 0) {
        if (bl > 0 && strncmp(ed, RDSPH_BUILD_ROOT, bl) == 0 && (ed[bl] == 0 || ed[bl] == '/') &&
            n < max)
            snprintf(dirs[n++], 1024, "%s/plugins", RDSPH_BUILD_ROOT);
        else if (n < max)
            snprintf(dirs[n++], 1024, "%s/%s", ed, RDSPH_PLUGIN_RELDIR);
    }
    /* where this library is (a program or Python using librdsph lives
     * elsewhere): its build tree's plugins, or LIBDIR/rdsph/plugins */
    static const char here = 0; /* an object of this library, for dladdr */
    Dl_info di;
    if (dladdr(&here, &di) && di.dli_fname && strlen(di.dli_fname) < sizeof ed && n < max) {
        snprintf(ed, sizeof ed, "%s", di.dli_fname);
        char *slash = strrchr(ed, '/');
        if (slash) {
            *slash = 0;
            if (bl > 0 && !strncmp(ed, RDSPH_BUILD_ROOT, bl) && (ed[bl] == 0 || ed[bl] == '/'))
                snprintf(dirs[n++], 1024, "%s/plugins", RDSPH_BUILD_ROOT);
            else
                snprintf(dirs[n++], 1024, "%s/rdsph/plugins", ed);
        }
    }
    if (n < max)
        snprintf(dirs[n++], 1024, "%s", RDSPH_PLUGIN_DIR);
    /* canonical (no bin/../lib), each directory once */
    int m = 0;
    for (int i = 0; i < n; i++) {
        char *r = realpath(dirs[i], NULL);
        if (r && strlen(r) < 1024)
            snprintf(dirs[i], 1024, "%s", r);
        free(r);
        int dup = 0;
        for (int j = 0; j < m && !dup; j++)
            dup = strcmp(dirs[j], dirs[i]) == 0;
        if (!dup && m != i)
            memcpy(dirs[m], dirs[i], 1024);
        m += !dup;
    }
    return m;
}

/* Version 2's members, where the descriptor gives rates() (v2 set). */
static int check_v2(const char *path, const rdsph_model *m, int *v2, rdsph_err *err)
{
    *v2 = m->abi >= 2 && m->struct_size >= RDSPH_MODEL_V2_SIZE && m->rates;
    if (m->abi >= 2 && m->struct_size >= RDSPH_MODEL_V2_SIZE && m->kind != RDSPH_MODEL_WALL &&
        m->kind != RDSPH_MODEL_BULK)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' declares kind %d: RDSPH_MODEL_WALL (0) or "
                            "RDSPH_MODEL_BULK (1) are allowed",
                            m->name, m->kind);
    if (!*v2) {
        if (m->abi >= 2 && m->struct_size >= RDSPH_MODEL_V2_SIZE && m->kind == RDSPH_MODEL_BULK)
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "bulk model '%s' has a NULL rates: a bulk model gives rates() "
                                "and rates_jacobian()",
                                m->name);
        /* a model of one source S: the members of contract 2 mean nothing
         * without rates() */
        if (m->abi >= 2 && m->struct_size >= RDSPH_MODEL_V2_SIZE &&
            (m->roles || m->coupling_j || m->coupling_r || m->rates_jacobian || m->nlaws ||
             m->laws || m->sinks || m->inputs))
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "model '%s' gives source() but also roles, couplings, laws, sinks "
                                "or inputs of contract 2, which only a model with rates() and "
                                "rates_jacobian() has: give rates() (J and R apart) or drop them",
                                m->name);
        return RDSPH_OK;
    }
    if (!m->rates_jacobian)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' has rates() but a NULL rates_jacobian: an analytic "
                            "Jacobian is required",
                            m->name);
    const int bulk = m->kind == RDSPH_MODEL_BULK;
    if (!m->coupling_r || (!bulk && !m->coupling_j))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' has no %s table: declare which inputs each rate "
                            "depends on",
                            m->name, m->coupling_r ? "coupling_j" : "coupling_r");
    if (m->nlaws < 0 || m->nlaws > RDSPH_MODEL_MAX_LAWS || (m->nlaws > 0 && !m->laws))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' declares %d conserved combinations: 0 to %d are "
                            "allowed (RDSPH_MODEL_MAX_LAWS)",
                            m->name, m->nlaws, RDSPH_MODEL_MAX_LAWS);
    for (int l = 0; l < m->nlaws; l++)
        if (!rdsph_name_valid(m->laws[l].name, RDSPH_NAME_LOWER) ||
            (!m->laws[l].wc && !m->laws[l].wg))
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "model '%s': conserved combination %d ('%s') needs a "
                                "well-formed name and weights (wc, wg)",
                                m->name, l, m->laws[l].name ? m->laws[l].name : "(null)");
    if (m->inputs & ~(RDSPH_INPUT_TIME | RDSPH_INPUT_POSITION))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' asks for inputs 0x%x: RDSPH_INPUT_TIME and "
                            "RDSPH_INPUT_POSITION are allowed",
                            m->name, m->inputs);
    const int ns = m->nslots;
    for (int a = 0; a < ns; a++) {
        const int role = m->roles ? m->roles[a] : RDSPH_ROLE_BULK_SURFACE;
        if (role > RDSPH_ROLE_BULK || (bulk && role != RDSPH_ROLE_BULK && m->roles))
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "model '%s': slot '%s' has role %d: %s", m->name, m->slots[a].name,
                                role,
                                bulk ? "every slot of a bulk model is RDSPH_ROLE_BULK"
                                     : "RDSPH_ROLE_BULK_SURFACE, _SURFACE or _BULK are allowed");
        /* a surface-only slot has no J, a bulk-only one no R (a bulk model's r is its R) */
        const unsigned char *own = role == RDSPH_ROLE_SURFACE         ? m->coupling_j
                                   : role == RDSPH_ROLE_BULK && !bulk ? m->coupling_r
                                                                      : NULL;
        for (int q = 0; own && q < 2 * ns; q++)
            if (own[2 * ns * a + q])
                return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                    "model '%s': slot '%s' is %s, so its %s is 0, but its row of "
                                    "%s declares a dependence (a product released into the bulk "
                                    "is a negative J, not an R)",
                                    m->name, m->slots[a].name,
                                    role == RDSPH_ROLE_SURFACE ? "surface-only" : "bulk-only",
                                    role == RDSPH_ROLE_SURFACE ? "J" : "R",
                                    role == RDSPH_ROLE_SURFACE ? "coupling_j" : "coupling_r");
        for (int r = 0; r < ns; r++) {
            const unsigned char *rj = m->coupling_j ? m->coupling_j + 2 * ns * r : NULL;
            const unsigned char *rr = m->coupling_r + 2 * ns * r;
            const int dc = (rj && !bulk && rj[a]) || rr[a],
                      dg = (rj && !bulk && rj[ns + a]) || rr[ns + a];
            if ((dc && role == RDSPH_ROLE_SURFACE) || (dg && (role == RDSPH_ROLE_BULK || bulk)))
                return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                    "model '%s': the coupling says a rate of slot '%s' depends "
                                    "on %s of slot '%s', which as %s has none",
                                    m->name, m->slots[r].name, dc ? "C" : "Gamma", m->slots[a].name,
                                    role == RDSPH_ROLE_SURFACE ? "a surface-only slot"
                                                               : "a bulk-only slot");
        }
    }
    return RDSPH_OK;
}

int rdsph_plugin_check_descriptor(const char *path, const rdsph_model *m, int *v2, rdsph_err *err)
{
    if (m->abi < RDSPH_MODEL_ABI_MIN || m->abi > RDSPH_MODEL_ABI)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "built against ABI %u, this rdsph speaks ABI "
                            "%d to %d: rebuild the plugin against this rdsph's "
                            "rdsph/model.h",
                            m->abi, RDSPH_MODEL_ABI_MIN, RDSPH_MODEL_ABI);
    if (m->struct_size < RDSPH_MODEL_REQUIRED_SIZE)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "descriptor is %zu bytes, smaller than the "
                            "%zu bytes of the required members: rebuild the "
                            "plugin against this rdsph's rdsph/model.h",
                            m->struct_size, (size_t)RDSPH_MODEL_REQUIRED_SIZE);
    if (!rdsph_name_valid(m->name, RDSPH_NAME_LOWER))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model name '%s' is not well formed: use "
                            "lower-case letters, digits and '_', starting "
                            "with a letter",
                            m->name ? m->name : "(null)");
    if (m->nslots < 1 || m->nslots > RDSPH_MODEL_MAX_SLOTS || !m->slots)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' declares %d slots: 1 to %d are "
                            "allowed",
                            m->name, m->nslots, RDSPH_MODEL_MAX_SLOTS);
    for (int a = 0; a < m->nslots; a++)
        if (!rdsph_name_valid(m->slots[a].name, RDSPH_NAME_LOWER))
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "model '%s': slot %d name '%s' is not "
                                "well formed",
                                m->name, a, m->slots[a].name ? m->slots[a].name : "(null)");
    int rc = check_v2(path, m, v2, err);
    if (rc)
        return rc;
    if (!*v2 && !m->source)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' has a NULL source: the source "
                            "function (or, ABI 2, rates) is required",
                            m->name);
    if (!*v2 && !m->jacobian)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' has a NULL jacobian: an analytic "
                            "Jacobian is required",
                            m->name);
    if (!*v2 && !m->coupling)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' has no coupling table: declare "
                            "which inputs each source depends on",
                            m->name);
    if (m->nparams < 0 || m->nparams > RDSPH_MODEL_MAX_PARAMS || (m->nparams > 0 && !m->params))
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "model '%s' declares %d parameters: 0 to %d "
                            "are allowed",
                            m->name, m->nparams, RDSPH_MODEL_MAX_PARAMS);
    for (int a = 0; a < m->nslots; a++) {
        for (int b = 0; b < a; b++)
            if (strcmp(m->slots[a].name, m->slots[b].name) == 0)
                return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                    "model '%s': slot '%s' declared twice", m->name,
                                    m->slots[a].name);
        /* a source may only depend on what its slots declare they read */
        for (int r = 0; r < m->nslots && !*v2; r++) {
            const unsigned char *row = m->coupling + 2 * m->nslots * r;
            if ((row[a] && !(m->slots[a].reads & RDSPH_READS_C)) ||
                (row[m->nslots + a] && !(m->slots[a].reads & RDSPH_READS_G)))
                return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                    "model '%s': coupling says S_%s "
                                    "depends on slot '%s', which does not "
                                    "declare reading it",
                                    m->name, m->slots[r].name, m->slots[a].name);
        }
    }
    for (int k = 0; k < m->nparams; k++) {
        const rdsph_model_param *q = &m->params[k];
        if (!rdsph_name_valid(q->name, 0))
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "model '%s': parameter %d name '%s' is "
                                "not well formed",
                                m->name, k, q->name ? q->name : "(null)");
        for (int j = 0; j < k; j++)
            if (strcmp(m->params[j].name, q->name) == 0)
                return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                    "model '%s': parameter '%s' declared twice (parameters %d "
                                    "and %d): a case could set only the first",
                                    m->name, q->name, j, k);
        if (!(q->min <= q->max) || (!q->required && !(q->def >= q->min && q->def <= q->max)))
            return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                                "model '%s': parameter '%s' default %g "
                                "lies outside its bounds [%g, %g]",
                                m->name, q->name, q->def, q->min, q->max);
    }
    return RDSPH_OK;
}

static int open_file(const char *path, rdsph_plugin **out, rdsph_err *err)
{
    int rc = rdsph_plugin_check_elf(path, err);
    if (rc)
        return rc;
    /* dlopen runs the library's constructors: plugin code */
    rdsph_plugin_guard_install();
    rdsph_plugin_model = path, rdsph_plugin_fn = "a constructor of the library (while loading)";
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    rdsph_plugin_fn = NULL;
    if (!h)
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "cannot open plugin: %s: check that it is a "
                            "shared object built for this machine",
                            dlerror());
    const rdsph_model *const *entry = dlsym(h, RDSPH_MODEL_ENTRY_SYMBOL);
    if (!entry || !*entry) {
        dlclose(h);
        return rdsph_err_at(err, RDSPH_EINPUT, path, 0, 0,
                            "no entry symbol '%s': not an rdsph reaction "
                            "plugin (define one with RDSPH_MODEL_EXPORT)",
                            RDSPH_MODEL_ENTRY_SYMBOL);
    }
    const rdsph_model *m = *entry;
    int v2 = 0;
    rc = rdsph_plugin_check_descriptor(path, m, &v2, err);
    if (rc)
        goto error_dlclose;
    rdsph_plugin *p = calloc(1, sizeof *p);
    if (!p) {
        rc = rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
        goto error_dlclose;
    }
    size_t copy = m->struct_size < sizeof p->model ? m->struct_size : sizeof p->model;
    memcpy(&p->model, m, copy); /* members past the plugin's size stay 0 */
    p->v2 = v2;
    p->handle = h;
    char *canon = realpath(path, NULL);
    p->path = rdsph_strdup(canon ? canon : path);
    free(canon);
    *out = p;
    return RDSPH_OK;

error_dlclose:
    dlclose(h);
    return rc;
}

static int is_path(const char *s)
{
    size_t l = strlen(s);
    return strchr(s, '/') || (l > 3 && strcmp(s + l - 3, ".so") == 0);
}

/* a model registered in process: the descriptor checked and copied */
static int open_registered(const rdsph_model *m, rdsph_plugin **out, rdsph_err *err)
{
    char where[128];
    snprintf(where, sizeof where, "(registered model '%.60s')", m->name);
    int v2 = 0;
    int rc = rdsph_plugin_check_descriptor(where, m, &v2, err);
    if (rc)
        return rc;
    rdsph_plugin *p = calloc(1, sizeof *p);
    if (!p)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
    size_t copy = m->struct_size < sizeof p->model ? m->struct_size : sizeof p->model;
    memcpy(&p->model, m, copy);
    p->v2 = v2;
    p->path = rdsph_strdup(where);
    *out = p;
    return RDSPH_OK;
}

int rdsph_plugin_open(const char *name, rdsph_plugin **out, rdsph_err *err)
{
    *out = NULL;
    const rdsph_registry *reg = rdsph_plugin_registry;
    for (int k = 0; reg && k < reg->n; k++)
        if (!strcmp(reg->m[k]->name, name))
            return open_registered(reg->m[k], out, err);
    if (is_path(name)) {
        if (access(name, R_OK) != 0)
            return rdsph_err_at(err, RDSPH_EINPUT, name, 0, 0,
                                "plugin file not found or not readable: %s", strerror(errno));
        return open_file(name, out, err);
    }
    char dirs[16][1024];
    int nd = rdsph_plugin_search_dirs(dirs, 16);
    for (int d = 0; d < nd; d++) {
        char path[1100];
        snprintf(path, sizeof path, "%s/%s.so", dirs[d], name);
        if (access(path, R_OK) == 0)
            return open_file(path, out, err);
    }
    /* not found: list what is there by file name (NAME.so with NAME a
     * model name), without loading anything: dlopen runs a library's
     * constructors, and a suggestion must not run code */
    static char names_buf[128][64];
    const char *names[128];
    int nn = 0;
    for (int d = 0; d < nd; d++) {
        DIR *dir = opendir(dirs[d]);
        struct dirent *e;
        while (dir && (e = readdir(dir)) && nn < 128) {
            size_t l = strlen(e->d_name);
            if (l < 4 || l - 3 >= sizeof names_buf[0] || strcmp(e->d_name + l - 3, ".so"))
                continue;
            char base[64];
            snprintf(base, sizeof base, "%.*s", (int)(l - 3), e->d_name);
            if (!rdsph_name_valid(base, RDSPH_NAME_LOWER))
                continue;
            int dup = 0;
            for (int i = 0; i < nn && !dup; i++)
                dup = !strcmp(names[i], base);
            if (dup)
                continue;
            snprintf(names_buf[nn], sizeof names_buf[nn], "%s", base);
            names[nn] = names_buf[nn];
            nn++;
        }
        if (dir)
            closedir(dir);
    }
    for (int i = 1; i < nn; i++) /* sorted, as the listing is */
        for (int j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
            const char *t = names[j];
            names[j] = names[j - 1];
            names[j - 1] = t;
        }
    char list[1024], where[1024];
    rdsph_join(list, sizeof list, names, nn);
    const char *dp[16];
    for (int d = 0; d < nd; d++)
        dp[d] = dirs[d];
    rdsph_join(where, sizeof where, dp, nd);
    char hintbuf[128];
    rdsph_did_you_mean(hintbuf, sizeof hintbuf, name, names, nn);
    rdsph_err_set(err, RDSPH_EINPUT,
                  "no reaction model '%s'%s; available: %s (searched %s; "
                  "set RDSPH_PLUGIN_PATH or give a path to the .so)",
                  name, hintbuf, nn ? list : "none", where);
    return RDSPH_EINPUT;
}

void rdsph_plugin_close(rdsph_plugin *p)
{
    if (!p)
        return;
    if (p->handle)
        dlclose(p->handle);
    if (p->ops.ctx && p->ops.free)
        p->ops.free(p->ops.ctx);
    free(p->path);
    free(p);
}

static int cmp_names(const void *a, const void *b)
{
    const rdsph_plugin *pa = *(rdsph_plugin *const *)a;
    const rdsph_plugin *pb = *(rdsph_plugin *const *)b;
    return strcmp(pa->model.name, pb->model.name);
}

int rdsph_plugin_scan(rdsph_plugin ***out, void (*bad)(const char *msg))
{
    char dirs[16][1024];
    int nd = rdsph_plugin_search_dirs(dirs, 16);
    int n = 0, cap = 0;
    rdsph_plugin **list = NULL;
    for (int d = 0; d < nd; d++) {
        DIR *dp = opendir(dirs[d]);
        if (!dp)
            continue;
        struct dirent *de;
        char *files[512];
        int nf = 0;
        while ((de = readdir(dp)) && nf < 512) {
            size_t l = strlen(de->d_name);
            if (l > 3 && strcmp(de->d_name + l - 3, ".so") == 0)
                files[nf++] = rdsph_strdup(de->d_name);
        }
        closedir(dp);
        for (int f = 0; f < nf; f++) {
            char path[1600];
            snprintf(path, sizeof path, "%s/%s", dirs[d], files[f]);
            free(files[f]);
            rdsph_plugin *p;
            rdsph_err e;
            if (open_file(path, &p, &e)) {
                char quoted[RDSPH_ERRLEN + 600];
                if (bad)
                    bad(rdsph_err_format(&e, NULL, quoted, sizeof quoted));
                continue;
            }
            int dup = 0;
            for (int i = 0; i < n; i++)
                dup |= strcmp(list[i]->model.name, p->model.name) == 0;
            if (dup) {
                rdsph_plugin_close(p);
                continue;
            }
            if (n == cap) {
                cap = cap ? 2 * cap : 16;
                rdsph_plugin **nl = realloc(list, (size_t)cap * sizeof *nl);
                if (!nl) {
                    rdsph_plugin_close(p);
                    break;
                }
                list = nl;
            }
            list[n++] = p;
        }
    }
    if (n > 1)
        qsort(list, (size_t)n, sizeof *list, cmp_names);
    *out = list;
    return n;
}

int rdsph_plugin_param_index(const rdsph_model *m, const char *name)
{
    for (int k = 0; k < m->nparams; k++)
        if (strcmp(m->params[k].name, name) == 0)
            return k;
    return -1;
}

int rdsph_plugin_slot_index(const rdsph_model *m, const char *name)
{
    for (int a = 0; a < m->nslots; a++)
        if (strcmp(m->slots[a].name, name) == 0)
            return a;
    return -1;
}

int rdsph_model_eval1(const rdsph_plugin *p, const double *par, double t, const double *x,
                      const double *C, const double *G, double *J, double *R, double *dJdC,
                      double *dJdG, double *dRdC, double *dRdG)
{
    const rdsph_model *m = &p->model;
    const int ns = m->nslots;
    const size_t v = sizeof(double) * (size_t)ns, j = v * (size_t)ns;
    double *outs[] = {J, R}, *jacs[] = {dJdC, dJdG, dRdC, dRdG};
    for (int q = 0; q < 2; q++)
        if (outs[q])
            memset(outs[q], 0, v);
    for (int q = 0; q < 4; q++)
        if (jacs[q])
            memset(jacs[q], 0, j);
    int rc = 0;
    if (p->v2) {
        const rdsph_model_env env = {t, x};
        double Jt[RDSPH_MODEL_MAX_SLOTS] = {0}, Rt[RDSPH_MODEL_MAX_SLOTS] = {0};
        double t0[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
        double t1[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
        double t2[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
        double t3[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
        const int bulk = m->kind == RDSPH_MODEL_BULK;
        if (J || R)
            rc = rdsph_plugin_rates(p, par, &env, 1, C, bulk ? NULL : G, bulk ? NULL : (J ? J : Jt),
                                    R ? R : Rt);
        if (!rc && (dJdC || dJdG || dRdC || dRdG))
            rc = rdsph_plugin_rates_jacobian(p, par, &env, 1, C, bulk ? NULL : G,
                                             bulk   ? NULL
                                             : dJdC ? dJdC
                                                    : t0,
                                             bulk   ? NULL
                                             : dJdG ? dJdG
                                                    : t1,
                                             dRdC ? dRdC : t2,
                                             bulk   ? NULL
                                             : dRdG ? dRdG
                                                    : t3);
        return rc;
    }
    double S[RDSPH_MODEL_MAX_SLOTS] = {0};
    double dC[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
    double dG[RDSPH_MODEL_MAX_SLOTS * RDSPH_MODEL_MAX_SLOTS] = {0};
    if ((J || R) && (rc = rdsph_plugin_source(p, par, 1, C, G, S)))
        return rc;
    for (int q = 0; q < 2; q++)
        if (outs[q])
            memcpy(outs[q], S, v);
    if ((dJdC || dJdG || dRdC || dRdG) && (rc = rdsph_plugin_jacobian(p, par, 1, C, G, dC, dG)))
        return rc;
    if (dJdC)
        memcpy(dJdC, dC, j);
    if (dRdC)
        memcpy(dRdC, dC, j);
    if (dJdG)
        memcpy(dJdG, dG, j);
    if (dRdG)
        memcpy(dRdG, dG, j);
    return 0;
}
