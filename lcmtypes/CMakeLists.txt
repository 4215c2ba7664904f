# palace::msgs: the LCM message types (lcmtypes/palace/*.lcm, package palace), generated for
# C++ by lcm-gen at build time into <build>/lcmtypes/palace/<type>.hpp, plus the header-only
# helpers of include/palace/msgs/. Consumers write #include "palace/<type>.hpp".
file(GLOB PALACE_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/palace/*.lcm)
set(PALACE_LCM_HPATH ${CMAKE_CURRENT_BINARY_DIR}/include)
set(PALACE_LCM_HEADERS "")
foreach(lcm_file ${PALACE_LCM_FILES})
  get_filename_component(type ${lcm_file} NAME_WE)
  list(APPEND PALACE_LCM_HEADERS ${PALACE_LCM_HPATH}/palace/${type}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${PALACE_LCM_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PALACE_LCM_HPATH}
  COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${PALACE_LCM_HPATH} ${PALACE_LCM_FILES}
  DEPENDS ${PALACE_LCM_FILES}
  COMMENT "lcm-gen: C++ headers for the palace LCM types"
  VERBATIM)
# ALL: installed even when nothing in the build includes them (PALACE_BUILD_TESTS=OFF).
add_custom_target(palace_msgs_generate ALL DEPENDS ${PALACE_LCM_HEADERS})

add_library(palace_msgs INTERFACE)
add_library(palace::msgs ALIAS palace_msgs)
set_target_properties(palace_msgs PROPERTIES EXPORT_NAME msgs)
add_dependencies(palace_msgs palace_msgs_generate)
target_include_directories(palace_msgs INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Generated code is not held to palace's warnings: SYSTEM.
target_include_directories(palace_msgs SYSTEM INTERFACE
  $<BUILD_INTERFACE:${PALACE_LCM_HPATH}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/palace/lcmtypes>)
target_link_libraries(palace_msgs INTERFACE PkgConfig::LCM)
target_compile_features(palace_msgs INTERFACE cxx_std_11)
# LCM 1.3.1's lcm_coretypes.h decodes doubles (and floats) by writing them through int64_t*
# (int32_t*): __double_decode_array casts the double* it fills. Under strict aliasing GCC -O3
# may keep a field's earlier value instead — a vehicle_waypoint_t decoded in palace_sim had
# D = 0 where -12 was sent. Everything that includes the generated headers compiles without
# that assumption (installed users too: the option is in the exported interface).
target_compile_options(palace_msgs INTERFACE -fno-strict-aliasing)
# GCC 12 miscompiles LCM 1.3.1's member-handler dispatch, (subs->handler->*subs->handlerMethod)
# in lcm-cpp-impl.hpp, under -fsanitize=vptr: cb_func segfaults (a 5-line subscribe/publish on
# memq reproduces it; subscribeFunction and -fno-sanitize=vptr do not). So code that includes
# LCM's C++ API leaves that one check out; the rest of UBSan stays.
if(PALACE_SANITIZERS MATCHES "undefined" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(palace_msgs INTERFACE $<BUILD_INTERFACE:-fno-sanitize=vptr>)
endif()
set_property(GLOBAL APPEND PROPERTY PALACE_LIBRARIES palace::msgs)
install(TARGETS palace_msgs EXPORT palaceTargets)
# <prefix>/include/palace/lcmtypes/palace/<type>.hpp, and the .lcm sources beside them for
# other languages' generators (Python, Java).
install(FILES ${PALACE_LCM_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/palace/lcmtypes/palace)
install(FILES ${PALACE_LCM_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/palace/lcmtypes/palace)

# Optional: palace_msgs.jar for lcm-spy (docs/messages.md). Off by default; needs Debian's
# liblcm-java (/usr/share/java/lcm.jar) and a JDK. The build never needs Java otherwise.
option(PALACE_BUILD_LCM_JAR "Build palace_msgs.jar (LCM types for Java / lcm-spy)" OFF)
if(PALACE_BUILD_LCM_JAR)
  find_package(Java 11 REQUIRED COMPONENTS Development)
  find_file(PALACE_LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
  if(NOT PALACE_LCM_JAR)
    message(FATAL_ERROR "PALACE_BUILD_LCM_JAR: /usr/share/java/lcm.jar not found (Debian: liblcm-java)")
  endif()
  set(jdir ${CMAKE_CURRENT_BINARY_DIR}/java)
  set(jar ${CMAKE_CURRENT_BINARY_DIR}/palace_msgs.jar)
  add_custom_command(
    OUTPUT ${jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${jdir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${jdir}/src ${jdir}/classes
    COMMAND ${LCM_GEN} -j --jpath ${jdir}/src ${PALACE_LCM_FILES}
    COMMAND ${CMAKE_COMMAND} -DJAVAC=${Java_JAVAC_EXECUTABLE} -DJAR=${Java_JAR_EXECUTABLE}
            -DCLASSPATH=${PALACE_LCM_JAR} -DSRC=${jdir}/src -DCLASSES=${jdir}/classes
            -DOUT=${jar} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_jar.cmake
    DEPENDS ${PALACE_LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/build_jar.cmake
    COMMENT "lcm-gen -j + javac: palace_msgs.jar"
    VERBATIM)
  add_custom_target(palace_msgs_jar ALL DEPENDS ${jar})
  install(FILES ${jar} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
endif()
