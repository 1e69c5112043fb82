/* advance.c — stepping to a time: the one landing rule of rdsph, used by
 * the run loop, the C API (rdsph_sim_advance) and the tests.  The step is
 * the plan's dt; the last one is shortened to land on the target (a step
 * within 1e-9 dt of it lands), and a landed time is set to the target
 * exactly; then every multirate effect catches up (rdsph_sim_sync). */
#include <math.h>

#include "sim.h"

int rdsph_sim_advance_to(rdsph_sim *s, double target, rdsph_step_hook hook, void *arg)
{
    if (!(target >= s->st.t - 1e-12 * fabs(target)))
        return RDSPH_EINPUT; /* backwards, or NaN */
    rdsph_sim_target(s, target);
    while (!(fabs(s->st.t - target) <= 1e-9 * s->dt) && s->st.t < target) {
        double dt = s->dt;
        if (s->st.t + dt >= target - 1e-9 * dt)
            dt = target - s->st.t;
        const int last = s->st.t + dt >= target - 1e-9 * dt;
        int rc = hook ? hook(s, dt, last, arg) : 0;
        if (!rc)
            rc = rdsph_sim_step(s, dt);
        if (rc)
            return rc;
    }
    s->st.t = target;
    return rdsph_sim_sync(s);
}
