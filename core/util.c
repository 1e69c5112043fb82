/* util.c — error messages with context, did-you-mean, allocation. */
#define _POSIX_C_SOURCE 200809L
#include "util.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <rdsph/rdsph.h>

/* Everything but the message: a fresh error of code at file:line:col. */
static void err_reset(rdsph_err *e, int code, const char *file, int line, int col)
{
    e->code = code;
    snprintf(e->file, sizeof e->file, "%s", file ? file : "");
    e->line = line;
    e->col = col;
    e->origin[0] = 0;
    e->species = e->interface = -1;
    e->particle = -1;
    e->detail[0] = 0;
}

int rdsph_err_set(rdsph_err *e, int code, const char *fmt, ...)
{
    if (e) {
        err_reset(e, code, NULL, 0, 0);
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(e->message, sizeof e->message, fmt, ap);
        va_end(ap);
    }
    return code;
}

int rdsph_err_at(rdsph_err *e, int code, const char *file, int line, int col, const char *fmt, ...)
{
    if (e) {
        err_reset(e, code, file, line, col);
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(e->message, sizeof e->message, fmt, ap);
        va_end(ap);
    }
    return code;
}

int rdsph_err_numeric(rdsph_err *e, int code, int species, int interface, long particle,
                      const char *what, const char *detail_fmt, ...)
{
    if (e) {
        err_reset(e, code, NULL, 0, 0);
        e->species = species, e->interface = interface, e->particle = particle;
        snprintf(e->message, sizeof e->message, "%s", what);
        va_list ap;
        va_start(ap, detail_fmt);
        vsnprintf(e->detail, sizeof e->detail, detail_fmt, ap);
        va_end(ap);
    }
    return code;
}

const char *rdsph_err_format(const rdsph_err *e, const char *severity, char *buf, size_t len)
{
    const char *sev = severity ? severity : "", *sep = severity ? ": " : "";
    if (e->file[0] && e->line > 0)
        snprintf(buf, len, "%s:%d:%d: %s%s%s", e->file, e->line, e->col, sev, sep, e->message);
    else if (e->file[0])
        snprintf(buf, len, "%s: %s%s%s", e->file, sev, sep, e->message);
    else if (severity)
        snprintf(buf, len, "%s: %s%s%s", e->origin[0] ? e->origin : "rdsph", sev, sep, e->message);
    else
        snprintf(buf, len, "%s", e->message);
    return buf;
}

void rdsph_err_print(const rdsph_err *e)
{
    char buf[RDSPH_ERRLEN + 600];
    fprintf(stderr, "%s\n", rdsph_err_format(e, "error", buf, sizeof buf));
}

int rdsph_exit_status(int code)
{
    if (code == RDSPH_OK || code == RDSPH_EFAIL || code == RDSPH_EINPUT || code == RDSPH_ENUMERIC ||
        code == RDSPH_ENOMEM)
        return code;
    if (code > 128 && code < 128 + 65) /* a signal's (RDSPH_INTERRUPTED: SIGINT's) */
        return code;
    return RDSPH_EFAIL;
}

const char *rdsph_strerror(int code)
{
    switch (code) {
    case RDSPH_OK:
        return "success";
    case RDSPH_EFAIL:
        return "internal or I/O failure";
    case RDSPH_EINPUT:
        return "bad input";
    case RDSPH_ENUMERIC:
        return "numerical failure";
    case RDSPH_ENOMEM:
        return "out of memory";
    case RDSPH_INTERRUPTED:
        return "interrupted";
    default:
        return code > 128 && code < 128 + 65 ? "stopped by a signal" : "unknown error code";
    }
}

void rdsph_err_prefix(rdsph_err *e, const char *fmt, ...)
{
    if (!e)
        return;
    char head[RDSPH_ERRLEN], old[RDSPH_ERRLEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    memcpy(old, e->message, sizeof old);
    snprintf(e->message, sizeof e->message, "%s%s", head, old);
}

static int edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63)
        return 99;
    int d[64][64];
    for (size_t i = 0; i <= la; i++)
        d[i][0] = (int)i;
    for (size_t j = 0; j <= lb; j++)
        d[0][j] = (int)j;
    for (size_t i = 1; i <= la; i++)
        for (size_t j = 1; j <= lb; j++) {
            int c = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            if (d[i - 1][j] + 1 < c)
                c = d[i - 1][j] + 1;
            if (d[i][j - 1] + 1 < c)
                c = d[i][j - 1] + 1;
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
                d[i - 2][j - 2] + 1 < c)
                c = d[i - 2][j - 2] + 1;
            d[i][j] = c;
        }
    return d[la][lb];
}

const char *rdsph_suggest(const char *word, const char *const *cand, int n)
{
    const char *best = NULL;
    int bestd = 99;
    for (int i = 0; i < n; i++) {
        int dd = edit_distance(word, cand[i]);
        if (dd < bestd) {
            bestd = dd;
            best = cand[i];
        }
    }
    int lim = (int)strlen(word) / 3 + 1;
    if (lim > 3)
        lim = 3;
    return bestd <= lim ? best : NULL;
}

const char *rdsph_did_you_mean(char *buf, size_t len, const char *word, const char *const *cand,
                               int n)
{
    const char *s = rdsph_suggest(word, cand, n);
    if (s)
        snprintf(buf, len, " (did you mean '%s'?)", s);
    else if (len)
        buf[0] = 0;
    return buf;
}

