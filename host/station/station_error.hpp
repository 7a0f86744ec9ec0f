// Errors of the total-station link. Every message is one line naming the call and the cause.
//
//   StationError      the line: no port, port vanished, no reply in time, malformed reply
//   ParameterError    a value refused before it was sent (out of range, not finite)
//   ReturnCodeError   the instrument answered with an error code:
//                     "AUT_MakePositioning: GRC_IVPARAM (2): invalid parameter"
#pragma once

#include <stdexcept>
#include <string>

namespace sg::station {

class StationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ParameterError : public StationError {
 public:
  using StationError::StationError;
};

class ReturnCodeError : public StationError {
 public:
  ReturnCodeError(const std::string& call, int rc);
  const std::string& call() const { return call_; }
  int code() const { return rc_; }

 private:
  std::string call_;
  int rc_;
};

}  // namespace sg::station
