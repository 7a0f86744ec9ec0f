#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "calib/calibration_parameters.hpp"
#include "calib/stereo_calibration.hpp"
#include "sim/default_rig.hpp"

namespace sg::calib {
namespace {
std::string temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("sg_calib_" + name)).string();
}
void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}
}  // namespace

TEST(CalibrationYaml, RoundTrips) {
  StereoCalibration c = sim::default_rig();
  c.rms_stereo = 0.25;
  c.per_view_errors = (cv::Mat_<double>(2, 3) << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
  const std::string p = temp("roundtrip.yaml");
  save_stereo_calibration(p, c);
  const StereoCalibration d = load_stereo_calibration(p);
  EXPECT_EQ(d.image_size, c.image_size);
  for (const auto& [a, b] : {std::pair{&c.K1, &d.K1},
                             {&c.D2, &d.D2},
                             {&c.R, &d.R},
                             {&c.T, &d.T},
                             {&c.P2, &d.P2},
                             {&c.Q, &d.Q},
                             {&c.per_view_errors, &d.per_view_errors}})
    EXPECT_LT(cv::norm(*a, *b), 1e-12);
  EXPECT_DOUBLE_EQ(d.rms_stereo, 0.25);
  EXPECT_NEAR(d.baseline(), 0.06, 0.001);
  std::filesystem::remove(p);
}

TEST(CalibrationYaml, CorruptOrIncompleteFilesGiveErrorsNamingFileAndKey) {
  const std::string p = temp("bad.yaml");
  write(p, "%YAML:1.0\n---\nimage_width: 640\nimage_height: [ 480\nK1: {{{\n");
  try {
    load_stereo_calibration(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  save_stereo_calibration(p, sim::default_rig());
  {  // drop the K2 key
    std::ifstream in(p);
    std::string all((std::istreambuf_iterator<char>(in)), {}), out;
    const auto a = all.find("K2:"), b = all.find("D2:");
    out = all.substr(0, a) + all.substr(b);
    write(p, out);
  }
  try {
    load_stereo_calibration(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'K2'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_stereo_calibration(temp("does_not_exist.yaml")), std::runtime_error);
  std::filesystem::remove(p);
}

// The parameter covariance is saved and loaded; a file without it (older than the key) loads
// with none; one whose size does not fit D1 and D2 is an error naming the key.
TEST(CalibrationYaml, ParameterCovarianceRoundTripsAndIsOptional) {
  StereoCalibration c = sim::default_rig();
  const int n = parameter_count(c);
  cv::Mat S(n, n, CV_64F);
  cv::randu(S, -1, 1);
  c.parameter_covariance = S * S.t() * 1e-4;
  const std::string p = temp("covariance.yaml");
  save_stereo_calibration(p, c);
  const StereoCalibration d = load_stereo_calibration(p);
  ASSERT_EQ(d.parameter_covariance.rows, n);
  EXPECT_LT(cv::norm(d.parameter_covariance, c.parameter_covariance), 1e-15);

  save_stereo_calibration(p, sim::default_rig());
  {
    std::ifstream in(p);
    const std::string all((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(all.find("parameter_covariance"), std::string::npos);
  }
  const StereoCalibration old = load_stereo_calibration(p);
  EXPECT_TRUE(old.parameter_covariance.empty());
  EXPECT_NEAR(old.baseline(), 0.06, 0.001);

  c.parameter_covariance = cv::Mat::eye(n - 1, n - 1, CV_64F);
  save_stereo_calibration(p, c);
  try {
    load_stereo_calibration(p);
    FAIL() << "a covariance of the wrong size was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'parameter_covariance'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  std::filesystem::remove(p);
}

}  // namespace sg::calib
