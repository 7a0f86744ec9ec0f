// `stereograsp features`: detect, describe, match and fit a model between two images; with a
// ground-truth homography, also the repeatability and the correct-match ratio.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "features/evaluation.hpp"
#include "features/extractor.hpp"
#include "features/matching.hpp"
#include "features/robust_model.hpp"

namespace {

namespace sf = sg::features;

struct FeaturesArgs {
  std::string detector = "surf", descriptor = "freak", model = "homography";
  std::string image1, image2, homography, draw;
  int max_keypoints = 0;
  double threshold_px = 3.0;
  float ratio = 0.8f;
  bool json = false;
};

double ms_since(int64_t t0) {
  return 1000.0 * static_cast<double>(cv::getTickCount() - t0) / cv::getTickFrequency();
}

cv::Mat load(const std::string& path, int min_side, const char* detector) {
  if (!std::filesystem::exists(path)) throw sg::cli::Failure("image not found: " + path, 2);
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw sg::cli::Failure("empty or unreadable image: " + path, 2);
  if (img.cols < min_side || img.rows < min_side)
    throw sg::cli::Failure("image " + path + " is " + std::to_string(img.cols) + "x" +
                               std::to_string(img.rows) + ", smaller than the " +
                               std::to_string(min_side) + " px the " + detector + " detector needs",
                           2);
  return img;
}

void run(const FeaturesArgs& a) {
  const auto det = sf::parse_detector(a.detector);
  const auto desc = sf::parse_descriptor(a.descriptor);
  if (!det) throw sg::cli::Failure("unknown detector '" + a.detector + "'", 2);
  if (!desc) throw sg::cli::Failure("unknown descriptor '" + a.descriptor + "'", 2);
  if (a.max_keypoints < 0) throw sg::cli::Failure("--max-keypoints must be >= 0", 2);
  const sf::Model model = a.model == "affine" ? sf::Model::affine : sf::Model::homography;

  std::optional<cv::Matx33d> H;
  if (!a.homography.empty()) {
    try {
      H = sf::read_homography(a.homography);
    } catch (const std::exception& e) {
      throw sg::cli::Failure(e.what(), 2);
    }
  }
  sf::ExtractorOptions opt;
  opt.max_keypoints = a.max_keypoints;
  const int min_side = *det == sf::Detector::surf ? sf::surf_min_image_side(opt.surf) : 16;
  const cv::Mat img1 = load(a.image1, min_side, a.detector.c_str());
  const cv::Mat img2 = load(a.image2, min_side, a.detector.c_str());

  std::optional<sf::Extractor> ex;
  try {
    ex.emplace(sf::make_extractor(*det, *desc, opt));
  } catch (const std::invalid_argument& e) {
    throw sg::cli::Failure(e.what(), 2);
  }
  double t_detect = 0, t_describe = 0;
  auto extract = [&](const cv::Mat& img, std::vector<cv::KeyPoint>& detected) {
    int64_t t0 = cv::getTickCount();
    std::vector<cv::KeyPoint> kps = ex->detect(img);
    t_detect += ms_since(t0);
    detected = kps;
    t0 = cv::getTickCount();
    sf::Features f;
    f.descriptors = ex->describe(kps);
    f.keypoints = std::move(kps);
    t_describe += ms_since(t0);
    return f;
  };
  std::vector<cv::KeyPoint> det1, det2;
  sf::Features f1, f2;
  try {
    f1 = extract(img1, det1);
    f2 = extract(img2, det2);
  } catch (const std::exception& e) {
    throw sg::cli::Failure(e.what(), 1);
  }

  int64_t t0 = cv::getTickCount();
  sf::MatchOptions mo;
  mo.ratio = a.ratio;
  const std::vector<cv::DMatch> matches =
      sf::match_descriptors(f1.descriptors, f2.descriptors, ex->norm(), mo);
  const double t_match = ms_since(t0);

  t0 = cv::getTickCount();
  std::vector<cv::Point2f> p1, p2;
  for (const cv::DMatch& m : matches) {
    p1.push_back(f1.keypoints[m.queryIdx].pt);
    p2.push_back(f2.keypoints[m.trainIdx].pt);
  }
  sf::RobustOptions ro;
  ro.threshold_px = a.threshold_px;
  const sf::ModelFit fit = sf::fit_model(p1, p2, model, ro);
  const double t_estimate = ms_since(t0);

  nlohmann::json j;
  j["detector"] = a.detector;
  j["descriptor"] = a.descriptor;
  j["keypoints"] = {f1.keypoints.size(), f2.keypoints.size()};
  j["tentative_matches"] = matches.size();
  j["inliers"] = fit.ok ? fit.inliers : 0;
  j["model_found"] = fit.ok;
  if (H) {
    const sf::Repeatability r = sf::repeatability(det1, det2, *H, img1.size(), img2.size());
    j["repeatability"] = r.repeatability;
    j["repeatability_criterion"] = "2.5 px and size within 1.5x after the local scale of H";
    j["correspondences"] = r.correspondences;
    const std::vector<unsigned char> mask(fit.inlier.begin(), fit.inlier.end());
    const int correct =
        fit.ok ? sf::count_correct_matches(f1.keypoints, f2.keypoints, matches, *H, 3.0, &mask) : 0;
    j["correct_matches"] = correct;
    j["correct_ratio"] =
        fit.ok && fit.inliers > 0 ? static_cast<double>(correct) / fit.inliers : 0.0;
    j["tentative_correct"] =
        sf::count_correct_matches(f1.keypoints, f2.keypoints, matches, *H, 3.0);
  } else {
    j["repeatability"] = nullptr;
    j["correct_matches"] = nullptr;
    j["correct_ratio"] = nullptr;
  }
  j["timings_ms"] = {{"detect", t_detect},
                     {"describe", t_describe},
                     {"match", t_match},
                     {"estimate", t_estimate},
                     {"total", t_detect + t_describe + t_match + t_estimate}};

  if (!a.draw.empty()) {
    const cv::Mat c1 = cv::imread(a.image1), c2 = cv::imread(a.image2);
    const std::vector<unsigned char> mask(fit.inlier.begin(), fit.inlier.end());
    const cv::Mat panels = sf::draw_match_panels(c1, f1.keypoints, c2, f2.keypoints, matches, mask);
    bool ok = false;
    try {
      ok = cv::imwrite(a.draw, panels);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw sg::cli::Failure("cannot write drawing " + a.draw, 1);
  }

  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s + %s: keypoints %zu / %zu, tentative matches %zu, inliers %d\n",
              a.detector.c_str(), a.descriptor.c_str(), f1.keypoints.size(), f2.keypoints.size(),
              matches.size(), fit.ok ? fit.inliers : 0);
  if (H)
    std::printf("repeatability %.3f, correct matches %d (ratio %.3f)\n",
                j["repeatability"].get<double>(), j["correct_matches"].get<int>(),
                j["correct_ratio"].get<double>());
  std::printf("timings ms: detect %.2f, describe %.2f, match %.2f, estimate %.2f\n", t_detect,
              t_describe, t_match, t_estimate);
}

void add_features(CLI::App& app) {
  auto args = std::make_shared<FeaturesArgs>();
  auto* c = app.add_subcommand(
      "features", "Detect, describe and match features between two images (SURF_FREAK and peers)");
  c->group("Vision");
  c->add_option("--detector", args->detector, "surf|sift|orb|brisk|akaze")
      ->check(CLI::IsMember({"surf", "sift", "orb", "brisk", "akaze"}));
  c->add_option("--descriptor", args->descriptor, "freak|surf|sift|orb|brisk|akaze")
      ->check(CLI::IsMember({"freak", "surf", "sift", "orb", "brisk", "akaze"}));
  c->add_option("--max-keypoints", args->max_keypoints, "keypoint budget per image (0: none)");
  c->add_option("IMG1", args->image1, "first image")->required();
  c->add_option("IMG2", args->image2, "second image")->required();
  c->add_option("--homography", args->homography,
                "ground-truth homography IMG1->IMG2, 3x3 text (Oxford H1toNp)");
  c->add_option("-o,--draw", args->draw, "write the matches before/after filtering to this image");
  c->add_option("--model", args->model, "homography|affine")
      ->check(CLI::IsMember({"homography", "affine"}));
  c->add_option("--inlier-px", args->threshold_px, "MSAC inlier threshold in pixels");
  c->add_option("--ratio", args->ratio, "Lowe ratio test (1: off)");
  c->add_flag("--json", args->json, "print the result as JSON");
  c->callback([args] { run(*args); });
}

}  // namespace

SG_CLI_COMMAND(features, add_features);
