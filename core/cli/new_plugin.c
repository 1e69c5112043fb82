/* new_plugin.c — `rdsph new-plugin`: the skeleton a plugin author starts
 * from (a template of contract 1 or 2, or the C of a case's mechanism) and
 * the Makefile that builds it against an installed rdsph or the build tree
 * that wrote it. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../case/mech.h"
#include "../plugin/plugin.h"
#include "cli.h"

#ifndef RDSPH_TEMPLATE
#define RDSPH_TEMPLATE ""
#endif

/* Copy the template replacing every "template" with name. */
static int write_from_template(const char *src, const char *dst, const char *name)
{
    FILE *in = fopen(src, "r");
    if (!in)
        return -1;
    FILE *out = fopen(dst, "w");
    if (!out) {
        fclose(in);
        return -1;
    }
    char line[1024];
    while (fgets(line, sizeof line, in)) {
        char *p = line, *q;
        while ((q = strstr(p, "template"))) {
            fwrite(p, 1, (size_t)(q - p), out);
            fputs(name, out);
            p = q + 8;
        }
        fputs(p, out);
    }
    fclose(in);
    return fclose(out);
}

/* 1 when this command runs from its build tree (RDSPH_BUILD_ROOT) */
static int in_build_tree(void)
{
    char exe[1024];
    const ssize_t l = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (l <= 0)
        return 0;
    exe[l] = 0;
    const size_t bl = strlen(RDSPH_BUILD_ROOT);
    return bl > 0 && !strncmp(exe, RDSPH_BUILD_ROOT, bl) && exe[bl] == '/';
}

/* The template file for kind (NULL: the contract-1 one-slot example):
 * $RDSPH_TEMPLATE's directory, the source tree when the command runs from
 * its build tree, beside the installed command (relocatable trees), then
 * the configured data directory. */
static const char *find_template(const char *kind, char *buf, size_t len)
{
    const char *base = !kind                   ? "template.c"
                       : !strcmp(kind, "wall") ? "template_wall.c"
                                               : "template_bulk.c";
    const char *env = getenv("RDSPH_TEMPLATE");
    if (env && *env) {
        const char *slash = strrchr(env, '/');
        if (!kind)
            return env;
        snprintf(buf, len, "%.*s%s", slash ? (int)(slash - env + 1) : 0, env, base);
        return buf;
    }
    char exe[1024];
    ssize_t l = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (l > 0) {
        exe[l] = 0;
        char *slash = strrchr(exe, '/');
        if (slash)
            *slash = 0;
        const size_t bl = strlen(RDSPH_BUILD_ROOT);
        if (bl > 0 && !strncmp(exe, RDSPH_BUILD_ROOT, bl) && (exe[bl] == 0 || exe[bl] == '/'))
            snprintf(buf, len, "%s/plugins/%s", RDSPH_SOURCE_ROOT, base);
        else
            snprintf(buf, len, "%s/../share/rdsph/%s", exe, base);
        if (access(buf, R_OK) == 0)
            return buf;
    }
    const char *slash = strrchr(RDSPH_TEMPLATE, '/');
    snprintf(buf, len, "%.*s%s", slash ? (int)(slash - RDSPH_TEMPLATE + 1) : 0, RDSPH_TEMPLATE,
             base);
    return buf;
}

