// Facial-capture takes (src/io/capture.cpp): Live Link Face's CSV layout (Timecode, BlendShapeCount,
// the 52 ARKit blendshapes capitalised, then head and eye rotations) and plain CSV with seconds, values
// worked out by hand; bad rows are errors naming the line.
#include "wrinkles/io/capture.h"

#include <gtest/gtest.h>

#include <cctype>
#include <string>

namespace wr::io {
namespace {

// Live Link Face's header: its names are ARKit's with a capital first letter.
std::string live_link_header() {
  std::string h = "Timecode,BlendShapeCount";
  for (const char* name : kArkitBlendshapes) {
    std::string n = name;
    n[0] = char(std::toupper(static_cast<unsigned char>(n[0])));
    h.append(",").append(n);  // (append, not +: GCC 12's -Wrestrict misfires on "," + n)
  }
  return h.append(
      ",HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll\n");
}

// A row: `timecode`, 61, every blendshape `value` except browInnerUp = `brow`, then nine rotations.
std::string live_link_row(const std::string& timecode, float value, float brow) {
  std::string r = timecode;
  r.append(",61");
  for (const char* name : kArkitBlendshapes)
    r.append(",").append(std::to_string(std::string(name) == "browInnerUp" ? brow : value));
  return r.append(",0.1,0.2,0.3,0,0,0,0,0,0\n");
}

TEST(Capture, LiveLinkFaceTimecodesAndLinearSampling) {
  // At 30 fps: frame 25.5 of second 11 and, 15 frames later, frame 10.5 of second 12: 0.5 s apart.
  const std::string csv = live_link_header() + live_link_row("17:32:11:25.5", 0.0f, 0.2f) +
                          live_link_row("17:32:12:10.5", 1.0f, 0.8f);
  CaptureTake take;
  const Status s = parse_capture(csv, "take.csv", 30.0f, take);
  ASSERT_TRUE(s) << s.message;
  ASSERT_EQ(take.times.size(), 2u);
  EXPECT_FLOAT_EQ(take.times[0], 0.0f);  // a timecode take starts at its first row
  EXPECT_NEAR(take.times[1], 0.5f, 1e-5f);
  EXPECT_EQ(take.arkit.size(), 52u);  // the rotations and BlendShapeCount are not blendshapes
  const int brow = arkit_index("browInnerUp");
  EXPECT_NEAR(take.sample(brow, 0.25f), 0.5f, 1e-5f);  // halfway: 0.2 + (0.8 - 0.2) / 2
  EXPECT_NEAR(take.sample(brow, -1.0f), 0.2f, 1e-6f);  // before the take: its first row
  EXPECT_NEAR(take.sample(brow, 9.0f), 0.8f, 1e-6f);   // after: its last
  EXPECT_NEAR(take.sample(arkit_index("jawOpen"), 0.125f), 0.25f, 1e-5f);
  EXPECT_NEAR(take.duration(), 0.5f, 1e-5f);
}

TEST(Capture, PlainCsvWithSecondsAndAnyCase) {
  CaptureTake take;
  const Status s =
      parse_capture("time, BROWINNERUP ,jawopen,other\n0,0,1,9\n2,1,0,9\n", "plain.csv", 30.0f, take);
  ASSERT_TRUE(s) << s.message;
  EXPECT_EQ(take.arkit.size(), 2u);
  EXPECT_FLOAT_EQ(take.sample(arkit_index("browInnerUp"), 0.5f), 0.25f);
  EXPECT_FLOAT_EQ(take.sample(arkit_index("jawOpen"), 1.5f), 0.25f);
  EXPECT_EQ(take.sample(arkit_index("tongueOut"), 1.0f), 0.0f);  // not in the take
  EXPECT_EQ(arkit_index("TongueOut"), 51);
  EXPECT_EQ(arkit_index("tongue"), -1);
}

TEST(Capture, AByteOrderMarkIsNotPartOfTheHeader) {
  // Excel's "CSV UTF-8" starts with EF BB BF: once "no Timecode or time column".
  CaptureTake take;
  const Status s = parse_capture("\xEF\xBB\xBFtime,jawOpen\n0,0\n1,1\n", "bom.csv", 30.0f, take);
  ASSERT_EQ(s.message, "");
  EXPECT_EQ(take.times.size(), 2u);
}

TEST(Capture, BadRowsNameTheLine) {
  CaptureTake take;
  const std::string header = "time,jawOpen\n";
  auto error = [&](const std::string& body) {
    return parse_capture(std::string(header).append(body), "t.csv", 30.0f, take);
  };
  EXPECT_EQ(error("0,0.5\n1\n").message, "t.csv:3: 1 fields, the header has 2");
  EXPECT_EQ(error("0,0.5\n1,half\n").message, "t.csv:3: jawOpen: \"half\" is not a number");
  EXPECT_EQ(error("1,0.5\n0,0.5\n").message, "t.csv:3: the time goes backwards");
  EXPECT_EQ(error("soon,0.5\n").message, "t.csv:2: \"soon\" is not a time in seconds");
  EXPECT_EQ(error("0,nan\n").code, Result::invalid_data);
  // A double beyond float (found by capture_fuzz: the interpolation overflowed) is refused.
  EXPECT_EQ(error("0,1e300\n").message, "t.csv:2: jawOpen: \"1e300\" is outside [-1e6, 1e6]");
  EXPECT_EQ(error("1e300,0\n").message, "t.csv:2: \"1e300\" is not a time in seconds");
  EXPECT_EQ(error("").code, Result::data_too_short);
  EXPECT_EQ(parse_capture("jawOpen\n0.5\n", "t.csv", 30.0f, take).message,
            "t.csv:1: no Timecode or time column in the header");
  EXPECT_EQ(parse_capture("Timecode,jawOpen\n00:00:01:40,0\n", "t.csv", 30.0f, take).message,
            "t.csv:2: \"00:00:01:40\" is not a timecode HH:MM:SS:FF[.fraction]");  // frame 40 at 30 fps
  EXPECT_TRUE(take.times.empty()) << "a failed read leaves nothing";
  EXPECT_EQ(load_capture("/nonexistent/take.csv", 30.0f, take).code, Result::file_not_found);
}

}  // namespace
}  // namespace wr::io
