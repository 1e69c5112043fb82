/* post.h — the checked reader of output files that `rdsph profile` and
 * `rdsph series` share (post_read.c; private to the command line). */
#ifndef RDSPH_POST_H
#define RDSPH_POST_H

#include <hdf5.h>
#include <stddef.h>

/* An output file, its tables read and checked. */
typedef struct out_file {
    const char *cmd, *path;
    hid_t f;
    int dim;
    double dx, V;             /* spacing; the volume of one particle */
    size_t N;                 /* particles */
    int P, S;                 /* phases, species */
    char **phases, **species; /* names (each array one allocation) */
    double *pos;              /* N x 3 */
    int *phase;               /* N */
    unsigned char *soluble;   /* S x P */
    double **area, **vol;     /* per species: particles/surface_area/SP, volume/SP, or NULL */
    int ns;                   /* complete outputs */
    char (*step)[8];          /* their groups' names, NNNNNN */
    double *time;
    char axis[4];     /* natural_axis, "" where the file has none */
    double centre[3]; /* natural_axis_centre */
    int has_centre;
} out_file;

/* Open and check path for the command cmd (0, or -1 with the one line
 * printed); close; one line "rdsph CMD: error: FILE: ..." (returns -1);
 * a field of output k (kind 'C', 'G' or 'm'; NULL and *absent when the
 * file has none, NULL and the line printed when it is malformed); string
 * and number attributes checked; a species' index, and the list of them. */
__attribute__((format(printf, 2, 3))) int rdsph_post_bad(const out_file *o, const char *fmt, ...);
char **rdsph_post_attr_names(const out_file *o, const char *name, int columns, int required,
                             int *count);
int rdsph_post_attr_nums(const out_file *o, hid_t obj, const char *path, const char *name, int n,
                         int required, int finite, double *v);
void rdsph_post_close(out_file *o);
double *rdsph_post_field(const out_file *o, int k, char kind, const char *sp, int *absent);
int rdsph_post_open(out_file *o, const char *cmd, const char *path);
/* The string attribute name of the object obj (a path in the file), as
 * column names (non-empty, printable, no ','); NULL with the line printed. */
char **rdsph_post_attr_names_of(const out_file *o, const char *obj, const char *name, int *count);
int rdsph_post_species_index(const out_file *o, const char *sp);
const char *rdsph_post_species_list(const out_file *o, char *buf, size_t len);

#endif
