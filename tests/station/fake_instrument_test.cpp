// The client against a scripted instrument on a pseudo-terminal made here: silence (timeout),
// garbage and partial lines, replies with wrong transaction ids, stale replies, malformed
// values, a vanished port, and values refused before they are sent (nothing on the line).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "station/geocom_request.hpp"
#include "station/line_splitter.hpp"
#include "station/station_error.hpp"
#include "station/total_station.hpp"
#include "station_emu_fixture.hpp"

namespace {

using namespace sg::station;
using namespace std::chrono_literals;

// A pty whose master end answers each request line with what `script` returns (may be empty).
class FakeInstrument {
 public:
  using Script = std::function<std::string(const Request&)>;
  explicit FakeInstrument(Script script) : script_(std::move(script)) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0)
      throw std::runtime_error("no pty");
    path_ = ptsname(master_);
    keep_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    termios t{};
    tcgetattr(keep_, &t);
    cfmakeraw(&t);
    tcsetattr(keep_, TCSANOW, &t);
    thread_ = std::thread([this] { run(); });
  }
  ~FakeInstrument() {
    stop_ = true;
    thread_.join();
    if (master_ >= 0) ::close(master_);
    ::close(keep_);
  }
  const std::string& path() const { return path_; }
  size_t bytes_received() const { return received_; }
  void write(const std::string& s) {
    [[maybe_unused]] auto n = ::write(master_, s.data(), s.size());
  }
  void hang_up_on_next_request() { hang_up_ = true; }

 private:
  void run() {
    LineSplitter lines;
    uint8_t buf[256];
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (master_ < 0 || ::poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) continue;
      received_ += size_t(n);
      for (const Line& l : lines.push(buf, size_t(n))) {
        const auto rq = parse_request(l.text);
        if (!rq) continue;
        if (hang_up_) {
          ::close(master_);
          ::close(keep_);
          keep_ = ::open("/dev/null", O_RDONLY);
          master_ = -1;
          break;
        }
        write(script_(*rq));
      }
    }
  }
  Script script_;
  int master_ = -1, keep_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false}, hang_up_{false};
  std::atomic<size_t> received_{0};
};

std::string id(const Request& r) {
  return std::to_string(r.trid.value_or(0));
}

