cmake_minimum_required(VERSION 3.10)
project(livox_surveillance)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(ROS_COMPONENTS
  roscpp nodelet pluginlib std_msgs std_srvs sensor_msgs geometry_msgs diagnostic_msgs
  diagnostic_updater dynamic_reconfigure rosbag topic_tools tf2 tf2_ros tf2_eigen
  pcl_conversions cv_bridge visualization_msgs roslib rosgraph_msgs tf2_msgs)
find_package(catkin REQUIRED COMPONENTS ${ROS_COMPONENTS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video calib3d)
find_package(PCL REQUIRED COMPONENTS common kdtree octree search segmentation registration filters)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)

add_message_files(FILES CustomPoint.msg CustomMsg.msg SegmenterStats.msg
  RegistrationResult.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

generate_dynamic_reconfigure_options(cfg/FrameIntegrator.cfg cfg/BackgroundSegmenter.cfg
  cfg/Registration.cfg)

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
target_link_libraries(${PROJECT_NAME}_core ${OpenCV_LIBS} ${PCL_LIBRARIES} Ceres::ceres yaml-cpp)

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
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)
set(TOOL_TARGETS)
foreach(src ${TOOL_SOURCES})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_link_libraries(${tool} ${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
  list(APPEND TOOL_TARGETS ${tool})
endforeach()
# The checkout itself: the workspace's package folder links to its entries (scripts/setup.sh).
get_filename_component(CHECKOUT_PACKAGE_XML ${PROJECT_SOURCE_DIR}/package.xml REALPATH)
get_filename_component(CHECKOUT_DIR ${CHECKOUT_PACKAGE_XML} DIRECTORY)
# The benchmark replays the official Avia table from the real-data folder beside the checkout.
set(TOOL_SOURCE_DIR ${CHECKOUT_DIR})
if(TARGET benchmark_segmenter)
  target_compile_definitions(benchmark_segmenter PRIVATE
    LIVOX_DATA_DIR_DEFAULT_TOOL="${TOOL_SOURCE_DIR}/../shared/data/livox")
endif()
# Registration (issue 10): the benchmark reads the real mlcc scene from the same folder.
if(TARGET benchmark_registration)
  target_compile_definitions(benchmark_registration PRIVATE
    LIVOX_DATA_DIR_DEFAULT_TOOL="${TOOL_SOURCE_DIR}/../shared/data/livox")
endif()

install(TARGETS ${PROJECT_NAME}_core ${PROJECT_NAME}_ros ${PROJECT_NAME}_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS ${TOOL_TARGETS} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch cfg rviz scenes DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# --- Tests ------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  roslaunch_add_file_check(launch)

  # The real Livox data lives beside the checkout in ../shared/data/livox; tests may be pointed
  # elsewhere with the LIVOX_DATA_DIR environment variable.
  set(REAL_SOURCE_DIR ${CHECKOUT_DIR})
  get_filename_component(LIVOX_DATA_DIR_DEFAULT ${REAL_SOURCE_DIR}/../shared/data/livox ABSOLUTE)
  add_definitions(-DLIVOX_DATA_DIR_DEFAULT="${LIVOX_DATA_DIR_DEFAULT}"
    -DLIVOX_PACKAGE_DIR="${REAL_SOURCE_DIR}")

  # Core unit tests: each test/core/test_NAME.cpp is one gtest binary, no ROS master needed.
  file(GLOB CORE_TESTS CONFIGURE_DEPENDS test/core/test_*.cpp)
  foreach(src ${CORE_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_BINARY_DIR} TIMEOUT 600)
    target_link_libraries(${name} ${PROJECT_NAME}_core gtest_main)
  endforeach()

  # ROS-layer unit tests (messages, conversions, bags): gtest binaries, no master needed.
  file(GLOB ROS_UNIT_TESTS CONFIGURE_DEPENDS test/ros/test_*.cpp)
  foreach(src ${ROS_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_BINARY_DIR} TIMEOUT 600)
    target_link_libraries(${name} ${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES} gtest_main)
    add_dependencies(${name} ${TOOL_TARGETS})  # some run the offline tools
  endforeach()

  # Nodelet behaviour under a real master: each test/rostest/NAME.test runs its gtest node
  # test/rostest/NAME.cpp (when present) against the nodelets it launches.
  add_library(${PROJECT_NAME}_test_nodelets EXCLUDE_FROM_ALL test/rostest/test_nodelets.cpp)
  add_dependencies(tests ${PROJECT_NAME}_test_nodelets)
  target_link_libraries(${PROJECT_NAME}_test_nodelets ${catkin_LIBRARIES})
  add_dependencies(${PROJECT_NAME}_test_nodelets ${PROJECT_NAME}_generate_messages_cpp)
  # pipeline_bag.test plays a driver bag that simulate_bag writes when the tests are built.
  set(PIPELINE_TEST_BAG ${PROJECT_BINARY_DIR}/test_data/courtyard_20s.bag)
  add_custom_command(OUTPUT ${PIPELINE_TEST_BAG}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/test_data
    COMMAND simulate_bag --quiet --scene ${CHECKOUT_DIR}/scenes/courtyard.yaml --duration 20 ${PIPELINE_TEST_BAG}
    DEPENDS simulate_bag ${CHECKOUT_DIR}/scenes/courtyard.yaml
    COMMENT "simulate_bag: the driver bag of pipeline_bag.test")
  add_custom_target(${PROJECT_NAME}_pipeline_test_bag DEPENDS ${PIPELINE_TEST_BAG})
  add_dependencies(tests ${PROJECT_NAME}_pipeline_test_bag)
  file(GLOB ROSTESTS CONFIGURE_DEPENDS test/rostest/*.test)
  foreach(launch ${ROSTESTS})
    get_filename_component(name ${launch} NAME_WE)
    if(name STREQUAL "pipeline_bag")
      add_rostest(${launch} ARGS bag:=${PIPELINE_TEST_BAG}
        DEPENDENCIES ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_pipeline_test_bag)
    elseif(EXISTS ${PROJECT_SOURCE_DIR}/test/rostest/${name}.cpp)
      add_rostest_gtest(rostest_${name} ${launch} test/rostest/${name}.cpp)
      target_link_libraries(rostest_${name} ${PROJECT_NAME}_ros ${PROJECT_NAME}_core ${catkin_LIBRARIES})
      add_dependencies(rostest_${name} ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_test_nodelets ${TOOL_TARGETS})
    else()
      add_rostest(${launch} DEPENDENCIES ${PROJECT_NAME}_nodelets ${PROJECT_NAME}_test_nodelets ${TOOL_TARGETS})
    endif()
  endforeach()
endif()
