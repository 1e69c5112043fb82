/* fuzz_case.c — libFuzzer target over the case loader: the input is a
 * case file's text.  Whatever it holds, loading must end in a validated
 * case or an error, never a crash, a hang or a leak; a small valid case is
 * also built and stepped a few times (initial data, plan, dt, effects).
 * Built with -Dfuzz=true under clang (tests/fuzz/meson.build); without it
 * replay.c runs the saved regressions through the same function. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "case/case.h"
#include "integrate/sim.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 1 << 20)
        return 0;
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = 0;
    rdsph_case c;
    rdsph_err err;
    if (rdsph_case_load(&c, "/nonexistent/fuzz.yaml", text, NULL, 0, &err) == 0) {
        double np = 1;
        for (int d = 0; d < c.dim; d++)
            np *= c.n[d] + 6;
        if (np < 20000) { /* small enough to build and step quickly */
            rdsph_sim s;
            if (rdsph_sim_init(&s, &c, 0, &err) == 0)
                for (int k = 0; k < 3 && rdsph_sim_step(&s, s.dt) == 0; k++)
                    ;
            rdsph_sim_fini(&s);
        }
    }
    rdsph_case_fini(&c);
    free(text);
    return 0;
}
