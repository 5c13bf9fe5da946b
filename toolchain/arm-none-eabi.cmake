# Cortex-M bare metal (QEMU MPS2 boards). CELLA_MCU selects the core: cortex-m4 (mps2-an386)
# or cortex-m7 (mps2-an500). Linked with the C driver, so no libstdc++ and no heap: anything
# that pulls in malloc fails to link on the undefined _sbrk.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CELLA_MCU "cortex-m4" CACHE STRING "cortex-m4 or cortex-m7")
if(CELLA_MCU STREQUAL "cortex-m4")
  set(_arch "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
  set(CELLA_QEMU_MACHINE "mps2-an386" CACHE STRING "")
elseif(CELLA_MCU STREQUAL "cortex-m7")
  set(_arch "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
  set(CELLA_QEMU_MACHINE "mps2-an500" CACHE STRING "")
else()
  message(FATAL_ERROR "CELLA_MCU must be cortex-m4 or cortex-m7, not '${CELLA_MCU}'")
endif()

set(CMAKE_C_FLAGS_INIT "${_arch} -ffunction-sections -fdata-sections -fno-math-errno")
set(CMAKE_CXX_FLAGS_INIT "${_arch} -ffunction-sections -fdata-sections -fno-math-errno -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${_arch}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_arch} -nostartfiles --specs=nano.specs -Wl,--gc-sections")
# Link C++ with the C driver: no -lstdc++ (the image needs none of it).
set(CMAKE_CXX_LINK_EXECUTABLE "<CMAKE_C_COMPILER> <FLAGS> <CMAKE_CXX_LINK_FLAGS> <LINK_FLAGS> <OBJECTS> -o <TARGET> <LINK_LIBRARIES> -lm")
set(CELLA_PLATFORM cortex_m CACHE STRING "")
