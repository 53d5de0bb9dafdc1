cmake_minimum_required(VERSION 3.10)
project(livox_surveillance)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# The checkout itself: the workspace's package folder links to its entries (scripts/setup.sh).
get_filename_component(CHECKOUT_PACKAGE_XML ${PROJECT_SOURCE_DIR}/package.xml REALPATH)
get_filename_component(CHECKOUT_DIR ${CHECKOUT_PACKAGE_XML} DIRECTORY)
# Source paths in __FILE__ (the ROS_* log macros record it) are written relative to the package,
# so no installed binary carries a path of the machine it was built on.
add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=${PROJECT_NAME}/
  -fmacro-prefix-map=${CHECKOUT_DIR}/=${PROJECT_NAME}/)

set(ROS_COMPONENTS
  roscpp nodelet pluginlib std_msgs std_srvs sensor_msgs geometry_msgs diagnostic_msgs
  diagnostic_updater dynamic_reconfigure image_transport rosbag topic_tools tf2 tf2_ros tf2_eigen
  pcl_conversions cv_bridge visualization_msgs roslib rosgraph_msgs tf2_msgs)
find_package(catkin REQUIRED COMPONENTS ${ROS_COMPONENTS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video calib3d photo)
find_package(PCL REQUIRED COMPONENTS common io kdtree octree search segmentation registration filters)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(TIFF REQUIRED)  # the range-image reader checks a TIFF header before OpenCV decodes it

add_message_files(FILES CustomPoint.msg CustomMsg.msg SegmenterStats.msg PixelBox.msg PixelBoxArray.msg
  InterpolatorStats.msg RegistrationResult.msg Correspondence.msg Correspondences.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

generate_dynamic_reconfigure_options(cfg/FrameIntegrator.cfg cfg/BackgroundSegmenter.cfg
  cfg/BackgroundInterpolator.cfg cfg/Registration.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_core ${PROJECT_NAME}_ros
  CATKIN_DEPENDS ${ROS_COMPONENTS} message_runtime
  DEPENDS EIGEN3 OpenCV PCL)

include_directories(include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS}
  ${PCL_INCLUDE_DIRS})

# --- Core: ROS-free algorithms (no ROS header may be included under src/core). ---------------
# Every file of the folder belongs to the library, so a new concept is one new .cpp/.h pair.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
add_library(${PROJECT_NAME}_core ${CORE_SOURCES})
target_include_directories(${PROJECT_NAME}_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME}_core ${OpenCV_LIBS} ${PCL_LIBRARIES} Ceres::ceres yaml-cpp TIFF::TIFF)

