/* sim.c — a simulation: scene, plan, fields, initial data, the stable dt
 * and the step (the plan's effects in order; see plan.c for the scheme). */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

static const char *const kernel_names[] = {"quintic", "wendland2", "wendland4", "cubic"};

void rdsph_sim_mass(const rdsph_sim *s, int sp, double *bulk, double *surf, double *area)
{
    const rdsph_lattice *L = &s->sc.L;
    double ms = 0, ar = 0;
    /* by planes: any decomposition; cut cells weigh by their volumes */
    const double mb = rdsph_par_lsum_w(L, s->st.C[sp], s->sc.vol[sp]) * L->V;
    for (int k = 0; k < s->c->nif; k++) {
        const rdsph_band *b = s->sc.band[k];
        if (!b)
            continue;
        for (int a = 0; a < rdsph_scene_slots(&s->sc, k); a++) {
            if (s->c->ifc[k].slot_species[a] != sp)
                continue;
            ms += rdsph_par_psum(L, b->idx, (long)b->nbi, s->st.m[k][a], NULL);
            if (area)
                ar += rdsph_par_psum(L, b->idx, (long)b->nbi, b->A, NULL);
        }
    }
    *bulk = mb;
    *surf = ms;
    if (area)
        *area = ar;
}

double rdsph_sim_memory(const rdsph_case *c, const rdsph_sim *s)
{
    double np = 1;
    for (int d = 0; d < c->dim; d++)
        np *= c->n[d] + 2 * RDSPH_GHOST;
    /* phase; per species C, D, held, and for mobile species W and rates */
    double bytes = np * (1 + 17.0 * c->nsp);
    if (!s) { /* before the geometry exists: every species mobile, a band of up to 1/4 */
        bytes += np * 16.0 * c->nsp;
        /* bulk diffusion stepped by accuracy: RKL2's four fields, SDIRK2's
         * solver (bulk_implicit.c, with a second hierarchy while it is
         * rebuilt) */
        bytes += np * c->nsp *
                 (c->bulk_implicit == RDSPH_BULK_RKL2     ? 32.0
                  : c->bulk_implicit == RDSPH_BULK_SDIRK2 ? 17.0 + 210 + 64
                                                          : 0);
        for (int k = 0; k < c->nif; k++) {
            const int ns = c->ifc[k].plugin->model.nslots;
            bytes += np * 4 + 0.25 * np * (25 + 40.0 * ns + 32);
        }
        return bytes;
    }
    for (int i = 0; i < s->plan.n; i++) {
        const rdsph_effect *e = &s->plan.e[i];
        if (e->type->bytes && e->state)
            bytes += e->type->bytes(e->state, &s->sc, e->target, np);
    }
    return bytes;
}

/* time.bulk: rkl2 with dt: auto: the step over which bulk diffusion's
 * sub-steps run, this fraction of the other limits */
#define RDSPH_RKL2_BASE 2.05

/* Minimum of the plan's dt limits by kind, on the current fields. */
static void dt_limits(rdsph_sim *s)
{
    s->dt_bulk = s->dt_surf = s->dt_exch = HUGE_VAL;
    for (int i = 0; i < s->plan.n; i++) {
        rdsph_effect *e = &s->plan.e[i];
        if (!e->type->dt_limit)
            continue;
        const double t0 = rdsph_wtime();
        double d = e->type->dt_limit(e->state, &s->ctx);
        e->setup_seconds += rdsph_wtime() - t0;
        double *slot = e->type->dt_class == RDSPH_DT_BULK        ? &s->dt_bulk
                       : e->type->dt_class == RDSPH_DT_CHEMISTRY ? &s->dt_exch
                                                                 : &s->dt_surf;
        if (d < *slot)
            *slot = d;
    }
}

static int plan_and_fields(rdsph_sim *s, rdsph_err *err)
{
    rdsph_plan_build(&s->plan, &s->sc);
    int rc = rdsph_plan_check(&s->plan, &s->sc, err);
    if (!rc)
        rc = rdsph_plan_alloc(&s->plan, &s->sc, err);
    for (int k = 0; k < s->c->nif && !rc; k++)
        if (s->sc.band[k] && !s->st.m[k][0])
            rc = rdsph_sim_init_surface(s, k, err);
    return rc;
}

