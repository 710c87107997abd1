# Bags (docs/ARCHITECTURE.md): topics and messages of a ROS recording,
# below the tracker. ROS 2 bags (ros2.cc) are read from their formats'
# specifications with SQLite, zstd and lz4. The ROS 1 backend needs Debian's rosbag_storage and
# sensor_msgs headers; its CMake config pulls in catkin's targets, so the
# headers and libraries are found directly. Without them the library still
# builds and says how to get them when a bag is given.
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(SENSOR_MSGS_INCLUDE_DIR sensor_msgs/JointState.h)
# rosbag/bag.h includes pluginlib, whose Debian headers sit one folder down.
find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
find_path(RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils)
find_path(AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
set(_ros1_libs rosbag_storage roscpp_serialization rostime cpp_common console_bridge boost_filesystem)
set(_ros1_found TRUE)
foreach(dir ROSBAG_INCLUDE_DIR SENSOR_MSGS_INCLUDE_DIR PLUGINLIB_INCLUDE_DIR CLASS_LOADER_INCLUDE_DIR
            RCPPUTILS_INCLUDE_DIR RCUTILS_INCLUDE_DIR AMENT_INDEX_INCLUDE_DIR)
  if(NOT ${dir})
    set(_ros1_found FALSE)
  endif()
endforeach()
set(_ros1_paths)
foreach(lib ${_ros1_libs})
  find_library(ROS1_LIB_${lib} ${lib})
  if(NOT ROS1_LIB_${lib})
    set(_ros1_found FALSE)
  endif()
  list(APPEND _ros1_paths ${ROS1_LIB_${lib}})
endforeach()
set(AUTOCAL_HAVE_ROS1_BAG ${_ros1_found} PARENT_SCOPE)

if(_ros1_found)
  message(STATUS "autocal: ROS 1 bags read with rosbag_storage")
  add_library(autocal_bag bag.cc ros1.cc ros2.cc ros2_write.cc)
  target_include_directories(autocal_bag SYSTEM PRIVATE ${ROSBAG_INCLUDE_DIR} ${SENSOR_MSGS_INCLUDE_DIR}
                             ${PLUGINLIB_INCLUDE_DIR} ${CLASS_LOADER_INCLUDE_DIR} ${RCPPUTILS_INCLUDE_DIR}
                             ${RCUTILS_INCLUDE_DIR} ${AMENT_INDEX_INCLUDE_DIR})
  target_link_libraries(autocal_bag PRIVATE ${_ros1_paths})
else()
  message(STATUS "autocal: no rosbag_storage (librosbag-storage-dev, libsensor-msgs-dev): built without ROS 1 bags")
  add_library(autocal_bag bag.cc ros1_none.cc ros2.cc ros2_write.cc)
endif()
add_library(autocal::bag ALIAS autocal_bag)
# ROS 2 bags need no ROS: SQLite for .db3, zstd, lz4 and zlib's CRC-32 for MCAP.
pkg_check_modules(ROS2_BAG_DEPS REQUIRED IMPORTED_TARGET sqlite3 libzstd liblz4 zlib)
target_link_libraries(autocal_bag PUBLIC autocal::base PRIVATE PkgConfig::ROS2_BAG_DEPS yaml-cpp)
autocal_fuzz_guided(bag.cc ros2.cc)
