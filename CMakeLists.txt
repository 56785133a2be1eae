# isph: truly incompressible SPH for 2-D channel flow past bluff bodies.
cmake_minimum_required(VERSION 3.20)
project(isph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
# FFTW3 and GSL serve the post-processing tools (postproc/); found here so a missing
# package fails at configure time rather than in the post-processing build.
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)

# Debian's hypre ships no CMake config: find its header and library directly.
find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY NAMES HYPRE REQUIRED)
add_library(hypre::hypre INTERFACE IMPORTED)
target_include_directories(hypre::hypre INTERFACE ${HYPRE_INCLUDE_DIR})
target_link_libraries(hypre::hypre INTERFACE ${HYPRE_LIBRARY} MPI::MPI_C)

# Code version recorded in every run's output folder, refreshed at every build.
set(ISPH_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/version.hpp)
add_custom_target(isph_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DVERSION_IN=${CMAKE_SOURCE_DIR}/src/version.hpp.in -DVERSION_OUT=${ISPH_VERSION_HEADER}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${ISPH_VERSION_HEADER}
  COMMENT "code version")

add_library(isph_core STATIC
  src/input/namelist.cpp
  src/input/parameters.cpp
  src/particles/particle_store.cpp
  src/particles/cell_list.cpp
  src/parallel/domain_decomposition.cpp
  src/geometry/body.cpp
  src/geometry/channel.cpp
  src/refinement/zones.cpp
  src/refinement/split_merge.cpp
  src/sph/gradient_correction.cpp
  src/sph/operators.cpp
  src/sph/shifting.cpp
  src/sph/interpolation.cpp
  src/pressure/ppe_solver.cpp
  src/boundary/walls.cpp
  src/forcing/flow_rate.cpp
  src/diagnostics/forces.cpp
  src/diagnostics/surface_force.cpp
  src/diagnostics/steady_state.cpp
  src/diagnostics/health.cpp
  src/io/atomic_file.cpp
  src/io/folder_lock.cpp
  src/io/hdf5_io.cpp
  src/diagnostics/field_sampler.cpp
  src/io/output.cpp
  src/time/initial_field.cpp
  src/time/integrator.cpp
  src/time/simulation.cpp
  src/io/run_summary.cpp
  src/util/stop_request.cpp
)
target_include_directories(isph_core PUBLIC src ${CMAKE_BINARY_DIR}/generated)
add_dependencies(isph_core isph_version)
target_include_directories(isph_core SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(isph_core PUBLIC OpenMP::OpenMP_CXX MPI::MPI_CXX hypre::hypre ${HDF5_C_LIBRARIES})

add_executable(isph src/main.cpp)
target_link_libraries(isph PRIVATE isph_core)

enable_testing()
add_subdirectory(postproc)
add_subdirectory(tests)