/* dt from the plan's stable limits (or time.dt checked against them);
 * explicit exchange that limits is refused or switched to implicit
 * (time.allow_switch). */
static int dt_from_limits(rdsph_sim *s, rdsph_err *err)
{
    const rdsph_case *c = s->c;
    int rc;
    if (c->dt_auto && c->bulk_implicit == RDSPH_BULK_RKL2 && c->tolerance_given &&
        !(c->tolerance > 0))
        return rdsph_err_at(err, RDSPH_EINPUT, c->tol_at.file, c->tol_at.line, c->tol_at.col,
                            "'tolerance': 0 leaves RKL2's sub-steps (time.bulk: rkl2, dt: auto) "
                            "nothing to step by: give a relative tolerance > 0 (default 1e-3) or "
                            "a time.dt");
    if (c->dt_auto && c->bulk_implicit == RDSPH_BULK_SDIRK2) /* no step of its own to take */
        return rdsph_err_at(err, RDSPH_EINPUT, c->bulk_at.file, c->bulk_at.line, c->bulk_at.col,
                            "'bulk': implicit steps bulk diffusion at the dt you choose, which "
                            "its accuracy sets: give time.dt (for a start, 4-16x forward "
                            "Euler's stable step, 0.52 dx^2/D_max in 2D, 0.50 in 3D; the time "
                            "error falls as dt^2), or take time.bulk: rkl2, whose sub-steps "
                            "dt: auto chooses by their error (time.tolerance)");
    dt_limits(s);
    double lim = fmin(s->dt_bulk, s->dt_surf);
    s->dt_limit = s->dt_bulk <= s->dt_surf ? "bulk diffusion" : "surface diffusion";
    if (s->dt_exch < lim) {
        /* explicit exchange is what limits: refuse, or switch if allowed */
        if (c->allow_switch) {
            fprintf(stderr,
                    "rdsph: note: explicit exchange needs dt < %.3g (stiffness estimate), "
                    "diffusion allows %.3g: switching to implicit exchange "
                    "(time.allow_switch)\n",
                    s->dt_exch, lim);
            s->sc.implicit = 1;
            rdsph_plan_free(&s->plan);
            memset(s->sc.band, 0, sizeof s->sc.band);
            memset(s->sc.sink, 0, sizeof s->sc.sink);
            memset(s->sc.couple, 0, sizeof s->sc.couple);
            if ((rc = plan_and_fields(s, err)))
                return rc;
            s->dt_exch = HUGE_VAL;
        } else if (c->dt_auto || c->dt > s->dt_exch) {
            const rdsph_pos *at = c->exchange_at.file[0] ? &c->exchange_at : &c->time_at;
            return rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                                "the explicit interface exchange is stiff: it is "
                                "stable only for dt < %.3g (Jacobian estimate) while diffusion "
                                "allows %.3g; set time.exchange: implicit (the default), or "
                                "time.dt below %.3g, or time.allow_switch: true",
                                s->dt_exch, lim, s->dt_exch);
        }
        if (s->dt_exch < lim)
            lim = s->dt_exch, s->dt_limit = "explicit exchange";
    }
    if (c->dt_auto && c->bulk_implicit == RDSPH_BULK_RKL2) {
        /* RKL2 by accuracy: its sub-steps follow the error within the step;
         * the step itself a fraction of what else limits it, so that
         * surface diffusion goes in the multirate's symmetric windows
         * (second order) rather than Lie-split about each step */
        s->dt = isfinite(lim) ? c->safety * lim / RDSPH_RKL2_BASE : c->t_end / 10;
        s->dt_limit = isfinite(lim) ? "bulk diffusion's sub-steps by accuracy within a "
                                      "fraction of surface diffusion's limit"
                                    : "bulk diffusion's sub-steps by accuracy within end / 10";
    } else if (c->dt_auto) {
        s->dt = isfinite(lim) ? c->safety * lim : c->t_end / 100;
        if (!isfinite(lim))
            s->dt_limit = "end time / 100 (no stability limit)";
    } else {
        if (c->dt > lim)
            return rdsph_err_at(err, RDSPH_EINPUT, c->dt_at.file, c->dt_at.line, c->dt_at.col,
                                "time.dt = %g exceeds the stable limit %.4g of %s: "
                                "reduce dt below %.4g or use dt: auto",
                                c->dt, lim, s->dt_limit, lim);
        s->dt = c->dt;
        s->dt_limit = "given";
    }
    if (s->dt > c->t_end)
        s->dt = c->t_end;
    return 0;
}

