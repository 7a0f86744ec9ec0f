// Randomised fuzzing (bounded in time; SG_FUZZ_SECONDS, default 4 here) of the GeoCOM reply and
// request parsers, the field parsers and the line splitter: random bytes, and valid lines
// mutated by bit flips, byte changes, truncations and insertions. Run under ASan/UBSan in CI.
// Invariants: nothing crashes; whatever parses re-formats to a line that parses to the same
// thing; every number accepted is finite; no line exceeds the splitter's limit.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "station/geocom_fields.hpp"
#include "station/geocom_reply.hpp"
#include "station/geocom_request.hpp"
#include "station/line_splitter.hpp"

namespace {

using namespace sg::station;

double budget_s() {
  const char* e = std::getenv("SG_FUZZ_SECONDS");
  return e ? std::atof(e) : 4.0;
}

std::string mutate(std::string s, std::mt19937& rng) {
  const char alphabet[] = "%R1PQ,:0123456789.-+eE\"\r\n x";
  switch (rng() % 6) {
    case 0:
      if (!s.empty()) s[rng() % s.size()] ^= char(1u << (rng() % 8));
      break;
    case 1:
      if (!s.empty()) s[rng() % s.size()] = alphabet[rng() % (sizeof alphabet - 1)];
      break;
    case 2:
      if (s.size() > 2) s.resize(rng() % s.size());
      break;
    case 3: {
      const size_t at = s.empty() ? 0 : rng() % s.size();
      std::string g(rng() % 8, ' ');
      for (auto& c : g) c = alphabet[rng() % (sizeof alphabet - 1)];
      s.insert(at, g);
      break;
    }
    case 4:
      if (!s.empty()) s.erase(rng() % s.size(), 1 + rng() % 3);
      break;
    default:
      break;
  }
  return s;
}

std::string valid_reply(std::mt19937& rng) {
  Reply r;
  r.com_rc = rng() % 10 == 0 ? 3077 : 0;
  r.trid = int(rng() % 8);
  const int codes[] = {0, 2, 1285, 8704, 1794};
  r.rc = codes[rng() % 5];
  const int n = int(rng() % 10);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int i = 0; i < n; ++i) {
    switch (rng() % 3) {
      case 0:
        r.values.push_back(format_double_field(u(rng)));
        break;
      case 1:
        r.values.push_back(format_integer_field(int64_t(rng()) - 2000000000LL));
        break;
      default:
        r.values.push_back(format_string_field("TS" + std::to_string(rng() % 100)));
    }
  }
  std::string s = format_reply(r);
  return s.substr(0, s.size() - 2);
}

void check_reply(const std::string& line, uint64_t& accepted) {
  const auto r = parse_reply(line);
  if (!r) return;
  ++accepted;
  std::string again = format_reply(*r);
  again.resize(again.size() - 2);
  const auto r2 = parse_reply(again);
  ASSERT_TRUE(r2) << again;
  ASSERT_EQ(r2->rc, r->rc);
  ASSERT_EQ(r2->trid, r->trid);
  ASSERT_EQ(r2->values, r->values);
  for (size_t i = 0; i < r->values.size(); ++i) {
    if (const auto d = reply_double(*r, i)) {
      ASSERT_TRUE(std::isfinite(*d)) << r->values[i];
    }
    reply_integer(*r, i);
    if (const auto s = reply_string(*r, i)) {
      ASSERT_EQ(s->find('"'), std::string::npos);
    }
  }
}

TEST(FuzzReplyParser, RandomAndMutatedLines) {
  std::mt19937 rng(2024);
  const auto t_end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(budget_s() * 0.7);
  uint64_t inputs = 0, accepted = 0;
  while (std::chrono::steady_clock::now() < t_end) {
    for (int i = 0; i < 500; ++i, ++inputs) {
      std::string in;
      if (rng() % 4 == 0) {
        in.resize(rng() % 120);
        for (auto& c : in) c = char(rng());
      } else {
        in = valid_reply(rng);
        for (int k = int(rng() % 3); k > 0; --k) in = mutate(in, rng);
      }
      check_reply(in, accepted);
      if (HasFatalFailure()) return;
      const auto rq = parse_request(in);
      if (rq) {
        std::string again = format_request(*rq);
        ASSERT_TRUE(parse_request(again.substr(1, again.size() - 3))) << again;
      }
      parse_integer_field(in);
      parse_double_field(in);
      parse_string_field(in);
    }
  }
  EXPECT_GT(inputs, 1000u);
  EXPECT_GT(accepted, inputs / 10) << "the unmutated share must get through";
  RecordProperty("inputs", std::to_string(inputs));
}

TEST(FuzzReplyParser, LineSplitterOnRandomStreams) {
  std::mt19937 rng(77);
  LineSplitter s(64);
  const auto t_end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(budget_s() * 0.3);
  uint64_t lines = 0;
  while (std::chrono::steady_clock::now() < t_end) {
    std::string chunk(rng() % 200, ' ');
    for (auto& c : chunk) c = rng() % 20 == 0 ? '\n' : char(rng());
    for (const Line& l : s.push(reinterpret_cast<const uint8_t*>(chunk.data()), chunk.size())) {
      ++lines;
      ASSERT_LE(l.text.size(), 64u);
      ASSERT_EQ(l.text.find('\n'), std::string::npos);
      check_reply(l.text, lines);
      if (HasFatalFailure()) return;
    }
    ASSERT_LE(s.partial().size(), 64u);
  }
  EXPECT_GT(lines, 1000u);
}

}  // namespace
