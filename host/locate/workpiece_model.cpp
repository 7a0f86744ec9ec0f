#include "locate/workpiece_model.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace sg::locate {
namespace {

constexpr const char* kFormat = "stereograsp-workpiece-1";

[[noreturn]] void bad_file(const std::string& path, const std::string& what) {
  throw std::runtime_error("workpiece model " + path + ": " + what);
}

cv::Mat affine_to_mat(const cv::Affine3d& T) {
  return cv::Mat(T.matrix, true);
}

// The first view's face, grey, at most 320 px on its long side (the dense alignment's template).
cv::Mat face_image_of(const ReferenceView& view) {
  cv::Rect crop = view.crop;
  if (crop.empty() && !view.mask.empty()) crop = cv::boundingRect(view.mask);
  if (crop.empty()) crop = cv::Rect(0, 0, view.image.cols, view.image.rows);
  cv::Mat grey;
  if (view.image.channels() == 3)
    cv::cvtColor(view.image(crop), grey, cv::COLOR_BGR2GRAY);
  else
    grey = view.image(crop).clone();
  const double s = 320.0 / std::max(grey.cols, grey.rows);
  if (s < 1) cv::resize(grey, grey, {}, s, s, cv::INTER_AREA);
  return grey;
}

// Centre offsets and sizes for a file without keypoint_frames: as if every keypoint came from the
// unwarped view (the crop's pixel size follows from the keypoints' pixel and metric positions).
void derive_keypoint_frames(WorkpieceModel& m) {
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < m.keypoints.size(); ++i) {
    if (m.keypoints[i].pt.x < m.keypoints[lo].pt.x) lo = i;
    if (m.keypoints[i].pt.x > m.keypoints[hi].pt.x) hi = i;
  }
  const double dp = m.keypoints[hi].pt.x - m.keypoints[lo].pt.x;
  const double sx = dp > 1 ? (m.object_points[hi].x - m.object_points[lo].x) / dp : 1e-3;
  m.centre_offsets.clear();
  m.size_mm.clear();
  for (size_t i = 0; i < m.keypoints.size(); ++i) {
    const cv::KeyPoint& k = m.keypoints[i];
    const double vx = -m.object_points[i].x / sx, vy = m.object_points[i].y / sx;
    const double a = k.angle * CV_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
    const double sz = std::max(1e-3f, k.size);
    m.centre_offsets.emplace_back(static_cast<float>((ca * vx + sa * vy) / sz),
                                  static_cast<float>((-sa * vx + ca * vy) / sz));
    m.size_mm.push_back(static_cast<float>(k.size * sx * 1000.0));
  }
}

}  // namespace

features::ExtractorOptions locate_extractor_options() {
  features::ExtractorOptions o;
  o.surf.hessian_threshold = 15.f;
  return o;
}

std::vector<cv::Point3f> WorkpieceModel::face_corners() const {
  const float hx = static_cast<float>(face_width / 2), hy = static_cast<float>(face_height / 2);
  const float z = static_cast<float>(thickness / 2);
  return {{-hx, hy, z}, {hx, hy, z}, {hx, -hy, z}, {-hx, -hy, z}};
}

std::vector<cv::Point2f> WorkpieceModel::face_points() const {
  std::vector<cv::Point2f> out;
  out.reserve(object_points.size());
  for (const auto& p : object_points) out.emplace_back(p.x, p.y);
  return out;
}

int directions_at_tilt(int base, double tilt_deg) {
  const double t = std::cos(tilt_deg * CV_PI / 180.0);
  if (base <= 0 || !(t > 0.05)) return base;
  return std::max(base, static_cast<int>(std::ceil(0.5 * base / t - 1e-9)));
}

