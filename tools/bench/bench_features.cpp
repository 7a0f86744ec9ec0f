// Features benchmark: 640x480 grey crops of the Oxford images, single-threaded and 2 threads
// (argument = cv::setNumThreads), our SURF and SURF_FREAK next to OpenCV's ORB (1000 features),
// SIFT, AKAZE and BRISK, and 1000 x 1000 FREAK descriptor matching next to OpenCV's BFMatcher.
//   bench_features --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// SG_DATA_DIR overrides the shared data folder.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "features/extractor.hpp"
#include "features/freak.hpp"
#include "features/matching.hpp"
#include "features/surf.hpp"

namespace sf = sg::features;

namespace {

std::string data_dir() {
  const char* e = std::getenv("SG_DATA_DIR");
  return e && *e ? e : SG_DEFAULT_DATA_DIR;
}

// 640x480 crop of an Oxford image (the same crop every time).
const cv::Mat& crop(const char* rel) {
  static std::map<std::string, cv::Mat> cache;
  cv::Mat& m = cache[rel];
  if (m.empty()) {
    const cv::Mat full = cv::imread(data_dir() + "/oxford-affine/" + rel, cv::IMREAD_GRAYSCALE);
    if (full.empty()) {
      std::fprintf(stderr, "bench_features: cannot read %s/oxford-affine/%s\n", data_dir().c_str(),
                   rel);
      std::exit(1);
    }
    m = full(cv::Rect(80, 80, 640, 480)).clone();
  }
  return m;
}
const cv::Mat& graf() {
  return crop("graf/img1.png");
}

void threads(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
}

void BM_SurfDetect(benchmark::State& state) {
  threads(state);
  sf::SurfDetector det;
  std::vector<cv::KeyPoint> kps;
  for (auto _ : state) {
    det.detect(graf(), kps);
    benchmark::DoNotOptimize(kps.data());
  }
  state.counters["keypoints"] = static_cast<double>(kps.size());
}

void BM_SurfDetectDescribe(benchmark::State& state) {
  threads(state);
  sf::Extractor ex = sf::make_extractor(sf::Detector::surf, sf::Descriptor::surf);
  sf::Features f;
  for (auto _ : state) {
    f = ex.extract(graf());
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["keypoints"] = static_cast<double>(f.keypoints.size());
}

void BM_SurfUprightDetectDescribe(benchmark::State& state) {
  threads(state);
  sf::ExtractorOptions o;
  o.surf.upright = true;
  sf::Extractor ex = sf::make_extractor(sf::Detector::surf, sf::Descriptor::surf, o);
  sf::Features f;
  for (auto _ : state) {
    f = ex.extract(graf());
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["keypoints"] = static_cast<double>(f.keypoints.size());
}

void BM_SurfFreak(benchmark::State& state) {
  threads(state);
  sf::Extractor ex = sf::make_extractor(sf::Detector::surf, sf::Descriptor::freak);
  sf::Features f;
  for (auto _ : state) {
    f = ex.extract(graf());
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["keypoints"] = static_cast<double>(f.keypoints.size());
}

void opencv_peer(benchmark::State& state, const cv::Ptr<cv::Feature2D>& f2d) {
  threads(state);
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  for (auto _ : state) {
    f2d->detectAndCompute(graf(), cv::noArray(), kps, desc);
    benchmark::DoNotOptimize(desc.data);
  }
  state.counters["keypoints"] = static_cast<double>(kps.size());
}
void BM_OpenCvOrb1000(benchmark::State& s) {
  opencv_peer(s, cv::ORB::create(1000));
}
void BM_OpenCvSift(benchmark::State& s) {
  opencv_peer(s, cv::SIFT::create());
}
void BM_OpenCvAkaze(benchmark::State& s) {
  opencv_peer(s, cv::AKAZE::create());
}
void BM_OpenCvBrisk(benchmark::State& s) {
  opencv_peer(s, cv::BRISK::create());
}

// 1000 FREAK descriptors of graf img1 and of img2 (both cropped), best 1000 by response.
struct MatchSets {
  cv::Mat d1, d2;
  MatchSets() {
    sf::ExtractorOptions o;
    o.max_keypoints = 1000;
    sf::Extractor ex = sf::make_extractor(sf::Detector::surf, sf::Descriptor::freak, o);
    d1 = ex.extract(graf()).descriptors;
    d2 = ex.extract(crop("graf/img2.png")).descriptors;
  }
};
const MatchSets& match_sets() {
  static const MatchSets m;
  return m;
}

void BM_HammingKnn2_1000x1000(benchmark::State& state) {
  threads(state);
  const MatchSets& m = match_sets();
  std::vector<sf::Knn2> nn;
  for (auto _ : state) {
    sf::hamming_knn2(m.d1, m.d2, nn);
    benchmark::DoNotOptimize(nn.data());
  }
  state.counters["rows"] = m.d1.rows;
}

void BM_MatchRatioCrossCheck_1000x1000(benchmark::State& state) {
  threads(state);
  const MatchSets& m = match_sets();
  std::vector<cv::DMatch> out;
  for (auto _ : state) {
    out = sf::match_descriptors(m.d1, m.d2, cv::NORM_HAMMING);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["matches"] = static_cast<double>(out.size());
}

void BM_OpenCvBfHammingKnn2_1000x1000(benchmark::State& state) {
  threads(state);
  const MatchSets& m = match_sets();
  cv::BFMatcher bf(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> nn;
  for (auto _ : state) {
    bf.knnMatch(m.d1, m.d2, nn, 2);
    benchmark::DoNotOptimize(nn.data());
  }
}

}  // namespace

#define SG_BENCH(fn) BENCHMARK(fn)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()
SG_BENCH(BM_OpenCvOrb1000);
SG_BENCH(BM_SurfDetect);
SG_BENCH(BM_SurfDetectDescribe);
SG_BENCH(BM_SurfUprightDetectDescribe);
SG_BENCH(BM_SurfFreak);
SG_BENCH(BM_OpenCvSift);
SG_BENCH(BM_OpenCvAkaze);
SG_BENCH(BM_OpenCvBrisk);
SG_BENCH(BM_HammingKnn2_1000x1000);
SG_BENCH(BM_MatchRatioCrossCheck_1000x1000);
SG_BENCH(BM_OpenCvBfHammingKnn2_1000x1000);

BENCHMARK_MAIN();
