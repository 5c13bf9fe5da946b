# Board support for the QEMU MPS2 Cortex-M boards, and the function that turns sources into a
# bare-metal image with a no-heap check.
# The board's console is the port's CmsdkUart (one UART implementation for both).
add_library(cella_board_cortex_m OBJECT startup.c board.cpp)
target_include_directories(cella_board_cortex_m PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cella_board_cortex_m PRIVATE cella_port_cortex_m)
cella_firmware_target(cella_board_cortex_m)
# C startup code: keep the strict warnings, but -Wconversion noise on register casts is fine in C.
set(CELLA_MCU_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/link.ld CACHE INTERNAL "")

# cella_add_mcu_image(<target> SOURCES <src>... [LIBS <lib>...])
# Builds <target>.elf with the board support, the linker script and a map file.
function(cella_add_mcu_image target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES} $<TARGET_OBJECTS:cella_board_cortex_m>)
  target_include_directories(${target} PRIVATE $<TARGET_PROPERTY:cella_board_cortex_m,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(${target} PRIVATE cella_firmware_flags ${ARG_LIBS} cella_port_cortex_m)
  target_link_options(${target} PRIVATE -T${CELLA_MCU_LINKER_SCRIPT} -Wl,-Map=$<TARGET_FILE:${target}>.map)
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${CELLA_MCU_LINKER_SCRIPT})
endfunction()

# cella_add_mcu_test(<name> <image-target> [EXPECT_STATUS <n> EXPECT_TEXT <text>])
# Runs the image on this preset's QEMU board (default pass: exit 0 and "RESULT PASS" on UART0)
# and checks that the image links no allocator.
function(cella_add_mcu_test name image)
  cmake_parse_arguments(ARG "" "EXPECT_STATUS;EXPECT_TEXT" "" ${ARGN})
  set(expect)
  if(DEFINED ARG_EXPECT_STATUS)
    set(expect ${ARG_EXPECT_STATUS} ${ARG_EXPECT_TEXT})
  endif()
  add_test(NAME ${name}
    COMMAND ${PROJECT_SOURCE_DIR}/toolchain/run-mcu ${CELLA_QEMU_MACHINE} $<TARGET_FILE:${image}> ${expect})
  set_tests_properties(${name} PROPERTIES LABELS "mcu;${CELLA_MCU}" TIMEOUT 300)
  if(NOT TEST ${image}_no_heap)
    add_test(NAME ${image}_no_heap COMMAND ${PROJECT_SOURCE_DIR}/toolchain/check-no-heap $<TARGET_FILE:${image}>)
    set_tests_properties(${image}_no_heap PROPERTIES LABELS "mcu;no-heap")
  endif()
endfunction()

# The port implementations for this board: SysTick clock, CMSDK UART as a serial stream, the
# stack watermark.
# A static library, so an image only links what it uses (and only then SysTick_Handler, which
# overrides startup.c's weak default).
add_library(cella_port_cortex_m STATIC src/systick_clock.cpp src/cmsdk_uart.cpp src/stack_watermark.cpp)
target_include_directories(cella_port_cortex_m PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cella_port_cortex_m PUBLIC cella_port)
cella_firmware_target(cella_port_cortex_m)
cella_header_check(cella_port_cortex_m ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The firmware image (firmware/): navigator, map and scheduler flying the built-in scenario.
add_subdirectory(firmware)