WorkpieceModel build_model(const std::vector<ReferenceView>& views, const ModelSpec& spec) {
  if (views.empty()) throw std::invalid_argument("workpiece model: no reference view given");
  if (!(spec.face_width > 0) || !(spec.face_height > 0) || !(spec.thickness >= 0))
    throw std::invalid_argument(
        "workpiece model: face width and height must be > 0 m, thickness >= 0 m");
  WorkpieceModel m;
  m.name = spec.name;
  m.detector = spec.detector;
  m.descriptor = spec.descriptor;
  m.face_width = spec.face_width;
  m.face_height = spec.face_height;
  m.thickness = spec.thickness;
  m.T_obj_grasp = spec.T_obj_grasp;
  features::Extractor ex = features::make_extractor(spec.detector, spec.descriptor, spec.extractor);
  std::vector<cv::Mat> rows;
  for (size_t v = 0; v < views.size(); ++v) {
    const ReferenceView& view = views[v];
    const std::string where = "workpiece model: reference view " + std::to_string(v + 1);
    if (view.image.empty() || view.image.depth() != CV_8U)
      throw std::invalid_argument(where + ": empty or not an 8-bit image");
    cv::Rect crop = view.crop;
    if (crop.empty() && !view.mask.empty()) {
      if (view.mask.size() != view.image.size() || view.mask.type() != CV_8UC1)
        throw std::invalid_argument(where + ": mask must be 8-bit single channel, image size");
      crop = cv::boundingRect(view.mask);
    }
    if (crop.empty()) crop = cv::Rect(0, 0, view.image.cols, view.image.rows);
    if ((crop & cv::Rect(0, 0, view.image.cols, view.image.rows)) != crop || crop.width < 16 ||
        crop.height < 16)
      throw std::invalid_argument(where + ": crop/mask outside the image or smaller than 16 px");
    cv::Mat grey;
    if (view.image.channels() == 3)
      cv::cvtColor(view.image(crop), grey, cv::COLOR_BGR2GRAY);
    else
      grey = view.image(crop).clone();
    cv::Mat face_mask =
        view.mask.empty() ? cv::Mat(grey.size(), CV_8U, cv::Scalar(255)) : view.mask(crop).clone();
    const double sx = spec.face_width / crop.width, sy = spec.face_height / crop.height;
    // The identity plus the simulated oblique views: A maps crop pixels to warped pixels.
    std::vector<cv::Matx23d> warps;
    for (double sc : spec.scales) {
      if (!(sc > 0)) throw std::invalid_argument("workpiece model: scales must be > 0");
      warps.emplace_back(sc, 0, 0, 0, sc, 0);
      for (double tilt : spec.tilts_deg) {
        const double t = std::cos(tilt * CV_PI / 180.0);
        const int n = directions_at_tilt(spec.tilt_directions, tilt);
        for (int k = 0; k < n && tilt > 0; ++k) {
          const double phi = CV_PI * k / n, c = std::cos(phi), s = std::sin(phi);
          // Compress by cos(tilt) along direction phi: R(phi) diag(t, 1) R(-phi).
          const cv::Matx22d L =
              sc * cv::Matx22d(c, -s, s, c) * cv::Matx22d(t, 0, 0, 1) * cv::Matx22d(c, s, -s, c);
          const cv::Vec2d centre(grey.cols / 2.0, grey.rows / 2.0);
          const cv::Vec2d off = sc * centre - L * centre;
          warps.emplace_back(L(0, 0), L(0, 1), off[0], L(1, 0), L(1, 1), off[1]);
        }
      }
    }
    for (const cv::Matx23d& A : warps) {
      // Fresh outputs for every warp: img/msk must never alias grey/face_mask, or one view's
      // warp would overwrite the reference for all the views after it.
      cv::Mat img, msk;
      const bool identity = A(0, 0) == 1 && A(1, 1) == 1 && A(0, 1) == 0 && A(1, 0) == 0;
      if (identity) {
        img = grey;
        msk = face_mask;
      } else {
        const cv::Size canvas(static_cast<int>(std::ceil(grey.cols * std::max(1.0, A(0, 0)))),
                              static_cast<int>(std::ceil(grey.rows * std::max(1.0, A(1, 1)))));
        const double shrink =
            std::min(1.0, std::sqrt(std::abs(A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0))));
        cv::Mat smooth;
        cv::GaussianBlur(grey, smooth, {0, 0}, 0.5 / shrink);  // anti-alias the compression
        cv::warpAffine(smooth, img, A, canvas, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
        cv::warpAffine(face_mask, msk, A, canvas, cv::INTER_NEAREST, cv::BORDER_CONSTANT);
        cv::erode(msk, msk, cv::Mat(), {-1, -1}, 2);
      }
      cv::Matx23d Ai;
      cv::invertAffineTransform(A, Ai);
      features::Features f = ex.extract(img);
      for (size_t i = 0; i < f.keypoints.size(); ++i) {
        cv::KeyPoint kp = f.keypoints[i];
        const cv::Point q(cvRound(kp.pt.x), cvRound(kp.pt.y));
        if (!cv::Rect(0, 0, msk.cols, msk.rows).contains(q) || msk.at<uint8_t>(q) == 0) continue;
        const cv::Vec2d p = Ai * cv::Vec3d(kp.pt.x, kp.pt.y, 1.0);  // back on the face
        kp.pt = cv::Point2f(static_cast<float>(p[0]), static_cast<float>(p[1]));
        // Centre offset and size in the warped view (what an oblique camera sees), see the header.
        const cv::Vec2d cw = A * cv::Vec3d(grey.cols / 2.0 - 0.5, grey.rows / 2.0 - 0.5, 1.0);
        const double a = kp.angle * CV_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
        const double vx = cw[0] - f.keypoints[i].pt.x, vy = cw[1] - f.keypoints[i].pt.y;
        const double sz = std::max(1e-3f, kp.size);
        m.centre_offsets.emplace_back(static_cast<float>((ca * vx + sa * vy) / sz),
                                      static_cast<float>((-sa * vx + ca * vy) / sz));
        const double det = std::abs(A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0));
        m.size_mm.push_back(static_cast<float>(kp.size * 1000.0 * sx / std::sqrt(det)));
        m.keypoints.push_back(kp);
        rows.push_back(f.descriptors.row(static_cast<int>(i)));
        m.object_points.emplace_back(static_cast<float>((p[0] + 0.5) * sx - spec.face_width / 2),
                                     static_cast<float>(spec.face_height / 2 - (p[1] + 0.5) * sy),
                                     static_cast<float>(spec.thickness / 2));
      }
    }
  }
  if (m.keypoints.size() < 8)
    throw std::invalid_argument(
        "workpiece model: only " + std::to_string(m.keypoints.size()) +
        " keypoints on the face (need >= 8; more texture or a larger view)");
  cv::vconcat(rows, m.descriptors);
  m.views = static_cast<int>(views.size());
  m.views_known = true;
  m.view_tilts_deg = spec.tilts_deg;
  m.view_scales = spec.scales;
  m.face_image = face_image_of(views.front());
  return m;
}

