cmake_minimum_required(VERSION 3.20)
project(afrlift_dem_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)

file(GLOB DEM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dem_core/src/*.cpp)
add_library(dem_core SHARED ${DEM_CORE_SOURCES})
target_include_directories(dem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dem_core/include
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/dem_core/src)
target_link_libraries(dem_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(dem_core PRIVATE -Wall -Wextra -O3 -fno-math-errno -fno-semantic-interposition)

enable_testing()
file(GLOB DEM_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dem_core/tests/test_*.cpp)
foreach(test_src ${DEM_CORE_TESTS})
  get_filename_component(test_name ${test_src} NAME_WE)
  add_executable(${test_name} ${test_src})
  target_include_directories(${test_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/dem_core/src
                                                   ${CMAKE_CURRENT_SOURCE_DIR}/dem_core/tests)
  target_link_libraries(${test_name} PRIVATE dem_core)
  add_test(NAME ${test_name} COMMAND ${test_name})
endforeach()
