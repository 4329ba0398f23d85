/* The link to the host (see link.h). */
#include "link.h"

#include "block.h"       /* block_current */
#include "board/gpio.h"  /* gpio_in_read */
#include "board/irq.h"   /* board_port_id, board_capabilities */
#include "board/timer.h" /* CIB_TIMER_HZ */
#include "board/uart.h"  /* uart_read_byte, uart_write */
#include "cib/codes.h"
#include "cib/frame.h"   /* cib_deframer, cib_rel_rx, cib_event_tx */
#include "cib/protocol.h" /* CIB_PROTOCOL_VERSION */
#include "cib_link_types.h" /* CIB_LINK_TYPES */
#include "clock.h"       /* clock_now_us */
#include "commands.h"    /* commands_execute */
#include "core.h"        /* core_state, core_boot_id */
#include "events.h"      /* events_pop */
#include "homing.h"      /* homing_homed, homing_switch_level */
#include "motion.h"      /* motion_position, motion_velocity */
#include "safety.h"      /* safety_faults, safety_heartbeat */

/* One include per link type: encoders, decoders and fingerprints. */
#include "cib_ack.h"
#include "cib_block_event.h"
#include "cib_fault_event.h"
#include "cib_heartbeat.h"
#include "cib_homing_result.h"
#include "cib_identify_reply.h"
#include "cib_identify_request.h"
#include "cib_ping.h"
#include "cib_pong.h"
#include "cib_resend_request.h"
#include "cib_status.h"
#include "cib_trigger_event.h"
#include "cib_clear_fault.h"
#include "cib_configure.h"
#include "cib_controlled_stop.h"
#include "cib_emergency_stop.h"
#include "cib_exposure_done.h"
#include "cib_home.h"
#include "cib_move.h"
#include "cib_program_control.h"
#include "cib_run_block.h"
#include "cib_shoot.h"

#ifndef CIB_BUILD_ID
#define CIB_BUILD_ID 0
#endif
#define FIRMWARE_VERSION 100 /* 0.1.0 as major*10000 + minor*100 + patch */

static struct {
  struct cib_deframer df;
  struct cib_rel_rx rx;
  struct cib_event_tx etx;
  uint8_t payload[CIB_FRAME_MAX_PAYLOAD];
  uint8_t wire[CIB_FRAME_MAX_WIRE];
  uint64_t next_status_us;
  uint8_t status_now;
  int8_t last_state;
  uint32_t last_faults;
} lk;

void link_init(void) {
  cib_deframer_init(&lk.df);
  cib_rel_rx_init(&lk.rx);
  cib_event_tx_init(&lk.etx);
  lk.next_status_us = 0;
  lk.status_now = 1;
  lk.last_state = -1;
  lk.last_faults = 0;
}

void link_status_now(void) { lk.status_now = 1; }

uint32_t link_errors(void) {
  const struct cib_frame_stats *s = &lk.df.stats;
  return s->crc_errors + s->cobs_errors + s->too_long + s->too_short;
}

/* Send an encoded payload as a plain (unnumbered) frame. */
static void send_plain(const uint8_t *payload, size_t len) {
  size_t n = cib_frame_encode(0, 0, payload, len, lk.wire, sizeof lk.wire);
  if (n) uart_write(lk.wire, n);
}

/* Send an encoded payload as a numbered event (kept in the ring for resending). */
static void send_event(const uint8_t *payload, size_t len) {
  size_t n = cib_event_tx_send(&lk.etx, payload, len, lk.wire, sizeof lk.wire);
  if (n) uart_write(lk.wire, n);
}

static int64_t now_us(void) { return (int64_t)clock_now_us(); }

/* Encode msg of type T into lk.payload; evaluates to the length or <0. */
#define ENCODE(T, msg) T##_encode(lk.payload, 0, (int)sizeof lk.payload, &(msg))

