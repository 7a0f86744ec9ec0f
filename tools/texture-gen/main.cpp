// Writes the generated face textures of tools/assets/textures (see its README.md): a printed
// label with text and a barcode, low-contrast wood and cardboard, each deterministic from its
// seed, and with --photos the downscaled copies of OpenCV sample photos.
//
//   sg-texture-gen --out tools/assets/textures [--photos /usr/share/doc/opencv-doc/examples/data]
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr int kJpegQuality = 88;
constexpr int kLongSide = 384;

void write_jpeg(const std::string& path, const cv::Mat& img) {
  if (!cv::imwrite(path, img, {cv::IMWRITE_JPEG_QUALITY, kJpegQuality}))
    throw std::runtime_error("cannot write " + path);
  std::printf("%s (%dx%d)\n", path.c_str(), img.cols, img.rows);
}

// Smooth random field in [-1, 1]: uniform noise blurred by sx, sy px (anisotropic).
cv::Mat smooth_noise(cv::Size size, cv::RNG& rng, double sx, double sy) {
  cv::Mat n(size, CV_32F);
  rng.fill(n, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::GaussianBlur(n, n, {0, 0}, sx, sy);
  double lo, hi;
  cv::minMaxLoc(n, &lo, &hi);
  return (n - lo) * (2.0 / std::max(1e-9, hi - lo)) - 1.0;
}

// Colour image from a grey field in [-1, 1]: base BGR plus field * amplitude (grey levels).
cv::Mat tint(const cv::Mat& field, cv::Scalar base, double amplitude) {
  std::vector<cv::Mat> ch(3);
  for (int c = 0; c < 3; ++c) ch[c] = base[c] + field * amplitude * (0.6 + 0.2 * c);
  cv::Mat out;
  cv::merge(ch, out);
  out.convertTo(out, CV_8UC3);
  return out;
}

// Wood: growth rings bent by a smooth warp and around two knots, fine fibres along the grain;
// about 20 grey levels of contrast on a light brown.
cv::Mat wood(uint64_t seed) {
  cv::RNG rng(seed);
  const cv::Size size(kLongSide, 256);
  const cv::Mat warp = smooth_noise(size, rng, 40, 25);
  const cv::Mat fibres = smooth_noise(size, rng, 6, 0.7);
  cv::Mat field(size, CV_32F);
  const double period = rng.uniform(9.0, 14.0);
  const cv::Point2d knots[2] = {{rng.uniform(60.0, 160.0), rng.uniform(60.0, 200.0)},
                                {rng.uniform(220.0, 330.0), rng.uniform(60.0, 200.0)}};
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      double bend = 0;
      for (const auto& k : knots) {
        const double dx = (x - k.x) / 3.0, dy = y - k.y, r2 = dx * dx + dy * dy;
        bend += 14.0 * std::exp(-r2 / 300.0) * (dy >= 0 ? 1 : -1);
      }
      const double r = y + 18.0 * warp.at<float>(y, x) + 0.02 * x + bend;
      const double ring = std::pow(0.5 + 0.5 * std::sin(2 * CV_PI * r / period), 3.0);
      field.at<float>(y, x) = static_cast<float>(0.7 * ring + 0.3 * fibres.at<float>(y, x));
    }
  for (const auto& k : knots)
    cv::ellipse(field, k, {7, 4}, 0, 0, 360, -1.6, cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(field, field, {0, 0}, 0.7);
  return tint(field, cv::Scalar(92, 140, 182), 20);
}

// Cardboard: kraft brown, faint corrugation stripes, short fibres, darker flecks and a faded
// print (arrows, a recycling mark and a few words): the surface about 12 grey levels of
// contrast, the print about 40 below it.
cv::Mat cardboard(uint64_t seed) {
  cv::RNG rng(seed);
  const cv::Size size(kLongSide, 288);
  const cv::Mat blotch = smooth_noise(size, rng, 20, 20);
  cv::Mat field(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      field.at<float>(y, x) =
          static_cast<float>(0.5 * blotch.at<float>(y, x) + 0.25 * std::sin(2 * CV_PI * x / 7.5));
  for (int i = 0; i < 900; ++i) {
    const cv::Point a(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const double ang = rng.uniform(0.0, CV_PI), len = rng.uniform(2.0, 7.0);
    const cv::Point b(a.x + static_cast<int>(len * std::cos(ang)),
                      a.y + static_cast<int>(len * std::sin(ang)));
    cv::line(field, a, b, rng.uniform(-1.0, 1.0), 1, cv::LINE_AA);
  }
  for (int i = 0; i < 40; ++i)
    cv::circle(field, {rng.uniform(0, size.width), rng.uniform(0, size.height)}, rng.uniform(1, 3),
               -1.5, cv::FILLED, cv::LINE_AA);
  const cv::Scalar ink(-4.0);
  for (int i = 0; i < 2; ++i) {
    const int x = 40 + 60 * i;
    cv::arrowedLine(field, {x, 120}, {x, 50}, ink, 4, cv::LINE_AA, 0, 0.35);
  }
  cv::rectangle(field, {20, 140, 112, 8}, ink, cv::FILLED, cv::LINE_AA);
  cv::putText(field, "HANDLE WITH CARE", {168, 232}, cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 2,
              cv::LINE_AA);
  cv::putText(field, "14 kg  42x30", {190, 262}, cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1,
              cv::LINE_AA);
  cv::putText(field, "FRAGILE", {160, 110}, cv::FONT_HERSHEY_DUPLEX, 1.1, ink, 2, cv::LINE_AA);
  cv::circle(field, {330, 40}, 22, ink, 3, cv::LINE_AA);
  cv::putText(field, "21 PAP", {300, 82}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  cv::putText(field, "THIS SIDE UP", {20, 180}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
  cv::GaussianBlur(field, field, {0, 0}, 0.8);
  return tint(field, cv::Scalar(105, 150, 190), 12);
}

// A printed label: coloured header with the product name, text lines, a barcode-like block with
// its digits, a batch box; drawn with cv::putText.
cv::Mat label(uint64_t seed) {
  cv::RNG rng(seed);
  const cv::Size size(kLongSide, 256);
  cv::Mat img(size, CV_8UC3, cv::Scalar(238, 242, 245));
  cv::rectangle(img, {0, 0, size.width, 64}, cv::Scalar(150, 70, 20), cv::FILLED);
  const int font = cv::FONT_HERSHEY_DUPLEX, small = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, "FLEXON 40", {14, 46}, font, 1.35, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  cv::circle(img, {336, 32}, 22, cv::Scalar(40, 180, 240), cv::FILLED, cv::LINE_AA);
  cv::putText(img, "M8", {319, 41}, font, 0.75, cv::Scalar(150, 70, 20), 2, cv::LINE_AA);
  const char* lines[] = {"Hex socket cap screws DIN 912", "Steel 8.8, zinc plated",
                         "Qty 50   M8 x 40 mm", "Store dry. Made in EU"};
  for (int i = 0; i < 4; ++i)
    cv::putText(img, lines[i], {14, 90 + 22 * i}, small, 0.55, cv::Scalar(40, 40, 40), 1,
                cv::LINE_AA);
  int x = 14;
  const int top = 180, bottom = 230;
  while (x < 214) {
    const int w = rng.uniform(1, 5);
    if (rng.uniform(0, 2))
      cv::rectangle(img, {x, top, w, bottom - top}, cv::Scalar(20, 20, 20), cv::FILLED);
    x += w + rng.uniform(1, 4);
  }
  std::string digits;
  for (int i = 0; i < 13; ++i) digits += static_cast<char>('0' + rng.uniform(0, 10));
  cv::putText(img, digits, {18, 247}, small, 0.5, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::rectangle(img, {236, 176, 134, 62}, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::putText(img, "LOT 2417-B", {244, 200}, small, 0.5, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  cv::putText(img, "EXP 11/29", {244, 226}, small, 0.5, cv::Scalar(30, 30, 190), 1, cv::LINE_AA);
  return img;
}

// A photo scaled to at most kLongSide px on its long side (INTER_AREA), in colour.
cv::Mat downscaled(const std::string& path) {
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) throw std::runtime_error("cannot read photo " + path);
  const double s = std::min(1.0, static_cast<double>(kLongSide) / std::max(img.cols, img.rows));
  cv::Mat out;
  cv::resize(img, out, {}, s, s, cv::INTER_AREA);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"generated face textures (label, wood, cardboard) and downscaled sample photos"};
  std::string out, photos;
  app.add_option("--out", out, "folder to write into")->required();
  app.add_option("--photos", photos, "OpenCV's samples/data folder: also write box and graffiti");
  CLI11_PARSE(app, argc, argv);
  try {
    write_jpeg(out + "/label.jpg", label(1501));
    write_jpeg(out + "/wood.jpg", wood(1502));
    write_jpeg(out + "/cardboard.jpg", cardboard(1503));
    if (!photos.empty()) {
      write_jpeg(out + "/box.jpg", downscaled(photos + "/box.png"));
      write_jpeg(out + "/graffiti.jpg", downscaled(photos + "/graf1.png"));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sg-texture-gen: %s\n", e.what());
    return 1;
  }
  return 0;
}
