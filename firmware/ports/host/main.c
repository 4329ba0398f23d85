/* cibfw-sim: the firmware core on a simulated station, behind a pseudo-terminal.
 *
 * Creates a pty (or opens --device), prints "pty: PATH" on stdout and runs the machine of sim.c.
 * Virtual time is paced against the wall clock by --speed (virtual seconds per wall second); bytes
 * from the host enter the virtual serial line when they are read. --truth-log FILE writes the
 * simulated world's truth of every shutter press, one JSON line each, appended (written and flushed
 * at the press, before the firmware reports the trigger):
 *   {"press": N, "t_ticks": T, "t32": T mod 2^32, "ticks_per_us": 72, "bar": B, "bar_error": E}
 * B is the bar's true position and E = B - (where the firmware's step pulses put it), both in
 * microsteps; t32 is the MCU timer at the press, which the trigger event's t_trigger_us ticks
 * (floor(ticks / ticks_per_us)) match modulo 2^32 also across MCU resets. The synthetic camera of
 * a simulated session renders each frame at the bar's true angle from it. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "board/timer.h" /* CIB_TICKS_PER_US */
#include "settings.h"
#include "sim.h"

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig) { (void)sig; stop_requested = 1; }

static int fd_link = -1;
static FILE *truth_log;
static uint64_t truth_presses;

static void log_press(uint64_t t_ticks, double bar, double bar_error) {
  fprintf(truth_log,
          "{\"press\": %llu, \"t_ticks\": %llu, \"t32\": %u, \"ticks_per_us\": %u, \"bar\": %.6f, \"bar_error\": %.6f}\n",
          (unsigned long long)++truth_presses, (unsigned long long)t_ticks, (unsigned)(uint32_t)t_ticks,
          (unsigned)CIB_TICKS_PER_US, bar, bar_error);
  fflush(truth_log);
}

static void tx(void *ctx, const uint8_t *data, size_t len) {
  (void)ctx;
  while (len) {
    ssize_t n = write(fd_link, data, len);
    if (n <= 0) return; /* nobody reading and the buffer is full: the bytes are lost, as on a wire */
    data += n;
    len -= (size_t)n;
  }
}

static double wall_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

static void make_raw(int fd) {
  struct termios t;
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    tcsetattr(fd, TCSANOW, &t);
  }
}

int main(int argc, char **argv) {
  struct sim_settings s;
  struct sim_program p;
  settings_defaults(&s, &p);
  int r = settings_parse(&s, &p, argc, argv, stdout, stderr);
  /* A new emulator process is a power-up: its boot id must differ from the previous process's even
   * with the same seed, or a host could not tell that a restarted emulator lost its state. Tests that
   * need a fixed boot id pass --boot-id. */
  if (s.boot_id == 0) s.boot_id = ((uint64_t)time(NULL) << 20) ^ (uint64_t)getpid() ^ 1u;
  if (r) return r > 0 ? 0 : 2;

  int slave = -1;
  char path[256];
  if (p.device[0]) {
    fd_link = open(p.device, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_link < 0) {
      fprintf(stderr, "cibfw-sim: cannot open %s: %s\n", p.device, strerror(errno));
      return 1;
    }
    snprintf(path, sizeof path, "%s", p.device);
  } else {
    if (openpty(&fd_link, &slave, path, NULL, NULL) < 0) {
      fprintf(stderr, "cibfw-sim: openpty: %s\n", strerror(errno));
      return 1;
    }
    /* Keep the slave open ourselves: the master then never reads EIO while no client is attached. */
    make_raw(slave);
    fcntl(fd_link, F_SETFL, fcntl(fd_link, F_GETFL) | O_NONBLOCK);
  }
  make_raw(fd_link);
  if (p.link[0]) {
    unlink(p.link);
    if (symlink(path, p.link) < 0) {
      fprintf(stderr, "cibfw-sim: symlink %s: %s\n", p.link, strerror(errno));
      return 1;
    }
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGPIPE, SIG_IGN);
  printf("pty: %s\n", path);
  fflush(stdout);

  if (p.truth_log[0]) {
    truth_log = fopen(p.truth_log, "a"); /* a restarted emulator goes on in the same log */
    if (!truth_log) {
      fprintf(stderr, "cibfw-sim: cannot write the truth log %s: %s\n", p.truth_log, strerror(errno));
      return 1;
    }
  }
  sim_init(&s, tx, NULL);
  if (truth_log) plant_on_press(log_press);
  double wall0 = wall_s();
  uint64_t last_poll_us = 0;
  uint32_t resets = 0;
  while (!stop_requested) {
    sim_step();
    uint64_t v_us = sim_now_us();
    if (p.exit_after_us >= 0 && v_us >= p.exit_after_us) break;
    if (p.verbose && sim_resets() != resets) {
      resets = sim_resets();
      fprintf(stderr, "cibfw-sim: reset %u at %.6f s (virtual)\n", resets, v_us * 1e-6);
    }
    /* Look at the line every 200 us of virtual time, and wait for the wall clock when ahead. */
    if (v_us - last_poll_us < 200) continue;
    last_poll_us = v_us;
    int timeout_ms = 0;
    if (p.speed > 0) {
      double ahead_s = v_us * 1e-6 / p.speed - (wall_s() - wall0);
      if (ahead_s > 0.001) timeout_ms = (int)(ahead_s * 1000);
      if (timeout_ms > 50) timeout_ms = 50;
    }
    struct pollfd pfd = {fd_link, POLLIN, 0};
    int pr = poll(&pfd, 1, timeout_ms);
    if (pr > 0 && (pfd.revents & POLLIN)) {
      uint8_t buf[4096];
      ssize_t n = read(fd_link, buf, sizeof buf);
      if (n > 0) sim_host_write(buf, (size_t)n);
    }
  }
  if (p.link[0]) unlink(p.link);
  if (truth_log) fclose(truth_log);
  if (slave >= 0) close(slave);
  close(fd_link);
  return 0;
}
