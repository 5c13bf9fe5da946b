# Bare-metal test images, run under qemu-system-arm on this preset's board.
if(CELLA_FAIL_ON_PURPOSE)
  add_compile_definitions(CELLA_FAIL_ON_PURPOSE)
endif()
add_compile_definitions(CELLA_MCU_NAME="${CELLA_MCU}")

cella_add_mcu_image(mcu_smoke SOURCES smoke_main.cpp LIBS cella_core)
cella_add_mcu_test(mcu_smoke mcu_smoke)

# The runner must see a failing check and a fault as failures.
cella_add_mcu_image(mcu_smoke_fails SOURCES smoke_main.cpp LIBS cella_core)
target_compile_definitions(mcu_smoke_fails PRIVATE CELLA_SMOKE_FAIL)
cella_add_mcu_test(mcu_failing_check_is_reported mcu_smoke_fails EXPECT_STATUS 1 EXPECT_TEXT "RESULT FAIL")

cella_add_mcu_image(mcu_fault SOURCES fault_main.cpp)
cella_add_mcu_test(mcu_fault_is_reported mcu_fault EXPECT_STATUS 99 EXPECT_TEXT "FAULT UsageFault CFSR=0x00010000")