/* dt shortened for the exchange's accuracy (time.tolerance), and surface
 * diffusion's multirate factor and stages. */
static void dt_accuracy_multirate(rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    /* accuracy (accuracy.c): where bulk diffusion does not limit dt (no
     * bulk diffusion in the plan: a well-mixed or a held bulk; dt is then
     * end/100 or surface diffusion's limit, which says nothing of the
     * chemistry), or when the case gives time.tolerance, dt keeps the
     * exchange's error at the end within it; otherwise the plan says when
     * the estimated error exceeds it */
    s->exch_error = NAN;
    /* (under RKL2 by accuracy time.tolerance is its sub-steps', and bulk
     * diffusion, whose limit is not finite there, is in the plan) */
    const int rkl2_auto = c->dt_auto && c->bulk_implicit == RDSPH_BULK_RKL2;
    if (c->dt_auto && c->tolerance > 0 && !rkl2_auto) {
        const int p = s->sc.exchange_scheme == RDSPH_EXCHANGE_SDIRK2 ? 2 : 1;
        const double h = rdsph_sim_dt_accuracy(s, s->dt, c->tolerance);
        if (h < s->dt && (!isfinite(s->dt_bulk) || c->tolerance_given)) {
            char was[sizeof s->dt_limit_buf]; /* dt_limit may be the buffer itself */
            snprintf(was, sizeof was, "%s", s->dt_limit);
            snprintf(s->dt_limit_buf, sizeof s->dt_limit_buf,
                     "the exchange's accuracy: time.tolerance %g on Gamma at t = %g; %s allows "
                     "%.4g",
                     c->tolerance, c->t_end, was, s->dt);
            s->dt_limit = s->dt_limit_buf;
            s->dt = h;
        } else if (h < s->dt)
            s->exch_error = c->tolerance * pow(s->dt / h, p);
    }
    /* Multirate: surface diffusion at its own stable step, m base steps,
     * when the base step is far below it (bulk diffusion limits). */
    s->multirate = 1, s->sd_stages = 1;
    if (c->multirate && isfinite(s->dt_surf) && s->dt_surf * c->safety > 2 * s->dt) {
        const double m = floor(c->safety * s->dt_surf / s->dt);
        s->multirate = m > 1e6 ? 1000000 : (int)m, s->sd_stages = 2;
        /* where the window is short (the two limits are close), RKL2's
         * longer stability interval lets it reach time.multirate_window base
         * steps: the fewest rates per step, s/m, over s = 3..10 stages,
         * against Heun's 2/m (docs/method.md) */
        const double win = c->mr_window;
        /* (not with RKL2 by accuracy: its step is already near surface
         * diffusion's limit, and longer windows only add splitting error) */
        const int longer = !(c->dt_auto && c->bulk_implicit == RDSPH_BULK_RKL2);
        for (int st = 3; longer && st <= 10 && s->multirate < win; st++) {
            double ms = floor(c->safety * rdsph_rkl2_reach(st) * s->dt_surf / s->dt);
            ms = ms > win ? win : ms;
            if ((double)st / ms < (double)s->sd_stages / s->multirate)
                s->multirate = (int)ms, s->sd_stages = st;
        }
        rdsph_plan_multirate(&s->plan, s->multirate, s->sd_stages);
    }
}

