/*
 * signals.c - the interrupt flag, and the emergency exit of a second signal.
 */
#include "fluid/signals.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#define SIGNALS_MAX_TRACKED 64
#define SIGNALS_PATH_MAX 1100

static volatile sig_atomic_t g_pending;
static volatile sig_atomic_t g_count;
static volatile sig_atomic_t g_child;
/* A slot is live when its flag is 1; the path is written before the flag. */
static char g_paths[SIGNALS_MAX_TRACKED][SIGNALS_PATH_MAX];
static volatile sig_atomic_t g_live[SIGNALS_MAX_TRACKED];
static int g_installed;

static void on_signal(int sig)
{
    g_count++;
    if (!g_pending) {
        g_pending = sig;
        return;
    }
    /* Second signal: leave now, cleaning up with async-signal-safe calls. */
    if (g_child > 0) {
        kill(-(pid_t)g_child, SIGKILL); /* its process group (it leads one) */
        kill((pid_t)g_child, SIGKILL);
    }
    for (int i = 0; i < SIGNALS_MAX_TRACKED; i++)
        if (g_live[i])
            unlink(g_paths[i]);
    static const char msg[] = "\nfluid: interrupted again: stopped at once\n";
    ssize_t w = write(2, msg, sizeof msg - 1);
    (void)w;
    _exit(128 + g_pending);
}

void signals_install(void)
{
    if (g_installed)
        return;
    g_installed = 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: waitpid and read return EINTR */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    /* a pipe to a child that died is an error from write (EPIPE), not death */
    signal(SIGPIPE, SIG_IGN);
}

int signals_count(void)
{
    return (int)g_count;
}

int signals_pending(void)
{
    return (int)g_pending;
}

int signals_exit_status(int sig)
{
    return 128 + sig;
}

void signals_set_child(pid_t pid)
{
    g_child = (sig_atomic_t)pid;
}

int signals_track(const char *path)
{
    if (strlen(path) >= SIGNALS_PATH_MAX)
        return -1;
    for (int i = 0; i < SIGNALS_MAX_TRACKED; i++) {
        if (!g_live[i]) {
            memcpy(g_paths[i], path, strlen(path) + 1);
            g_live[i] = 1;
            return i;
        }
    }
    return -1;
}

void signals_untrack(int slot)
{
    if (slot >= 0 && slot < SIGNALS_MAX_TRACKED)
        g_live[slot] = 0;
}
