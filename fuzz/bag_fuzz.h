// The MCAP and SQLite targets: one bag file through everything a user's
// command does with it (bag-info's text and JSON, identify's command and
// odometry log, and the fields of every topic by the standard types'
// defaults). Each step is tolerated on its own, so that a refusal of one
// does not hide the others.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cleggtune/ident/bag.h"
#include "fuzz_target.h"

namespace cleggtune::fuzz {

inline void FuzzBagFile(const std::string& path) {
  BagInfo info;
  bool have_info = false;
  Tolerant([&] {
    info = ReadBagInfo(path, "fuzz");
    have_info = true;
    (void)FormatBagInfo(info);
    (void)BagInfoJson(info);
  });
  Tolerant([&] { (void)ReadBagLog(path, BagLogOptions{}, "fuzz"); });
  if (!have_info) return;
  // Each topic's fields (a few topics: each is another pass over the file).
  for (std::size_t i = 0; i < info.topics.size() && i < 3; ++i) {
    BagSeriesRequest r;
    r.topic = info.topics[i].name;
    r.defaults = {{"geometry_msgs/msg/Twist", {"linear.x", "angular.z"}},
                  {"geometry_msgs/msg/TwistStamped", {"twist.linear.x", "twist.angular.z"}},
                  {"geometry_msgs/msg/TwistWithCovarianceStamped", {"twist.twist.linear.x", "twist.twist.angular.z"}},
                  {"nav_msgs/msg/Odometry", {"twist.twist.linear.x", "pose.pose.orientation.w"}}};
    r.stamps = i % 2 ? BagStamps::kReceive : BagStamps::kAuto;
    Tolerant([&] { (void)ReadBagSeries(path, {r}, "fuzz"); });
  }
}

}  // namespace cleggtune::fuzz
