/* plugins.c — `rdsph plugins` and `rdsph check-plugin`: introspection of
 * reaction models in the manner of gst-inspect, and the conformance
 * battery (`rdsph new-plugin`: new_plugin.c). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../case/mech.h"
#include "../plugin/plugin.h"
#include "cli.h"

/* Whether spec is CASE.yaml:ENTRY (or .yml); the file into file. */
int rdsph_cli_case_spec(const char *spec, char *file, size_t len, const char **entry)
{
    const char *colon = strrchr(spec, ':');
    if (!colon || !colon[1])
        return 0;
    const size_t l = (size_t)(colon - spec);
    if (!((l > 5 && !strncmp(colon - 5, ".yaml", 5)) || (l > 4 && !strncmp(colon - 4, ".yml", 4))))
        return 0;
    if (l >= len)
        return 0;
    memcpy(file, spec, l);
    file[l] = 0;
    *entry = colon + 1;
    return 1;
}

int rdsph_cli_case_model_open(void *u, const char *spec, rdsph_plugin **pl, rdsph_err *err)
{
    rdsph_cli_case_model *cm = u;
    char file[1024];
    const char *entry;
    if (!rdsph_cli_case_spec(spec, file, sizeof file, &entry))
        return rdsph_err_set(err, RDSPH_EINPUT, "'%s' is not CASE.yaml:ENTRY", spec);
    memset(&cm->c, 0, sizeof cm->c);
    if (rdsph_case_load(&cm->c, file, NULL, NULL, 0, err)) {
        rdsph_case_fini(&cm->c);
        return RDSPH_EINPUT;
    }
    cm->loaded = 1;
    *pl = rdsph_case_entry_model(&cm->c, entry, &cm->params);
    if (!*pl) {
        char names[1024] = "";
        size_t o = 0;
        for (int k = 0; k < cm->c.nif && o < sizeof names; k++)
            o += (size_t)snprintf(names + o, sizeof names - o, "%s%s", o ? ", " : "",
                                  cm->c.ifc[k].name);
        for (int r = 0; r < cm->c.nrx && o < sizeof names; r++)
            o += (size_t)snprintf(names + o, sizeof names - o, "%s%s", o ? ", " : "",
                                  cm->c.rx[r].name);
        rdsph_err_set(err, RDSPH_EINPUT,
                      "%s has no interface or reaction '%s' (its interfaces and reactions: %s)",
                      file, entry, o ? names : "none");
        rdsph_case_fini(&cm->c);
        cm->loaded = 0;
        return RDSPH_EINPUT;
    }
    return 0;
}

void rdsph_cli_case_model_close(void *u, rdsph_plugin *pl)
{
    rdsph_cli_case_model *cm = u;
    (void)pl; /* the case owns it */
    if (cm->loaded)
        rdsph_case_fini(&cm->c);
    cm->loaded = 0;
}

/* The length of the well-formed UTF-8 sequence at s (1-4), or 0. */
static int utf8_len(const unsigned char *s)
{
    const int n = s[0] < 0x80             ? 1
                  : (s[0] & 0xE0) == 0xC0 ? 2
                  : (s[0] & 0xF0) == 0xE0 ? 3
                  : (s[0] & 0xF8) == 0xF0 ? 4
                                          : 0;
    for (int i = 1; i < n; i++)
        if ((s[i] & 0xC0) != 0x80)
            return 0;
    if ((n == 2 && s[0] < 0xC2) || (n == 3 && s[0] == 0xE0 && s[1] < 0xA0) ||
        (n == 4 && (s[0] > 0xF4 || (s[0] == 0xF0 && s[1] < 0x90))))
        return 0; /* overlong or beyond U+10FFFF */
    return n;
}

/* A JSON string: escaped, and a byte that is not UTF-8 (a plugin's
 * summary may hold anything) written as U+FFFD. */
