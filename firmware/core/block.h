/* The block program: a circular imaging block run by the firmware, stop after stop, and the
 * host-paced single stop (move-and-shoot).
 *
 * A block has N stops: equally spaced over one bar revolution (stop k at first + dir * round(k *
 * rev / N), so the spacing error never accumulates) or at a given spacing, or at an explicit list
 * of positions. Each stop: move there (with the backlash take-up approach), settle, report
 * STOP_REACHED, trigger the camera (with retries), next. With a host-triggered camera (trigger =
 * TRIGGER_HOST, proto/run_block.lcm: stop-and-wait) the stop instead waits after STOP_REACHED,
 * without a time limit (the host's heartbeat guards it), until the host reports the exposure done
 * (block_exposure_done), and the program moves on at once. Pause finishes the current stop and holds;
 * resume continues; abort stops in a controlled way. The thesis' Experiment II took 32 photos per
 * block this way (seed 003, 5.3.2, Fig. 15). */
#ifndef CIB_BLOCK_H
#define CIB_BLOCK_H

#include <stdint.h> /* int16_t, int32_t */

#include "cib_run_block.h" /* cib_run_block: the length of its positions list */
#include "config.h"        /* fw_config */

#ifdef __cplusplus
extern "C" {
#endif

/* Length of an explicit list of stops: that of run_block.positions (proto/run_block.lcm). */
#define BLOCK_MAX_POSITIONS ((int)(sizeof((cib_run_block *)0)->positions / sizeof((cib_run_block *)0)->positions[0]))
#define BLOCK_MAX_STOPS 10000

/* A block as requested by run_block (or shoot, as a one-stop program). */
struct block_request {
  int16_t block;          /* block number reported back */
  int16_t first_stop;     /* first stop index to take */
  int16_t n_stops;        /* number of stops */
  int32_t first_position; /* stop 0 (microsteps) */
  int32_t spacing;        /* microsteps between stops; 0 = one revolution / n_stops */
  int8_t direction;       /* +1 / -1 */
  int32_t settle_us;      /* -1 = configured */
  int8_t trigger;         /* CIB_RUN_BLOCK_TRIGGER_NONE, _LINE or _HOST */
  int16_t n_positions;    /* > 0: explicit list */
  int32_t positions[BLOCK_MAX_POSITIONS];
};

/* Reset (boot). */
void block_init(void);
/* Take revolution length and settle time from a configuration. */
void block_configure(const fw_config *c);
/* Start a block; returns CIB_OK, CIB_ERR_BLOCK_PLAN (detail: offending value) or CIB_ERR_BUSY. */
int block_start(const struct block_request *r, int32_t *detail);
/* Host-paced single stop: move (if move) to position, settle, trigger: the shutter line (trigger 0 or
 * TRIGGER_LINE), or STOP_REACHED and the wait for the host (TRIGGER_HOST); CIB_ERR_BAD_ARGUMENT for
 * another trigger value. */
int block_shoot(int16_t block, int16_t stop, int move, int32_t position, int8_t trigger);
/* The host's exposure at the stop the program waits at is over: CIB_OK (the program moves on),
 * CIB_ERR_NOT_RUNNING (nothing waits) or CIB_ERR_BAD_ARGUMENT (another block or stop; detail: the
 * stop that waits). */
int block_exposure_done(int16_t block, int16_t stop, int32_t *detail);
/* PAUSE, RESUME, ABORT (program_control values); CIB_OK or CIB_ERR_NOT_RUNNING. */
int block_control(int action);
/* End the program at once with status code (shutdown / controlled stop path). */
void block_abort(int code);
/* 1 while a program (block or single stop) runs; 1 in *paused while held. */
int block_active(int *paused);
/* Running block and stop (-1 if none). */
int16_t block_current(int16_t *stop);
/* Position of stop k of request r (pure; used by tests). */
int32_t block_stop_position(const struct block_request *r, int32_t rev_steps, int16_t k);
/* Main loop: advance the program. */
void block_poll(void);

#ifdef __cplusplus
}
#endif
#endif
