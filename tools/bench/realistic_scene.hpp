// The realistic locate case of issue 15 ("speed on realistic input"), shared by bench_locate and
// sg-locate-pi-workload: a workpiece model taught by build_model (the code of `stereograsp model
// create`) from a 360 x 240 px photo-like view of the 90 x 60 mm baboon face (the renderer's
// fronto-parallel view at 4000 px/m, then the blur, noise and exposure of a photograph), and a
// 640 x 480 scene of that part on a finely textured table with clutter, at 0.5-0.6 m.
#pragma once

#include <opencv2/imgproc.hpp>

#include <memory>

#include "locate/workpiece_model.hpp"
#include "sim/default_rig.hpp"
#include "sim/renderer.hpp"
#include "sim/scene_generator.hpp"
#include "sim/workpiece_reference.hpp"

namespace sg::bench {

struct RealisticCase {
  calib::StereoCalibration rig = sim::default_rig();
  std::shared_ptr<const sim::TextureSet> tex = std::make_shared<const sim::TextureSet>();
  sim::WorkpieceSpec part;
  locate::ReferenceView photo;  // 360 x 240 px
  sim::RenderedPair pair;
  // The next pair with the part moved 30 mm to the side and turned 2 deg about its face normal:
  // beyond the alignment's reach from the last pose, within the tracking search's.
  sim::RenderedPair moved;

  RealisticCase() {
    photo = sim::render_reference_view(tex, part, 4000.0);
    // A photograph, not a render: lens blur, sensor noise and a darker exposure.
    cv::Mat grey;
    cv::cvtColor(photo.image, grey, cv::COLOR_BGR2GRAY);
    cv::GaussianBlur(grey, grey, {0, 0}, 0.7);
    cv::Mat noise(grey.size(), CV_32F);
    cv::RNG rng(15);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 2.0);
    grey.convertTo(grey, CV_32F, 0.85, 12.0);
    grey += noise;
    grey.convertTo(photo.image, CV_8U);
    sim::SceneOptions so;
    so.workpieces = {part};
    so.min_distance = 0.5;
    so.max_distance = 0.6;
    so.min_clutter = 5;
    so.max_clutter = 7;
    sim::SimScene scene = sim::generate_scene(rig, *tex, so, 7015);
    // A finely textured table (about 4000 keypoints in the 1.5x resampled left image).
    scene.table_texture = "building";
    scene.table_texel_m = 0.0012;
    const sim::StereoRenderer renderer(rig, tex);
    pair = renderer.render(scene, 0, 2);
    for (sim::SimObject& o : scene.objects)
      if (o.workpiece)
        o.T_cam_obj = cv::Affine3d(cv::Matx33d::eye(), cv::Vec3d(0.03, 0, 0)) * o.T_cam_obj *
                      cv::Affine3d(cv::Vec3d(0, 0, 2 * CV_PI / 180), cv::Vec3d(0, 0, 0));
    moved = renderer.render(scene, 1, 2);
  }

  locate::WorkpieceModel model(features::Detector det, features::Descriptor des) const {
    locate::ModelSpec spec = sim::sim_model_spec(part);
    spec.detector = det;
    spec.descriptor = des;
    return locate::build_model({photo}, spec);
  }
};

}  // namespace sg::bench
