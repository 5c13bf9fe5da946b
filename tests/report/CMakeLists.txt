# make demo's report.html in headless Chromium: every run's 3-D view draws (host preset only;
# it flies two scenarios with cella-sim). Skipped (exit 77) when chromium is missing.
if(TARGET cella-sim AND NOT CELLA_SANITIZE)
  add_test(NAME report_html_renders_runs
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test-report-html $<TARGET_FILE:cella-sim>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(report_html_renders_runs PROPERTIES LABELS "report;demo" TIMEOUT 180
                       SKIP_RETURN_CODE 77)
endif()
