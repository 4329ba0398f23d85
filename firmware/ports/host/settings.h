/* Settings of the emulator: one table of every knob, read from --name=value flags and from a file
 * of "name = value" lines, listed with their defaults by --help. */
#ifndef CIB_SIM_SETTINGS_H
#define CIB_SIM_SETTINGS_H

#include <stdio.h> /* FILE */

#include "sim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Options of the program itself, beside the machine's. */
struct sim_program {
  char link[256];     /* create a symlink to the pty here ("" = none) */
  char device[256];   /* use this existing tty instead of a new pty ("" = new pty) */
  double speed;       /* virtual seconds per wall second (0 = as fast as possible) */
  double exit_after_us; /* stop after this much virtual time (<0 = never) */
  int verbose;
  char truth_log[256]; /* append a JSON line per shutter press with the bar's truth ("" = none) */
};

/* Defaults for both. */
void settings_defaults(struct sim_settings *s, struct sim_program *p);
/* Set one setting by name from text; returns 0 on success, -1 unknown name, -2 bad value. */
int settings_set(struct sim_settings *s, struct sim_program *p, const char *name, const char *value);
/* Read "name = value" lines (# comments); returns 0 or prints the bad line to err and returns -1. */
int settings_load(struct sim_settings *s, struct sim_program *p, const char *path, FILE *err);
/* Parse argv (--name=value, --name value, --config FILE, --help); returns 0, 1 for --help
 * (already printed), -1 on error (printed to err). */
int settings_parse(struct sim_settings *s, struct sim_program *p, int argc, char **argv, FILE *out, FILE *err);

#ifdef __cplusplus
}
#endif
#endif
