# bench_raycast: dense depth-camera frames (320 x 240 rays) cast through World::caster() and
# through the reference (every primitive per ray, OctoMap's castRay for a scan); rays per second.
add_executable(bench_raycast bench_raycast.cpp)
target_link_libraries(bench_raycast PRIVATE cella_monte_carlo)
target_compile_options(bench_raycast PRIVATE -Wall -Wextra -Werror -Wshadow)
set_source_files_properties(bench_raycast.cpp PROPERTIES COMPILE_OPTIONS
  "-fexceptions;-frtti;-Wno-conversion;-Wno-sign-conversion;-Wno-double-promotion")
target_compile_definitions(bench_raycast PRIVATE CELLA_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
