// A robot that speaks autocal's protocol over TCP (docs/ROBOT_PROTOCOL.md)
// with its cameras at URLs (camera:N, MJPEG over HTTP, a GStreamer
// pipeline): `autocal sim-robot`, or a robot's own bridge.
#pragma once

#include <memory>

#include "live/options.h"
#include "live/robot.h"

namespace autocal::live {

// The robot at options.robot (tcp://HOST:PORT) with its cameras at
// options.left and options.right.
std::unique_ptr<Robot> MakeTcpRobot(const LiveOptions& options);

}  // namespace autocal::live