static int sim_init(rdsph_sim *s, const rdsph_case *c, int flags, rdsph_shared *shared,
                    rdsph_par *par, rdsph_err *err)
{
    memset(s, 0, sizeof *s);
    s->c = c;
    s->t_sync = HUGE_VAL;
    s->share = 1;
    const double t_setup = rdsph_wtime();
    double need = rdsph_sim_memory(c, NULL), avail = rdsph_mem_available();
    if (par && par->size > 1) { /* a rank holds its slab and a window around it */
        const int ax = c->dim == 3 ? 2 : 1;
        need *= fmin(1.0, ((double)c->n[ax] / par->size + 2.0 * RDSPH_PAR_WINDOW) / c->n[ax]);
    }
    if (need > 0.9 * avail)
        return rdsph_err_at(err, RDSPH_EINPUT, c->file, 0, 0,
                            "the case needs about %.3g GiB (estimate) but %.3g GiB "
                            "are available: increase dx or shrink the domain",
                            need / 1073741824.0, avail / 1073741824.0);
    int rc = rdsph_scene_init_par(&s->sc, c, shared, par, err);
    if (rc)
        return rc;
    s->sc.naive = (flags & RDSPH_SIM_NAIVE) != 0;
    s->ctx.sc = &s->sc;
    s->ctx.state = &s->st;
    s->ctx.inflow = s->inflow;
    s->ctx.ledger = s->ledger;
    unsigned char *mask = calloc(s->sc.L.np, 1);
    if (!mask)
        return rdsph_err_set(err, RDSPH_ENOMEM, "out of memory");
    for (int sp = 0; sp < c->nsp && !rc; sp++)
        rc = rdsph_sim_init_bulk(s, sp, mask, err);
    free(mask);
    rc = rdsph_par_agree(&s->sc.L, rc, (char *)err, sizeof *err, NULL, 0);
    if (rc)
        return rc;
    rdsph_sim_floors(s);
    for (int sp = 0; sp < c->nsp && !rc; sp++)
        rc = rdsph_sim_check_bulk(s, sp, err);
    /* a rank's window may hold what another's does not: the first rank's
     * error for all */
    rc = rdsph_par_agree(&s->sc.L, rc, (char *)err, sizeof *err, NULL, 0);
    rdsph_memtrace("the scene and the bulk fields");
    if (rc || (rc = plan_and_fields(s, err)))
        return rc;
    /* an interface whose phases never meet on this lattice has nothing to do
     * (a distributed run's rank may hold none of a band that exists) */
    for (int k = 0; k < c->nif && !rdsph_par_on(&s->sc.L); k++)
        if (s->sc.band[k] && s->sc.band[k]->nbi == 0)
            return rdsph_err_at(err, RDSPH_EINPUT, c->file, c->ifc[k].line, c->ifc[k].col,
                                "interface '%s' has no particles: phases '%s' and '%s' do not "
                                "meet on this lattice (check the geometry, or remove the "
                                "interface)",
                                c->ifc[k].name, c->phase[c->ifc[k].ph[0]],
                                c->phase[c->ifc[k].ph[1]]);
    /* the ghost frame of the initial data, before any limit reads it */
    for (int i = 0; i < s->plan.n; i++)
        if (s->plan.e[i].type->frame)
            s->plan.e[i].type->apply(s->plan.e[i].state, &s->ctx, 0, &s->fail);
    if ((rc = dt_from_limits(s, err)))
        return rc;
    rdsph_memtrace("the stable steps");
    dt_accuracy_multirate(s);
    rdsph_memtrace("the accuracy estimate and the multirate plan");

    const double steps = ceil(c->t_end / s->dt - 1e-9);
    /* the value that made it so: a given dt or safety, else the end */
    const rdsph_pos *at = !c->dt_auto                                ? &c->dt_at
                          : c->safety_at.file[0] && c->safety < 1e-6 ? &c->safety_at
                                                                     : &c->end_at;
    if (!(steps <= RDSPH_MAX_STEPS))
        return rdsph_err_at(err, RDSPH_EINPUT, at->file, at->line, at->col,
                            "time.end = %g with dt = %.4g (%s) is %.3g steps; at most %.0e are "
                            "allowed: shorten time.end or raise dt (or time.safety)",
                            c->t_end, s->dt, s->dt_limit, steps, RDSPH_MAX_STEPS);
    for (int sp = 0; sp < c->nsp; sp++) {
        double b, m;
        rdsph_sim_mass(s, sp, &b, &m, NULL);
        s->mass0[sp] = b + m;
    }
    s->setup_wall = rdsph_wtime() - t_setup;
    return 0;
}

