/* upscale.h — what upscale.c and upscale_uptake.c share (private to the
 * command). */
#ifndef RDSPH_UPSCALE_H
#define RDSPH_UPSCALE_H

#include "../util.h"

#define RDSPH_UPSCALE_MAXSETS 64
#define RDSPH_UPTAKE_SAMPLES  40

/* One transient run's uptake: per volume of the box, the species' surface
 * mass q and bulk mass at the sample times, and the fitted
 * q_inf (1 - exp(-k t)): capacity q_inf, rate k, the RMS misfit over q at
 * the end. */
typedef struct rdsph_uptake_run {
    int n;
    double t[RDSPH_UPTAKE_SAMPLES], surf[RDSPH_UPTAKE_SAMPLES], bulk[RDSPH_UPTAKE_SAMPLES];
    double capacity, rate, misfit, seconds;
} rdsph_uptake_run;

typedef struct rdsph_uptake {
    int done, has_sd; /* without: the same with no surface diffusion (has_sd) */
    rdsph_uptake_run with, without;
} rdsph_uptake;

/* The case as written (with the overrides) run to time.end, species sp's
 * uptake fitted; again without surface diffusion where the case has it. */
int rdsph_upscale_uptake(const char *file, const char *const *sets, int nsets, const char *sp,
                         int quiet, rdsph_uptake *u, rdsph_err *err);

#endif
