/* guard.c — naming a plugin that crashes `rdsph run`: the exchange marks
 * each call into plugin code (model and function, per thread), and a
 * handler for SIGSEGV, SIGBUS, SIGFPE, SIGILL and SIGABRT prints which
 * model and function were running before the default action ends the
 * process (exit status 128 + the signal: 139 for SIGSEGV, 134 for
 * SIGABRT).  Only async-signal-safe calls in the handler. */
#include "plugin.h"

#include <signal.h>
#include <string.h>
#include <unistd.h>

_Thread_local const char *rdsph_plugin_model, *rdsph_plugin_fn;

static void say(const char *s)
{
    ssize_t r = write(2, s, strlen(s));
    (void)r;
}

static void handler(int sig)
{
    const char *name = sig == SIGSEGV  ? "SIGSEGV (invalid memory access)"
                       : sig == SIGBUS ? "SIGBUS (bus error)"
                       : sig == SIGFPE ? "SIGFPE (arithmetic exception)"
                       : sig == SIGILL ? "SIGILL (illegal instruction)"
                                       : "SIGABRT (abort)";
    const char *model = rdsph_plugin_model, *fn = rdsph_plugin_fn;
    say("rdsph: fatal: ");
    say(name);
    if (fn && model) {
        say(" in the reaction model '");
        say(model);
        say("', function ");
        say(fn);
        say(": the plugin crashed (rdsph check-plugin ");
        say(model);
        say(" runs its battery in a separate process)\n");
    } else
        say(" inside rdsph, not in plugin code\n");
    signal(sig, SIG_DFL); /* the default action: the exit status says the signal */
    raise(sig);
}

void rdsph_plugin_guard_install(void)
{
    static const int sigs[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_NODEFER;
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++)
        sigaction(sigs[k], &sa, NULL);
}