void save_model(const std::string& path, const WorkpieceModel& m) {
  cv::FileStorage fs;
  if (!fs.open(path, cv::FileStorage::WRITE))
    throw std::runtime_error("workpiece model " + path + ": cannot open for writing");
  fs << "format" << kFormat << "name" << m.name;
  fs << "detector" << features::to_string(m.detector);
  fs << "descriptor" << features::to_string(m.descriptor);
  fs << "face_width" << m.face_width << "face_height" << m.face_height << "thickness"
     << m.thickness;
  fs << "T_obj_grasp" << affine_to_mat(m.T_obj_grasp);
  cv::Mat kp(m.size(), 7, CV_32F);
  for (int i = 0; i < m.size(); ++i) {
    const cv::KeyPoint& k = m.keypoints[static_cast<size_t>(i)];
    const float r[7] = {k.pt.x,
                        k.pt.y,
                        k.size,
                        k.angle,
                        k.response,
                        static_cast<float>(k.octave),
                        static_cast<float>(k.class_id)};
    for (int j = 0; j < 7; ++j) kp.at<float>(i, j) = r[j];
  }
  fs << "keypoints" << kp << "descriptors" << m.descriptors;
  fs << "object_points" << cv::Mat(m.object_points, true).reshape(1);
  fs << "views" << m.views;
  if (m.views_known) fs << "view_tilts_deg" << m.view_tilts_deg << "view_scales" << m.view_scales;
  cv::Mat frames(m.size(), 3, CV_32F);
  for (int i = 0; i < m.size() && m.centre_offsets.size() == m.keypoints.size(); ++i) {
    frames.at<float>(i, 0) = m.centre_offsets[static_cast<size_t>(i)].x;
    frames.at<float>(i, 1) = m.centre_offsets[static_cast<size_t>(i)].y;
    frames.at<float>(i, 2) = m.size_mm[static_cast<size_t>(i)];
  }
  if (m.centre_offsets.size() == m.keypoints.size()) fs << "keypoint_frames" << frames;
  if (!m.face_image.empty()) fs << "face_image" << m.face_image;
}

