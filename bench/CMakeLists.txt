# `cmake --build build --target bench`: speed is shown here, never by a timed test.
add_custom_target(bench
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:umbra-render> ${CMAKE_SOURCE_DIR}
  DEPENDS umbra-render USES_TERMINAL)
# `cmake --build build --target bench_sequence`: a sequence's cost against one frame's.
add_custom_target(bench_sequence
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sequence.sh $<TARGET_FILE:umbra-render> ${CMAKE_SOURCE_DIR}
  DEPENDS umbra-render USES_TERMINAL)