void rdsph_cli_json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; p && *p;) {
        const int n = utf8_len(p);
        if (n == 0) {
            fputs("\\ufffd", f);
            p++;
            continue;
        }
        if (*p == '"' || *p == '\\')
            fputc('\\', f);
        if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fwrite(p, 1, (size_t)n, f);
        p += n;
    }
    fputc('"', f);
}

void rdsph_cli_json_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.17g", v);
    else
        fputs("null", f); /* JSON has no infinity: null means unbounded */
}

static const char *kind_name(const rdsph_model *m)
{
    return m->kind == RDSPH_MODEL_BULK ? "bulk" : "wall";
}

static const char *role_name(const rdsph_model *m, int a)
{
    static const char *const names[] = {"bulk-and-surface", "surface-only", "bulk-only"};
    const int r = rdsph_model_role(m, a);
    return r >= 0 && r <= RDSPH_ROLE_BULK ? names[r] : "?";
}

/* one coupling table as {"slot": ["C:x", ...], ...} */
static void json_coupling(const rdsph_model *m, const unsigned char *cp)
{
    printf("{");
    for (int a = 0; a < m->nslots; a++) {
        printf("%s", a ? ", " : "");
        rdsph_cli_json_str(stdout, m->slots[a].name);
        printf(": [");
        int first = 1;
        for (int j = 0; j < 2 * m->nslots; j++)
            if (cp[a * 2 * m->nslots + j]) {
                printf("%s\"%s:%s\"", first ? "" : ", ", j < m->nslots ? "C" : "G",
                       m->slots[j % m->nslots].name);
                first = 0;
            }
        printf("]");
    }
    printf("}");
}

/* a version-2 model's couplings, conserved combinations and sinks */
static void json_v2(const rdsph_model *m)
{
    if (m->coupling_j) {
        printf(",\n   \"coupling_J\": ");
        json_coupling(m, m->coupling_j);
    }
    printf(",\n   \"coupling_R\": ");
    json_coupling(m, m->coupling_r);
    printf(",\n   \"conserved\": [");
    for (int l = 0; l < m->nlaws; l++) {
        printf("%s{\"name\": ", l ? ", " : "");
        rdsph_cli_json_str(stdout, m->laws[l].name);
        const double *w[2] = {m->laws[l].wc, m->laws[l].wg};
        for (int h = 0; h < 2; h++) {
            printf(", \"%s\": {", h ? "surface" : "bulk");
            int first = 1;
            for (int a = 0; a < m->nslots && w[h]; a++)
                if (w[h][a] != 0) {
                    printf("%s", first ? "" : ", ");
                    rdsph_cli_json_str(stdout, m->slots[a].name);
                    printf(": %.17g", w[h][a]);
                    first = 0;
                }
            printf("}");
        }
        printf("}");
    }
    printf("],\n   \"sinks\": [");
    int first = 1;
    for (int a = 0; a < m->nslots && m->sinks; a++)
        if (m->sinks[a]) {
            printf("%s", first ? "" : ", ");
            rdsph_cli_json_str(stdout, m->slots[a].name);
            first = 0;
        }
    printf("]");
}

