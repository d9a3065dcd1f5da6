// The size limits of a text bed (docs/errors.md: a box side of at most 1000 d_L, a volume of at
// most 1e8 d_L^3, a sphere diameter of at most 100 d_L) at their edges: the limit itself is
// read, the next double above it is refused on its line with the limit in the message. The
// CLI tests use 1e9, which a limit moved by any factor below 1e9 would still refuse.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>

#include "bed/bed_text_io.hpp"
#include "core/error.hpp"

using namespace rodperc;

namespace {

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

double above(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }

Bed read(const std::string& text) {
  std::istringstream in(text);
  return read_bed_text_stream(in, "edge.txt");
}

// The message of the refusal, or "" when the bed was read.
std::string refusal(const std::string& text) {
  try {
    read(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(BedTextBounds, ABoxSideOfAtMost1000) {
  EXPECT_EQ(refusal("box 1000 10 10\n1 1 1\n"), "");
  EXPECT_EQ(refusal("box 10 10 1000\n1 1 1\n"), "");
  const std::string m = refusal("box 10 " + num(above(1000)) + " 10\n1 1 1\n");
  EXPECT_EQ(m.rfind("edge.txt:1: box side Ly = ", 0), 0u) << m;
  EXPECT_NE(m.find("is too large: at most 1000 d_L"), std::string::npos) << m;
}

TEST(BedTextBounds, ABoxVolumeOfAtMost1e8) {
  EXPECT_EQ(refusal("box 1000 1000 100\n1 1 1\n"), "");
  const std::string m = refusal("box 1000 1000 " + num(above(100)) + "\n1 1 1\n");
  EXPECT_EQ(m.rfind("edge.txt:1: box volume", 0), 0u) << m;
  EXPECT_NE(m.find("at most 1e+08 d_L^3"), std::string::npos) << m;
}

TEST(BedTextBounds, ADiameterOfAtMost100) {
  EXPECT_EQ(refusal("box 200 200 200\n1 1 1 100\n"), "");
  const Bed b = read("box 200 200 200\n1 1 1 100\n");
  ASSERT_EQ(b.size(), 1u);
  const std::string m = refusal("box 200 200 200\n1 1 1 1\n5 5 5 " + num(above(100)) + "\n");
  EXPECT_EQ(m.rfind("edge.txt:3: diameter d = ", 0), 0u) << m;
  EXPECT_NE(m.find("is too large: at most 100 d_L"), std::string::npos) << m;
}

TEST(BedTextBounds, ADiameterMustBeSmallerThanTheSmallestSide) {
  EXPECT_EQ(refusal("box 50 4 50\n1 1 1 " + num(std::nextafter(4.0, 0.0)) + "\n"), "");
  const std::string m = refusal("box 50 4 50\n1 1 1 4\n");
  EXPECT_NE(m.find("does not fit the box: need d < the smallest box side 4"), std::string::npos)
      << m;
}

}  // namespace