TEST(FakeInstrument, SilentInstrumentTimesOutWithAClearMessage) {
  FakeInstrument fake([](const Request&) { return std::string(); });
  sg::test::LogCapture log;
  TotalStation ts(fake.path(), log.options(0.3));
  const auto t0 = std::chrono::steady_clock::now();
  try {
    ts.null_proc();
    FAIL() << "no reply must throw";
  } catch (const StationError& e) {
    EXPECT_NE(
        std::string(e.what()).find("COM_NullProc: no reply from " + fake.path() + " within 300 ms"),
        std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s) << "never hangs";
}

TEST(FakeInstrument, ShortReplyWithTheRightIdIsMalformedNotSkipped) {
  FakeInstrument fake([](const Request& r) {
    const int wrong = r.trid.value_or(0) % 7 + 1;
    return "line noise\r\n" + std::string("%R1P,0,") + std::to_string(wrong) + ":0,9.0,9.0\r\n" +
           "%R1P,0," + id(r) + ":0,1.0\r\n(short reply above, next: cut)" + "\x01\x7f%R1P,0," +
           id(r) + ":0,1.2500000000,1.5000000000\r\n";
  });
  sg::test::LogCapture log;
  TotalStation ts(fake.path(), log.options());
  // The short reply with the right id is a malformed reply: refused with a message.
  EXPECT_THROW(ts.get_angle5(), StationError);
}

TEST(FakeInstrument, RightReplyAfterNoiseAndAWrongId) {
  FakeInstrument fake([](const Request& r) {
    const int wrong = r.trid.value_or(0) % 7 + 1;
    return "line noise\r\n%R1P,0," + std::to_string(wrong) + ":0,9.0,9.0\r\n%R1P,0,1:x\r\n" +
           "\x01\x7f%R1P,0," + id(r) + ":0,1.2500000000,1.5000000000\r\n";
  });
  sg::test::LogCapture log;
  TotalStation ts(fake.path(), log.options());
  const auto a = ts.get_angle5();
  EXPECT_DOUBLE_EQ(a.value.hz, 1.25);
  EXPECT_DOUBLE_EQ(a.value.v, 1.5);
  EXPECT_GE(ts.client().discarded(), 4u);  // noise, wrong id, bad reply, prefix garbage
  bool logged_id = false;
  for (const std::string& l : *log.lines)
    logged_id = logged_id || l.find("waits for transaction id") != std::string::npos;
  EXPECT_TRUE(logged_id);
}

TEST(FakeInstrument, StaleReplyBeforeTheRequestIsNotTheAnswer) {
  FakeInstrument fake([](const Request& r) {
    return "%R1P,0," + id(r) + (r.rpc == 0 ? ":0\r\n" : ":0,\"REAL\"\r\n");
  });
  sg::test::LogCapture log;
  TotalStation ts(fake.path(), log.options());
  ts.null_proc();  // id 1
  // A late reply carrying the id the next call will use, and an unfinished line.
  fake.write("%R1P,0,2:0,\"STALE\"\r\n%R1P,0,2:0,\"HALF");
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(ts.instrument_name().value, "REAL");
  EXPECT_EQ(ts.client().discarded(), 2u);
}

TEST(FakeInstrument, MalformedValuesAreRefusedNamingTheCall) {
  FakeInstrument fake([](const Request& r) {
    if (r.rpc == 5003) return "%R1P,0," + id(r) + ":0,12.5\r\n";  // serial not an integer
    if (r.rpc == 5004) return "%R1P,0," + id(r) + ":0,TS16\r\n";  // name not quoted
    return "%R1P,0," + id(r) + ":0,1.0,2.0,3.0\r\n";              // too many values
  });
  TotalStation ts(fake.path());
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const StationError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([&] { ts.instrument_no(); }).find("CSV_GetInstrumentNo: malformed reply"),
            std::string::npos);
  EXPECT_NE(message([&] { ts.instrument_name(); }).find("quoted string"), std::string::npos);
  EXPECT_NE(message([&] { ts.get_angle5(); }).find("expected 2 values"), std::string::npos);
}

TEST(FakeInstrument, OutOfRangeValuesAreRefusedBeforeSending) {
  FakeInstrument fake([](const Request& r) { return "%R1P,0," + id(r) + ":0\r\n"; });
  TotalStation ts(fake.path());
  EXPECT_THROW(ts.set_velocity(0.80, 0.0), ParameterError);
  EXPECT_THROW(ts.set_velocity(0.0, -0.791), ParameterError);
  EXPECT_THROW(ts.set_velocity(NAN, 0.0), ParameterError);
  EXPECT_THROW(ts.make_positioning(-0.1, 1.0), ParameterError);
  EXPECT_THROW(ts.make_positioning(1.0, 6.3), ParameterError);
  EXPECT_THROW(ts.make_positioning(INFINITY, 1.0), ParameterError);
  try {
    ts.set_velocity(1.0, 0.0);
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(),
                 "MOT_SetVelocity: Hz speed 1 rad/s outside [-0.79, 0.79] rad/s, not sent");
  }
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(fake.bytes_received(), 0u) << "nothing may reach the line";
  EXPECT_EQ(ts.set_velocity(0.79, -0.79), 0);  // the limits themselves are allowed
  std::this_thread::sleep_for(50ms);
  EXPECT_GT(fake.bytes_received(), 0u);
}

TEST(FakeInstrument, MissingAndVanishedPort) {
  try {
    TotalStation ts("/dev/sg-no-such-port");
    FAIL();
  } catch (const StationError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/sg-no-such-port: no such device"),
              std::string::npos);
  }
  FakeInstrument fake([](const Request& r) { return "%R1P,0," + id(r) + ":0\r\n"; });
  TotalStation ts(fake.path());
  ts.null_proc();
  fake.hang_up_on_next_request();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(ts.null_proc(), StationError);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
}

}  // namespace