int rdsph_sim_init_shared(rdsph_sim *s, const rdsph_case *c, int flags, rdsph_shared *shared,
                          rdsph_err *err)
{
    return sim_init(s, c, flags, shared, NULL, err);
}

int rdsph_sim_init_par(rdsph_sim *s, const rdsph_case *c, int flags, rdsph_par *par, rdsph_err *err)
{
    return sim_init(s, c, flags, NULL, par, err);
}

int rdsph_sim_init(rdsph_sim *s, const rdsph_case *c, int flags, rdsph_err *err)
{
    return sim_init(s, c, flags, NULL, NULL, err);
}

void rdsph_sim_fini(rdsph_sim *s)
{
    rdsph_plan_free(&s->plan);
    free(s->ctx.lat);
    for (int sp = 0; sp < RDSPH_MAXSP; sp++)
        free(s->st.C[sp]);
    for (int k = 0; k < RDSPH_MAXIF; k++)
        for (int a = 0; a < RDSPH_MODEL_MAX_SLOTS; a++)
            free(s->st.m[k][a]), free(s->st.G[k][a]);
    rdsph_scene_fini(&s->sc);
    memset(s, 0, sizeof *s);
}

long rdsph_sim_runs(const rdsph_sim *s, const char *name)
{
    long n = 0;
    for (int i = 0; i < s->plan.n; i++)
        if (!strcmp(s->plan.e[i].type->name, name))
            n += s->plan.e[i].runs;
    return n;
}

/* The steps the run loop takes: it shortens the step that would pass an
 * output time, so each output interval takes ceil(interval / dt) steps. */
/* The steps the run will take: the run loop's own arithmetic (cli/run.c:
 * a step is shortened to land on each output time, t snaps to it), so the
 * plan's count is the run's; by the closed form above 5e7 steps. */
long rdsph_sim_planned_steps(const rdsph_sim *s)
{
    const rdsph_case *c = s->c;
    double t = 0;
    long n = 0;
    for (int k = 0; k < c->nout; k++) {
        if (c->tout[k] <= t)
            continue;
        n += (long)ceil((c->tout[k] - t) / s->dt - 1e-9);
        t = c->tout[k];
    }
    if (n > 50000000L)
        return n;
    n = 0, t = 0;
    for (int k = 0; k < c->nout; k++) {
        const double target = c->tout[k];
        if (target <= t + 1e-12 * c->t_end)
            continue;
        for (;;) {
            double dt = s->dt;
            if (t + dt >= target - 1e-9 * dt)
                dt = target - t;
            t += dt, n++;
            if (fabs(t - target) <= 1e-9 * s->dt) {
                t = target;
                break;
            }
        }
    }
    return n;
}

