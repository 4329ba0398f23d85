/* Settings table of the emulator (see settings.h). */
#include "settings.h"

#include <stddef.h> /* offsetof */
#include <stdlib.h> /* strtod */
#include <string.h> /* strcmp */

enum { T_DOUBLE, T_INT, T_I64, T_U32, T_STR };
enum { W_SIM, W_PROG };

struct knob {
  const char *name;
  int where, type;
  size_t off;
  const char *help;
};

#define SIMK(name, field, type, help) {name, W_SIM, type, offsetof(struct sim_settings, field), help}
#define PROGK(name, field, type, help) {name, W_PROG, type, offsetof(struct sim_program, field), help}

static const struct knob knobs[] = {
  PROGK("link", link, T_STR, "create a symlink to the pty at this path"),
  PROGK("device", device, T_STR, "use this existing tty instead of creating a pty"),
  PROGK("speed", speed, T_DOUBLE, "virtual seconds per wall second (0 = as fast as possible)"),
  PROGK("exit-after-us", exit_after_us, T_DOUBLE, "exit after this much virtual time (us; <0 = never)"),
  PROGK("verbose", verbose, T_INT, "1 = log resets and injections to stderr"),
  PROGK("truth-log", truth_log, T_STR, "write a JSON line per shutter press: the bar's true position and error (cibfw-sim only)"),
  SIMK("microsteps-per-rev", plant.microsteps_per_rev, T_INT, "motor microsteps per motor revolution"),
  SIMK("gear-ratio", plant.gear_ratio, T_INT, "motor revolutions per bar revolution (worm gear)"),
  SIMK("backlash", plant.backlash, T_DOUBLE, "worm gear backlash (motor microsteps)"),
  SIMK("periodic-error", plant.periodic_error, T_DOUBLE, "gear error amplitude once per worm revolution (microsteps)"),
  SIMK("periodic-phase-deg", plant.periodic_phase_deg, T_DOUBLE, "its phase (degrees of the worm's turn)"),
  SIMK("periodic-error-2", plant.periodic_error_2, T_DOUBLE, "gear error amplitude twice per worm revolution (microsteps)"),
  SIMK("periodic-phase-2-deg", plant.periodic_phase_2_deg, T_DOUBLE, "its phase (degrees of the worm's turn)"),
  SIMK("ratio-error", plant.ratio_error, T_DOUBLE, "relative gear ratio error: the bar turns 1 + this per nominal turn"),
  SIMK("start-position", plant.start_position, T_DOUBLE, "bar position at power-on (microsteps)"),
  SIMK("switch-position", plant.switch_position, T_DOUBLE, "home switch closing edge (bar microsteps)"),
  SIMK("switch-width", plant.switch_width, T_DOUBLE, "home switch closed region width (microsteps)"),
  SIMK("switch-hysteresis", plant.switch_hysteresis, T_DOUBLE, "home switch opening hysteresis (microsteps)"),
  SIMK("switch-noise", plant.switch_noise, T_DOUBLE, "std. dev. of the switch edge per transition (microsteps)"),
  SIMK("switch-bounces", plant.switch_bounces, T_INT, "extra toggle pairs after each switch transition"),
  SIMK("switch-bounce-us", plant.switch_bounce_us, T_DOUBLE, "duration of the contact bounce (us)"),
  SIMK("switch-stuck", plant.switch_stuck, T_INT, "0 works, 1 stuck open, 2 stuck closed, 3 chatters"),
  SIMK("shutter-lag-us", plant.shutter_lag_us, T_DOUBLE, "shutter press to flash-sync closing (us)"),
  SIMK("shutter-jitter-us", plant.shutter_jitter_us, T_DOUBLE, "std. dev. of the shutter lag (us)"),
  SIMK("exposure-us", plant.exposure_us, T_DOUBLE, "flash-sync closed time (us)"),
  SIMK("miss-first", plant.miss_first, T_INT, "the first N shutter presses give no exposure"),
  SIMK("miss-every", plant.miss_every, T_INT, "every Nth press gives no exposure (0 = never)"),
  SIMK("miss-probability", plant.miss_probability, T_DOUBLE, "probability that a press gives no exposure"),
  SIMK("lose-steps-at", plant.lose_steps_at, T_I64, "after this many step pulses (-1 = never) ..."),
  SIMK("lose-steps", plant.lose_steps, T_INT, "... the motor skips this many (lost steps)"),
  SIMK("estop-at-us", plant.estop_at_us, T_DOUBLE, "e-stop input closes at this virtual time (us; <0 = never)"),
  SIMK("driver-fault-at-us", plant.driver_fault_at_us, T_DOUBLE, "driver fault output active from this virtual time (us; <0 = never)"),
  SIMK("seed", plant.seed, T_U32, "random seed of noise, jitter, misses and line faults"),
  SIMK("rx-corrupt", rx_corrupt, T_DOUBLE, "probability a byte host->firmware gets a bit flipped"),
  SIMK("rx-drop", rx_drop, T_DOUBLE, "probability a byte host->firmware is lost"),
  SIMK("tx-corrupt", tx_corrupt, T_DOUBLE, "probability a byte firmware->host gets a bit flipped"),
  SIMK("tx-drop", tx_drop, T_DOUBLE, "probability a byte firmware->host is lost"),
  SIMK("reset-at-us", reset_at_us, T_DOUBLE, "reset the MCU at this virtual time (us; <0 = never)"),
  SIMK("hang-at-us", hang_at_us, T_DOUBLE, "main loop hangs at this virtual time: watchdog reset (us; <0 = never)"),
  SIMK("baud", baud, T_U32, "serial line rate host->firmware (0 = unlimited)"),
  SIMK("boot-id", boot_id, T_I64, "mixed into the boot id (0 = new at every start of the process)"),
  SIMK("device-id", device_id, T_I64, "the board's fixed identity (identify_reply.device_id)"),
};
#define N_KNOBS (sizeof knobs / sizeof knobs[0])

