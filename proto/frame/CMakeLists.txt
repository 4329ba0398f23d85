# The framing library: compiled into the firmware images, the emulator and the host.
add_library(cib_frame STATIC crc32.c cobs.c frame.c reliable.c events.c)
target_include_directories(cib_frame PUBLIC include)
target_link_libraries(cib_frame PUBLIC cib_codes_enum)
target_compile_options(cib_frame PRIVATE -ffunction-sections -fdata-sections)
cib_sanitize(cib_frame)
