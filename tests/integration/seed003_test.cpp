// Seed 003's parallel mechanisms driven through their virtual chains, over real processes: a
// joint-space station publishing the chain's setpoints along the seed's path, a controller running
// the kinematic coupling, and the plant integrating the whole mechanism, over DDS in lockstep.
// Assertions read summary.json's `mechanism` (analysis/mechanism.cpp) and the plant's loop.json.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "process.hpp"
#include "robots/parallel/delta4.hpp"

namespace teleop::itest {
namespace {

/// The plant's figures, after checking the run completed and nothing was rejected.
nlohmann::json run_mechanism(const std::string& scenario, Run& run) {
  run = launch_seed(scenario);
  EXPECT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  EXPECT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);
  for (const auto& [svc, samples] : run.summary["samples"].items()) {
    const nlohmann::json rejected = samples.value("rejected", nlohmann::json::object());
    for (const auto& [topic, n] : rejected.items()) EXPECT_EQ(n.get<int>(), 0) << svc << " " << topic;
  }
  const nlohmann::json m = run.summary["mechanism"]["plant"];
  std::cout << scenario << ": " << m.dump() << std::endl;
  return m;
}

TEST(Seed003, ThreeRrrFollowsTheLemniscateOfItsVirtualChain) {
  itest::Run run;
  const auto m = run_mechanism("seed003_3rrr_lemniscate", run);
  ASSERT_TRUE(m.is_object()) << run.summary.dump(2).substr(0, 2000);
  EXPECT_TRUE(m["fault"].is_null()) << m["fault"].dump();
  EXPECT_EQ(m["assembled_rows"], m["rows"]);  // no fault: every row assembled
  EXPECT_GT(m["rows"].get<int>(), 19000);
  // Unprojected RK4 at 1 kHz: the platform stays on the chain to far below a micrometre...
  EXPECT_LT(m["platform_error_mm"]["max"].get<double>(), 1e-3);
  EXPECT_LT(m["loop_residual_max_m"].get<double>(), 1e-6);
  // ...and the chain on the lemniscate to within the lag of the station -> controller -> plant hops
  // (a few periods at <= 2.7 cm/s) and no further.
  EXPECT_LT(m["chain_path_error_mm"]["max"].get<double>(), 0.2);
  EXPECT_GT(m["chain_path_error_mm"]["max"].get<double>(), 0.0);  // the hops' lag is real
  EXPECT_GT(m["singularity_measure_min"].get<double>(), 0.3);     // far from every leg's singularity
}

/// Where a leg of the default Delta-4 stretches on the Z axis (x = y = phi = 0): the leg's
/// attachment offset (G - e1) horizontally, the reach e2 + e3 in all.
double full_stretch_z() {
  const robots::parallel::delta4::Parameters p;
  const double reach = p.arm_m + p.forearm_m, offset = p.base_radius_m - p.platform_radius_m;
  return -std::sqrt(reach * reach - offset * offset);
}

TEST(Seed003, Delta4LegsStretchWhereTheWorkspaceEndsWithAndWithoutDriftCorrection) {
  const double z_star = full_stretch_z();
  const double z0 = -0.30, speed = 0.002;  // the scenarios' start and eq. 5.46's 2 mm/s
  const double t_boundary = (z0 - z_star) / speed;
  itest::Run projected_run, drift_run;
  const auto projected = run_mechanism("seed003_delta4_zline", projected_run);
  const auto drift = run_mechanism("seed003_delta4_zline_drift", drift_run);
  for (const auto* m : {&projected, &drift}) {
    ASSERT_TRUE(m->is_object());
    ASSERT_TRUE((*m)["fault"].is_object()) << m->dump();
    EXPECT_EQ((*m)["fault"]["kind"], "workspace_boundary");
    // The platform ends within a millimetre above the legs' full stretch, reached by the path at
    // t_boundary (the hops' lag and the fault threshold's margin are a fraction of that).
    const double z_end = (*m)["platform_at_end_m"][2].get<double>();
    EXPECT_GT(z_end, z_star);
    EXPECT_LT(z_end - z_star, 1e-3);
    EXPECT_NEAR((*m)["fault"]["time_s"].get<double>(), t_boundary, 0.5);
  }
  // The projection changes the fault's time by less than a period: the boundary is the workspace's.
  EXPECT_NEAR(projected["fault"]["time_s"].get<double>(), drift["fault"]["time_s"].get<double>(), 1.5e-3);
  EXPECT_LT(projected["loop_residual_max_m"].get<double>(), 1e-12);
  EXPECT_GT(drift["loop_residual_max_m"].get<double>(), projected["loop_residual_max_m"].get<double>());
  std::cout << "full stretch z* = " << z_star << " m, reached by the path at " << t_boundary << " s" << std::endl;
}

}  // namespace
}  // namespace teleop::itest
