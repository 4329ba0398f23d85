# STM32F103 (Blue Pill, 72 MHz) image, register level: the core without the S-curve planner (no
# floating point linked), DWT/SysTick/EXTI/TIM2/USART1/IWDG HAL. No malloc: checked after linking.
cib_fw_core(cib_fw_core_stm32 72000000 OFF)
# STEP pulses up to 1 us are timed inside the step interrupt (one interrupt per step); a wake
# nearer than SysTick's entry and exit (64 cycles) is waited for inside the interrupt.
target_compile_definitions(cib_fw_core_stm32 PRIVATE CIB_STEP_INLINE_TICKS=72 SCHED_SPIN_TICKS=64)
target_compile_options(cib_fw_core_stm32 PRIVATE ${CIB_M3_FLAGS} -fstack-usage)

add_executable(cibfw-stm32f103.elf board.c ../common/vectors.c)
target_include_directories(cibfw-stm32f103.elf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_compile_options(cibfw-stm32f103.elf PRIVATE ${CIB_M3_FLAGS} -ffunction-sections -fdata-sections -Wno-comment)
target_link_libraries(cibfw-stm32f103.elf PRIVATE cib_fw_core_stm32)
target_link_options(cibfw-stm32f103.elf PRIVATE ${CIB_M3_FLAGS} -nostartfiles --specs=nano.specs --specs=nosys.specs
  -T${CMAKE_CURRENT_SOURCE_DIR}/stm32f103.ld -L${CMAKE_CURRENT_SOURCE_DIR}/../common -Wl,--gc-sections
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/cibfw-stm32f103.map)
set_target_properties(cibfw-stm32f103.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stm32f103.ld)
# Sizes, and a failing build if malloc (or any allocator) made it into the image.
add_custom_command(TARGET cibfw-stm32f103.elf POST_BUILD
  COMMAND ${CMAKE_SIZE} cibfw-stm32f103.elf
  COMMAND sh -c "! arm-none-eabi-nm cibfw-stm32f103.elf | grep -E ' (malloc|_malloc_r|calloc|realloc|free|_sbrk)$$'"
  COMMAND ${CMAKE_OBJCOPY} -O binary cibfw-stm32f103.elf cibfw-stm32f103.bin
  VERBATIM)