void rdsph_sim_print_plan(const rdsph_sim *s, FILE *f)
{
    const rdsph_case *c = s->c;
    const rdsph_lattice *L = &s->sc.L;
    fprintf(f,
            "plan: %dD, %d x %d%s%.0d particles (%zu), dx = %g, kernel %s (r_c = 3h, %d "
            "neighbours)\n",
            c->dim, c->n[0], c->n[1], c->dim == 3 ? " x " : "", c->dim == 3 ? c->n[2] : 0, L->nint,
            c->dx, kernel_names[c->kernel], L->st.n);
    fprintf(f, "  phases:");
    for (int p = 0; p < c->nph; p++)
        fprintf(f, " %s %zu", c->phase[p], s->sc.nphase[p]);
    if (s->sc.vf) /* docs/method.md, "cut cells" */
        fprintf(f, "\n  walls: cut cells, %.0f particles with their own volume (%.2f-%.2f V)",
                s->sc.ncut, s->sc.cut_lo, s->sc.cut_hi);
    fprintf(f, "\n  effects, in step order:\n");
    rdsph_plan_print(&s->plan, &s->sc, f);
    fprintf(f, "  fields: C[");
    for (int sp = 0; sp < c->nsp; sp++)
        fprintf(f, "%s%s", sp ? "," : "", c->sp[sp].name);
    fprintf(f, "]");
    for (int k = 0; k < c->nif; k++) {
        const rdsph_band *b = s->sc.band[k];
        if (!b)
            continue;
        fprintf(f, " A[%s] m,G[%s:", c->ifc[k].name, c->ifc[k].name);
        for (int a = 0; a < rdsph_scene_slots(&s->sc, k); a++)
            fprintf(f, "%s%s", a ? "," : "", c->sp[c->ifc[k].slot_species[a]].name);
        fprintf(f, "]%s", b->nrm ? " normals" : "");
    }
    fprintf(f, "\n  memory: %.3g MiB\n", rdsph_sim_memory(c, s) / 1048576.0);
    double dmax = 0;
    for (int sp = 0; sp < c->nsp; sp++)
        for (int p = 0; p < c->nph; p++)
            if (rdsph_bulk_diffusion_wants(&s->sc, sp) && c->sp[sp].D[p] > dmax)
                dmax = c->sp[sp].D[p];
    fprintf(f, "  dt = %.6g (limited by %s", s->dt, s->dt_limit);
    if (isfinite(s->dt_bulk))
        fprintf(f, "; bulk limit %.4g = %.3f h^2/D_max", s->dt_bulk,
                s->dt_bulk * dmax / (L->h * L->h));
    if (isfinite(s->dt_surf))
        fprintf(f, "; surface limit %.4g", s->dt_surf);
    if (isfinite(s->dt_exch))
        fprintf(f, "; explicit-exchange limit %.4g", s->dt_exch);
    if (c->dt_auto)
        fprintf(f, "; safety %g", c->safety);
    fprintf(f, "), %ld steps to t = %g\n", rdsph_sim_planned_steps(s), c->t_end);
    if (s->multirate > 1 && s->sd_stages >= 3)
        fprintf(f,
                "  multirate: surface diffusion every %d steps (dt_s = %.4g, %.2f x its "
                "forward-Euler limit, RKL2 with %d stages: %.2f x theirs);"
                " time.multirate: false runs it every step\n",
                s->multirate, s->multirate * s->dt, s->multirate * s->dt / s->dt_surf, s->sd_stages,
                s->multirate * s->dt / (s->dt_surf * rdsph_rkl2_reach(s->sd_stages)));
    else if (s->multirate > 1)
        fprintf(f,
                "  multirate: surface diffusion every %d steps (dt_s = %.4g, %.2f x its limit, "
                "Heun); time.multirate: false runs it every step\n",
                s->multirate, s->multirate * s->dt, s->multirate * s->dt / s->dt_surf);
    if (c->bulk_why[0]) /* time.bulk: auto's choice, where the case asks for accuracy */
        fprintf(f, "  bulk: %s\n", c->bulk_why);
    if (c->notes[0]) /* what the case parse noticed (a shape the domain clips) */
        fputs(c->notes, f);
    for (int p = 0; p < c->nph; p++) /* a phase table shared by a study may mean it */
        if (!s->sc.nphase[p])
            fprintf(f,
                    "  note: phase '%s' (%s:%d:%d) has no particles: neither the geometry nor "
                    "the background gives it, so what the case says of it is unused\n",
                    c->phase[p], c->phase_at[p].file, c->phase_at[p].line, c->phase_at[p].col);
    int bands = 0;
    for (int k = 0; k < c->nif; k++)
        bands += s->sc.band[k] != NULL;
    if (c->bulk_implicit && bands && s->sc.exchange_scheme != RDSPH_EXCHANGE_COUPLED)
        fprintf(f,
                "  warning: the interface exchange is %s about bulk diffusion stepped by "
                "accuracy (time.bulk): above forward Euler's step its splitting leaves an error "
                "beside the walls that grows as dt/dx and stays at steady state (the Robin "
                "annulus at 4x that step: 1e-2 RMS against 5e-5; docs/method.md); with "
                "time.bulk: rkl2, time.exchange: coupled takes it inside the stages\n",
                rdsph_scene_strang(&s->sc)
                    ? "Strang-split"
                    : "Lie-split (backward Euler: the step is first order in dt)");
    if (isfinite(s->exch_error)) /* the plan's statement of accuracy, not a warning */
        fprintf(f,
                "  accuracy in time: the exchange's error on Gamma at t = %g is about %.2g at "
                "this dt (estimated by step doubling at the start); %s\n",
                c->t_end, s->exch_error,
                s->sc.exchange_scheme == RDSPH_EXCHANGE_SDIRK2
                    ? "time.tolerance: ERR sets dt to meet ERR"
                    : "time.tolerance: ERR sets dt to meet ERR, time.exchange: sdirk2 makes it "
                      "second order in dt (docs/method.md says when that is the better choice)");
}

