// The fk / ik / plan subcommands of the stereograsp binary, through the real executable.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_data.hpp"

namespace {

struct Result {
  int status = -1;
  std::string out;
};

Result run(const std::string& args) {
  const std::string cmd = sg::test::bin_path("stereograsp").string() + " " + args + " 2>&1";
  Result r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string arm(const char* name) {
  return sg::test::source_path(std::string("firmware/arms/") + name + ".yaml").string();
}

TEST(KinematicsCli, FkMatchesThePuma560Literature) {
  // Corke, RVC: p560.fkine(qz) = translation (0.4521, -0.15005, 0.4318), R = identity.
  const Result r = run("fk --arm " + arm("puma560") + " --joints 0 0 0 0 0 0 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["position"][0].get<double>(), 0.4521, 1e-6);
  EXPECT_NEAR(j["position"][1].get<double>(), -0.15005, 1e-6);
  EXPECT_NEAR(j["position"][2].get<double>(), 0.4318, 1e-6);
  EXPECT_NEAR(j["quaternion"][0].get<double>(), 1.0, 1e-9);
  for (int i = 1; i < 4; ++i) EXPECT_NEAR(j["quaternion"][i].get<double>(), 0.0, 1e-9);
}

TEST(KinematicsCli, IkReturnsEveryBranchAndTheSeedsBranch) {
  const std::string q = "0.3 0.9 -1.2 0.4 0.8 0.2";
  const Result f = run("fk --arm " + arm("puma560") + " --joints " + q + " --json");
  ASSERT_EQ(f.status, 0) << f.out;
  const auto fj = nlohmann::json::parse(f.out);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g",
                fj["position"][0].get<double>(), fj["position"][1].get<double>(),
                fj["position"][2].get<double>(), fj["quaternion"][0].get<double>(),
                fj["quaternion"][1].get<double>(), fj["quaternion"][2].get<double>(),
                fj["quaternion"][3].get<double>());
  const Result r =
      run("ik --arm " + arm("puma560") + " --pose " + buf + " --seed " + q + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["solutions"].size(), 8u);
  const int best = j["best"].get<int>();
  const double want[6] = {0.3, 0.9, -1.2, 0.4, 0.8, 0.2};
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(j["solutions"][best]["q"][i].get<double>(), want[i], 1e-9);
  EXPECT_TRUE(j["solutions"][best]["in_limits"].get<bool>());
}

TEST(KinematicsCli, IkRefusesWithAReason) {
  const Result r = run("ik --arm " + arm("desktop6") + " --pose 1.0 0 0.1 1 0 0 0 --json");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("out of reach"), std::string::npos) << r.out;
  const Result q = run("ik --arm " + arm("desktop6") + " --pose 0.2 0 0.1 2 0 0 0");
  EXPECT_NE(q.status, 0);
  EXPECT_NE(q.out.find("quaternion"), std::string::npos) << q.out;
  const Result m = run("fk --arm /nonexistent/arm.yaml --joints 0 0 0 0 0 0");
  EXPECT_EQ(m.status, 2);
  EXPECT_NE(m.out.find("/nonexistent/arm.yaml"), std::string::npos) << m.out;
}

TEST(KinematicsCli, PlanDurationAndSamples) {
  const std::filesystem::path csv =
      std::filesystem::temp_directory_path() / ("sg_plan_" + std::to_string(::getpid()) + ".csv");
  const Result r =
      run("plan --arm " + arm("desktop6") + " --from 0 0 0 0 0 0 --to 1 -0.5 0.5 0 0.3 2 --csv " +
          csv.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const double d = j["duration"].get<double>();
  // Joint 6 (2 rad at 3 rad/s, 12 rad/s^2, 120 rad/s^3) sets the pace.
  EXPECT_NEAR(d, 2.0 / 3.0 + 3.0 / 12.0 + 12.0 / 120.0, 1e-6);
  std::ifstream f(csv);
  std::string line, last;
  int rows = 0;
  std::getline(f, line);
  EXPECT_EQ(line.substr(0, 8), "t,q1,q2,");
  while (std::getline(f, line)) {
    last = line;
    ++rows;
  }
  std::filesystem::remove(csv);
  EXPECT_EQ(rows, j["samples"].get<int>());
  EXPECT_NE(last.find(",1,-0.5,0.5,0,0.3,2,"), std::string::npos) << last;
  const Result bad = run("plan --arm " + arm("desktop6") + " --from 0 0 0 0 0 0 --to 9 0 0 0 0 0");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("--to: joint 1"), std::string::npos) << bad.out;
}

}  // namespace
