/* compare.h — what `rdsph compare` draws its curves from (compare_curves.c):
 * the variants' series rows, mean surface concentrations and profiles
 * along the case's natural axis. */
#ifndef RDSPH_CLI_COMPARE_H
#define RDSPH_CLI_COMPARE_H

#include <stdio.h>

#include "../integrate/sim.h"

/* A variant's rows of series.csv: the file and the variant's name. */
typedef struct rdsph_compare_series {
    FILE *f;
    const char *name;
} rdsph_compare_series;

/* The case's natural axis, the output's (rdsph_output_natural_axis): one
 * rule for rdsph plot, rdsph profile, the run's hint and these profiles. */
typedef struct rdsph_compare_axis {
    int radial, cyl_axis, dir;
    double c[3];
    const char *name;
} rdsph_compare_axis;

rdsph_compare_axis rdsph_compare_axis_of(const rdsph_case *c);
/* Mean surface concentration of species sp: surface mass over area
 * (and the surface mass into *surf when it is not NULL). */
double rdsph_compare_mean_gamma(const rdsph_sim *s, int sp, double *surf);
/* The variant's rows of series.csv from its output's fine series
 * (/series, a row every output.series_every): bulk and surface mass and
 * the mean Gamma (surface mass over the area) per species; RDSPH_EFAIL
 * (with the message) when the output cannot be read back. */
int rdsph_compare_series_rows(const rdsph_compare_series *q, const char *h5, const rdsph_sim *s);
/* Bulk profiles of every species along the axis at the end: mean C over
 * the interior particles where the species is soluble, in bins over the
 * range the particles span (one per lattice layer along a box axis, 40
 * along a radius), as CSV rows "NAME,SPECIES,coordinate,C". */
void rdsph_compare_profile(FILE *f, const char *name, const rdsph_sim *s,
                           const rdsph_compare_axis *ax);

#endif
