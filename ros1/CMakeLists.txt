# A ROS 1 robot for the live loop and `sim-robot --ros` (docs/ARCHITECTURE.md):
# above live and robot, below app. Built with Debian's roscpp where its
# headers and libraries are found (found directly, as bag/ finds rosbag's:
# ROS's CMake configs pull in catkin's targets); without them ros1/none.cc
# says how to get them, and the rest of autocal never needs ROS.
find_path(ROSCPP_INCLUDE_DIR ros/node_handle.h)
find_path(ROS1_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/JointState.h)
find_path(TRAJECTORY_MSGS_INCLUDE_DIR trajectory_msgs/JointTrajectory.h)
set(_roscpp_libs roscpp rosconsole roscpp_serialization rostime xmlrpcpp cpp_common boost_thread)
set(_roscpp_found TRUE)
foreach(dir ROSCPP_INCLUDE_DIR ROS1_SENSOR_MSGS_INCLUDE_DIR TRAJECTORY_MSGS_INCLUDE_DIR)
  if(NOT ${dir})
    set(_roscpp_found FALSE)
  endif()
endforeach()
set(_roscpp_paths)
foreach(lib ${_roscpp_libs})
  find_library(ROSCPP_LIB_${lib} ${lib})
  if(NOT ROSCPP_LIB_${lib})
    set(_roscpp_found FALSE)
  endif()
  list(APPEND _roscpp_paths ${ROSCPP_LIB_${lib}})
endforeach()
set(AUTOCAL_HAVE_ROSCPP ${_roscpp_found} PARENT_SCOPE)

if(_roscpp_found)
  message(STATUS "autocal: a ROS 1 robot for live (roscpp)")
  add_library(autocal_ros1 node.cc robot.cc sim_node.cc)
  target_include_directories(autocal_ros1 SYSTEM PRIVATE ${ROSCPP_INCLUDE_DIR} ${ROS1_SENSOR_MSGS_INCLUDE_DIR}
                             ${TRAJECTORY_MSGS_INCLUDE_DIR})
  target_link_libraries(autocal_ros1 PRIVATE ${_roscpp_paths} opencv_imgcodecs Threads::Threads)
else()
  message(STATUS "autocal: no roscpp (libroscpp-dev, libsensor-msgs-dev, libtrajectory-msgs-dev): `live` and "
                 "`sim-robot` built without ROS robots")
  add_library(autocal_ros1 none.cc)
endif()
add_library(autocal::ros1 ALIAS autocal_ros1)
target_link_libraries(autocal_ros1 PUBLIC autocal::live autocal::robot autocal::model PRIVATE autocal::tracker
                      autocal::bag autocal::base)
