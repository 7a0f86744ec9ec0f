// `stereograsp arm` as a user types it: options of `arm` after its subcommand, as before it, and
// the units of the Cartesian options.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>

#include "emu_fixture.hpp"

namespace {

TEST(ArmCli, OptionsOfArmAreAcceptedAfterTheSubcommand) {
  sg::test::EmuRig rig;
  std::string before, after, mixed;
  ASSERT_EQ(sg::test::run_cli("arm --port " + rig.host_port + " --json status", &before), 0)
      << before;
  ASSERT_EQ(sg::test::run_cli("arm --port " + rig.host_port + " status --json", &after), 0)
      << after;
  ASSERT_EQ(sg::test::run_cli("arm status --port " + rig.host_port + " --json", &mixed), 0)
      << mixed;
  for (const std::string* out : {&before, &after, &mixed}) {
    const auto j = nlohmann::json::parse(*out);
    EXPECT_EQ(j["status"]["state"], "idle") << *out;
    EXPECT_EQ(j["status"]["q"].size(), 6u) << *out;
    EXPECT_EQ(j["controller"]["joints"], 6) << *out;
  }
  // An option that neither the subcommand nor `arm` has is still refused, by name.
  std::string bad;
  EXPECT_NE(sg::test::run_cli("arm --port " + rig.host_port + " status --jsn", &bad), 0);
  EXPECT_NE(bad.find("--jsn"), std::string::npos) << bad;
}

TEST(ArmCli, ApproachTakesMetresOrAUnitAndRefusesNonsense) {
  std::string out;
  // Refused before the port is opened: the value names the flag.
  EXPECT_EQ(sg::test::run_cli("arm --port /dev/does-not-exist move-pose 0.2 0 0.05 0 1 0 0 "
                              "--approach 5furlong",
                              &out),
            2)
      << out;
  EXPECT_NE(out.find("--approach"), std::string::npos) << out;
  EXPECT_EQ(sg::test::run_cli("arm --port /dev/does-not-exist move-pose 0.2 0 0.05 0 1 0 0 "
                              "--retreat -0.01",
                              &out),
            2)
      << out;
  EXPECT_NE(out.find("--retreat"), std::string::npos) << out;
  // Well-formed lengths get as far as the (missing) port.
  for (const char* v : {"0.05", "5cm", "50mm"}) {
    EXPECT_EQ(sg::test::run_cli(std::string("arm --port /dev/does-not-exist move-pose 0.2 0 0.05 "
                                            "0 1 0 0 --approach ") +
                                    v,
                                &out),
              5)
        << v << ": " << out;
    EXPECT_NE(out.find("/dev/does-not-exist"), std::string::npos) << out;
  }
}

}  // namespace
