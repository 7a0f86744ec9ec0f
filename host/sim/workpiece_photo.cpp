#include "sim/workpiece_photo.hpp"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "locate/face_rectify.hpp"
#include "sim/renderer.hpp"

namespace sg::sim {
namespace {

// A hand-held camera: 640 x 480, f = 800 px, mild barrel distortion.
calib::StereoCalibration photo_camera() {
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 800, 0, 319.5, 0, 800, 239.5, 0, 0, 1);
  const cv::Mat D = (cv::Mat_<double>(1, 5) << -0.05, 0.01, 0, 0, 0);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << -0.06, 0, 0);
  return calib::make_stereo_calibration({640, 480}, K, D, K, D, cv::Mat::eye(3, 3, CV_64F), T);
}

// The camera in the table frame (z up, the part's face centre at (0, 0, height)), looking at the
// face centre from `tilt` off its normal at azimuth `azimuth`, rolled by `roll` about its axis.
cv::Affine3d camera_in_table(double height, double distance, double tilt, double azimuth,
                             double roll) {
  const cv::Vec3d c(0, 0, height);
  const cv::Vec3d p = c + distance * cv::Vec3d(std::sin(tilt) * std::cos(azimuth),
                                               std::sin(tilt) * std::sin(azimuth), std::cos(tilt));
  const cv::Vec3d z = cv::normalize(c - p);
  cv::Vec3d x = cv::Vec3d(1, 0, 0) - z[0] * z;  // the part's x along the image columns
  x = cv::normalize(x);
  cv::Vec3d y = z.cross(x);
  const cv::Vec3d xr = std::cos(roll) * x + std::sin(roll) * y;
  y = z.cross(xr);
  const cv::Matx33d R(xr[0], y[0], z[0], xr[1], y[1], z[1], xr[2], y[2], z[2]);
  return cv::Affine3d(R, p);
}

}  // namespace

FacePhoto photograph_face(std::shared_ptr<const TextureSet> textures, const WorkpieceSpec& part,
                          const SimScene& scene, uint64_t seed, const PhotoOptions& opt) {
  if (part.shape != Shape::box)
    throw std::invalid_argument("face photo: only a box's face has four corners to click");
  std::mt19937_64 g(seed * 0x2545F4914F6CDD1Dull + 17);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); };
  const calib::StereoCalibration cam = photo_camera();
  FacePhoto out;
  out.tilt_deg = uni(opt.min_tilt_deg, opt.max_tilt_deg);
  const double f = cam.K1.at<double>(0, 0);
  const double distance = f * part.size[0] / (opt.face_fraction * cam.image_size.width);
  const cv::Affine3d T_table_cam = camera_in_table(
      part.size[2], distance, out.tilt_deg * CV_PI / 180, uni(-CV_PI, CV_PI), uni(-0.15, 0.15));
  const cv::Affine3d T_cam_table = T_table_cam.inv();

  SimScene s;
  s.seed = seed;
  s.T_cam_table = T_cam_table;
  s.table_size = {1.0, 1.0};
  s.table_texture = scene.table_texture;
  s.background_texture = scene.background_texture;
  s.light = scene.light;
  // The light keeps its direction relative to the table.
  const cv::Vec3d ld_table = scene.T_cam_table.rotation().t() * scene.light.direction;
  s.light.direction = T_cam_table.rotation() * ld_table;
  s.light.gain_left = s.light.gain_right = 1.0;
  s.noise_sigma = scene.noise_sigma;
  s.blur_sigma = scene.blur_sigma;
  SimObject o;
  o.name = "workpiece0";
  o.shape = Shape::box;
  o.size = part.size;
  o.texture = part.texture;
  o.workpiece = true;
  o.T_cam_obj = T_cam_table * cv::Affine3d(cv::Matx33d::eye(), cv::Vec3d(0, 0, part.size[2] / 2));
  s.objects.push_back(o);

  const StereoRenderer renderer(cam, std::move(textures));
  out.image = renderer.render(s, 0, 2).left;
  const double hx = part.size[0] / 2, hy = part.size[1] / 2, hz = part.size[2] / 2;
  std::vector<cv::Point3d> face;
  for (const cv::Vec3d& q : {cv::Vec3d(-hx, hy, hz), cv::Vec3d(hx, hy, hz), cv::Vec3d(hx, -hy, hz),
                             cv::Vec3d(-hx, -hy, hz)}) {
    const cv::Vec3d p = o.T_cam_obj * q;
    face.emplace_back(p[0], p[1], p[2]);
  }
  std::vector<cv::Point2d> px;
  cv::projectPoints(face, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam.K1, cam.D1, px);
  for (size_t i = 0; i < 4; ++i)
    out.corners[i] = cv::Point2f(static_cast<float>(px[i].x), static_cast<float>(px[i].y));
  return out;
}

locate::ReferenceView photo_reference_view(std::shared_ptr<const TextureSet> textures,
                                           const WorkpieceSpec& part, const SimScene& scene,
                                           uint64_t seed, const PhotoOptions& options) {
  const FacePhoto photo = photograph_face(std::move(textures), part, scene, seed, options);
  return locate::rectified_view(photo.image, photo.corners, part.size[0], part.size[1]);
}

locate::WorkpieceModel build_photo_model(std::shared_ptr<const TextureSet> textures,
                                         const WorkpieceSpec& part, const SimScene& scene,
                                         const locate::ModelSpec& spec, uint64_t seed,
                                         const PhotoOptions& options) {
  return locate::build_model(
      {photo_reference_view(std::move(textures), part, scene, seed, options)}, spec);
}

}  // namespace sg::sim
