// Tracking a generated sequence with known truth: the target moves, turns and changes size
// over a textured background; the centre error's median stays within 0.5 px, the target is
// reported lost while it is out of view (never at a wrong place) and found again after.
#include <gtest/gtest.h>

#include <algorithm>

#include "generated_sequence.hpp"
#include "track/tracker.hpp"

namespace st = sg::track;

TEST(Tracker, FollowsGeneratedSequenceWithinHalfAPixelMedian) {
  const auto seq = sg::test::generate_sequence(90, 30, 160, 40, 46);
  st::Tracker tr(st::teach(seq.frames[0].image, seq.crop));
  std::vector<double> err;
  int found_visible = 0, visible = 0, regions = 0;
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const auto& f = seq.frames[i];
    const st::TrackResult r = tr.step(f.image, f.t);
    EXPECT_EQ(r.frame, static_cast<int64_t>(i));
    if (!f.visible) {
      EXPECT_FALSE(r.found) << "frame " << i << " reported at " << r.centre;
      continue;
    }
    ++visible;
    if (!r.found) continue;
    ++found_visible;
    if (!r.redetected) ++regions;
    err.push_back(cv::norm(r.centre - cv::Point2f(seq.centre(i))));
    EXPECT_LT(err.back(), 3.0) << "frame " << i;
  }
  EXPECT_EQ(found_visible, visible);
  EXPECT_GT(regions, visible * 3 / 4);  // most frames were searched in the predicted region only
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LE(err[err.size() / 2], 0.5);
}

TEST(Tracker, ResetSearchesTheWholeFrame) {
  const auto seq = sg::test::generate_sequence(3);
  st::Tracker tr(st::teach(seq.frames[0].image, seq.crop));
  EXPECT_TRUE(tr.step(seq.frames[0].image, 0).redetected);
  EXPECT_FALSE(tr.step(seq.frames[1].image, seq.frames[1].t).redetected);
  tr.reset();
  const st::TrackResult r = tr.step(seq.frames[2].image, seq.frames[2].t);
  EXPECT_TRUE(r.redetected);
  EXPECT_TRUE(r.found);
  EXPECT_THROW(tr.step(cv::Mat(), 1.0), std::invalid_argument);
}

// The intensity refinement (ECC of the taught patch, DetectOptions::refine) on the same
// sequence: the centre's median error shrinks from the features' own to a small fraction of
// a pixel.
TEST(Tracker, IntensityRefinementTightensTheCentre) {
  const auto seq = sg::test::generate_sequence(60);
  auto median_error = [&](bool refine) {
    st::TrackOptions o;
    o.detect.refine = refine;
    st::Tracker tr(st::teach(seq.frames[0].image, seq.crop), o);
    std::vector<double> err;
    int refined = 0;
    for (size_t i = 0; i < seq.frames.size(); ++i) {
      const st::TrackResult r = tr.step(seq.frames[i].image, seq.frames[i].t);
      EXPECT_TRUE(r.found) << "frame " << i;
      if (!r.found) continue;
      refined += r.detection.refined;
      err.push_back(cv::norm(r.centre - cv::Point2f(seq.centre(i))));
    }
    EXPECT_EQ(refined, refine ? static_cast<int>(seq.frames.size()) : 0);
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    return err[err.size() / 2];
  };
  const double features = median_error(false), refined = median_error(true);
  EXPECT_LT(refined, 0.5 * features);  // measured: 0.096 px with features alone, 0.035 refined
  EXPECT_LT(refined, 0.06);
}
