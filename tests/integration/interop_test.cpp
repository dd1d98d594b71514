// A second DDS vendor beside a real run (docs/topics.md#interop): tests/integration/fastdds_peer, a
// reader of eProsima Fast DDS 2.9 (Debian's) whose types fastddsgen generated from idl/teleop.idl,
// on slave/measured_js of a seed002_exp2 run, over UDP on loopback.
//
// Today the two vendors discover each other and Fast DDS matches the plant's writer, but Cyclone's
// writer refuses the reader: our @appendable types travel as XCDR2 only, and Fast DDS 2.x announces
// XCDR1. The test holds what a user must see then: the plant names the refused match and the policy,
// in its log as it happens and in its loop.json, instead of a silent zero.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>

#include "process.hpp"

namespace teleop::itest {
namespace {

TEST(Interop, AFastDdsReaderRefusedForItsDataRepresentationIsNamedByThePlant) {
  const auto dir = fresh_dir("interop_fastdds");
  const int domain = 160 + static_cast<int>(::getpid() % 40);
  Background peer(executable("fastdds_peer") + " --domain " + std::to_string(domain) +
                      " --partition 'seed002_exp2-*' --read slave/measured_js --type JointState --seconds 60",
                  dir / "peer.log");
  const auto launcher = run_command(executable("teleop_launch") + " " + source_path("deploy/scenarios/seed002_exp2.yaml") +
                                    " --no-progress --domain " + std::to_string(domain) + " --run-dir " +
                                    (dir / "run").string());
  ASSERT_EQ(launcher.exit_code, 0) << launcher.output;
  ASSERT_EQ(peer.stop(SIGINT), 0) << peer.log();
  const auto at = peer.log().find("{\"topic\"");
  ASSERT_NE(at, std::string::npos) << peer.log();
  const auto seen = nlohmann::json::parse(peer.log().substr(at, peer.log().find('\n', at) - at));
  EXPECT_GE(seen["matched"].get<int>(), 1) << "Fast DDS did not even discover the plant's writer: " << seen.dump();
  EXPECT_EQ(seen["samples"].get<int>(), 0) << "Fast DDS now reads our XCDR2 samples: update docs/topics.md#interop";

  const auto loop = read_json(dir / "run" / "plant.loop.json");
  ASSERT_TRUE(loop.contains("refused_matches")) << loop.dump(2).substr(0, 2000);
  bool named = false;
  for (const auto& line : loop["refused_matches"])
    named = named || line.get<std::string>().find("writer 'slave/measured_js' refused a reader: incompatible data "
                                                  "representation") != std::string::npos;
  EXPECT_TRUE(named) << loop["refused_matches"].dump(2);
  const auto log = run_command("cat " + (dir / "run" / "plant.log").string()).output;
  EXPECT_NE(log.find("dds: writer 'slave/measured_js' refused a reader: incompatible data representation"),
            std::string::npos)
      << log.substr(0, 3000);
  std::cout << "fastdds_peer: " << seen.dump() << "\nplant.loop.json refused_matches: " << loop["refused_matches"].dump()
            << std::endl;
}

}  // namespace
}  // namespace teleop::itest
