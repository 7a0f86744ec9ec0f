// The strict GeoCOM parsers over recorded reply strings (well-formed ones as instruments send
// them, and malformed ones), the field parsers, the request formatter and the line splitter.
#include <gtest/gtest.h>

#include <cmath>

#include "station/geocom_fields.hpp"
#include "station/geocom_reply.hpp"
#include "station/geocom_request.hpp"
#include "station/line_splitter.hpp"

namespace {

using namespace sg::station;

TEST(GeoComReply, ParsesRecordedReplies) {
  // TMC_GetAngle5 as a TS16 answers it.
  auto r = parse_reply("%R1P,0,3:0,4.712388980385,1.570796326795");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->com_rc, 0);
  EXPECT_EQ(r->trid, 3);
  EXPECT_EQ(r->rc, 0);
  ASSERT_EQ(r->values.size(), 2u);
  EXPECT_DOUBLE_EQ(*reply_double(*r, 0), 4.712388980385);
  EXPECT_DOUBLE_EQ(*reply_double(*r, 1), 1.570796326795);

  // CSV_GetInstrumentName: a quoted string; CR still attached is tolerated.
  r = parse_reply("%R1P,0,0:0,\"TS16\"\r");
  ASSERT_TRUE(r);
  EXPECT_EQ(*reply_string(*r, 0), "TS16");
  EXPECT_FALSE(reply_double(*r, 0));

  // An error code without values, and TMC_ANGLE_OK with values.
  r = parse_reply("%R1P,0,7:2");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->rc, 2);
  EXPECT_TRUE(r->values.empty());
  r = parse_reply("%R1P,0,1:1285,0.1,1.6,0.0000");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->rc, 1285);
  EXPECT_EQ(r->values.size(), 3u);

  // A communication-layer error in RC_COM.
  r = parse_reply("%R1P,3077,0:0");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->com_rc, 3077);
}

TEST(GeoComReply, RejectsMalformedReplies) {
  const char* bad[] = {
      "",                                  // empty
      "%R1Q,0,1:0",                        // a request, not a reply
      "R1P,0,1:0",                         // no %
      "%R1P,0,1",                          // no ':'
      "%R1P,0:0",                          // no TrId
      "%R1P,0,1,2:0",                      // too many header fields
      "%R1P,x,1:0",                        // RC_COM not a number
      "%R1P,0,-1:0",                       // negative TrId
      "%R1P,0,1:",                         // no return code
      "%R1P,0,1:abc",                      // return code not a number
      "%R1P,0,1:0,",                       // empty trailing value
      "%R1P,0,1:0,,1.0",                   // empty middle value
      "%R1P,0,1:+0",                       // '+' not allowed
      "%R1P,0,1: 0",                       // space not allowed
      "%R1P,0,1:99999999999999999999999",  // overflow
      "%R1P,0,1:0,1.0\n",                  // line end inside
      "  %R1P,0,1:0",                      // leading noise (the client cuts it, the parser refuses)
  };
  for (const char* s : bad) {
    std::string why;
    EXPECT_FALSE(parse_reply(s, &why)) << "accepted: '" << s << "'";
    EXPECT_FALSE(why.empty()) << s;
  }
}

TEST(GeoComReply, ValuesAreTypedStrictly) {
  const auto r = parse_reply("%R1P,0,1:0,1.5,abc,\"x\",1e-3,nan,inf,0x10,1.,.5,-2,3000000000");
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(*reply_double(*r, 0), 1.5);
  EXPECT_FALSE(reply_double(*r, 1));
  EXPECT_FALSE(reply_double(*r, 2));
  EXPECT_DOUBLE_EQ(*reply_double(*r, 3), 1e-3);
  EXPECT_FALSE(reply_double(*r, 4));
  EXPECT_FALSE(reply_double(*r, 5));
  EXPECT_FALSE(reply_double(*r, 6));
  EXPECT_FALSE(reply_double(*r, 7));  // "1." needs fraction digits
  EXPECT_FALSE(reply_double(*r, 8));  // ".5" needs an integer part
  EXPECT_EQ(*reply_integer(*r, 9), -2);
  EXPECT_EQ(*reply_integer(*r, 10), 3000000000LL);
  EXPECT_FALSE(reply_integer(*r, 0));  // 1.5 is no integer
  EXPECT_FALSE(reply_double(*r, 11));  // beyond the values
}

