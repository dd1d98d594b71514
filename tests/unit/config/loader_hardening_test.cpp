// The scenario loader against hostile or broken files (issue 12's fuzzing findings): names that
// would leave the run folder or break file names, a stray second YAML document, control bytes in
// messages, rates no loop can run.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "base_scenario.hpp"
#include "config/fields.hpp"
#include "config/scenario.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;

using LoaderHardening = test_data::ScenarioFileTest;

std::string renamed_plant(const std::string& name) { return edited("\n  plant:\n", "\n  '" + name + "':\n"); }

TEST_F(LoaderHardening, ServiceNamesThatAreNoSafeFileNamesAreRefused) {
  for (const std::string& bad : std::vector<std::string>{"../escape", "a/b", ".hidden", "plant\xff\xfe", "x y", std::string(32, 'p')}) {
    try {
      load_scenario(write(renamed_plant(bad)));
      ADD_FAILURE() << "accepted service name '" << bad << "'";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("a service name is 1..31 characters"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(load_scenario(write(edited("\n  station:\n", "\n  station-2_b:\n"))));
}

TEST_F(LoaderHardening, RobotNamesAreCheckedTheSameWay) {
  expect_error(edited("\n  slave:\n", "\n  '../slave':\n"), "robots.../slave", "a robot name is 1..31 characters", "../slave");
}

TEST_F(LoaderHardening, ASecondYamlDocumentIsRefused) {
  try {
    load_scenario(write(kBase + "---\nanalysis:\n  settle_s: 5\n"));
    ADD_FAILURE() << "a file with two documents was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("holds 2 YAML documents"), std::string::npos) << e.what();
  }
}

TEST_F(LoaderHardening, MessagesCarryNoControlBytes) {
  try {
    load_scenario(write(renamed_plant("\x1b[31mred")));
    ADD_FAILURE() << "accepted a name with an escape sequence";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(std::none_of(msg.begin(), msg.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
        << msg;
    EXPECT_NE(msg.find("\\x1b[31mred"), std::string::npos) << msg;
  }
  EXPECT_EQ(message_text(std::string("a\nb\x7f\xc3\xa9")), "a\\x0ab\\x7f\\xc3\\xa9");
  EXPECT_EQ(message_text(std::string(300, 'x'), 10), "xxxxxxxxxx... (290 more bytes)");
}

TEST_F(LoaderHardening, RatesNoLoopCanRunAreRefusedAtLoad) {
  expect_error(edited("    rate_hz: 1000\n    command:", "    rate_hz: 1e-12\n    command:"), "services.plant.rate_hz",
               "must be in [1, 20000] Hz", "1e-12");
  expect_error(edited("    robot: master\n    rate_hz: 1000\n", "    robot: master\n    rate_hz: 1e-320\n"),
               "services.station.rate_hz", "must be in [1, 20000] Hz", "");
}

}  // namespace
}  // namespace teleop::config
