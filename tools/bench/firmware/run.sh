#!/usr/bin/env bash
# Firmware benchmarks: every number of docs/benchmarks.md, rerunnable.
#   tools/bench/firmware/run.sh [native build dir] [arm build dir]
# The native build needs the target fw_bench; the arm build the two images (preset "arm").
set -euo pipefail
cd "$(dirname "$0")/../../.."
native=${1:-build/firmware}
arm=${2:-build/arm}

echo "== emulator: step-time error, trigger, home repeatability"
"$native/tests/firmware/fw_bench" all

echo "== mps2-an385 under QEMU (-icount shift=0: 1 instruction = 1 ns): step interrupt and planner"
qemu-system-arm -M mps2-an385 -display none -monitor none -serial null \
  -semihosting-config enable=on,target=native,arg=cibfw,arg=--bench-isr=1 \
  -icount shift=0,sleep=off -kernel "$arm/firmware/ports/mps2-an385/cibfw-mps2.elf"

echo "== STM32F103 image"
arm-none-eabi-size "$arm/firmware/ports/stm32f103/cibfw-stm32f103.elf"
if arm-none-eabi-nm "$arm/firmware/ports/stm32f103/cibfw-stm32f103.elf" | grep -E ' (malloc|_malloc_r|free|_sbrk)$'; then
  echo "allocator linked!"; exit 1
else
  echo "no malloc/free/_sbrk linked"
fi
echo "step interrupt path (SysTick_Handler -> sched_dispatch -> core_channel_event, instructions in the listings):"
arm-none-eabi-objdump -d --no-show-raw-insn "$arm/firmware/ports/stm32f103/cibfw-stm32f103.elf" |
  awk '/<(SysTick_Handler|sched_dispatch|timer_set_compare|timer_read_time|core_channel_event|stepper_event|unstep|load_next|gpio_out_write)>:/{name=$2; n=0; next}
       name && /^ +[0-9a-f]+:/{n++} /^$/{if(name){print "  " name " " n; name=""}}'