/* The C plugin equivalent to the mechanism of spec, into src. */
static int write_from_mechanism(const char *spec, const char *src, const char *name)
{
    rdsph_cli_case_model cm = {0};
    rdsph_plugin *p = NULL;
    rdsph_err err;
    char file[1024];
    const char *entry;
    if (!rdsph_cli_case_spec(spec, file, sizeof file, &entry)) {
        return rdsph_cli_error("new-plugin", RDSPH_EINPUT,
                               "--from %s: give CASE.yaml:ENTRY, an interface "
                               "or reaction of a case file written as a mechanism",
                               spec);
    }
    if (rdsph_cli_case_model_open(&cm, spec, &p, &err)) {
        rdsph_err_print(&err);
        return RDSPH_EINPUT;
    }
    const rdsph_mech *mech = rdsph_mech_of(p);
    if (!mech) {
        rdsph_cli_error("new-plugin", RDSPH_EINPUT,
                        "--from %s: that entry uses the plugin '%s' (%s), "
                        "not a mechanism: it is C already",
                        spec, p->model.name, p->path);
        rdsph_cli_case_model_close(&cm, p);
        return RDSPH_EINPUT;
    }
    FILE *f = fopen(src, "w");
    int rc = !f || rdsph_mech_emit_c(mech, name, f);
    if (f && fclose(f))
        rc = 1;
    if (rc) {
        rdsph_cli_error("new-plugin", RDSPH_EFAIL, "cannot write %s: %s", src, strerror(errno));
        remove(src);
        rdsph_cli_case_model_close(&cm, p);
        return RDSPH_EFAIL;
    }
    printf("the plugin computes what %s's mechanism computes, bitwise; a case names it as\n"
           "  model: %s\n  slots: {",
           spec, name);
    for (int a = 0; a < p->model.nslots; a++)
        printf("%s%s: %s", a ? ", " : "", p->model.slots[a].name,
               cm.c.sp[a < RDSPH_MODEL_MAX_SLOTS ? rdsph_mech_slot_species(mech, a) : 0].name);
    printf("}\n  parameters: the mechanism's (");
    for (int k = 0; k < p->model.nparams; k++)
        printf("%s%s", k ? ", " : "", p->model.params[k].name);
    printf(")\n");
    rdsph_cli_case_model_close(&cm, p);
    return 0;
}