/* "negative concentration of species 'A' at particle 812 (x = (..)) on
 * interface 'w', t = .., dt = .., effect bulk-diffusion: C = -0.002" */
static void format_fail(rdsph_sim *s, const rdsph_effect *e, double dt)
{
    rdsph_err *f = &s->fail;
    char where[256] = "", on[160] = "", what[RDSPH_ERRLEN];
    double x[3] = {0, 0, 0};
    if (f->particle >= 0) {
        rdsph_lat_pos(&s->sc.L, (size_t)f->particle, x);
        snprintf(where, sizeof where, " at particle %ld (x = (%g, %g, %g))", f->particle, x[0],
                 x[1], x[2]);
    }
    if (f->interface >= 0)
        snprintf(on, sizeof on, " on interface '%s'", s->c->ifc[f->interface].name);
    snprintf(what, sizeof what, "%s", f->message);
    snprintf(f->message, sizeof f->message, "%s%s%s%s%s%s, t = %.9g, dt = %.6g, effect %s%s%s",
             what, f->species >= 0 ? " of species '" : "",
             f->species >= 0 ? s->c->sp[f->species].name : "", f->species >= 0 ? "'" : "", where,
             on, s->st.t + dt, dt, e->type->name, f->detail[0] ? ": " : "", f->detail);
}

/* Distributed runs (par.h): the halo of what effect e wrote, for the
 * effects after it.  Ghost-frame and held-particle writes (RDSPH_F_CFRAME,
 * RDSPH_F_CHELD) are made alike on every rank; the surface concentrations G are brought
 * up to date by the average itself. */
static void halo_after(rdsph_sim *s, const rdsph_effect *e)
{
    const rdsph_lattice *L = &s->sc.L;
    const unsigned w = e->type->writes;
    const int wc = (w & RDSPH_F_C) != 0, wm = (w & RDSPH_F_M) != 0;
    const int tgt = e->type->target;
    if (wc) {
        if (tgt == RDSPH_TARGET_SPECIES)
            rdsph_par_halo(L, s->st.C[e->target], 1, 0);
        else if (tgt == RDSPH_TARGET_INTERFACE) {
            const rdsph_interface *f = &s->c->ifc[e->target];
            for (int a = 0; a < rdsph_scene_slots(&s->sc, e->target); a++)
                rdsph_par_halo(L, s->st.C[f->slot_species[a]], 1, 0);
        } else
            for (int sp = 0; sp < s->c->nsp; sp++)
                rdsph_par_halo(L, s->st.C[sp], 1, 0);
    }
    if (wm && tgt == RDSPH_TARGET_INTERFACE && s->sc.band[e->target])
        for (int a = 0; a < rdsph_scene_slots(&s->sc, e->target); a++)
            rdsph_par_halo_list(L, s->sc.band[e->target]->idx, (long)s->sc.band[e->target]->nbi,
                                s->st.m[e->target][a]);
}

/* Run effect e over the interval [start, start + dt] (ctx->t0). */
static int run_effect_at(rdsph_sim *s, rdsph_effect *e, double start, double dt)
{
    s->ctx.t0 = start;
    const double t0 = rdsph_wtime();
    int rc = e->type->apply(e->state, &s->ctx, dt, &s->fail);
    if (rdsph_par_on(&s->sc.L)) { /* every rank stops, with the first failure's message */
        if (rc)
            format_fail(s, e, dt);
        rc = rdsph_par_agree(&s->sc.L, rc, (char *)&s->fail, sizeof s->fail, NULL, 0);
        if (rc)
            return rc;
        halo_after(s, e);
    }
    e->seconds += rdsph_wtime() - t0;
    if (rc) {
        format_fail(s, e, dt);
        return rc;
    }
    e->runs++;
    e->pending = 0;
    e->due = 0;
    return 0;
}

