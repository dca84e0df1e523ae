include(GoogleTest)
add_subdirectory(analysis)