static void send_ack(uint16_t seq, int64_t type, int code, int32_t detail) {
  cib_ack a;
  a.mcu_time_us = now_us();
  a.command_seq = seq;
  a.command_type = type;
  a.status = (int16_t)code;
  a.detail = detail;
  a.boot_id = core_boot_id();
  int n = ENCODE(cib_ack, a);
  if (n <= 0) return;
  cib_rel_rx_store_ack(&lk.rx, seq, lk.payload, (size_t)n);
  send_plain(lk.payload, (size_t)n);
}

/* Not inlined: its 300-byte reply stays off the stack of the command path. */
__attribute__((noinline)) static void send_identify(void) {
  cib_identify_reply r;
  r.mcu_time_us = now_us();
  r.protocol_version = CIB_PROTOCOL_VERSION;
  r.firmware_version = FIRMWARE_VERSION;
  r.build_id = (int64_t)CIB_BUILD_ID;
  r.boot_id = core_boot_id();
  r.device_id = (int64_t)board_device_id();
  r.clock_hz = CIB_TIMER_HZ;
  r.capabilities = board_capabilities();
  r.port = (int8_t)board_port_id();
  int k = 0, i;
#define X(t) r.type_fingerprints[k++] = __cib_##t##_get_hash();
  CIB_LINK_TYPES(X)
#undef X
  r.n_types = (int8_t)k;
  for (i = k; i < 32; i++) r.type_fingerprints[i] = 0;
  int n = ENCODE(cib_identify_reply, r);
  if (n > 0) send_plain(lk.payload, (size_t)n);
}

static void send_fault_event(int code, int32_t detail) {
  cib_fault_event e;
  e.mcu_time_us = now_us();
  e.code = (int16_t)code;
  e.detail = detail;
  e.position = motion_position();
  int n = ENCODE(cib_fault_event, e);
  if (n > 0) send_event(lk.payload, (size_t)n);
}

static void handle_resend(const struct cib_frame *f) {
  cib_resend_request m;
  if (cib_resend_request_decode(f->payload, 0, f->len, &m) < 0) return;
  uint16_t s = (uint16_t)m.first_seq, last = (uint16_t)m.last_seq;
  int32_t lost = 0, guard = 0;
  for (;; s++) {
    size_t n = cib_event_tx_resend(&lk.etx, s, lk.wire, sizeof lk.wire);
    if (n) uart_write(lk.wire, n);
    else lost++;
    if (s == last || ++guard > 1024) break;
  }
  if (lost) send_fault_event(CIB_FAULT_EVENTS_LOST, lost);
}

static void handle_plain(const struct cib_frame *f) {
  int64_t fp = cib_frame_fingerprint(f);
  if (fp == __cib_ping_get_hash()) {
    cib_ping p;
    if (cib_ping_decode(f->payload, 0, f->len, &p) < 0) return;
    cib_pong q;
    q.mcu_time_us = now_us();
    q.host_time_us = p.host_time_us;
    q.id = p.id;
    int n = ENCODE(cib_pong, q);
    if (n > 0) send_plain(lk.payload, (size_t)n);
  } else if (fp == __cib_heartbeat_get_hash()) {
    safety_heartbeat();
  } else if (fp == __cib_identify_request_get_hash()) {
    send_identify();
  } else if (fp == __cib_resend_request_get_hash()) {
    handle_resend(f);
  }
}

static void handle_frame(const struct cib_frame *f) {
  if (!(f->flags & CIB_FLAG_RELIABLE)) {
    handle_plain(f);
    return;
  }
  int32_t detail = 0;
  int code;
  switch (cib_rel_rx_check(&lk.rx, f->seq, f->flags)) {
  case CIB_RX_EXECUTE:
    code = commands_execute(f, &detail);
    send_ack(f->seq, cib_frame_fingerprint(f), code, detail);
    break;
  case CIB_RX_DUPLICATE: {
    size_t len;
    const uint8_t *a = cib_rel_rx_stored_ack(&lk.rx, f->seq, &len);
    if (a) send_plain(a, len);
    if (commands_is_estop(f)) commands_execute(f, &detail); /* idempotent; safety first */
    break;
  }
  case CIB_RX_OUT_OF_ORDER:
    /* Dropped (it will be retransmitted in order), except the emergency stop. */
    if (commands_is_estop(f)) commands_execute(f, &detail);
    break;
  }
}