void rdsph_sim_target(rdsph_sim *s, double t)
{
    s->t_sync = t;
}

/* The next multirate window from this step on: up to m steps, ending at
 * the sync target if it comes first (its time then the rest to it). */
static void window_plan(const rdsph_sim *s, const rdsph_effect *e, int *steps, double *time,
                        int *at_sync)
{
    const double rem = s->t_sync - s->st.t;
    long n = isfinite(rem) && rem > 0 ? (long)ceil(rem / s->dt - 1e-9) : LONG_MAX;
    n = n < 1 ? 1 : n;
    *steps = n < e->every ? (int)n : e->every;
    *at_sync = *steps == n;
    *time = *at_sync ? rem : *steps * s->dt;
}

/* An effect's interval ends where it is applied unless it owes time
 * (pending > 0: the interval began pending before) */
static int run_effect(rdsph_sim *s, rdsph_effect *e, double dt)
{
    return run_effect_at(s, e, s->st.t - (e->pending > 0 ? e->pending : 0), dt);
}

/* Run a multirate effect over tau, keeping the window's bookkeeping. */
static int run_window(rdsph_sim *s, rdsph_effect *e, double tau)
{
    const int due = e->due;
    const double pending = e->pending;
    const int rc = run_effect(s, e, tau);
    e->due = due, e->pending = pending;
    return rc;
}

int rdsph_sim_apply_effect(rdsph_sim *s, int i, double tau)
{
    return run_window(s, &s->plan.e[i], tau);
}

int rdsph_sim_step(rdsph_sim *s, double dt)
{
    for (int i = 0; i < s->plan.n; i++) {
        rdsph_effect *e = &s->plan.e[i];
        if (!e->type->apply)
            continue;
        int rc = 0;
        if (e->strang) { /* the last step's closing half and this step's opening one */
            rc = run_effect(s, e, e->pending + 0.5 * dt);
            e->pending = 0.5 * dt;
        } else if (e->every == 1)
            rc = run_effect(s, e, dt);
        else if (e->every > 1) {
            /* symmetric windows: S(W/2) B ... B S(W/2), the closing half
             * merged with the next window's opening one */
            double w;
            if (e->win == 0) { /* a window opens: what is owed and half of it */
                window_plan(s, e, &e->win, &w, &e->wsync);
                const double tau = e->pending + 0.5 * w;
                e->due = 0, e->pending = -0.5 * w;
                rc = tau > 0 ? run_window(s, e, tau) : 0;
            }
            e->pending += dt;
            if (!rc && ++e->due >= e->win) {
                if (e->wsync) /* the closing half is the sync's */
                    e->win = 0, e->due = 0;
                else {
                    int at;
                    const double close = e->pending, t = s->st.t;
                    s->st.t = t + dt; /* the next window is planned from the step's end */
                    window_plan(s, e, &e->win, &w, &at);
                    s->st.t = t;
                    e->wsync = at, e->due = 0, e->pending = -0.5 * w;
                    rc = run_window(s, e, close + 0.5 * w);
                }
            }
        } else {
            e->pending += dt;
            if (e->every > 1 && ++e->due >= e->every)
                rc = run_effect(s, e, e->pending);
        }
        if (rc)
            return rc;
    }
    s->st.t += dt;
    s->st.step++;
    return 0;
}

int rdsph_sim_sync(rdsph_sim *s)
{
    for (int i = 0; i < s->plan.n; i++) {
        rdsph_effect *e = &s->plan.e[i];
        if (!e->type->apply || (e->every == 1 && !e->strang) ||
            (e->every != 0 && !(e->pending > 0)))
            continue;
        /* inside a window (a sync the window was not planned for): what is
         * owed, the window going on; at its end, the closing half */
        const int inside = e->every > 1 && e->win > 0;
        const int due = e->due;
        int rc = run_effect(s, e, e->pending);
        if (inside)
            e->due = due;
        if (rc)
            return rc;
    }
    return 0;
}
