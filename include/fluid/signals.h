/*
 * signals.h - SIGINT and SIGTERM for long runs.
 *
 * The first signal sets a flag that the step loops poll (signals_pending):
 * the run stops at the next step, writes what it has and exits 130 (SIGINT)
 * or 143 (SIGTERM).  A second signal ends the process at once, from the
 * handler: it kills the registered child (ffmpeg), unlinks the registered
 * temporary files (only async-signal-safe calls) and _exits with the same
 * status, so even then no finished-looking file is left behind.
 *
 * Invariant: every temporary output is registered between its creation and
 * its rename or removal (util_file_* and video do it), so the emergency exit
 * can remove it.
 */
#ifndef FLUID_SIGNALS_H
#define FLUID_SIGNALS_H

#include <sys/types.h>

/* Install the handlers (idempotent).  Without SA_RESTART: a blocking wait
 * for a child returns EINTR so it can stop the child. */
void signals_install(void);

/* The first signal received (SIGINT, SIGTERM), or 0. */
int signals_pending(void);

/* How many signals arrived so far (a wait that must stop only on a new
 * one compares counts). */
int signals_count(void);

/* The exit status for a signal: 128 + its number (130, 143). */
int signals_exit_status(int sig);

/* The child process to kill on an emergency exit (0: none). */
void signals_set_child(pid_t pid);

/* Temporary files to unlink on an emergency exit.  Returns a slot (or -1
 * when the table is full: the file is then simply not tracked). */
int signals_track(const char *path);
void signals_untrack(int slot);

#endif
