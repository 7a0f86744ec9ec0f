// A located pose's JSON (daemon::PoseEvent::to_json, as the web view and the plant bridge give
// it) carries the evidence of its detection: a pose from the keypoints more than `min_inliers`
// homography inliers; one tracked from the last pose (found_by "last_pose", no features) the
// aligned face's correlation and its stereo points instead.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace sg::test {

inline void expect_pose_evidence(const nlohmann::json& p, int min_inliers) {
  if (p["found_by"] == "last_pose") {
    EXPECT_GT(p["correlation"].get<double>(), 0.7) << p.dump();
    EXPECT_GE(p["stereo_points"].get<int>(), 10) << p.dump();
  } else {
    EXPECT_EQ(p["found_by"], "keypoints") << p.dump();
    EXPECT_GT(p["inliers"].get<int>(), min_inliers) << p.dump();
  }
}

}  // namespace sg::test