static void print_json(rdsph_plugin **list, int n)
{
    printf("{\"abi\": %d, \"models\": [", RDSPH_MODEL_ABI);
    for (int i = 0; i < n; i++) {
        const rdsph_model *m = &list[i]->model;
        printf("%s\n  {\"name\": ", i ? "," : "");
        rdsph_cli_json_str(stdout, m->name);
        printf(", \"version\": ");
        rdsph_cli_json_str(stdout, m->version);
        printf(", \"summary\": ");
        rdsph_cli_json_str(stdout, m->summary);
        printf(", \"file\": ");
        rdsph_cli_json_str(stdout, list[i]->path);
        printf(", \"kind\": \"%s\", \"contract\": %d", kind_name(m), list[i]->v2 ? 2 : 1);
        printf(",\n   \"slots\": [");
        for (int a = 0; a < m->nslots; a++) {
            const unsigned r = rdsph_model_reads(list[i], a);
            printf("%s{\"name\": ", a ? ", " : "");
            rdsph_cli_json_str(stdout, m->slots[a].name);
            printf(", \"role\": \"%s\", \"reads_C\": %s, \"reads_G\": %s}", role_name(m, a),
                   r & RDSPH_READS_C ? "true" : "false", r & RDSPH_READS_G ? "true" : "false");
        }
        printf("],\n   \"parameters\": [");
        for (int k = 0; k < m->nparams; k++) {
            const rdsph_model_param *q = &m->params[k];
            printf("%s\n     {\"name\": ", k ? "," : "");
            rdsph_cli_json_str(stdout, q->name);
            printf(", \"required\": %s, \"default\": ", q->required ? "true" : "false");
            if (q->required)
                fputs("null", stdout);
            else
                rdsph_cli_json_num(stdout, q->def);
            printf(", \"unit\": ");
            rdsph_cli_json_str(stdout, q->unit);
            printf(", \"min\": ");
            rdsph_cli_json_num(stdout, q->min);
            printf(", \"max\": ");
            rdsph_cli_json_num(stdout, q->max);
            printf(", \"doc\": ");
            rdsph_cli_json_str(stdout, q->doc);
            printf("}");
        }
        printf("]");
        if (list[i]->v2)
            json_v2(m);
        else {
            printf(",\n   \"coupling\": ");
            json_coupling(m, m->coupling);
        }
        printf(",\n   \"equilibrium\": %s}", m->equilibrium ? "true" : "false");
    }
    printf("\n]}\n");
}

static void text_coupling(const rdsph_model *m, const unsigned char *cp, const char *what)
{
    const int ns = m->nslots, cols = m->kind == RDSPH_MODEL_BULK ? ns : 2 * ns;
    printf("  coupling of %s (rows %s_a; x = depends on):\n    %-10s", what, what, "");
    for (int j = 0; j < cols; j++) {
        char h[80];
        snprintf(h, sizeof h, "%s:%s", j < ns ? "C" : "G", m->slots[j % ns].name);
        printf(" %-8s", h);
    }
    printf("\n");
    for (int a = 0; a < ns; a++) {
        printf("    %s:%-8s", what, m->slots[a].name);
        for (int j = 0; j < cols; j++)
            printf(" %-8s", cp[a * 2 * ns + j] ? "x" : ".");
        printf("\n");
    }
}

static void print_text(rdsph_plugin **list, int n)
{
    for (int i = 0; i < n; i++) {
        const rdsph_model *m = &list[i]->model;
        printf("%s%s %s — %s\n  file: %s\n", i ? "\n" : "", m->name, m->version ? m->version : "",
               m->summary ? m->summary : "", list[i]->path);
        printf("  kind: %s model, contract %d%s\n", kind_name(m), list[i]->v2 ? 2 : 1,
               list[i]->v2 ? (m->kind == RDSPH_MODEL_BULK ? " (r = dC/dt per particle)"
                                                          : " (J from the bulk, R on the surface)")
                           : " (one source S per slot: J = R = S)");
        printf("  slots:\n");
        for (int a = 0; a < m->nslots; a++) {
            const unsigned r = rdsph_model_reads(list[i], a);
            printf("    %-12s %-17s reads %s%s%s%s\n", m->slots[a].name, role_name(m, a),
                   r & RDSPH_READS_C ? "C" : "", (r & 3u) == 3u ? ", " : "",
                   r & RDSPH_READS_G ? "Gamma" : (r ? "" : "nothing"),
                   m->sinks && m->sinks[a] ? " (a sink)" : "");
        }
        printf("  parameters:%s\n", m->nparams ? "" : " none");
        for (int k = 0; k < m->nparams; k++) {
            const rdsph_model_param *q = &m->params[k];
            char def[40];
            if (q->required)
                snprintf(def, sizeof def, "required");
            else
                snprintf(def, sizeof def, "default %g", q->def);
            printf("    %-10s %-16s [%g, %g] %-18s %s\n", q->name, def, q->min, q->max,
                   q->unit ? q->unit : "", q->doc ? q->doc : "");
        }
        if (list[i]->v2) {
            if (m->coupling_j)
                text_coupling(m, m->coupling_j, "J");
            text_coupling(m, m->coupling_r, m->kind == RDSPH_MODEL_BULK ? "r" : "R");
            printf("  conserved:%s\n", m->nlaws ? "" : " none declared");
            for (int l = 0; l < m->nlaws; l++) {
                printf("    %-12s", m->laws[l].name);
                const double *w[2] = {m->laws[l].wc, m->laws[l].wg};
                for (int h = 0; h < 2; h++)
                    for (int a = 0; a < m->nslots && w[h]; a++)
                        if (w[h][a] != 0)
                            printf(" %+g %s_%s", w[h][a], h ? "Gamma" : "C", m->slots[a].name);
                printf("%s%s\n", m->laws[l].doc && *m->laws[l].doc ? "  — " : "",
                       m->laws[l].doc ? m->laws[l].doc : "");
            }
        } else
            text_coupling(m, m->coupling, "S");
        printf("  equilibrium: %s\n", m->equilibrium ? "declared" : "none");
    }
}