TEST(GeoComFields, StringsAndNumbers) {
  EXPECT_EQ(*parse_string_field("\"TS16 I\""), "TS16 I");
  EXPECT_EQ(*parse_string_field("\"\""), "");
  EXPECT_FALSE(parse_string_field("\"a\"b\""));
  EXPECT_FALSE(parse_string_field("\"open"));
  EXPECT_FALSE(parse_string_field("TS16"));
  EXPECT_FALSE(parse_string_field("\""));
  EXPECT_EQ(format_double_field(1.0), "1.0000000000");
  EXPECT_EQ(format_double_field(-0.79), "-0.7900000000");
  EXPECT_NEAR(*parse_double_field(format_double_field(2.0943951023931953)), 2.0943951023931953,
              1e-10);
  EXPECT_EQ(format_string_field("TS16"), "\"TS16\"");
}

TEST(GeoComRequest, FormatsWithLeadingLfAndCrLf) {
  EXPECT_EQ(format_request({2107, 3, {"1"}}), "\n%R1Q,2107,3:1\r\n");
  EXPECT_EQ(format_request({0, 1, {}}), "\n%R1Q,0,1:\r\n");
  EXPECT_EQ(format_request({5004, std::nullopt, {}}), "\n%R1Q,5004:\r\n");
  EXPECT_EQ(format_request({9027, 7, {"1.0000000000", "1.5000000000", "0", "0", "0"}}),
            "\n%R1Q,9027,7:1.0000000000,1.5000000000,0,0,0\r\n");
}

TEST(GeoComRequest, ParsesWhatItFormats) {
  const Request in{6004, 5, {"0.1000000000", "-0.2000000000"}};
  std::string line = format_request(in);
  line = line.substr(1, line.size() - 3);  // the splitter removes LF ... CR LF
  const auto out = parse_request(line);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->rpc, 6004);
  EXPECT_EQ(out->trid, 5);
  EXPECT_EQ(out->params, in.params);
  EXPECT_FALSE(parse_request("%R1Q,abc:1"));
  EXPECT_FALSE(parse_request("%R1Q,2107,1"));
  EXPECT_FALSE(parse_request("%R1Q,2107,1:1,"));
  EXPECT_FALSE(parse_request("%R1P,0,1:0"));
  const auto bare = parse_request("%R1Q,5004:");
  ASSERT_TRUE(bare);
  EXPECT_FALSE(bare->trid);
  EXPECT_TRUE(bare->params.empty());
}

TEST(LineSplitter, SplitsPartialAndOverlongLines) {
  LineSplitter s(16);
  const std::string a = "%R1P,0,1:0\r\n%R1P";
  auto lines = s.push(reinterpret_cast<const uint8_t*>(a.data()), a.size());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].text, "%R1P,0,1:0");
  EXPECT_TRUE(lines[0].had_cr);
  EXPECT_EQ(s.partial(), "%R1P");
  const std::string b = ",0,2:0\nAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA\r\nok\r\n";
  lines = s.push(reinterpret_cast<const uint8_t*>(b.data()), b.size());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "%R1P,0,2:0");
  EXPECT_FALSE(lines[0].had_cr);
  EXPECT_TRUE(lines[1].overlong);
  EXPECT_EQ(lines[1].text.size(), 16u);
  EXPECT_EQ(lines[2].text, "ok");
  EXPECT_FALSE(lines[2].overlong);
}

}  // namespace