static int name_char(char c, int flags, int first)
{
    if (c >= 'a' && c <= 'z')
        return 1;
    if (c >= 'A' && c <= 'Z')
        return !(flags & RDSPH_NAME_LOWER);
    if (first)
        return 0;
    return (c >= '0' && c <= '9') || c == '_' || (c == '-' && (flags & RDSPH_NAME_DASH));
}

int rdsph_name_valid(const char *name, int flags)
{
    if (!name || !name[0] || strlen(name) > 63)
        return 0;
    for (size_t i = 0; name[i]; i++)
        if (!name_char(name[i], flags, i == 0))
            return 0;
    return 1;
}

void rdsph_join(char *buf, size_t len, const char *const *names, int n)
{
    size_t used = 0;
    buf[0] = 0;
    for (int i = 0; i < n && used < len; i++)
        used += (size_t)snprintf(buf + used, len - used, "%s%s", i ? ", " : "", names[i]);
}

void *rdsph_xcalloc(size_t n, size_t size)
{
    if (n == 0 || size == 0)
        return calloc(1, 1);
    if (n > SIZE_MAX / size)
        return NULL;
    return calloc(n, size);
}

int rdsph_grow(void *pp, size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size)
        return -1;
    const size_t bytes = n * size;
    void *old; /* pp points at some T *: copied, not aliased through void ** */
    memcpy(&old, pp, sizeof old);
    void *q = realloc(old, bytes > 0 ? bytes : 1);
    if (!q)
        return -1;
    memcpy(pp, &q, sizeof q);
    return 0;
}

char *rdsph_strdup(const char *s)
{
    size_t l = strlen(s) + 1;
    char *r = malloc(l);
    if (r)
        memcpy(r, s, l);
    return r;
}

double rdsph_wtime(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* glibc maps a large allocation of its own and returns it when freed,
 * above a threshold that moves up as such blocks are freed (to 32 MiB at
 * most), and gives the heap's top back to the kernel once 128 KiB of it
 * are free.  Both make memory come back as fresh pages, each faulted in
 * and zeroed by the kernel again, which is slow on a virtual machine:
 *   - the set-up's temporaries (a lattice field or a few, 8-24 MB for a
 *     million particles) each mapped afresh: the threshold fixed at 32 MiB
 *     (porous Case 2's set-up 2.1-2.3 s -> 1.8 s, outputs 0.76 -> 0.62 s,
 *     Case 1's peak 209.5 -> 216.8 MiB);
 *   - an output's buffers, freed at the heap's top, given back and faulted
 *     in again by the next output, and the more so as the file's metadata
 *     moved the heap's top (a small scene's output cost 1.5 ms rising to
 *     2.1 ms over 4,000 outputs): up to 256 MiB of freed heap kept (0.64-0.86
 *     ms over the 4,000; porous Case 2's outputs 0.64 -> 0.56 s).
 * The peak is the same: memory kept is memory that was in use. */
void rdsph_malloc_setup(void)
{
#ifdef __GLIBC__
    if (!getenv("MALLOC_MMAP_THRESHOLD_"))
        mallopt(M_MMAP_THRESHOLD, 32 << 20);
    if (!getenv("MALLOC_TRIM_THRESHOLD_"))
        mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

static double status_mib(const char *key) /* a VmXXX line of /proc/self/status */
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = 0;
    const size_t n = strlen(key);
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, key, n) && sscanf(line + n, " %lf", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return kb / 1024;
}

static double memtrace_peak; /* the largest peak seen before a reset */

void rdsph_memtrace(const char *where)
{
    if (!getenv("RDSPH_MEMTRACE"))
        return;
    const double rss = status_mib("VmRSS:"), hwm = status_mib("VmHWM:");
    if (hwm > memtrace_peak)
        memtrace_peak = hwm;
    fprintf(stderr, "memtrace: %s: resident %.1f MiB, peak since the last mark %.1f MiB\n", where,
            rss, hwm);
    FILE *f = fopen("/proc/self/clear_refs", "w"); /* "5": reset VmHWM */
    if (f) {
        fputs("5", f);
        fclose(f);
    }
}

double rdsph_mem_peak(void)
{
    const double hwm = status_mib("VmHWM:");
    return hwm > memtrace_peak ? hwm : memtrace_peak;
}

double rdsph_omp_grain = 32768;

double rdsph_mem_available(void)
{
    /* a batch job's share (cgroup limits are not in MemAvailable), or a
     * test's: RDSPH_MEMORY=BYTES, with a K, M or G suffix */
    const char *env = getenv("RDSPH_MEMORY");
    if (env && *env) {
        char *end;
        double v = strtod(env, &end);
        v *= *end == 'K' || *end == 'k'   ? 1024.0
             : *end == 'M' || *end == 'm' ? 1048576.0
             : *end == 'G' || *end == 'g' ? 1073741824.0
                                          : 1.0;
        if (v > 0 && isfinite(v))
            return v;
    }
    FILE *f = fopen("/proc/meminfo", "r");
    if (!f)
        return HUGE_VAL;
    char line[256];
    double kb = HUGE_VAL;
    while (fgets(line, sizeof line, f))
        if (sscanf(line, "MemAvailable: %lf kB", &kb) == 1)
            break;
    fclose(f);
    return kb * 1024;
}