static void warn_bad(const char *msg)
{
    fprintf(stderr, "rdsph plugins: warning: skipped %s\n", msg);
}

/* One line a model: name, version, slots, summary, file. */
static void print_lines(rdsph_plugin **list, int n)
{
    int w = 4;
    for (int i = 0; i < n; i++)
        if ((int)strlen(list[i]->model.name) > w)
            w = (int)strlen(list[i]->model.name);
    for (int i = 0; i < n; i++) {
        const rdsph_model *m = &list[i]->model;
        char slots[256] = "";
        size_t u = 0;
        for (int a = 0; a < m->nslots && u < sizeof slots; a++)
            u += (size_t)snprintf(slots + u, sizeof slots - u, "%s%s", a ? "," : "",
                                  m->slots[a].name);
        printf("%-*s %-6s %-4s %-18s %s  (%s)\n", w, m->name, m->version ? m->version : "",
               kind_name(m), slots, m->summary ? m->summary : "", list[i]->path);
    }
}

static const rdsph_cli_opt plugins_opts[] = {
    {"json", 'j', 0, NULL,
     "the same as JSON (the form is in the installed\ndocs, share/doc/rdsph/plugins-json.md)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_plugins_cmd = {
    "plugins",
    "list the reaction models found, or show one",
    "[NAME|PATH|CASE.yaml:ENTRY]",
    "Without NAME: one line a model in the plugin search path (name,\n"
    "version, slots, summary, file).  With NAME (or the path of a .so): that\n"
    "model in full: file, species slots and what they read, parameters\n"
    "(default, bounds, unit, meaning), the coupling matrix, a declared\n"
    "equilibrium.  The search path: $RDSPH_PLUGIN_PATH (colon-separated),\n"
    "~/.local/lib/rdsph/plugins, the installed plugin directory.  With\n"
    "CASE.yaml:ENTRY: the model of that interface or reaction of a case file;\n"
    "for a mechanism also its species, reactions, rate laws and conservation\n"
    "laws (docs/mechanisms.md).\n",
    plugins_opts,
    NULL,
    rdsph_cli_plugins};

int rdsph_cli_plugins(int argc, char **argv)
{
    int json = 0;
    const char *only = NULL;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_plugins_cmd, argc + 1, argv - 1)) != -1;) {
        if (ch != 'j')
            return RDSPH_EINPUT;
        json = 1;
    }
    if (optind < argc + 1)
        only = argv[optind - 1];
    if (optind + 1 < argc + 1) {
        return rdsph_cli_error("plugins", RDSPH_EINPUT,
                               "one model name at a time, got '%s' and '%s'", only, argv[optind]);
    }
    rdsph_plugin **list = NULL;
    int n = 0;
    char cfile[1024];
    const char *centry;
    if (only && rdsph_cli_case_spec(only, cfile, sizeof cfile, &centry)) {
        /* a case file's model: its description, and a mechanism's equations */
        rdsph_cli_case_model cm = {0};
        rdsph_err err;
        rdsph_plugin *p = NULL;
        if (rdsph_cli_case_model_open(&cm, only, &p, &err)) {
            rdsph_err_print(&err);
            return RDSPH_EINPUT;
        }
        if (json)
            print_json(&p, 1);
        else {
            print_text(&p, 1);
            const rdsph_mech *mech = rdsph_mech_of(p);
            if (mech)
                rdsph_mech_describe(mech, cm.params, stdout);
        }
        rdsph_cli_case_model_close(&cm, p);
        return 0;
    }
    if (only) { /* one model: by name in the search path, or a .so file */
        rdsph_err err;
        rdsph_plugin *p = NULL;
        if (rdsph_plugin_open(only, &p, &err)) {
            rdsph_err_print(&err);
            return err.code ? err.code : RDSPH_EINPUT;
        }
        list = malloc(sizeof *list);
        if (!list) {
            rdsph_plugin_close(p);
            return rdsph_cli_error("plugins", RDSPH_ENOMEM, "out of memory");
        }
        list[0] = p, n = 1;
    } else
        n = rdsph_plugin_scan(&list, warn_bad);
    if (json)
        print_json(list, n);
    else if (n == 0) {
        char dirs[8][1024];
        const int nd = rdsph_plugin_search_dirs(dirs, 8);
        printf("no reaction models found; searched:");
        for (int d = 0; d < nd; d++)
            printf(" %s", dirs[d]);
        printf(" (set RDSPH_PLUGIN_PATH)\n");
    } else if (only)
        print_text(list, n);
    else {
        print_lines(list, n);
        printf("\n%d models; 'rdsph plugins NAME' shows one in full\n", n);
    }
    for (int i = 0; i < n; i++)
        rdsph_plugin_close(list[i]);
    free(list);
    return 0;
}