# --- ROS adapters: message <-> core conversion, parameters, the per-job ROS classes. ----------
file(GLOB ROS_SOURCES CONFIGURE_DEPENDS src/ros/*.cpp)
add_library(${PROJECT_NAME}_ros ${ROS_SOURCES})
add_dependencies(${PROJECT_NAME}_ros ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg
  ${catkin_EXPORTED_TARGETS})
target_link_libraries(${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})

# --- Nodelet shims: one small class per job, loaded by pluginlib. ------------------------------
file(GLOB NODELET_SOURCES CONFIGURE_DEPENDS src/nodelets/*.cpp)
add_library(${PROJECT_NAME}_nodelets ${NODELET_SOURCES})
target_link_libraries(${PROJECT_NAME}_nodelets ${PROJECT_NAME}_ros ${catkin_LIBRARIES})
class_loader_hide_library_symbols(${PROJECT_NAME}_nodelets)

# --- Command-line tools: each src/tools/NAME.cpp is the program NAME. -------------------------
# Targets carry the project's prefix (catkin builds one CMake project per workspace, where a
# plain "evaluate" would clash with another package's); OUTPUT_NAME keeps `rosrun
# livox_surveillance evaluate`. TOOL_TARGETS lists the target names.
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)
set(TOOL_TARGETS)
foreach(src ${TOOL_SOURCES})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${PROJECT_NAME}_${tool} ${src})
  set_target_properties(${PROJECT_NAME}_${tool} PROPERTIES OUTPUT_NAME ${tool})
  target_link_libraries(${PROJECT_NAME}_${tool} ${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  list(APPEND TOOL_TARGETS ${PROJECT_NAME}_${tool})
endforeach()
install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_ros ${PROJECT_NAME}_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS ${TOOL_TARGETS} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
# From the checkout's real files: the workspace's package folder is a folder of links
# (scripts/setup.sh), which install() would copy as links back into the checkout. catkin_package()
# installed package.xml that way already: replace it (and any link an older install left) first.
set(SHARE_ENTRIES package.xml nodelet_plugins.xml launch cfg rviz scenes)
install(CODE "
  foreach(entry ${SHARE_ENTRIES})
    set(dest \"\$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/\${entry}\")
    if(IS_SYMLINK \"\${dest}\")
      file(REMOVE \"\${dest}\")
    endif()
  endforeach()")
install(FILES ${CHECKOUT_DIR}/package.xml ${CHECKOUT_DIR}/nodelet_plugins.xml
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY ${CHECKOUT_DIR}/launch ${CHECKOUT_DIR}/cfg ${CHECKOUT_DIR}/rviz ${CHECKOUT_DIR}/scenes
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# --- Tests ------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)

  # The real Livox data lives beside the checkout in ../shared/data/livox; tests may be pointed
  # elsewhere with the LIVOX_DATA_DIR environment variable. Test binaries are never installed, so
  # they may know the source tree.
  get_filename_component(LIVOX_DATA_DIR_DEFAULT ${CHECKOUT_DIR}/../shared/data/livox ABSOLUTE)
  set(TEST_DEFINITIONS LIVOX_DATA_DIR_DEFAULT="${LIVOX_DATA_DIR_DEFAULT}" LIVOX_PACKAGE_DIR="${CHECKOUT_DIR}")

  # A gtest binary NAME from SOURCE, target livox_surveillance_NAME, run by run_tests.
  # catkin_add_gtest() runs a test by its target name, which would have to be the file name:
  # this registers the same run (catkin_run_tests_target) with the binary's real path.
  function(livox_add_gtest name source)
    set(target ${PROJECT_NAME}_${name})
    catkin_add_executable_with_gtest(${target} ${source} EXCLUDE_FROM_ALL)
    set_target_properties(${target} PROPERTIES OUTPUT_NAME ${name})
    target_compile_definitions(${target} PRIVATE ${TEST_DEFINITIONS})
    add_dependencies(tests ${target})
    catkin_run_tests_target("gtest" ${name} "gtest-${name}.xml"
      COMMAND "$<TARGET_FILE:${target}> --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/gtest-${name}.xml"
      DEPENDENCIES ${target} WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  endfunction()

  # Core unit tests: each test/core/test_NAME.cpp is one gtest binary, no ROS master needed.
  file(GLOB CORE_TESTS CONFIGURE_DEPENDS test/core/test_*.cpp)
  foreach(src ${CORE_TESTS})
    get_filename_component(name ${src} NAME_WE)
    livox_add_gtest(${name} ${src})
    target_link_libraries(${PROJECT_NAME}_${name} ${PROJECT_NAME}_core gtest_main)
  endforeach()

  # ROS-layer unit tests (messages, conversions, bags): gtest binaries, no master needed.
  file(GLOB ROS_UNIT_TESTS CONFIGURE_DEPENDS test/ros/test_*.cpp)
  foreach(src ${ROS_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    livox_add_gtest(${name} ${src})
    target_link_libraries(${PROJECT_NAME}_${name} ${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES} gtest_main)
    add_dependencies(${PROJECT_NAME}_${name} ${TOOL_TARGETS})  # some run the offline tools
  endforeach()

  # The installed package, alone: test_install installs the workspace into a private folder
  # (DESTDIR) and runs pipeline.launch from there in a clean environment.
  if(TARGET ${PROJECT_NAME}_test_install)
    target_compile_definitions(${PROJECT_NAME}_test_install PRIVATE
      LIVOX_CMAKE_BINARY_DIR="${CMAKE_BINARY_DIR}" LIVOX_INSTALL_PREFIX="${CMAKE_INSTALL_PREFIX}")
    add_dependencies(${PROJECT_NAME}_test_install ${PROJECT_NAME}_nodelets)
  endif()

  # Nodelet behaviour under a real master: each test/rostest/NAME.test runs its gtest node
  # test/rostest/NAME.cpp (when present) against the nodelets it launches. The test nodelets
  # are a package of their own in test/rostest/test_plugins, put on the manager's
  # ROS_PACKAGE_PATH by the rostests that load them: livox_surveillance's package.xml exports
  # only what is installed.
  add_library(${PROJECT_NAME}_test_nodelets EXCLUDE_FROM_ALL test/rostest/test_nodelets.cpp)
  add_dependencies(tests ${PROJECT_NAME}_test_nodelets)
  target_link_libraries(${PROJECT_NAME}_test_nodelets ${catkin_LIBRARIES})
  add_dependencies(${PROJECT_NAME}_test_nodelets ${PROJECT_NAME}_generate_messages_cpp)
  # pipeline_bag.test plays a driver bag that simulate_bag writes when the tests are built.
  set(PIPELINE_TEST_BAG ${PROJECT_BINARY_DIR}/test_data/courtyard_20s.bag)
  add_custom_command(OUTPUT ${PIPELINE_TEST_BAG}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/test_data
    COMMAND ${PROJECT_NAME}_simulate_bag --quiet --scene ${CHECKOUT_DIR}/scenes/courtyard.yaml --duration 20
      ${PIPELINE_TEST_BAG}
    DEPENDS ${PROJECT_NAME}_simulate_bag ${CHECKOUT_DIR}/scenes/courtyard.yaml
    COMMENT "simulate_bag: the driver bag of pipeline_bag.test")
  add_custom_target(${PROJECT_NAME}_pipeline_test_bag DEPENDS ${PIPELINE_TEST_BAG})
  add_dependencies(tests ${PROJECT_NAME}_pipeline_test_bag)
  file(GLOB ROSTESTS CONFIGURE_DEPENDS test/rostest/*.test)
  # Rostests known to be unreliable, left out of the suite (and CI) unless asked for with
  # -DLIVOX_UNRELIABLE_ROSTESTS=ON (see README "Reliability"). None at present: pipeline_respawn
  # and multi_sensor came back once their causes were found (a bond that saw one heartbeat never
  # breaks: loader_watchdog; a segmenter's backlog on two shared cores: the balance is awaited).
  option(LIVOX_UNRELIABLE_ROSTESTS "also build and run the rostests known to be unreliable" OFF)
  set(UNRELIABLE_ROSTESTS)
  foreach(launch ${ROSTESTS})
    get_filename_component(name ${launch} NAME_WE)
    if(NOT LIVOX_UNRELIABLE_ROSTESTS AND name IN_LIST UNRELIABLE_ROSTESTS)
      continue()
    endif()
    if(name STREQUAL "pipeline_bag")
      add_rostest(${launch} ARGS bag:=${PIPELINE_TEST_BAG}
        DEPENDENCIES ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_pipeline_test_bag)
    elseif(EXISTS ${PROJECT_SOURCE_DIR}/test/rostest/${name}.cpp)
      add_rostest_gtest(${PROJECT_NAME}_rostest_${name} ${launch} test/rostest/${name}.cpp)
      set_target_properties(${PROJECT_NAME}_rostest_${name} PROPERTIES OUTPUT_NAME rostest_${name})
      target_compile_definitions(${PROJECT_NAME}_rostest_${name} PRIVATE ${TEST_DEFINITIONS})
      target_link_libraries(${PROJECT_NAME}_rostest_${name} ${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
      add_dependencies(${PROJECT_NAME}_rostest_${name} ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_test_nodelets
        ${TOOL_TARGETS})
    else()
      add_rostest(${launch} DEPENDENCIES ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_test_nodelets ${TOOL_TARGETS})
    endif()
  endforeach()
endif()
