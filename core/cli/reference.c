/* reference.c — `rdsph reference`: the validation references as CSV, for
 * plots and for anyone checking a run by hand.
 *   rdsph reference cylinder --D D [--K K --Ceq C --q0 Q] [--a 1 --b 2 --C0 1]
 *                            [--r R0:R1:N] --t T1,T2,...
 *   rdsph reference competitive [--k K1o,K2o,K1c,K2c] [--n 2,3] [--C Co,Cc]
 *                            --t T1,T2,... (or --t0 0 --t1 10 --n 101) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../reference/reference.h"
#include "../util.h"
#include "cli.h"

static int parse_list(const char *s, double *out, int max)
{
    int n = 0;
    char *end;
    while (*s && n < max) {
        out[n++] = strtod(s, &end);
        if (end == s)
            return -1;
        s = *end == ',' ? end + 1 : end;
        if (*end && *end != ',')
            return -1;
    }
    return n;
}

int rdsph_cli_reference(int argc, char **argv)
{
    if (argc < 1) {
        fprintf(stderr, "rdsph reference: error: give 'cylinder' or 'competitive' (see 'rdsph help "
                        "reference')\n");
        return RDSPH_EINPUT;
    }
    const char *kind = argv[0];
    double D = 1, K = 0, Ceq = 0, q0 = 0, a = 1, b = 2, C0 = 1, r0 = 1, r1 = 2;
    double t[512], k[4] = {1, 1, 1, 1}, nexp[2] = {2, 3}, conc[2] = {1, 1};
    int nt = 0, nr = 101;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!v) {
            fprintf(stderr, "rdsph reference: error: option '%s' needs a value\n", o);
            return RDSPH_EINPUT;
        }
        i++;
        int bad = 0;
        if (!strcmp(o, "--D"))
            D = atof(v);
        else if (!strcmp(o, "--K"))
            K = atof(v);
        else if (!strcmp(o, "--Ceq"))
            Ceq = atof(v);
        else if (!strcmp(o, "--q0"))
            q0 = atof(v);
        else if (!strcmp(o, "--a"))
            a = atof(v);
        else if (!strcmp(o, "--b"))
            b = atof(v);
        else if (!strcmp(o, "--C0"))
            C0 = atof(v);
        else if (!strcmp(o, "--r"))
            bad = sscanf(v, "%lf:%lf:%d", &r0, &r1, &nr) != 3 || nr < 2;
        else if (!strcmp(o, "--t"))
            bad = (nt = parse_list(v, t, 512)) < 1;
        else if (!strcmp(o, "--k"))
            bad = parse_list(v, k, 4) != 4;
        else if (!strcmp(o, "--n"))
            bad = parse_list(v, nexp, 2) != 2;
        else if (!strcmp(o, "--C"))
            bad = parse_list(v, conc, 2) != 2;
        else {
            fprintf(stderr, "rdsph reference: error: unknown option '%s'\n", o);
            return RDSPH_EINPUT;
        }
        if (bad) {
            fprintf(stderr, "rdsph reference: error: bad value '%s' for %s\n", v, o);
            return RDSPH_EINPUT;
        }
    }
    if (nt == 0) {
        fprintf(stderr, "rdsph reference: error: give times with --t T1,T2,...\n");
        return RDSPH_EINPUT;
    }
    if (!strcmp(kind, "cylinder")) {
        rdsph_cylinder_ref c;
        if (rdsph_cylinder_ref_init(&c, a, b, C0, D, K, Ceq, q0, 4000)) {
            fprintf(stderr, "rdsph reference: error: out of memory\n");
            return RDSPH_EFAIL;
        }
        printf("r");
        for (int j = 0; j < nt; j++)
            printf(",C(t=%g)", t[j]);
        printf("\n");
        for (int i = 0; i < nr; i++) {
            double r = r0 + (r1 - r0) * i / (nr - 1);
            printf("%.9g", r);
            for (int j = 0; j < nt; j++)
                printf(",%.12g", rdsph_cylinder_ref_eval(&c, r, t[j]));
            printf("\n");
        }
        rdsph_cylinder_ref_fini(&c);
        return 0;
    }
    if (!strcmp(kind, "competitive")) {
        printf("t,G:oxy,G:chr\n");
        for (int j = 0; j < nt; j++) {
            double G[2];
            if (rdsph_ref_competitive(k, (int)nexp[0], (int)nexp[1], conc[0], conc[1], t[j], G))
                return RDSPH_ENUMERIC;
            printf("%.9g,%.12g,%.12g\n", t[j], G[0], G[1]);
        }
        return 0;
    }
    fprintf(stderr,
            "rdsph reference: error: unknown reference '%s' (allowed: cylinder, competitive)\n",
            kind);
    return RDSPH_EINPUT;
}