WorkpieceModel load_model(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ))
      bad_file(path, "cannot open (missing or unreadable)");
  } catch (const cv::Exception&) {
    bad_file(path, "not a readable YAML/XML file");
  }
  auto node = [&](const char* key) {
    cv::FileNode n = fs[key];
    if (n.empty()) bad_file(path, std::string("missing key '") + key + "'");
    return n;
  };
  WorkpieceModel m;
  try {
    const std::string format = static_cast<std::string>(node("format"));
    if (format != kFormat) bad_file(path, "format '" + format + "', expected " + kFormat);
    m.name = static_cast<std::string>(node("name"));
    const auto det = features::parse_detector(static_cast<std::string>(node("detector")));
    const auto des = features::parse_descriptor(static_cast<std::string>(node("descriptor")));
    if (!det || !des) bad_file(path, "unknown detector or descriptor");
    m.detector = *det;
    m.descriptor = *des;
    m.face_width = static_cast<double>(node("face_width"));
    m.face_height = static_cast<double>(node("face_height"));
    m.thickness = static_cast<double>(node("thickness"));
    if (!(m.face_width > 0) || !(m.face_height > 0) || !(m.thickness >= 0))
      bad_file(path, "face_width/face_height must be > 0, thickness >= 0");
    cv::Mat G, kp, op;
    node("T_obj_grasp") >> G;
    if (G.rows != 4 || G.cols != 4) bad_file(path, "'T_obj_grasp' must be a 4x4 matrix");
    G.convertTo(G, CV_64F);
    m.T_obj_grasp = cv::Affine3d(cv::Matx44d(G));
    node("keypoints") >> kp;
    node("descriptors") >> m.descriptors;
    node("object_points") >> op;
    if (kp.cols != 7 || kp.type() != CV_32F) bad_file(path, "'keypoints' must be Nx7 float");
    if (m.descriptors.rows != kp.rows)
      bad_file(path, "'descriptors' has " + std::to_string(m.descriptors.rows) + " rows, " +
                         std::to_string(kp.rows) + " keypoints");
    if (op.rows != kp.rows || op.cols != 3) bad_file(path, "'object_points' must be Nx3");
    if (kp.rows < 8) bad_file(path, "fewer than 8 keypoints");
    const bool binary = m.descriptors.type() == CV_8U;
    const bool want_binary =
        m.descriptor != features::Descriptor::surf && m.descriptor != features::Descriptor::sift;
    if (binary != want_binary) bad_file(path, "'descriptors' type does not fit the descriptor");
    op.convertTo(op, CV_32F);
    for (int i = 0; i < kp.rows; ++i) {
      const float* r = kp.ptr<float>(i);
      cv::KeyPoint k(r[0], r[1], r[2], r[3], r[4], static_cast<int>(r[5]), static_cast<int>(r[6]));
      m.keypoints.push_back(k);
      m.object_points.emplace_back(op.at<float>(i, 0), op.at<float>(i, 1), op.at<float>(i, 2));
    }
    m.views = fs["views"].empty() ? 1 : static_cast<int>(fs["views"]);
    if (!fs["view_scales"].isNone()) {
      fs["view_tilts_deg"] >> m.view_tilts_deg;
      fs["view_scales"] >> m.view_scales;
      if (m.view_scales.empty())
        bad_file(path, "'view_scales' is empty (at least the 1 of the taught view)");
      m.views_known = true;
    }
    cv::Mat frames;
    if (!fs["keypoint_frames"].empty()) fs["keypoint_frames"] >> frames;
    if (frames.empty()) {
      derive_keypoint_frames(m);
    } else {
      if (frames.rows != kp.rows || frames.cols != 3 || frames.type() != CV_32F)
        bad_file(path, "'keypoint_frames' must be Nx3 float, one row per keypoint");
      for (int i = 0; i < frames.rows; ++i) {
        m.centre_offsets.emplace_back(frames.at<float>(i, 0), frames.at<float>(i, 1));
        m.size_mm.push_back(frames.at<float>(i, 2));
      }
    }
    if (!fs["face_image"].empty()) {
      fs["face_image"] >> m.face_image;
      if (m.face_image.type() != CV_8UC1 || m.face_image.cols < 16 || m.face_image.rows < 16)
        bad_file(path, "'face_image' must be an 8-bit grey image of at least 16x16 px");
    }
  } catch (const cv::Exception& e) {
    bad_file(path, std::string("malformed content (") + e.err + ")");
  }
  return m;
}

}  // namespace sg::locate
