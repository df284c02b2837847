/*
 * datadir.h - where the shipped scenes and studies live, and finding a scene
 * or a study by name.
 *
 * The data folder holds scenes/ (with scenes/studies/ and
 * scenes/verification/).  It is, in order: $FLUID_DATADIR when set; the
 * install's share folder next to the binary (<bin>/../share/fluid, so a
 * staged or relocated install finds its own data); the checkout the binary
 * was built in (<checkout>/build/fluid -> <checkout>); the share folder of
 * the configured prefix (compiled in).
 *
 * A scene argument is, in order: an existing file as given; NAME.scene in the
 * working folder; DATA/scenes/NAME.scene, then DATA/scenes/verification/.
 * Studies are looked up the same way in DATA/scenes/studies/.  A relative
 * path that does not exist in the working folder (scenes/x.scene, as the
 * shipped studies name their scene) is also tried under DATA.
 */
#ifndef FLUID_DATADIR_H
#define FLUID_DATADIR_H

#include <stddef.h>
#include <stdio.h>

/* The data folder ("" when none exists). */
const char *datadir_path(void);

enum datadir_kind { DATADIR_SCENE, DATADIR_STUDY };

/* Resolve arg to a readable file path in out.  0 on success; -1 when it is
 * not found (a message saying where it looked is printed to stderr). */
int datadir_find(enum datadir_kind kind, const char *arg, char *out, size_t cap);

/* `fluid scenes`: every shipped scene, verification case and study with the
 * first line of its opening comment.  0 on success. */
int datadir_list(FILE *fp);

#endif
