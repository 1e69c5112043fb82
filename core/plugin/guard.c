/* guard.c — plugin code that fails inside `rdsph run`: the core marks each
 * call into plugin code (model and function, per thread), and
 *  - a handler for SIGSEGV, SIGBUS, SIGFPE, SIGILL and SIGABRT prints which
 *    model and function were running before the default action ends the
 *    process (exit status 128 + the signal: 139 for SIGSEGV, 134 for
 *    SIGABRT);
 *  - an exit handler turns exit() called from plugin code (a constructor,
 *    validate(), source() ...) into exit status RDSPH_EXIT_PLUGIN with the
 *    model and function named, so a plugin cannot make a run that did not
 *    finish look successful;
 *  - validate() runs under a time limit (RDSPH_PLUGIN_TIMEOUT seconds,
 *    default 10) and with a message buffer rdsph terminates itself.
 * All of it only in a program that calls rdsph_install_crash_reports (the
 * rdsph command does): a program using the library keeps its own signal
 * handlers, exit and alarm (validate()'s buffer is terminated always).
 * Only async-signal-safe calls in the handlers. */
#include "plugin.h"

#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

_Thread_local const char *rdsph_plugin_model, *rdsph_plugin_fn;

/* the validate() being timed (one at a time, on the main thread) */
static const char *volatile timed_model;
/* off in check-plugin's child, whose parent reports (status and signal);
 * on only in a program that asked for it (the rdsph command): a library
 * leaves its host's signals, exit and alarm alone */
static volatile int guard_off, guard_wanted;

static void say(const char *s)
{
    ssize_t r = write(2, s, strlen(s));
    (void)r;
}

static void say_where(const char *model, const char *fn)
{
    say(" in the reaction model '");
    say(model);
    say("', function ");
    say(fn);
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
        say_where(model, fn);
        say(": the plugin crashed (rdsph check-plugin runs its battery in a separate "
            "process)\n");
    } else
        say(" inside rdsph, not in plugin code\n");
    signal(sig, SIG_DFL); /* the default action: the exit status says the signal */
    raise(sig);
}

static void on_alarm(int sig)
{
    (void)sig;
    const char *model = timed_model;
    if (!model)
        return;
    say("rdsph: fatal: the reaction model '");
    say(model);
    say("' did not return from validate() within the time limit (RDSPH_PLUGIN_TIMEOUT "
        "seconds): the run did not start\n");
    _exit(RDSPH_EXIT_PLUGIN);
}

/* exit() from plugin code: the thread that called it still has the mark */
static void on_exit_call(void)
{
    const char *model = rdsph_plugin_model, *fn = rdsph_plugin_fn;
    if (!fn || !model || guard_off)
        return;
    say("rdsph: fatal: exit() called");
    say_where(model, fn);
    say(": the plugin ended the process; the run did not finish\n");
    _exit(RDSPH_EXIT_PLUGIN);
}

void rdsph_plugin_guard_off(void)
{
    static const int sigs[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
    guard_off = 1;
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++)
        signal(sigs[k], SIG_DFL);
}

void rdsph_install_crash_reports(void)
{
    guard_wanted = 1;
    rdsph_plugin_guard_install();
}

void rdsph_plugin_guard_install(void)
{
    static int installed;
    if (guard_off || !guard_wanted)
        return;
    static const int sigs[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = handler;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND | SA_NODEFER;
    for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++)
        sigaction(sigs[k], &sa, NULL);
    if (!installed) {
        installed = 1;
        atexit(on_exit_call);
    }
}

int rdsph_plugin_validate(const rdsph_model *m, const double *p, char *msg, size_t len)
{
    if (!m->validate)
        return 0;
    msg[0] = 0;
    const char *pm = rdsph_plugin_model, *pf = rdsph_plugin_fn; /* (nested calls) */
    if (!guard_wanted || guard_off || timed_model) { /* a library's host keeps its alarm */
        rdsph_plugin_model = m->name, rdsph_plugin_fn = "validate()";
        const int rc = m->validate(p, msg, len);
        rdsph_plugin_model = pm, rdsph_plugin_fn = pf;
        msg[len - 1] = 0;
        return rc;
    }
    unsigned limit = 10;
    const char *tl = getenv("RDSPH_PLUGIN_TIMEOUT");
    if (tl && atoi(tl) > 0)
        limit = (unsigned)atoi(tl);
    struct sigaction sa, old;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_alarm;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGALRM, &sa, &old);
    timed_model = m->name;
    rdsph_plugin_model = m->name, rdsph_plugin_fn = "validate()";
    const unsigned before = alarm(limit);
    const int rc = m->validate(p, msg, len);
    alarm(before);
    rdsph_plugin_model = pm, rdsph_plugin_fn = pf;
    timed_model = NULL;
    sigaction(SIGALRM, &old, NULL);
    msg[len - 1] = 0; /* a message that filled the buffer is cut, not over-read */
    return rc;
}
