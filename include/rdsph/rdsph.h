/* rdsph/rdsph.h — the public entry points of librdsph for programs that
 * drive runs (reaction plugins include only rdsph/model.h). */
#ifndef RDSPH_RDSPH_H
#define RDSPH_RDSPH_H

#ifdef __cplusplus
extern "C" {
#endif

/* Version string ("0.1.0") and the git revision the library was built
 * from ("v0.1.0-12-gabcdef" or "unknown"). */
const char *rdsph_version(void);
const char *rdsph_revision(void);

/* The allocator settings rdsph runs with, for a program's main() to call
 * before it allocates (glibc; elsewhere nothing): blocks below 32 MiB from
 * the heap, and up to 256 MiB of freed heap kept, so that the set-up's
 * temporaries and an output's buffers reuse pages already faulted in.  A
 * setting given in the environment (MALLOC_MMAP_THRESHOLD_,
 * MALLOC_TRIM_THRESHOLD_) stands. */
void rdsph_malloc_setup(void);

/* Run the rdsph command line with argv (as main would); returns the exit
 * code (0 ok, 2 bad input, 3 numerical failure). */
int rdsph_cli_main(int argc, char **argv);

#ifdef __cplusplus
}
#endif
#endif
