# Cortex-M3 image for QEMU's mps2-an385: the core (25 MHz timer, S-curve on), the CMSDK HAL and
# the emulator's plant. Run: qemu-system-arm -M mps2-an385 -display none -monitor none
#   -semihosting-config enable=on,target=native -serial unix:PATH,server=on,wait=on -kernel cibfw-mps2.elf
cib_fw_core(cib_fw_core_mps2 25000000 ON)
# STEP pulses up to 1 us are timed inside the step interrupt (one interrupt per step).
target_compile_definitions(cib_fw_core_mps2 PRIVATE CIB_STEP_INLINE_TICKS=25)
target_compile_options(cib_fw_core_mps2 PRIVATE ${CIB_M3_FLAGS})

set(host_port ${CMAKE_CURRENT_SOURCE_DIR}/../host)
add_executable(cibfw-mps2.elf main.c board.c semihost.c ../common/vectors.c ${host_port}/plant.c ${host_port}/settings.c)
target_include_directories(cibfw-mps2.elf PRIVATE ${host_port} ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_compile_options(cibfw-mps2.elf PRIVATE ${CIB_M3_FLAGS} -ffunction-sections -fdata-sections -Wno-comment)
target_link_libraries(cibfw-mps2.elf PRIVATE cib_fw_core_mps2 m)
target_link_options(cibfw-mps2.elf PRIVATE ${CIB_M3_FLAGS} -nostartfiles --specs=nano.specs --specs=nosys.specs
  -T${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld -L${CMAKE_CURRENT_SOURCE_DIR}/../common -Wl,--gc-sections
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/cibfw-mps2.map)
set_target_properties(cibfw-mps2.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
add_custom_command(TARGET cibfw-mps2.elf POST_BUILD COMMAND ${CMAKE_SIZE} cibfw-mps2.elf VERBATIM)
