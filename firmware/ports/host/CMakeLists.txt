# Host port: the serial emulator cibfw-sim (core + pty + simulated plant). The step timer runs at
# 72 MHz like the STM32F103's, so timings in ticks compare directly.
cib_fw_core(cib_fw_core_host 72000000 ON)

# The machine (HAL on a virtual clock + plant): linked by cibfw-sim and by the firmware tests.
add_library(cibfw_sim STATIC sim.c plant.c settings.c)
target_include_directories(cibfw_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cibfw_sim PUBLIC cib_fw_core_host m)
set_target_properties(cibfw_sim PROPERTIES C_STANDARD 99)
cib_sanitize(cibfw_sim)
# The core calls the HAL, the HAL calls the core: link them as one group.
target_link_options(cibfw_sim INTERFACE -Wl,--start-group $<TARGET_FILE:cib_fw_core_host> $<TARGET_FILE:cibfw_sim> -Wl,--end-group)

add_executable(cibfw-sim main.c)
target_link_libraries(cibfw-sim PRIVATE cibfw_sim util)
set_target_properties(cibfw-sim PROPERTIES C_STANDARD 99)
cib_sanitize(cibfw-sim)
