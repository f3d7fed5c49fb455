#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "amrrt/scene/input_error.hpp"

namespace amrrt {
namespace {

TEST(InputError, MessageNamesFileLineFieldAndProblem) {
  const InputError e("scenes/x.yaml", "obstacles[2].radius", 14, "must be > 0, got -1");
  EXPECT_EQ(std::string(e.what()), "scenes/x.yaml:14: field 'obstacles[2].radius': must be > 0, got -1");
  EXPECT_EQ(e.file(), "scenes/x.yaml");
  EXPECT_EQ(e.field(), "obstacles[2].radius");
  EXPECT_EQ(e.line(), 14);
  EXPECT_EQ(e.message(), "must be > 0, got -1");
}

TEST(InputError, UnknownLineAndWholeFileProblemsAreLeftOut) {
  EXPECT_EQ(std::string(InputError("m.pgm", "image", 0, "truncated").what()),
            "m.pgm: field 'image': truncated");
  EXPECT_EQ(std::string(InputError("m.pgm", "", 0, "cannot be read").what()), "m.pgm: cannot be read");
  EXPECT_EQ(std::string(InputError("m.map", "", 3, "bad header").what()), "m.map:3: bad header");
}

TEST(InputError, IsARuntimeError) {
  try {
    throw InputError("f", "g", 1, "h");
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("f:1"), std::string::npos);
    return;
  }
  FAIL() << "not caught as std::runtime_error";
}

}  // namespace
}  // namespace amrrt
