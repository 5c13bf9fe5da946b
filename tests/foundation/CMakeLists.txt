# Foundation smoke tests: Eigen fixed-size math and the allocation guard on host and tx2; the
# FPU, static constructors, Eigen and the failure/fault reporting on the Cortex-M boards.
if(CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_mcu_image(mcu_smoke SOURCES smoke_main.cpp LIBS cella_core cella_mcu_check)
  cella_add_mcu_test(mcu_smoke mcu_smoke)

  # The runner must see a failing check and a fault as failures.
  cella_add_mcu_image(mcu_smoke_fails SOURCES smoke_main.cpp LIBS cella_core cella_mcu_check)
  target_compile_definitions(mcu_smoke_fails PRIVATE CELLA_SMOKE_FAIL)
  cella_add_mcu_test(mcu_failing_check_is_reported mcu_smoke_fails EXPECT_STATUS 1 EXPECT_TEXT "RESULT FAIL")

  cella_add_mcu_image(mcu_fault SOURCES fault_main.cpp)
  cella_add_mcu_test(mcu_fault_is_reported mcu_fault EXPECT_STATUS 99 EXPECT_TEXT "FAULT UsageFault CFSR=0x00010000")
else()
  cella_add_gtest(smoke_test SOURCES smoke_test.cpp LIBS cella_core LABELS foundation)
endif()