void link_poll(void) {
  int i;
  for (i = 0; i < LINK_RX_PER_POLL; i++) {
    int b = uart_read_byte();
    if (b < 0) break;
    struct cib_frame f;
    if (cib_deframer_push(&lk.df, (uint8_t)b, &f)) handle_frame(&f);
  }
}

static void send_core_event(const struct core_event *e) {
  int n = -1;
  switch (e->kind) {
  case EV_TRIGGER: {
    cib_trigger_event m;
    m.mcu_time_us = (int64_t)e->t_us;
    m.block = e->u.trigger.block;
    m.stop = e->u.trigger.stop;
    m.attempt = e->u.trigger.attempt;
    m.result = e->u.trigger.result;
    m.position = e->u.trigger.position;
    m.t_trigger_us = (int64_t)e->u.trigger.t_trigger_us;
    m.t_exposure_start_us = (int64_t)e->u.trigger.t_exposure_start_us;
    m.t_exposure_end_us = (int64_t)e->u.trigger.t_exposure_end_us;
    n = ENCODE(cib_trigger_event, m);
    break;
  }
  case EV_HOMING: {
    cib_homing_result m;
    m.mcu_time_us = (int64_t)e->t_us;
    m.status = e->u.homing.status;
    m.switch_position = e->u.homing.switch_position;
    m.position = e->u.homing.position;
    n = ENCODE(cib_homing_result, m);
    break;
  }
  case EV_FAULT: {
    cib_fault_event m;
    m.mcu_time_us = (int64_t)e->t_us;
    m.code = e->u.fault.code;
    m.detail = e->u.fault.detail;
    m.position = e->u.fault.position;
    n = ENCODE(cib_fault_event, m);
    break;
  }
  case EV_BLOCK: {
    cib_block_event m;
    m.mcu_time_us = (int64_t)e->t_us;
    m.block = e->u.block.block;
    m.stop = e->u.block.stop;
    m.kind = e->u.block.kind;
    m.status = e->u.block.status;
    n = ENCODE(cib_block_event, m);
    break;
  }
  default:
    break;
  }
  if (n > 0) send_event(lk.payload, (size_t)n);
}

static void send_status(void) {
  cib_status s;
  s.mcu_time_us = now_us();
  s.state = (int8_t)core_state();
  s.position = motion_position();
  s.velocity = motion_velocity();
  s.homed = (int8_t)homing_homed();
  s.motor_enabled = (int8_t)motion_driver_enabled();
  s.faults = (int32_t)safety_faults();
  struct gpio_in flash = {CIB_PIN_FLASH_SYNC}, estop = {CIB_PIN_ESTOP};
  s.inputs = (int8_t)((homing_switch_level() ? CIB_STATUS_INPUT_HOME : 0) |
                      (gpio_in_read(flash) ? CIB_STATUS_INPUT_FLASH_SYNC : 0) |
                      (gpio_in_read(estop) ? CIB_STATUS_INPUT_ESTOP : 0));
  s.block = block_current(&s.stop);
  s.link_errors = (int32_t)link_errors();
  s.events_sent = lk.etx.next_seq;
  s.boot_id = core_boot_id();
  int n = ENCODE(cib_status, s);
  if (n > 0) send_plain(lk.payload, (size_t)n);
}

void link_flush_events(void) {
  struct core_event e;
  while (events_pop(&e)) {
    send_core_event(&e);
    lk.status_now = 1;
  }
  int8_t st = (int8_t)core_state();
  uint32_t faults = safety_faults();
  if (st != lk.last_state || faults != lk.last_faults) lk.status_now = 1;
  uint64_t t = clock_now_us();
  if (lk.status_now || t >= lk.next_status_us) {
    lk.last_state = st;
    lk.last_faults = faults;
    lk.status_now = 0;
    lk.next_status_us = t + LINK_STATUS_PERIOD_US;
    send_status();
  }
}
