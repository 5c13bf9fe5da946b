# The scheduler: on the virtual clock everywhere gtest runs (host, tx2); on the Cortex-M boards
# on the SysTick clock under QEMU -icount.
if(CELLA_PLATFORM STREQUAL "cortex_m")
  if(TARGET cella_port_cortex_m)
    cella_add_mcu_image(mcu_scheduler SOURCES mcu_scheduler_main.cpp
      LIBS cella_core cella_port_cortex_m cella_mcu_check)
    cella_add_mcu_test(mcu_scheduler mcu_scheduler)
  endif()
else()
  cella_add_gtest(scheduler_test SOURCES scheduler_test.cpp LIBS cella_core cella_port_sim LABELS scheduler)
endif()
