/* opts.c — command-line options of every subcommand: getopt_long with
 * rdsph's messages (the option, the value, what is allowed, where to read
 * more), and strict number parsing (no atof: "--D abc" is an error, not 0). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../util.h"
#include "cli.h"

int rdsph_cli_error(const char *cmd, int code, const char *fmt, ...)
{
    rdsph_err e;
    rdsph_err_set(&e, code, "%s", "");
    snprintf(e.origin, sizeof e.origin, "rdsph%s%s", cmd ? " " : "", cmd ? cmd : "");
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e.message, sizeof e.message, fmt, ap);
    va_end(ap);
    rdsph_err_print(&e);
    return code;
}

int rdsph_cli_getopt(const char *cmd, int argc, char **argv, const char *shortopts,
                     const struct option *longopts)
{
    opterr = 0;
    char spec[128];
    snprintf(spec, sizeof spec, ":%s", shortopts); /* ':' reports a missing value */
    const int c = getopt_long(argc, argv, spec, longopts, NULL);
    if (c == '?' || c == ':') {
        const char *opt = argv[optind - 1];
        char name[64];
        if (optopt && !(opt[0] == '-' && opt[1] == '-'))
            snprintf(name, sizeof name, "-%c", optopt);
        else
            snprintf(name, sizeof name, "%s", opt);
        char *eq = strchr(name, '=');
        if (eq)
            *eq = 0;
        if (c == ':')
            rdsph_cli_error(cmd, RDSPH_EINPUT, "option '%s' needs a value (see 'rdsph help %s')",
                            name, cmd);
        else
            rdsph_cli_error(cmd, RDSPH_EINPUT, "unknown option '%s' (see 'rdsph help %s')", name,
                            cmd);
        return -2;
    }
    return c;
}

int rdsph_cli_next(const rdsph_cli_cmd *cmd, int argc, char **argv)
{
    struct option lo[RDSPH_CLI_MAXOPTS + 1];
    char so[2 * RDSPH_CLI_MAXOPTS + 1];
    int n = 0, k = 0;
    for (const rdsph_cli_opt *o = cmd->opts; o && o->name && n < RDSPH_CLI_MAXOPTS; o++, n++) {
        lo[n] = (struct option){o->name, o->value ? required_argument : no_argument, NULL, o->key};
        if (o->short_too) {
            so[k++] = (char)o->key;
            if (o->value)
                so[k++] = ':';
        }
    }
    lo[n] = (struct option){NULL, 0, NULL, 0};
    so[k] = 0;
    return rdsph_cli_getopt(cmd->name, argc, argv, so, lo);
}

/* "-o, --output FILE" of an option ("    --name FILE" without a short
 * one: the long names line up) */
static void opt_label(const rdsph_cli_opt *o, char *buf, size_t len)
{
    char head[8] = "    ";
    if (o->short_too)
        snprintf(head, sizeof head, "-%c, ", (char)o->key);
    snprintf(buf, len, "%s--%s%s%s", head, o->name, o->value ? " " : "", o->value ? o->value : "");
}

void rdsph_cli_help(const rdsph_cli_cmd *c, FILE *f)
{
    const int any = c->opts && c->opts[0].name;
    fprintf(f, "%s: %s\n\nusage: rdsph %s%s%s%s\n", c->name, c->summary, c->name,
            c->args && c->args[0] ? " " : "", c->args ? c->args : "", any ? " [OPTION]..." : "");
    if (c->text && c->text[0])
        fprintf(f, "\n%s", c->text);
    enum { W = 24 };
    fprintf(f, "\noptions:\n");
    static const rdsph_cli_opt help = {"help", 'h', 1, NULL, "this help"};
    for (const rdsph_cli_opt *o = any ? c->opts : &help;; o++) {
        if (!o->name)
            o = &help;
        if (!o->help) /* an alias of the option before it */
            continue;
        char label[96];
        opt_label(o, label, sizeof label);
        fprintf(f, "  %-*s", W, label);
        if (strlen(label) > W - 2)
            fprintf(f, "\n  %*s", W, "");
        for (const char *p = o->help; *p;) {
            const char *e = strchr(p, '\n');
            const int l = e ? (int)(e - p) : (int)strlen(p);
            fprintf(f, "%.*s\n", l, p);
            p += l + (e ? 1 : 0);
            if (*p)
                fprintf(f, "  %*s", W, "");
        }
        if (o == &help)
            break;
    }
    if (c->after && c->after[0])
        fprintf(f, "\n%s", c->after);
}

int rdsph_cli_double(const char *cmd, const char *opt, const char *val, double lo, double hi,
                     double *out)
{
    char *end;
    errno = 0;
    const double v = strtod(val, &end);
    if (end == val || *end || errno == ERANGE || !isfinite(v) || v < lo || v > hi) {
        rdsph_cli_error(cmd, RDSPH_EINPUT, "%s takes a number in [%g, %g], got '%s'", opt, lo, hi,
                        val);
        return -1;
    }
    *out = v;
    return 0;
}

int rdsph_cli_long(const char *cmd, const char *opt, const char *val, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    const long v = strtol(val, &end, 10);
    if (end == val || *end || errno == ERANGE || v < lo || v > hi) {
        rdsph_cli_error(cmd, RDSPH_EINPUT, "%s takes an integer in [%ld, %ld], got '%s'", opt, lo,
                        hi, val);
        return -1;
    }
    *out = v;
    return 0;
}

int rdsph_cli_list(const char *cmd, const char *opt, const char *val, char sep, int nmin, int nmax,
                   double *out)
{
    int n = 0;
    const char *s = val;
    for (;;) {
        char *end;
        errno = 0;
        const double v = strtod(s, &end);
        if (end == s || (*end && *end != sep) || errno == ERANGE || !isfinite(v) || n == nmax)
            break;
        out[n++] = v;
        if (!*end) {
            if (n >= nmin)
                return n;
            break;
        }
        s = end + 1;
    }
    if (nmin == nmax)
        rdsph_cli_error(cmd, RDSPH_EINPUT, "%s takes %d numbers separated by '%c', got '%s'", opt,
                        nmin, sep, val);
    else
        rdsph_cli_error(cmd, RDSPH_EINPUT, "%s takes %d to %d numbers separated by '%c', got '%s'",
                        opt, nmin, nmax, sep, val);
    return -1;
}

int rdsph_cli_file(const char *cmd, const char *what, const char *path)
{
    /* stat, not open: a FIFO would block an open (the loaders refuse
     * what is not a regular file, with their own message) */
    struct stat sb;
    if (stat(path, &sb) == 0 && (!S_ISREG(sb.st_mode) || access(path, R_OK) == 0))
        return 0;
    if (errno == 0)
        errno = EACCES;
    rdsph_cli_error(cmd, RDSPH_EINPUT, "%s: %s (the %s)", path, strerror(errno), what);
    return -1;
}
