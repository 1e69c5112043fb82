/* util.h — small shared helpers of the rdsph core: error messages that carry
 * their context, did-you-mean suggestions, checked allocation. */
#ifndef RDSPH_UTIL_H
#define RDSPH_UTIL_H

#include <stddef.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define RDSPH_ERRLEN 2048

/* The codes (and the rdsph command's exit codes, DESIGN: interfaces
 * everyone relies on): RDSPH_OK, RDSPH_EFAIL, RDSPH_EINPUT, RDSPH_ENUMERIC,
 * from the public header. */
#include <rdsph/rdsph.h>

/* The one error type of rdsph: what went wrong (message), where (file,
 * line, col; line 0 when only the file is known, file "" when not even
 * that), who reports it (origin: "rdsph compare"; "" for rdsph itself) and
 * the code (RDSPH_EINPUT, ...) that the exit status derives from
 * (rdsph_exit_status).  A numerical failure also names where in the
 * state it happened: species, interface and lattice particle (-1: none)
 * and the values there (detail: "C = -0.002"), which the integrator
 * completes with the time, dt and effect.  Formatted in one place,
 * rdsph_err_format. */
typedef struct rdsph_err {
    int code;
    char file[512];
    int line, col;
    char origin[40];
    int species, interface;
    long particle;
    char detail[160];
    char message[RDSPH_ERRLEN];
} rdsph_err;

/* Set the message (printf-style), no position.  Returns code, so `return
 * rdsph_err_set(e, RDSPH_EINPUT, ...)` reads naturally.  e may be NULL. */
int rdsph_err_set(rdsph_err *e, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Set the message with its position in file (line and col 0: none). */
int rdsph_err_at(rdsph_err *e, int code, const char *file, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));
/* A numerical failure in the state: the species, interface and particle
 * (-1: none), the message what, and the values there (detail, a second
 * printf format whose arguments follow).  Returns code. */
int rdsph_err_numeric(rdsph_err *e, int code, int species, int interface, long particle,
                      const char *what, const char *detail_fmt, ...)
    __attribute__((format(printf, 7, 8)));
/* Prepend context to an existing message ("while loading X: ..."). */
void rdsph_err_prefix(rdsph_err *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* The one formatter: "FILE:LINE:COL: SEVERITY: MESSAGE", "FILE: SEVERITY:
 * MESSAGE" or "ORIGIN: SEVERITY: MESSAGE" (ORIGIN "rdsph" when it has
 * none) into buf; severity NULL leaves it out (an error quoted inside
 * another: "FILE:LINE:COL: MESSAGE").  Returns buf. */
const char *rdsph_err_format(const rdsph_err *e, const char *severity, char *buf, size_t len);
/* The formatted error, one line, on stderr. */
void rdsph_err_print(const rdsph_err *e);
/* The exit status of the rdsph command for a code: RDSPH_OK 0,
 * RDSPH_EFAIL 1, RDSPH_EINPUT 2, RDSPH_ENUMERIC 3, RDSPH_ENOMEM 5 (4: a
 * plugin ended the process, plugin/guard.c), 128 + N for signal N
 * (RDSPH_INTERRUPTED: 130); any other code is an internal failure, 1. */
int rdsph_exit_status(int code);

/* Closest candidate to word by edit distance, or NULL if none is close. */
const char *rdsph_suggest(const char *word, const char *const *cand, int n);
/* " (did you mean 'X'?)" for the closest candidate, or "", in buf; returns
 * buf.  The one did-you-mean of rdsph: every list of alternatives uses it. */
const char *rdsph_did_you_mean(char *buf, size_t len, const char *word, const char *const *cand,
                               int n);
/* The one name validator.  A name rdsph uses in files, options, HDF5
 * paths and C identifiers: 1-63 characters, a letter first, then letters,
 * digits, '_' (and '-' with RDSPH_NAME_DASH); RDSPH_NAME_LOWER: lower case
 * only (model names: C symbols and file names).  Returns 1 if valid. */
enum { RDSPH_NAME_DASH = 1, RDSPH_NAME_LOWER = 2 };
int rdsph_name_valid(const char *name, int flags);
/* Write "a, b, c" of n names into buf. */
void rdsph_join(char *buf, size_t len, const char *const *names, int n);

void *rdsph_xcalloc(size_t n, size_t size); /* NULL on overflow/failure */
/* Resize the array *pp of size-byte elements to n (overflow-checked);
 * *pp is unchanged on failure.  Returns 0, or -1. */
int rdsph_grow(void *pp, size_t n, size_t size);
char *rdsph_strdup(const char *s);

/* Monotonic wall clock in seconds. */
double rdsph_wtime(void);
/* With RDSPH_MEMTRACE set: one line on stderr, "memtrace: WHERE:
 * resident R MiB, peak since the last mark P MiB", the kernel's peak
 * (VmHWM) then reset, so that each stretch between marks shows its own
 * peak (set-up parts, the first step, the first output).  rdsph_mem_peak
 * is the process's peak resident MiB over the marks and since. */
void rdsph_memtrace(const char *where);
double rdsph_mem_peak(void);

/* Bytes of memory available: $RDSPH_MEMORY (BYTES[K|M|G]: a batch job's
 * share, which MemAvailable does not know), else MemAvailable of
 * /proc/meminfo, HUGE_VAL when unknown. */
double rdsph_mem_available(void);

/* The loop length from which loops run on the OpenMP threads (32768): a
 * test lowers it to compare the threaded kernels on small scenes (results
 * are bitwise the same at any thread count). */
extern double rdsph_omp_grain; /* a double: compared with loops of any integer type */

#endif
