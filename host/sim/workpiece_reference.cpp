#include "sim/workpiece_reference.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

#include "sim/renderer.hpp"

namespace sg::sim {

locate::ReferenceView render_reference_view(std::shared_ptr<const sim::TextureSet> textures,
                                            const sim::WorkpieceSpec& part, double px_per_m) {
  if (!(px_per_m > 0)) throw std::invalid_argument("reference view: px_per_m must be > 0");
  const double w = part.size[0], h = part.shape == sim::Shape::box ? part.size[1] : part.size[0];
  const cv::Size size(static_cast<int>(std::lround(w * px_per_m)),
                      static_cast<int>(std::lround(h * px_per_m)));
  if (size.width < 16 || size.height < 16)
    throw std::invalid_argument("reference view: face smaller than 16 px at this px_per_m");
  // A distortion-free camera at distance Z looking straight down at the top face.
  const double Z = 0.5, f = px_per_m * Z;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << f, 0, (size.width - 1) / 2.0, 0, f,
                     (size.height - 1) / 2.0, 0, 0, 1);
  const cv::Mat D = cv::Mat::zeros(1, 5, CV_64F);
  const cv::Mat R = cv::Mat::eye(3, 3, CV_64F);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.06, 0, 0);
  const calib::StereoCalibration rig = calib::make_stereo_calibration(size, K, D, K, D, R, T);
  sim::SimScene scene;
  scene.noise_sigma = 0;
  scene.blur_sigma = 0;
  scene.light.ambient = 1.0;
  scene.light.diffuse = 0.0;
  scene.table_size = {0, 0};
  sim::SimObject o;
  o.name = "reference";
  o.shape = part.shape;
  o.size = part.size;
  o.texture = part.texture;
  o.texel_m = 0.0004;
  o.workpiece = true;
  // Object x = camera x, object y = -camera y, object z (outward normal) = -camera z.
  const cv::Matx33d R_co(1, 0, 0, 0, -1, 0, 0, 0, -1);
  o.T_cam_obj = cv::Affine3d(R_co, cv::Vec3d(0, 0, Z + part.size[2] / 2));
  scene.objects.push_back(o);
  scene.T_cam_table = cv::Affine3d(R_co, cv::Vec3d(0, 0, Z + part.size[2] + 1.0));
  const sim::StereoRenderer renderer(rig, std::move(textures));
  locate::ReferenceView view;
  view.image = renderer.render(scene, 0, 3).left;
  if (part.shape == sim::Shape::cylinder) {
    view.mask = cv::Mat::zeros(size, CV_8U);
    cv::circle(view.mask, {size.width / 2, size.height / 2}, size.width / 2 - 2, 255, cv::FILLED);
    view.crop = cv::Rect(0, 0, size.width, size.height);
  }
  return view;
}

locate::ModelSpec sim_model_spec(const sim::WorkpieceSpec& part, const cv::Affine3d& T_obj_grasp) {
  locate::ModelSpec s;
  s.name = part.texture + (part.shape == sim::Shape::box ? "-box" : "-cylinder");
  s.face_width = part.size[0];
  s.face_height = part.shape == sim::Shape::box ? part.size[1] : part.size[0];
  s.thickness = part.size[2];
  s.T_obj_grasp = T_obj_grasp;
  return s;
}

locate::WorkpieceModel build_sim_model(std::shared_ptr<const sim::TextureSet> textures,
                                       const sim::WorkpieceSpec& part,
                                       const locate::ModelSpec& spec, double px_per_m) {
  return locate::build_model({render_reference_view(std::move(textures), part, px_per_m)}, spec);
}

}  // namespace sg::sim
