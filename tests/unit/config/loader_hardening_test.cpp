// The scenario loader against hostile or broken files (issue 12's fuzzing findings): names that
// would leave the run folder or break file names, a stray second YAML document, control bytes in
// messages, rates no loop can run, a mapping or a list where a name or a number belongs (yaml-cpp's
// own "bad conversion" named no field), unknown keys, files and lists too large to read.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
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

/// Loading `text` throws a ScenarioError; its message.
std::string refusal(const std::string& text) {
  try {
    load_scenario_text(text, "/virtual/scenario.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return "";
}

TEST_F(LoaderHardening, AListOrAMappingAsAKeyNamesTheMappingAndThePosition) {
  // Found by the mutation exercise: yaml-cpp's "bad conversion", which named no field.
  expect_error(edited("    rate_hz: 1000\n    command:", "    [rate_hz]: 1000\n    command:"), "services.plant",
               "keys must be plain names, not a list at line 49, column 5", "[rate_hz]");
  expect_error(edited("  slave:\n    model: phantom_omni", "  {slave: 1}:\n    model: phantom_omni"), "robots",
               "keys must be plain names, not a mapping", "{slave: 1}");
  expect_error(edited("duration_s: 10\n", "duration_s: 10\n? [a, b]\n: 1\n"), "<top level>", "keys must be plain names",
               "[a, b]");
}

TEST_F(LoaderHardening, AListOrAMappingAsAValueNamesTheFieldAndThePosition) {
  expect_error(edited("    rate_hz: 1000\n    command:", "    rate_hz: {a: 1}\n    command:"), "services.plant.rate_hz",
               "must be a number, not a mapping at line 49, column 14", "{a: 1}");
  expect_error(edited("    robot: slave\n    rate_hz: 1000\n    command:", "    robot: [slave]\n    rate_hz: 1000\n    command:"),
               "services.plant.robot", "must be a string, not a list at line", "[slave]");
  expect_error(edited("      radius_m: 0.035\n", "      radius_m:\n        - 1\n"), "services.station.reference.radius_m",
               "must be a number, not a list", "[1]");
  expect_error(edited("scenario: seed002_exp2\n", "scenario: ~\n"), "scenario", "must be a string, not null", "null");
}

TEST_F(LoaderHardening, UnknownKeysAreNamedWithTheKeysThatApply) {
  expect_error(edited("    command_timeout_s: 0.05\n", "    command_timeout_s: 0.05\n    comand_timeout: 1\n"),
               "services.plant.comand_timeout", "unknown key at line", "comand_timeout");
  const auto msg = refusal(edited("    command_timeout_s: 0.05\n", "    command_timeout_s: 0.05\n    comand_timeout: 1\n"));
  EXPECT_NE(msg.find("expected one of: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("command_timeout_s"), std::string::npos) << msg;
  // An empty key (found by the mutation exercise: "unknown key" with nothing after it).
  expect_error(edited("    command_timeout_s: 0.05\n", "    command_timeout_s: 0.05\n    '': 1\n"), "services.plant.",
               "unknown key '' (an empty key)", "");
}

TEST_F(LoaderHardening, AFileLargerThanTheLimitIsRefusedWithoutEchoingIt) {
  const auto file = dir_.path() / "huge.yaml";
  {
    std::ofstream out(file);
    out << kBase << "# " << std::string(kMaxScenarioBytes, 'x') << "\n";
  }
  try {
    load_scenario(file);
    ADD_FAILURE() << "accepted a file of more than kMaxScenarioBytes";
  } catch (const ScenarioError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(": is more than " + std::to_string(kMaxScenarioBytes) + " bytes"), std::string::npos) << msg;
    EXPECT_LT(msg.size(), 400u) << msg;
  }
  // Not a file at all: a folder, or a device that never ends.
  EXPECT_THROW(load_scenario(dir_.path()), ScenarioError);
  EXPECT_THROW(load_scenario("/dev/zero"), ScenarioError);
}

TEST_F(LoaderHardening, LongListsAreRefusedByTheirLengthBeforeTheirEntriesAreRead) {
  std::string many = "[";
  for (int i = 0; i < 20000; ++i) many += i ? ", 0" : "0";
  many += "]";
  // A per-joint list longer than any robot's joint count.
  expect_error(edited("      kp: [1.5, 1.5, 1.5]\n", "      kp: " + many + "\n"), "services.controller.control.kp",
               "must have one entry per joint (3)", "20000 entries");
  expect_error(edited("    initial_q: [0, 0, 0]\n  slave:", "    initial_q: " + many + "\n  slave:"), "robots.master.initial_q",
               "must have one entry per joint (3)", "20000 entries");
  const auto msg = refusal(edited("      kp: [1.5, 1.5, 1.5]\n", "      kp: " + many + "\n"));
  EXPECT_LT(msg.size(), 400u) << msg;
}

TEST_F(LoaderHardening, MapsOfNamedEntriesAreBounded) {
  std::string robots = "robots:\n";
  for (std::size_t i = 0; i <= kMaxNamedEntries; ++i) robots += "  r" + std::to_string(i) + ":\n    model: phantom_omni\n";
  // The base file has two robots: 67 in all.
  expect_error(edited("robots:\n", robots), "robots", "names at most 64 robots", "67 entries");
}

TEST_F(LoaderHardening, LongStringsAreRefusedAndNeverEchoed) {
  const std::string topic(kMaxStringBytes + 1, 't');
  expect_error(edited("      topic: slave/servo_jf\n", "      topic: " + topic + "\n"), "services.plant.command.topic",
               "must be at most 4096 bytes long", "4097 bytes");
  // A long value is cut in the message (message_text): a 3000-byte topic name is refused by the
  // topic-name rule without being echoed whole.
  const std::string other(3000, 'o');
  const auto msg = refusal(edited("      topic: slave/servo_jf\n", "      topic: " + other + "\n"));
  EXPECT_NE(msg.find("a topic name is 1..63 characters"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(2800 more bytes)"), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 2100u);
}

TEST_F(LoaderHardening, AReferenceFileNameTooLongForTheFileSystemIsARefusal) {
  // std::filesystem::exists throws for ENAMETOOLONG; the loader must refuse it as a bad field.
  const std::string text = edited("      type: circle\n      center_m: [0, 0, 0]\n      radius_m: 0.035\n      period_s: 6\n      plane: xz\n",
                                  "      type: csv\n      file: " + std::string(4000, 'f') + ".csv\n");
  const auto msg = refusal(text);
  EXPECT_NE(msg.find("services.station.reference.file: file does not exist"), std::string::npos) << msg;
}

TEST_F(LoaderHardening, DeepNestingIsRefusedAsInvalidYaml) {
  const std::string deep = "scenario: " + std::string(5000, '[') + std::string(5000, ']') + "\n";
  const auto msg = refusal(deep);
  EXPECT_NE(msg.find("/virtual/scenario.yaml: "), std::string::npos) << msg;
}

TEST_F(LoaderHardening, ACommaOutsideAFlowCollectionIsASyntaxErrorNotAHang) {
  // Found by the fuzzer: YAML::LoadAll of yaml-cpp 0.7 never returned on these (it kept adding
  // null documents until memory ran out).
  for (const std::string& text : {std::string(",\n"), std::string(",scenario: x\n"), "#\n," + kBase}) {
    const auto msg = refusal(text);
    EXPECT_NE(msg.find("/virtual/scenario.yaml: not valid YAML: yaml-cpp: error at line "), std::string::npos) << msg;
  }
  EXPECT_NE(refusal(",\n").find("at line 1, column 1: the parser cannot go on"), std::string::npos);
}

}  // namespace
}  // namespace teleop::config
