// What the bag backends (ros1.cc, ros2.cc) share: naming the files, and
// choosing the topic a reader takes, with one sentence when it cannot.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace autocal::bag {

// "a.bag, b.bag".
std::string JoinedFiles(const std::vector<std::string>& files);

// The topic of `types` (topic → message type) a reader of `kind`
// ("joint_state" or "image") takes: `topic`, or `topic`/compressed when only
// that is there (image_transport's name). `wanted` are the backend's type
// names for the kind and `what` says them to a person. "" with `error`
// (the topics of those types there are, and the config key to set) when
// the topic is missing or of another type.
std::string ChooseTopic(const std::vector<std::string>& files, const std::map<std::string, std::string>& types,
                        const std::string& topic, const std::string& kind, const std::vector<std::string>& wanted,
                        const std::string& what, std::string* error);

}  // namespace autocal::bag
