add_subdirectory(eval)
add_subdirectory(cli)
add_subdirectory(loadgen)
add_subdirectory(examples)
