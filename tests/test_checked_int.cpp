// The library's one checked double-to-int conversion (src/support/checked_int.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <string>

#include "support/checked_int.hpp"

namespace amrrt::detail {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(CheckedInt, ConvertsEveryValueAnIntHoldsExactly) {
  EXPECT_EQ(checked_int(0.0, "x"), 0);
  EXPECT_EQ(checked_int(-17.0, "x"), -17);
  EXPECT_EQ(checked_int(std::ceil(2.0000001), "x"), 3);
  EXPECT_EQ(checked_int(2147483647.0, "x"), std::numeric_limits<int>::max());
  EXPECT_EQ(checked_int(-2147483647.0, "x"), -std::numeric_limits<int>::max());
}

// Each of `bad` converted by `convert` is a std::length_error naming `what`.
template <typename Convert>
void expect_errors_naming(Convert convert, std::initializer_list<double> bad, const std::string& what) {
  for (const double value : bad) {
    try {
      (void)convert(value, what.c_str());
      ADD_FAILURE() << "no error for " << value;
    } catch (const std::length_error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

TEST(CheckedInt, RejectsWhatAnIntCannotHoldNamingWhatItCounts) {
  expect_errors_naming([](double v, const char* what) { return checked_int(v, what); },
                       {kNaN, kInf, -kInf, 2147483648.0, -2147483649.0, 1e300, -1e300}, "arc_path: steps");
}

TEST(CheckedSize, ConvertsEveryCountUpTo2To53Exactly) {
  EXPECT_EQ(checked_size(0.0, "x"), 0u);
  EXPECT_EQ(checked_size(std::ceil(2.0000001), "x"), 3u);
  EXPECT_EQ(checked_size(4294967296.0, "x"), std::size_t{4294967296});  // past an int and a 32-bit unsigned
  EXPECT_EQ(checked_size(kMaxCheckedSize, "x"), std::size_t{9007199254740992});
}

TEST(CheckedSize, RejectsNegativeNonFiniteAndHugeValuesNamingWhatItCounts) {
  expect_errors_naming([](double v, const char* what) { return checked_size(v, what); },
                       {kNaN, kInf, -kInf, -1.0, -0.5, 2.0 * kMaxCheckedSize, 1e300},
                       "track_arc_path: steps");
}

TEST(ClampedInt, ClampsInFloatingPointBeforeTheConversion) {
  EXPECT_EQ(clamped_int(5.0, 0, 9), 5);
  EXPECT_EQ(clamped_int(-3.0, 0, 9), 0);
  EXPECT_EQ(clamped_int(12.0, 0, 9), 9);
  EXPECT_EQ(clamped_int(1e300, 0, 9), 9);  // cast first, this was undefined (INT_MIN on x86)
  EXPECT_EQ(clamped_int(-1e300, 0, 9), 0);
  EXPECT_EQ(clamped_int(kInf, 2, 9), 9);
  EXPECT_EQ(clamped_int(kNaN, 2, 9), 2);
}

}  // namespace
}  // namespace amrrt::detail
