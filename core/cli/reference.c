/* reference.c — `rdsph reference`: the validation references as CSV, for
 * plots and for anyone checking a run by hand.
 *   rdsph reference cylinder --D D [--K K --Ceq C --q0 Q] [--a 1 --b 2 --C0 1]
 *                            [--r R0:R1:N] --t T1,T2,...
 *   rdsph reference sphere   (the same options: the spherical shell a < r < b)
 *   rdsph reference competitive [--k K1o,K2o,K1c,K2c] [--n 2,3] [--C Co,Cc]
 *                            --t T1,T2,... (or --t0 0 --t1 10 --n 101) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../reference/reference.h"
#include "../util.h"
#include "cli.h"

/* The hollow cylinder's or the spherical shell's C(r, t) as CSV; p: a, b,
 * C0, D, K, Ceq, q0. */
static int print_radial(int sph, const double p[7], double r0, double r1, int nr, const double *t,
                        int nt)
{
    rdsph_cylinder_ref c;
    rdsph_sphere_ref sr;
    if (sph ? rdsph_sphere_ref_init(&sr, p[0], p[1], p[2], p[3], p[4], p[5], p[6], 4000)
            : rdsph_cylinder_ref_init(&c, p[0], p[1], p[2], p[3], p[4], p[5], p[6], 4000)) {
        return rdsph_cli_error("reference", RDSPH_ENOMEM, "out of memory");
    }
    printf("r");
    for (int j = 0; j < nt; j++)
        printf(",C(t=%g)", t[j]);
    printf("\n");
    for (int i = 0; i < nr; i++) {
        double r = r0 + (r1 - r0) * i / (nr - 1);
        printf("%.9g", r);
        for (int j = 0; j < nt; j++)
            printf(",%.12g", sph ? rdsph_sphere_ref_eval(&sr, r, t[j])
                                 : rdsph_cylinder_ref_eval(&c, r, t[j]));
        printf("\n");
    }
    if (sph)
        rdsph_sphere_ref_fini(&sr);
    else
        rdsph_cylinder_ref_fini(&c);
    return 0;
}

/* The competitive adsorption's Gamma(t) as CSV. */
static int print_competitive(const double *k, const double *nexp, const double *conc,
                             const double *t, int nt)
{
    printf("t,G:oxy,G:chr\n");
    for (int j = 0; j < nt; j++) {
        double G[2];
        if (rdsph_ref_competitive(k, (int)nexp[0], (int)nexp[1], conc[0], conc[1], t[j], G))
            return RDSPH_ENUMERIC;
        printf("%.9g,%.12g,%.12g\n", t[j], G[0], G[1]);
    }
    return 0;
}

static const rdsph_cli_opt reference_opts[] = {
    {"t", 't', 0, "T1,T2,...", "the times (required)"},
    {"D", 'D', 0, "D", "cylinder, sphere: the diffusivity (default 1)"},
    {"K", 'K', 0, "K", "the wall's rate constant, >= 0 (default 0: no flux)"},
    {"Ceq", 'e', 0, "C", "the wall's equilibrium concentration (default 0)"},
    {"q0", 'q', 0, "Q", "the wall's constant source (default 0)"},
    {"a", 'a', 0, "A", "the inner radius (default 1)"},
    {"b", 'b', 0, "B", "the outer radius, > A (default 2)"},
    {"C0", '0', 0, "C", "the concentration held at r = b (default 1)"},
    {"r", 'r', 0, "R0:R1:N", "N radii from R0 to R1 (default 1:2:101)"},
    {"k", 'k', 0, "K1o,K2o,K1c,K2c", "competitive: the rate constants (default 1,1,1,1)"},
    {"n", 'n', 0, "NO,NC", "competitive: the site counts (default 2,3)"},
    {"C", 'C', 0, "CO,CC", "competitive: the bulk concentrations (default 1,1)"},
    {NULL, 0, 0, NULL, NULL}};
const rdsph_cli_cmd rdsph_cli_reference_cmd = {
    "reference",
    "print an analytic or ODE reference as CSV",
    "cylinder|sphere|competitive",
    "cylinder: the hollow-cylinder solution (Carslaw & Jaeger) for a < r < b\n"
    "with C(b) = C0, C(r,0) = 0 and the wall condition D dC/dr = K (C - Ceq)\n"
    "+ q0 at r = a.  sphere: the same in the spherical shell a < r < b (3D).\n"
    "competitive: eq. (15) and eq. (16) at constant bulk concentrations by\n"
    "GSL odeiv2 (rtol 1e-12).\n",
    reference_opts,
    NULL,
    rdsph_cli_reference};

