# Unit and integration tests (GoogleTest, run by ctest).
# Each area lives in its own subdirectory; shared helpers in support/.
include(GoogleTest)

# Path of the real dataset; tests that need it skip with a message when absent.
# Set before support/, which passes it to every test as LOCOMEM_DEV_DATASET.
set(LOCOMEM_DEV_DATASET "${CMAKE_SOURCE_DIR}/../shared/datasets/construction-locomotion-dev"
    CACHE PATH "Development dataset (optional)")
add_subdirectory(support)

foreach(area common memory agent speech local services eval loadgen deploy reliability cascade adversarial)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
