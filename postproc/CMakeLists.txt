# Post-processing: numerical cores (FFTW spectra, GSL spline fits) in a library the tests use,
# and the command-line tools run/table1 calls.
add_library(isph_post STATIC time_series.cpp spectrum.cpp recirculation.cpp)
target_include_directories(isph_post PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(isph_post PUBLIC PkgConfig::FFTW3 PkgConfig::GSL)

add_executable(isph-forces isph_forces.cpp)
target_link_libraries(isph-forces PRIVATE isph_post isph_core)
add_executable(isph-recirculation isph_recirculation.cpp)
target_link_libraries(isph-recirculation PRIVATE isph_post isph_core)