static const rdsph_cli_opt check_opts[] = {{"json", 'j', 0, NULL, "the results as JSON"},
                                           {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_check_plugin_cmd = {
    "check-plugin",
    "run the conformance battery on a plugin",
    "NAME|PATH|CASE.yaml:ENTRY",
    "Loads the model and runs every conformance check (loader checks,\n"
    "Jacobian against finite differences at 1000 random states, coupling\n"
    "honesty, finite outputs, block-size and thread independence, declared\n"
    "equilibrium).  One PASS/FAIL line per check; exit 0 only if all pass.\n"
    "CASE.yaml:ENTRY checks the model of a case file's interface or reaction\n"
    "(a plugin or a mechanism written as equations).\n",
    check_opts,
    NULL,
    rdsph_cli_check_plugin};

int rdsph_cli_check_plugin(int argc, char **argv)
{
    const char *name = NULL;
    int json = 0;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_check_plugin_cmd, argc + 1, argv - 1)) != -1;) {
        if (ch != 'j')
            return RDSPH_EINPUT;
        json = 1;
    }
    if (optind < argc + 1)
        name = argv[optind - 1];
    if (!name || optind + 1 < argc + 1) {
        return rdsph_cli_error("check-plugin", RDSPH_EINPUT,
                               "give one model NAME, a PATH to a .so, or "
                               "CASE.yaml:ENTRY (an interface or reaction of a case file)");
    }
    char cfile[1024];
    const char *centry;
    if (rdsph_cli_case_spec(name, cfile, sizeof cfile, &centry)) {
        rdsph_cli_case_model cm = {0};
        const rdsph_model_opener op = {rdsph_cli_case_model_open, rdsph_cli_case_model_close, &cm};
        return rdsph_conformance_run_with(name, json, &op);
    }
    return rdsph_conformance_run(name, json);
}
