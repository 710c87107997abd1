// A recording held in a bag (RecordingFiles::bag, bag/bag.h): each image
// topic as a frame source, the joint-state topic as the joint log.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "bag/bag.h"
#include "model/rig.h"
#include "tracker/options.h"
#include "tracker/source.h"
#include "tracker/table.h"

namespace autocal::tracker {

// The frames of one image topic, timed by header.stamp (exposure times, as
// a camera driver gives them). sensor_msgs/CompressedImage (JPEG, PNG) or
// sensor_msgs/Image (mono8, mono16, bgr8, rgb8, bgra8, rgba8, bayer_*8).
// nullptr with `error` when the topic cannot be read.
std::unique_ptr<FrameSource> OpenBagSource(const RecordingFiles::Bag& bag, const std::string& topic,
                                           std::string* error, Pixels pixels = Pixels::kColour);

// The frames of any reader of image messages: a bag's topic, or a live
// subscription (ros1/), named `where` and the reader's topic in messages.
std::unique_ptr<FrameSource> FramesOf(std::unique_ptr<bag::TopicReader> reader, const std::string& where,
                                      Pixels pixels = Pixels::kColour);

// The sensor_msgs/JointState name of each of the rig's readings (joint_1 …
// joint_N, cam_right, cam_left): its name in `renamed` (reading, JointState
// name: data.recording.joints, live.robot.ros.joints), else the rig's own
// name for the joint (rig.arm[j].joint, as an imported URDF names it), else
// the reading's.
std::vector<std::string> JointStateNames(const model::RigLayout& layout,
                                         const std::vector<std::pair<std::string, std::string>>& renamed);

// The joint-state topic as a joint log: columns t, joint_1 … joint_N,
// cam_right, cam_left (`columns`), one row per stamp once every reading has
// been seen. Each reading is found by its JointState name (bag.joints, or
// the rig's own name); messages that carry only some names (one publisher
// per part of the robot) update those, and a row holds the latest of each.
// A fixed-camera rig's cam_right and cam_left are 0 where the bag has none.
// `damage`, if given, says what a damaged file cost (bag::TopicReader::Damage).
bool ReadBagLog(const RecordingFiles::Bag& bag, const std::vector<std::string>& columns,
                const model::RigLayout& layout, Table* log, std::string* error, std::string* damage = nullptr);

// A recording of videos (or image folders) and a joint log written as one
// bag of `format` at `path` (bag::CreateWriter) with `topics`' topic names,
// the messages interleaved in time as a recorder gets them: each frame a CompressedImage
// holding the video's own JPEG (MJPEG), on the image topic's /compressed
// as image_transport names it, or, for another codec, a mono8 Image; each
// log row a JointState with the names ReadBagLog looks for (topics.joints,
// else the rig's joint names, else the readings'). Frame and row times
// become header stamps, to the nanosecond. What `simulate --bag` writes. `progress(done, total)`, if
// given, after every frame.
bool WriteRecordingBag(const RecordingFiles& from, const model::RigLayout& layout, const std::string& path,
                       bag::Format format, const RecordingFiles::Bag& topics, std::string* error,
                       const std::function<void(long, long)>& progress = nullptr);

}  // namespace autocal::tracker
