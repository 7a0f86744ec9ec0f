// GeoCOM return codes: the named table of the codes the calls of this client can return.
//
// A code is one of four kinds:
//   ok       GRC_OK: the call succeeded, every value is valid
//   info     the values are valid; the instrument adds a remark (accuracy not guaranteed)
//   warning  the call did something and some values are valid (e.g. TMC_ANGLE_OK 1285:
//            the angles are valid but there is no distance)
//   error    the call failed; no value of the reply may be used
// Unknown codes are errors.
#pragma once

#include <string>

namespace sg::station {

enum class Severity { ok, info, warning, error };

struct ReturnCode {
  int code;
  const char* name;     // "GRC_IVPARAM"
  const char* meaning;  // "invalid parameter"
  Severity severity;
};

// Codes used by name in the client and the emulator.
namespace grc {
inline constexpr int kOk = 0;
inline constexpr int kUndefined = 1;
inline constexpr int kIvParam = 2;
inline constexpr int kIvResult = 3;
inline constexpr int kFatal = 4;
inline constexpr int kNotImpl = 5;
inline constexpr int kTimeOut = 6;
inline constexpr int kAbort = 8;
inline constexpr int kSysBusy = 13;
inline constexpr int kComCantDecode = 3074;
inline constexpr int kComProcUnavail = 3081;
inline constexpr int kTmcNoFullCorrection = 1283;
inline constexpr int kTmcAccuracyGuarantee = 1284;
inline constexpr int kTmcAngleOk = 1285;
inline constexpr int kTmcAngleNotFullCorr = 1288;
inline constexpr int kTmcAngleNoAccGuaranty = 1289;
inline constexpr int kTmcAngleError = 1290;
inline constexpr int kTmcDistPpm = 1291;
inline constexpr int kTmcDistError = 1292;
inline constexpr int kTmcBusy = 1293;
inline constexpr int kTmcSignalError = 1294;
inline constexpr int kMotUnready = 1792;
inline constexpr int kMotBusy = 1793;
inline constexpr int kMotNotOconst = 1794;
inline constexpr int kMotNotConfig = 1795;
inline constexpr int kMotNotPosit = 1796;
inline constexpr int kMotNotService = 1797;
inline constexpr int kMotNotBusy = 1798;
inline constexpr int kMotNotLock = 1799;
inline constexpr int kMotNotSpiral = 1800;
inline constexpr int kAutTimeout = 8704;
inline constexpr int kAutDetentError = 8705;
inline constexpr int kAutAngleError = 8706;
inline constexpr int kAutMotorError = 8707;
inline constexpr int kAutIncAcc = 8708;
inline constexpr int kAutDevError = 8709;
inline constexpr int kAutNoTarget = 8710;
inline constexpr int kAutMultipleTargets = 8711;
inline constexpr int kAutBadEnvironment = 8712;
inline constexpr int kAutDetectorError = 8713;
inline constexpr int kAutNotEnabled = 8714;
inline constexpr int kAutCalAcc = 8715;
inline constexpr int kAutAccuracy = 8716;
}  // namespace grc

// The table entry of a code, or nullptr for a code not in the table.
const ReturnCode* find_return_code(int code);

// The kind of a code (unknown codes are errors).
Severity severity_of(int code);

// True when the values of a reply with this code are valid (ok, info, warning).
inline bool values_valid(int code) {
  return severity_of(code) != Severity::error;
}

// "GRC_IVPARAM (2): invalid parameter"; "unknown return code (4711)" when not in the table.
std::string describe_return_code(int code);

// Every entry of the table, for documentation and tests. Sets *count.
const ReturnCode* return_code_table(int* count);

}  // namespace sg::station