int rdsph_cli_reference(int argc, char **argv)
{
    if (argc < 1 || argv[0][0] == '-') {
        return rdsph_cli_error(
            "reference", RDSPH_EINPUT,
            "give 'cylinder', 'sphere' or 'competitive' (see 'rdsph help reference')");
    }
    const char *kind = argv[0];
    double D = 1, K = 0, Ceq = 0, q0 = 0, a = 1, b = 2, C0 = 1, r0 = 1, r1 = 2;
    double t[512], k[4] = {1, 1, 1, 1}, nexp[2] = {2, 3}, conc[2] = {1, 1}, rr[3];
    int nt = 0, nr = 101;
    const double inf = HUGE_VAL;
    optind = 0;
    for (int ch; (ch = rdsph_cli_next(&rdsph_cli_reference_cmd, argc, argv)) != -1;) {
        int bad = 0;
        switch (ch) {
        case 'D':
            bad = rdsph_cli_double("reference", "--D", optarg, 1e-300, inf, &D);
            break;
        case 'K':
            bad = rdsph_cli_double("reference", "--K", optarg, 0, inf, &K);
            break;
        case 'e':
            bad = rdsph_cli_double("reference", "--Ceq", optarg, -inf, inf, &Ceq);
            break;
        case 'q':
            bad = rdsph_cli_double("reference", "--q0", optarg, -inf, inf, &q0);
            break;
        case 'a':
            bad = rdsph_cli_double("reference", "--a", optarg, 1e-300, inf, &a);
            break;
        case 'b':
            bad = rdsph_cli_double("reference", "--b", optarg, 1e-300, inf, &b);
            break;
        case '0':
            bad = rdsph_cli_double("reference", "--C0", optarg, -inf, inf, &C0);
            break;
        case 'r':
            bad = rdsph_cli_list("reference", "--r (R0:R1:N)", optarg, ':', 3, 3, rr) < 0;
            if (!bad && (rr[2] < 2 || rr[2] > 1e6 || rr[2] != floor(rr[2]))) {
                rdsph_cli_error("reference", RDSPH_EINPUT,
                                "--r R0:R1:N needs an integer N in [2, "
                                "1e6], got '%s'",
                                optarg);
                bad = 1;
            }
            if (!bad)
                r0 = rr[0], r1 = rr[1], nr = (int)rr[2];
            break;
        case 't':
            bad = (nt = rdsph_cli_list("reference", "--t", optarg, ',', 1, 512, t)) < 0;
            for (int j = 0; j < nt && !bad; j++)
                if (t[j] < 0) {
                    rdsph_cli_error("reference", RDSPH_EINPUT, "--t takes times >= 0, got '%s'",
                                    optarg);
                    bad = 1;
                }
            break;
        case 'k':
            bad = rdsph_cli_list("reference", "--k", optarg, ',', 4, 4, k) < 0;
            break;
        case 'n':
            bad = rdsph_cli_list("reference", "--n", optarg, ',', 2, 2, nexp) < 0;
            break;
        case 'C':
            bad = rdsph_cli_list("reference", "--C", optarg, ',', 2, 2, conc) < 0;
            break;
        default:
            return RDSPH_EINPUT;
        }
        if (bad)
            return RDSPH_EINPUT;
    }
    if (optind < argc) {
        return rdsph_cli_error("reference", RDSPH_EINPUT,
                               "unexpected argument '%s' (see 'rdsph help "
                               "reference')",
                               argv[optind]);
    }
    if (!(b > a)) {
        return rdsph_cli_error("reference", RDSPH_EINPUT,
                               "--b must exceed --a (got a = %g, b = %g)", a, b);
    }
    if (nt == 0) {
        return rdsph_cli_error("reference", RDSPH_EINPUT, "give times with --t T1,T2,...");
    }
    if (!strcmp(kind, "cylinder") || !strcmp(kind, "sphere")) {
        const double p[7] = {a, b, C0, D, K, Ceq, q0};
        return print_radial(!strcmp(kind, "sphere"), p, r0, r1, nr, t, nt);
    }
    if (!strcmp(kind, "competitive"))
        return print_competitive(k, nexp, conc, t, nt);
    return rdsph_cli_error("reference", RDSPH_EINPUT,
                           "unknown reference '%s' (allowed: cylinder, sphere, competitive)", kind);
}
