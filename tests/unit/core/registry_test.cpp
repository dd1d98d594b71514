// core::Registry, the extension mechanism's core: names, origins, refusals, order, stable addresses.
#include "core/registry.hpp"

#include <gtest/gtest.h>

#include <string>

namespace teleop::core {
namespace {

struct Law {
  std::string name;
  int gain = 0;
};

TEST(Registry, FindsWhatWasAddedWithItsOriginInRegistrationOrder) {
  Registry<Law> laws("control law");
  laws.add({"pd", 1});
  laws.add({"impedance", 2}, "/opt/lab/libarm.so");
  ASSERT_NE(laws.find("impedance"), nullptr);
  EXPECT_EQ(laws.find("impedance")->gain, 2);
  EXPECT_EQ(laws.find("missing"), nullptr);
  EXPECT_EQ(laws.origin("pd"), "built-in");
  EXPECT_EQ(laws.origin("impedance"), "/opt/lab/libarm.so");
  EXPECT_EQ(laws.origin("missing"), "");
  EXPECT_EQ(laws.names(), (std::vector<std::string>{"pd", "impedance"}));
  EXPECT_EQ(laws.size(), 2u);
  EXPECT_EQ(laws.kind(), "control law");
}

TEST(Registry, ATakenNameIsRefusedNamingBothOriginsAndTheFirstEntryStays) {
  Registry<Law> laws("control law");
  laws.add({"pd", 1});
  try {
    laws.add({"pd", 7}, "/opt/lab/libarm.so");
    FAIL() << "a second 'pd' was accepted";
  } catch (const RegistryError& e) {
    EXPECT_STREQ(e.what(), "control law 'pd' of /opt/lab/libarm.so: the name is already registered by built-in");
  }
  EXPECT_EQ(laws.find("pd")->gain, 1);
  EXPECT_EQ(laws.size(), 1u);
}

TEST(Registry, ANameThatNoScenarioCouldUseIsRefused) {
  Registry<Law> laws("robot model");
  for (const char* bad : {"", "two words", "dash-ed", "a.b", "x/y"}) {
    EXPECT_THROW(laws.add({bad, 0}, "lib.so"), RegistryError) << "'" << bad << "'";
  }
  EXPECT_THROW(laws.add({std::string(64, 'a'), 0}), RegistryError);
  EXPECT_NO_THROW(laws.add({std::string(63, 'a'), 0}));
  EXPECT_EQ(laws.size(), 1u);
}

TEST(Registry, EntriesKeepTheirAddressAsMoreAreAdded) {
  Registry<Law> laws("control law");
  const Law* first = &laws.add({"first", 1});
  for (int i = 0; i < 1000; ++i) laws.add({"law_" + std::to_string(i), i});
  EXPECT_EQ(laws.find("first"), first);
  EXPECT_EQ(laws.entries().front(), first);
  EXPECT_EQ(laws.entries().size(), 1001u);
}

}  // namespace
}  // namespace teleop::core
