// CSV in one place: the field writer and the line splitter the campaign and the replay share.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "juggler/common/csv.hpp"

namespace juggler::app {
namespace {

using Fields = std::vector<std::string>;

TEST(Csv, AFieldWithACommaAQuoteOrANewlineIsQuotedAndSplitsBack) {
  const std::string command = "juggler --set 'law.center=[0.8, 0.1]' --note \"a\"";
  EXPECT_EQ(common::csv_field("plain"), "plain");
  EXPECT_EQ(common::csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(common::csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  const std::string line =
      "1," + common::csv_field(command) + ",," + common::csv_field("two\nlines");
  EXPECT_EQ(common::split_csv_line(line), (Fields{"1", command, "", "two\nlines"}));
}

TEST(Csv, ALinesCarriageReturnIsNotPartOfItsLastField) {
  EXPECT_EQ(common::split_csv_line("t_s,q1\r"), (Fields{"t_s", "q1"}));
  EXPECT_EQ(common::split_csv_line(""), (Fields{""}));
  std::vector<std::string> reused{"stale"};
  common::split_csv_line("a,b", reused);
  EXPECT_EQ(reused, (Fields{"a", "b"}));
}

TEST(Csv, ANumberIsNanUnlessTheWholeFieldIsOne) {
  EXPECT_EQ(common::csv_number("0.25"), 0.25);
  EXPECT_EQ(common::csv_number("-3e-3"), -3e-3);
  EXPECT_TRUE(std::isnan(common::csv_number("")));
  EXPECT_TRUE(std::isnan(common::csv_number("JUGGLING")));
  EXPECT_TRUE(std::isnan(common::csv_number("1.5 m")));
}

}  // namespace
}  // namespace juggler::app
