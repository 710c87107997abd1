// The ground floor's promises, which every library leans on: what the one
// median means for even and empty inputs, how numbers print when they do not
// exist, an enum's one name table, an option table read and written through
// the struct's own fields, and a failed check as an exception, never an exit.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "base/check.h"
#include "base/names.h"
#include "base/numbers.h"
#include "base/options.h"
#include "base/workers.h"

namespace {

using namespace autocal;

TEST(BaseMedian, OddEvenAndEmpty) {
  EXPECT_EQ(Median(std::vector<double>{3, 1, 2}), 2);
  // Of an even count, the upper of the two middle values: a value of the data.
  EXPECT_EQ(Median(std::vector<double>{4, 1, 3, 2}), 3);
  EXPECT_EQ(Median(std::vector<double>{7}), 7);
  EXPECT_TRUE(std::isnan(Median(std::vector<double>{})));
}

TEST(BaseNumbers, WhatDoesNotExistPrintsAsADash) {
  EXPECT_EQ(FormatNumber(0.019234, 3), "0.0192");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::quiet_NaN()), "-");
  EXPECT_EQ(FormatFixed(126.4751, 3), "126.475");
  EXPECT_EQ(FormatFixed(std::numeric_limits<double>::infinity()), "-");
  // Beyond 10¹⁰ in significant digits, not in hundreds of digits.
  EXPECT_LT(FormatFixed(-1e308).size(), 16u);
}

enum class Colour { kRed, kGreen, kBlue };

TEST(BaseNames, OneTableNamesParsesListsAndSays) {
  const Names<Colour> names{{Colour::kRed, "red"}, {Colour::kGreen, "green"}, {Colour::kBlue, "blue"}};
  EXPECT_STREQ(names(Colour::kGreen), "green");
  Colour c = Colour::kRed;
  EXPECT_TRUE(names.Parse("blue", &c));
  EXPECT_EQ(c, Colour::kBlue);
  EXPECT_FALSE(names.Parse("Blue", &c));
  EXPECT_EQ(names.List(), (std::vector<std::string>{"red", "green", "blue"}));
  EXPECT_EQ(names.Sentence(), "red, green or blue");
}

struct Settings {
  double gain = 0.5;
  int count = 3;
  bool verbose = false;
  std::string label = "a";
};

TEST(BaseOptions, ATableReadsAndWritesTheStructsOwnFields) {
  const OptionTable<Settings> table = OptionTable<Settings>()
                                          .Num("gain", [](Settings& s) -> auto& { return s.gain; }, "a gain")
                                          .Int("count", [](Settings& s) -> auto& { return s.count; }, 1, 9, "a count")
                                          .Flag("verbose", [](Settings& s) -> auto& { return s.verbose; }, "say more")
                                          .Text("label", [](Settings& s) -> auto& { return s.label; }, "a name");
  ASSERT_EQ(table.options().size(), 4u);
  Settings s;
  for (const auto& o : table.options()) {
    auto v = o.get(s);
    if (o.name == "gain") v.number = 2.5;
    if (o.name == "count") v.integer = 7;
    if (o.name == "verbose") v.flag = true;
    if (o.name == "label") v.text = "b";
    o.set(s, v);
  }
  EXPECT_EQ(s.gain, 2.5);
  EXPECT_EQ(s.count, 7);
  EXPECT_TRUE(s.verbose);
  EXPECT_EQ(s.label, "b");
  EXPECT_EQ(table.options()[1].lo, 1);
  EXPECT_EQ(table.options()[1].hi, 9);
  EXPECT_EQ(table.options()[2].kind, OptionTable<Settings>::Kind::kFlag);
}

TEST(BaseCheck, AFailedCheckThrowsNamingTheCondition) {
  try {
    AUTOCAL_CHECK(1 + 1 == 3, "arithmetic");
    FAIL() << "no throw";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("1 + 1 == 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("arithmetic"), std::string::npos) << e.what();
  }
}

// Every share of every loop runs once, on as many threads as asked, however
// many loops the same workers run and whatever their share counts.
TEST(BaseWorkers, EveryShareRunsOnceOnTheThreadsAsked) {
  Workers workers(3);
  EXPECT_EQ(workers.size(), 3);
  for (int loop = 0; loop < 200; ++loop) {
    const int shares = 1 + loop % 3;
    std::vector<int> runs(shares, 0);
    std::vector<std::thread::id> by(shares);
    workers.Run(shares, [&](int t) {
      ++runs[t];
      by[t] = std::this_thread::get_id();
    });
    for (int t = 0; t < shares; ++t) EXPECT_EQ(runs[t], 1) << loop << " " << t;
    EXPECT_EQ(by[0], std::this_thread::get_id());
    for (int t = 1; t < shares; ++t) EXPECT_NE(by[t], std::this_thread::get_id());
  }
  std::vector<int> hits(10000, 0);
  ParallelFor(workers, 10000, 512, [&](int a, int e) {
    for (int i = a; i < e; ++i) ++hits[i];
  });
  for (int h : hits) ASSERT_EQ(h, 1);
  std::atomic<int> calls{0};
  ParallelFor(workers, 100, 512, [&](int a, int e) {  // fewer than a grain: the caller alone
    EXPECT_EQ(a, 0);
    EXPECT_EQ(e, 100);
    ++calls;
  });
  EXPECT_EQ(calls, 1);
  EXPECT_THROW(workers.Run(4, [](int) {}), InternalError);
}

}  // namespace
