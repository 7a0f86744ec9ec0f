// The named return-code table: the codes the issue names, their kinds, and the one-line text.
#include <gtest/gtest.h>

#include <set>

#include "station/return_codes.hpp"
#include "station/station_error.hpp"

namespace {

using namespace sg::station;

TEST(ReturnCodes, NamesTheCodesTheCallsReturn) {
  const std::pair<int, const char*> expected[] = {
      {0, "GRC_OK"},
      {1, "GRC_UNDEFINED"},
      {2, "GRC_IVPARAM"},
      {3, "GRC_IVRESULT"},
      {4, "GRC_FATAL"},
      {5, "GRC_NOT_IMPL"},
      {6, "GRC_TIME_OUT"},
      {1285, "TMC_ANGLE_OK"},
      {1284, "TMC_ACCURACY_GUARANTEE"},
      {1292, "TMC_DIST_ERROR"},
      {8704, "AUT_TIMEOUT"},
      {8707, "AUT_MOTOR_ERROR"},
      {1794, "MOT_NOT_OCONST"},
      {1792, "MOT_UNREADY"},
      {3081, "GRC_COM_PROC_UNAVAIL"},
  };
  for (const auto& [code, name] : expected) {
    const ReturnCode* r = find_return_code(code);
    ASSERT_NE(r, nullptr) << code;
    EXPECT_STREQ(r->name, name);
  }
  EXPECT_EQ(find_return_code(4711), nullptr);
}

TEST(ReturnCodes, WarningsKeepValuesErrorsDoNot) {
  EXPECT_EQ(severity_of(0), Severity::ok);
  EXPECT_EQ(severity_of(grc::kTmcAngleOk), Severity::warning);
  EXPECT_EQ(severity_of(grc::kTmcAccuracyGuarantee), Severity::info);
  EXPECT_EQ(severity_of(grc::kTmcNoFullCorrection), Severity::warning);
  EXPECT_EQ(severity_of(grc::kIvParam), Severity::error);
  EXPECT_EQ(severity_of(grc::kAutTimeout), Severity::error);
  EXPECT_EQ(severity_of(4711), Severity::error);  // unknown: an error
  EXPECT_TRUE(values_valid(grc::kTmcAngleOk));
  EXPECT_FALSE(values_valid(grc::kTmcDistError));
  EXPECT_FALSE(values_valid(grc::kAutMotorError));
}

TEST(ReturnCodes, OneLineTextNamesCallCodeAndMeaning) {
  EXPECT_EQ(describe_return_code(2), "GRC_IVPARAM (2): invalid parameter");
  EXPECT_EQ(describe_return_code(4711), "unknown return code (4711)");
  const ReturnCodeError e("AUT_MakePositioning", 2);
  EXPECT_STREQ(e.what(), "AUT_MakePositioning: GRC_IVPARAM (2): invalid parameter");
  EXPECT_EQ(e.code(), 2);
}

TEST(ReturnCodes, TableHasUniqueCodesAndNames) {
  int n = 0;
  const ReturnCode* t = return_code_table(&n);
  ASSERT_GT(n, 40);
  std::set<int> codes;
  std::set<std::string> names;
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE(codes.insert(t[i].code).second) << t[i].code;
    EXPECT_TRUE(names.insert(t[i].name).second) << t[i].name;
    EXPECT_GT(std::string(t[i].meaning).size(), 5u);
    EXPECT_EQ(t[i].severity == Severity::ok, t[i].code == 0);
  }
}

}  // namespace