void settings_defaults(struct sim_settings *s, struct sim_program *p) {
  sim_defaults(s);
  memset(p, 0, sizeof *p);
  p->speed = 1;
  p->exit_after_us = -1;
}

static void *field(const struct knob *k, struct sim_settings *s, struct sim_program *p) {
  return (char *)(k->where == W_SIM ? (void *)s : (void *)p) + k->off;
}

int settings_set(struct sim_settings *s, struct sim_program *p, const char *name, const char *value) {
  size_t i;
  for (i = 0; i < N_KNOBS; i++) {
    if (strcmp(knobs[i].name, name) != 0) continue;
    void *f = field(&knobs[i], s, p);
    char *end;
    if (knobs[i].type == T_STR) {
      size_t n = strlen(value);
      if (n >= 256) return -2;
      memcpy(f, value, n + 1);
      return 0;
    }
    double v = strtod(value, &end);
    if (end == value || *end != '\0') return -2;
    switch (knobs[i].type) {
    case T_DOUBLE: *(double *)f = v; break;
    case T_INT: *(int32_t *)f = (int32_t)v; break;
    case T_I64: *(int64_t *)f = (int64_t)v; break;
    case T_U32: *(uint32_t *)f = (uint32_t)v; break;
    default: return -2;
    }
    return 0;
  }
  return -1;
}

static char *trim(char *t) {
  while (*t == ' ' || *t == '\t') t++;
  char *e = t + strlen(t);
  while (e > t && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\n' || e[-1] == '\r')) *--e = '\0';
  return t;
}

int settings_load(struct sim_settings *s, struct sim_program *p, const char *path, FILE *err) {
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(err, "cibfw-sim: cannot open settings file %s\n", path);
    return -1;
  }
  char line[512];
  int no = 0;
  while (fgets(line, sizeof line, f)) {
    no++;
    char *h = strchr(line, '#');
    if (h) *h = '\0';
    char *t = trim(line);
    if (!*t) continue;
    char *eq = strchr(t, '=');
    if (!eq) {
      fprintf(err, "cibfw-sim: %s:%d: expected name = value\n", path, no);
      fclose(f);
      return -1;
    }
    *eq = '\0';
    int r = settings_set(s, p, trim(t), trim(eq + 1));
    if (r) {
      fprintf(err, "cibfw-sim: %s:%d: %s setting '%s'\n", path, no, r == -1 ? "unknown" : "bad value for", trim(t));
      fclose(f);
      return -1;
    }
  }
  fclose(f);
  return 0;
}

static void print_help(FILE *out) {
  struct sim_settings s;
  struct sim_program p;
  settings_defaults(&s, &p);
  fprintf(out, "cibfw-sim: the CIB Station firmware on a simulated station behind a pseudo-terminal.\n"
               "Prints 'pty: PATH' on stdout, then serves the link protocol on it.\n\n"
               "usage: cibfw-sim [--config FILE] [--NAME=VALUE | --NAME VALUE]...\n\n"
               "settings (file lines are 'NAME = VALUE'):\n");
  size_t i;
  for (i = 0; i < N_KNOBS; i++) {
    void *f = field(&knobs[i], &s, &p);
    char def[64];
    switch (knobs[i].type) {
    case T_DOUBLE: snprintf(def, sizeof def, "%g", *(double *)f); break;
    case T_INT: snprintf(def, sizeof def, "%d", (int)*(int32_t *)f); break;
    case T_I64: snprintf(def, sizeof def, "%lld", (long long)*(int64_t *)f); break;
    case T_U32: snprintf(def, sizeof def, "%u", (unsigned)*(uint32_t *)f); break;
    default: snprintf(def, sizeof def, "\"%s\"", (char *)f); break;
    }
    fprintf(out, "  --%-20s %s (default %s)\n", knobs[i].name, knobs[i].help, def);
  }
}

int settings_parse(struct sim_settings *s, struct sim_program *p, int argc, char **argv, FILE *out, FILE *err) {
  int i;
  for (i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      print_help(out);
      return 1;
    }
    if (strncmp(a, "--", 2) != 0) {
      fprintf(err, "cibfw-sim: unexpected argument '%s' (see --help)\n", a);
      return -1;
    }
    char name[128];
    const char *value;
    const char *eq = strchr(a, '=');
    if (eq) {
      size_t n = (size_t)(eq - a - 2);
      if (n >= sizeof name) n = sizeof name - 1;
      memcpy(name, a + 2, n);
      name[n] = '\0';
      value = eq + 1;
    } else {
      snprintf(name, sizeof name, "%s", a + 2);
      if (i + 1 >= argc) {
        fprintf(err, "cibfw-sim: --%s needs a value\n", name);
        return -1;
      }
      value = argv[++i];
    }
    if (strcmp(name, "config") == 0) {
      if (settings_load(s, p, value, err)) return -1;
      continue;
    }
    int r = settings_set(s, p, name, value);
    if (r == -1) {
      fprintf(err, "cibfw-sim: unknown setting --%s (see --help)\n", name);
      return -1;
    }
    if (r == -2) {
      fprintf(err, "cibfw-sim: bad value '%s' for --%s\n", value, name);
      return -1;
    }
  }
  return 0;
}
