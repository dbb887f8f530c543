# Unit and integration tests (GoogleTest, run by ctest).
# Each area lives in its own subdirectory; shared helpers in support/.
include(GoogleTest)

# Tests that evaluate a real recording read it from the LOCOMEM_DATASET
# environment variable at run time and skip with the reason when it is unset.
add_subdirectory(support)

foreach(area common memory agent speech local services eval loadgen deploy security scaling reliability cascade
             adversarial report)
  add_subdirectory(${area})
endforeach()
