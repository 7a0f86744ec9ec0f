#include "station/return_codes.hpp"

#include "station/station_error.hpp"

namespace sg::station {
namespace {

using S = Severity;

// Names and meanings as in Leica's GeoCOM reference (TPS1200/TS30/TS16 families).
constexpr ReturnCode kTable[] = {
    {0, "GRC_OK", "function successfully completed", S::ok},
    {1, "GRC_UNDEFINED", "unknown error, result unspecified", S::error},
    {2, "GRC_IVPARAM", "invalid parameter", S::error},
    {3, "GRC_IVRESULT", "invalid result", S::error},
    {4, "GRC_FATAL", "fatal error", S::error},
    {5, "GRC_NOT_IMPL", "not implemented", S::error},
    {6, "GRC_TIME_OUT", "function execution timed out, result unspecified", S::error},
    {7, "GRC_SET_INCOMPL", "parameter setup for subsystem is incomplete", S::error},
    {8, "GRC_ABORT", "function execution has been aborted", S::error},
    {9, "GRC_NOMEMORY", "fatal error, not enough memory", S::error},
    {10, "GRC_NOTINIT", "fatal error, subsystem not initialised", S::error},
    {12, "GRC_SHUT_DOWN", "subsystem is down", S::error},
    {13, "GRC_SYSBUSY", "system busy, already in use", S::error},
    {14, "GRC_HWFAILURE", "fatal error, hardware failure", S::error},
    {15, "GRC_ABORT_APPL", "execution of application has been aborted", S::error},
    {16, "GRC_LOW_POWER", "operation aborted, insufficient power supply level", S::error},
    {17, "GRC_IVVERSION", "invalid version of file", S::error},
    {18, "GRC_BATT_EMPTY", "battery empty", S::error},
    {20, "GRC_NO_EVENT", "no event pending", S::error},
    {21, "GRC_OUT_OF_TEMP", "out of temperature range", S::error},
    {22, "GRC_INSTRUMENT_TILT", "instrument tilting out of range", S::error},
    {23, "GRC_COM_SETTING", "communication error", S::error},
    {24, "GRC_NO_ACTION", "GRC_TYPE input 'do no action'", S::error},
    {25, "GRC_SLEEP_MODE", "instrument went into sleep mode", S::error},
    {26, "GRC_NOTOK", "function not successfully completed", S::error},
    {27, "GRC_NA", "not available (licence key not available)", S::error},
    {28, "GRC_OVERFLOW", "overflow error", S::error},
    {29, "GRC_STOPPED", "system or subsystem has been stopped", S::error},
    {1283, "TMC_NO_FULL_CORRECTION", "measurement without full correction", S::warning},
    {1284, "TMC_ACCURACY_GUARANTEE", "accuracy can not be guaranteed", S::info},
    {1285, "TMC_ANGLE_OK", "angles valid, no distance", S::warning},
    {1288, "TMC_ANGLE_NOT_FULL_CORR", "angles valid but not fully corrected, no distance",
     S::warning},
    {1289, "TMC_ANGLE_NO_ACC_GUARANTY", "angles valid, accuracy not guaranteed, no distance",
     S::info},
    {1290, "TMC_ANGLE_ERROR", "no angle measurement", S::error},
    {1291, "TMC_DIST_PPM", "wrong setting of PPM or MM on the EDM", S::error},
    {1292, "TMC_DIST_ERROR", "distance measurement not done (no aim, etc.)", S::error},
    {1293, "TMC_BUSY", "system is busy (no measurement done)", S::error},
    {1294, "TMC_SIGNAL_ERROR", "no signal on the EDM (only in signal mode)", S::error},
    {1792, "MOT_UNREADY", "motorisation not ready (no controller running)", S::error},
    {1793, "MOT_BUSY", "motorisation is handling another task", S::error},
    {1794, "MOT_NOT_OCONST", "motorisation is not in velocity mode (MOT_OCONST)", S::error},
    {1795, "MOT_NOT_CONFIG", "motorisation is in the wrong mode or busy", S::error},
    {1796, "MOT_NOT_POSIT", "motorisation is not in positioning mode", S::error},
    {1797, "MOT_NOT_SERVICE", "motorisation is not in service mode", S::error},
    {1798, "MOT_NOT_BUSY", "motorisation is handling no task", S::error},
    {1799, "MOT_NOT_LOCK", "motorisation is not in tracking mode", S::error},
    {1800, "MOT_NOT_SPIRAL", "motorisation is not in spiral mode", S::error},
    {3072, "GRC_COM_ERO", "initiate extended runtime operation (ERO)", S::error},
    {3073, "GRC_COM_CANT_ENCODE", "cannot encode arguments in client", S::error},
    {3074, "GRC_COM_CANT_DECODE", "cannot decode results in client", S::error},
    {3075, "GRC_COM_CANT_SEND", "hardware error while sending", S::error},
    {3076, "GRC_COM_CANT_RECV", "hardware error while receiving", S::error},
    {3077, "GRC_COM_TIMEDOUT", "request timed out", S::error},
    {3078, "GRC_COM_WRONG_FORMAT", "packet format error", S::error},
    {3079, "GRC_COM_VER_MISMATCH", "version mismatch between client and server", S::error},
    {3080, "GRC_COM_CANT_DECODE_REQ", "cannot decode arguments in server", S::error},
    {3081, "GRC_COM_PROC_UNAVAIL", "unknown RPC, procedure ID invalid", S::error},
    {3082, "GRC_COM_CANT_ENCODE_REP", "cannot encode results in server", S::error},
    {3083, "GRC_COM_SYSTEM_ERR", "unspecified generic system error", S::error},
    {3085, "GRC_COM_FAILED", "unspecified error", S::error},
    {3093, "GRC_COM_TR_ID_MISMATCH", "transaction ID mismatch", S::error},
    {8704, "AUT_TIMEOUT", "position not reached", S::error},
    {8705, "AUT_DETENT_ERROR", "positioning not possible due to mounted EDM", S::error},
    {8706, "AUT_ANGLE_ERROR", "angle measurement error", S::error},
    {8707, "AUT_MOTOR_ERROR", "motorisation error", S::error},
    {8708, "AUT_INCACC", "position not exactly reached", S::warning},
    {8709, "AUT_DEV_ERROR", "deviation measurement error", S::error},
    {8710, "AUT_NO_TARGET", "no target detected", S::error},
    {8711, "AUT_MULTIPLE_TARGETS", "multiple targets detected", S::error},
    {8712, "AUT_BAD_ENVIRONMENT", "bad environment conditions", S::error},
    {8713, "AUT_DETECTOR_ERROR", "error in target acquisition", S::error},
    {8714, "AUT_NOT_ENABLED", "target acquisition not enabled", S::error},
    {8715, "AUT_CALACC", "ATR calibration failed", S::error},
    {8716, "AUT_ACCURACY", "target position not exactly reached", S::warning},
};

}  // namespace

const ReturnCode* find_return_code(int code) {
  for (const ReturnCode& r : kTable)
    if (r.code == code) return &r;
  return nullptr;
}

Severity severity_of(int code) {
  const ReturnCode* r = find_return_code(code);
  return r ? r->severity : Severity::error;
}

std::string describe_return_code(int code) {
  const ReturnCode* r = find_return_code(code);
  if (!r) return "unknown return code (" + std::to_string(code) + ")";
  return std::string(r->name) + " (" + std::to_string(code) + "): " + r->meaning;
}

const ReturnCode* return_code_table(int* count) {
  *count = int(sizeof kTable / sizeof kTable[0]);
  return kTable;
}

ReturnCodeError::ReturnCodeError(const std::string& call, int rc)
    : StationError(call + ": " + describe_return_code(rc)), call_(call), rc_(rc) {}

}  // namespace sg::station