static const rdsph_cli_opt new_opts[] = {
    {"kind", 'k', 0, "wall|bulk",
     "wall: a wall model of contract 2 (J and R per slot, a\nsurface-only product, a conservation "
     "law); bulk: a bulk\nmodel (reactions: in a phase), A <=> B.  Without --kind:\na one-slot "
     "wall model in contract-1 form (one source S)"},
    {"from", 'f', 0, "CASE.yaml:ENTRY",
     "the C plugin equivalent to that entry's mechanism\n(bitwise the same results, Jacobian "
     "included)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_new_plugin_cmd = {
    "new-plugin",
    "write a skeleton reaction plugin",
    "NAME [DIR]",
    "Writes DIR/NAME.c (default DIR: ./NAME) with a worked example and its\n"
    "Jacobian, and a Makefile that builds NAME.so with pkg-config --cflags\n"
    "rdsph.  Then: make && rdsph check-plugin ./NAME.so\n",
    new_opts,
    NULL,
    rdsph_cli_new_plugin};

int rdsph_cli_new_plugin(int argc, char **argv)
{
    const char *kind = NULL, *from = NULL;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_new_plugin_cmd, argc + 1, argv - 1)) != -1;) {
        if (ch == 'f') {
            from = optarg;
            continue;
        }
        if (ch != 'k')
            return RDSPH_EINPUT;
        kind = optarg;
        if (strcmp(kind, "wall") && strcmp(kind, "bulk")) {
            return rdsph_cli_error("new-plugin", RDSPH_EINPUT,
                                   "--kind %s: 'wall' (interface chemistry: J and "
                                   "R per slot) or 'bulk' (reactions inside a phase) are allowed",
                                   kind);
        }
    }
    argc -= optind - 1, argv += optind - 1;
    if (argc < 1 || argc > 2) {
        return rdsph_cli_error("new-plugin", RDSPH_EINPUT,
                               "usage: rdsph new-plugin NAME [DIR] "
                               "[--kind wall|bulk | --from CASE.yaml:ENTRY]");
    }
    const char *name = argv[0];
    if (!rdsph_name_valid(name, RDSPH_NAME_LOWER) || strlen(name) > 60) {
        return rdsph_cli_error("new-plugin", RDSPH_EINPUT,
                               "model name '%s' is not well formed: "
                               "use lower-case letters, digits and '_', starting with a letter",
                               name);
    }
    const char *dir = argc > 1 ? argv[1] : name;
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        return rdsph_cli_error("new-plugin", RDSPH_EFAIL, "cannot create %s: %s", dir,
                               strerror(errno));
    }
    char src[1200], mk[1200];
    snprintf(src, sizeof src, "%s/%s.c", dir, name);
    snprintf(mk, sizeof mk, "%s/Makefile", dir);
    FILE *f = fopen(src, "r");
    if (f) {
        fclose(f);
        return rdsph_cli_error("new-plugin", RDSPH_EINPUT, "%s exists; not overwriting it", src);
    }
    if (from) {
        const int rc = write_from_mechanism(from, src, name);
        if (rc)
            return rc;
    } else {
        char tbuf[1200];
        const char *tmpl = find_template(kind, tbuf, sizeof tbuf);
        if (write_from_template(tmpl, src, name) != 0) {
            return rdsph_cli_error("new-plugin", RDSPH_EFAIL,
                                   "cannot write %s from the template %s: %s", src, tmpl,
                                   strerror(errno));
        }
    }
    f = fopen(mk, "w");
    if (!f) {
        return rdsph_cli_error("new-plugin", RDSPH_EFAIL, "cannot write %s", mk);
    }
    fprintf(f,
            "# Builds the %s reaction plugin against %s (GNU make).\n"
            "#   make            build %s.so\n"
            "#   make check      run rdsph's conformance battery on it\n"
            "#   make install    copy it into PLUGINDIR, where rdsph finds it by name\n"
            "#                   (default: %s)\n"
            "#   make uninstall  remove it from PLUGINDIR\n",
            name, in_build_tree() ? "the rdsph build tree that wrote it" : "an installed rdsph",
            name,
            in_build_tree() ? "your own, $HOME/.local/lib/rdsph/plugins"
                            : "the installed plugin directory; for your own\n"
                              "#                   account: make install "
                              "PLUGINDIR=$$HOME/.local/lib/rdsph/plugins");
    if (in_build_tree()) /* no rdsph.pc to find: the tree's own paths */
        fprintf(f,
                "CFLAGS ?= -O2 -Wall -Wextra -std=c11\n"
                "RDSPH_CFLAGS := -I%s/include\n"
                "RDSPH ?= %s/core/rdsph\n"
                "PLUGINDIR ?= $(HOME)/.local/lib/rdsph/plugins\n\n",
                RDSPH_SOURCE_ROOT, RDSPH_BUILD_ROOT);
    else
        fprintf(f,
                "# pkg-config must find rdsph.pc: for rdsph installed into a prefix P, set\n"
                "#   PKG_CONFIG_PATH=P/lib/x86_64-linux-gnu/pkgconfig (docs/writing-plugins.md).\n"
                "PKG_CONFIG ?= pkg-config\n"
                "ifeq ($(filter clean,$(MAKECMDGOALS)),)\n"
                "ifneq ($(shell $(PKG_CONFIG) --exists rdsph && echo yes),yes)\n"
                "$(error pkg-config cannot find rdsph.pc: set PKG_CONFIG_PATH to the directory "
                "holding it, e.g. PREFIX/lib/x86_64-linux-gnu/pkgconfig for rdsph installed into "
                "PREFIX (see docs/writing-plugins.md))\n"
                "endif\n"
                "endif\n"
                "CFLAGS ?= -O2 -Wall -Wextra -std=c11\n"
                "RDSPH_CFLAGS := $(shell $(PKG_CONFIG) --cflags rdsph)\n"
                "RDSPH ?= $(shell $(PKG_CONFIG) --variable=rdsph rdsph)\n"
                "PLUGINDIR ?= $(shell $(PKG_CONFIG) --variable=plugindir rdsph)\n\n");
    fprintf(f,
            "%s.so: %s.c\n"
            "\t$(CC) $(CFLAGS) $(RDSPH_CFLAGS) -fPIC -shared -fvisibility=hidden -o $@ $< -lm\n\n"
            "check: %s.so\n\t$(RDSPH) check-plugin ./%s.so\n\n"
            "install: %s.so\n\tmkdir -p $(DESTDIR)$(PLUGINDIR)\n"
            "\tcp %s.so $(DESTDIR)$(PLUGINDIR)/%s.so\n\n"
            "uninstall:\n\trm -f $(DESTDIR)$(PLUGINDIR)/%s.so\n\n"
            "clean:\n\trm -f %s.so\n.PHONY: check install uninstall clean\n",
            name, name, name, name, name, name, name, name, name);
    fclose(f);
    printf("wrote %s and %s\nnext: make -C %s && make -C %s check (then make -C %s install: "
           "cases can say model: %s)\n",
           src, mk, dir, dir, dir, name);
    return 0;
}
