# `cmake --build build --target bench`: speed is shown here, never by a timed test.
# umbra-ray-cost: the tracer's cost a ray by spin, method and image order (ray_cost.c).
add_executable(umbra-ray-cost ray_cost.c)
target_link_libraries(umbra-ray-cost PRIVATE umbra_core)
add_custom_target(bench
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:umbra-render> ${CMAKE_SOURCE_DIR}
  COMMAND $<TARGET_FILE:umbra-ray-cost> ${CMAKE_SOURCE_DIR}/config/scenes/default.yaml
  DEPENDS umbra-render umbra-ray-cost USES_TERMINAL)
# `cmake --build build --target bench_sequence`: a sequence's cost against one frame's.
add_custom_target(bench_sequence
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sequence.sh $<TARGET_FILE:umbra-render> ${CMAKE_SOURCE_DIR}
  DEPENDS umbra-render USES_TERMINAL)
