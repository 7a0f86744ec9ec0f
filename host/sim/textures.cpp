#include "sim/textures.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace sg::sim {

namespace fs = std::filesystem;

std::string default_texture_dir() {
  const char* e = std::getenv("SG_TEXTURE_DIR");
  if (e && *e) return e;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path dir = exe.parent_path().parent_path() / "share/stereograsp/textures";
  if (!ec && fs::is_directory(dir)) return dir.string();
  throw std::runtime_error("textures: no folder " + dir.string() +
                           " (install share/stereograsp/textures with the program, or set "
                           "SG_TEXTURE_DIR)");
}

TextureSet::TextureSet(const std::string& folder) {
  dir_ = folder.empty() ? default_texture_dir() : folder;
  const std::string& dir = dir_;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const auto ext = entry.path().extension().string();
    if (ext != ".jpg" && ext != ".png") continue;
    cv::Mat img = cv::imread(entry.path().string(), cv::IMREAD_COLOR);
    if (img.empty()) continue;
    Mip m;
    cv::Mat f;
    img.convertTo(f, CV_32FC3, 1.0 / 255.0);
    m.levels.push_back(f);
    while (m.levels.back().cols > 8 && m.levels.back().rows > 8) {
      cv::Mat d;
      cv::pyrDown(m.levels.back(), d);
      m.levels.push_back(d);
    }
    tex_[entry.path().stem().string()] = std::move(m);
  }
  if (tex_.empty()) throw std::runtime_error("textures: no readable image in " + dir);
}

std::vector<std::string> TextureSet::names() const {
  std::vector<std::string> n;
  for (const auto& [k, v] : tex_) n.push_back(k);
  return n;
}

const TextureSet::Mip& TextureSet::get(const std::string& name) const {
  auto it = tex_.find(name);
  if (it == tex_.end()) {
    std::string known;
    for (const auto& [k, v] : tex_) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("texture '" + name + "' is not in " + dir_ + " (" + known + ")");
  }
  return it->second;
}

void TextureSet::require(const std::string& name) const {
  (void)get(name);
}

namespace {
cv::Vec3f bilinear(const cv::Mat& img, double u, double v) {
  const int w = img.cols, h = img.rows;
  u -= 0.5;
  v -= 0.5;
  const double fu = std::floor(u), fv = std::floor(v);
  const float a = static_cast<float>(u - fu), b = static_cast<float>(v - fv);
  auto wrap = [](long i, int n) { return static_cast<int>(((i % n) + n) % n); };
  const int x0 = wrap(static_cast<long>(fu), w), x1 = wrap(static_cast<long>(fu) + 1, w);
  const int y0 = wrap(static_cast<long>(fv), h), y1 = wrap(static_cast<long>(fv) + 1, h);
  const auto* r0 = img.ptr<cv::Vec3f>(y0);
  const auto* r1 = img.ptr<cv::Vec3f>(y1);
  return (r0[x0] * (1 - a) + r0[x1] * a) * (1 - b) + (r1[x0] * (1 - a) + r1[x1] * a) * b;
}
}  // namespace

cv::Vec3f TextureSet::sample(const std::string& name, double u, double v,
                             double texels_per_px) const {
  const Mip& m = get(name);
  const double lod = std::clamp(std::log2(std::max(1.0, texels_per_px)), 0.0,
                                static_cast<double>(m.levels.size() - 1));
  const int l0 = static_cast<int>(std::floor(lod));
  const int l1 = std::min(l0 + 1, static_cast<int>(m.levels.size()) - 1);
  const float t = static_cast<float>(lod - l0);
  // cv::pyrDown centres texel j of the next level on texel 2j of this one, so level l's
  // coordinate is u / 2^l + (1 - 2^-l) / 2, not u / 2^l (that shifted coarse levels by up to a
  // texel and a half towards +u, +v: a far part's texture sat off its geometry).
  const double s0 = std::ldexp(1.0, -l0), s1 = std::ldexp(1.0, -l1);
  const double o0 = 0.5 * (1 - s0), o1 = 0.5 * (1 - s1);
  cv::Vec3f c = bilinear(m.levels[static_cast<size_t>(l0)], u * s0 + o0, v * s0 + o0);
  if (t > 0 && l1 != l0)
    c = c * (1 - t) + bilinear(m.levels[static_cast<size_t>(l1)], u * s1 + o1, v * s1 + o1) * t;
  return c;
}

}  // namespace sg::sim
