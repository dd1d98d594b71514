// A controller's `predictor` (the Krstic delay compensation).
#include "config/fields.hpp"
#include "config/sections.hpp"
#include "control/predictor.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::config {

PredictorSettings parse_predictor(Fields f) {
  PredictorSettings p;
  // The names are control::PredictorMode's table; the setting keeps the name (docs/predictor.md).
  p.mode = std::string(to_name(
      enum_field<control::PredictorMode>(f, "mode", "predictor mode", from_name<control::PredictorMode>(p.mode))));
  p.horizon_s = f.number("horizon_s");
  require(p.horizon_s >= 0, f, "horizon_s", "must be >= 0 s", fmt_num(p.horizon_s));
  p.max_horizon_s = f.number("max_horizon_s", std::max(1.0, 2 * p.horizon_s));
  require(p.max_horizon_s >= p.horizon_s && p.max_horizon_s <= 10, f, "max_horizon_s", "must be in [horizon_s, 10] s",
          fmt_num(p.max_horizon_s));
  if (f.has("horizon_from")) {
    auto h = f.map("horizon_from");
    p.horizon_estimator = h.string("estimator");
    p.horizon_link = h.string("link");
    p.horizon_statistic = enum_field<PredictorSettings::Statistic>(h, "statistic", "statistic", p.horizon_statistic);
    p.horizon_hysteresis_s = h.number("hysteresis_s", p.horizon_hysteresis_s);
    require(p.horizon_hysteresis_s >= 0, h, "hysteresis_s", "must be >= 0 s", fmt_num(p.horizon_hysteresis_s));
    h.finish();
  } else {
    f.raw("horizon_from");
  }
  if (f.has("actuation_delay_s")) {
    p.actuation_delay_s = f.number("actuation_delay_s");
    require(p.actuation_delay_s >= 0 && p.actuation_delay_s <= 1, f, "actuation_delay_s", "must be in [0, 1] s",
            fmt_num(p.actuation_delay_s));
  } else {
    f.raw("actuation_delay_s");
    p.actuation_delay_s = -1;  // resolved to the plant's period once all services are known
  }
  p.correction_time_constant_s = f.number("correction_time_constant_s", p.correction_time_constant_s);
  require(p.correction_time_constant_s >= 0 && p.correction_time_constant_s <= 100, f, "correction_time_constant_s",
          "must be in [0, 100] s (0 = no correction)", fmt_num(p.correction_time_constant_s));
  const auto friction = f.string("model_friction", std::string("none"));
  require(friction == "none" || friction == "nominal", f, "model_friction", "must be none or nominal", friction);
  p.model_nominal_friction = friction == "nominal";
  p.use_state_age = f.boolean("use_state_age", p.use_state_age);
  const double steps = f.number("amortized_steps_per_tick", p.amortized_steps_per_tick);
  require(steps >= 2 && steps <= 100 && steps == std::floor(steps), f, "amortized_steps_per_tick",
          "must be a whole number in [2, 100]", fmt_num(steps));
  p.amortized_steps_per_tick = static_cast<int>(steps);
  p.rebuild_on_horizon_change = f.boolean("rebuild_on_horizon_change", p.rebuild_on_horizon_change);
  p.adaptation = std::string(to_name(enum_field<control::PredictorAdaptation>(
      f, "adaptation", "predictor adaptation", from_name<control::PredictorAdaptation>(p.adaptation))));
  p.observer_time_constant_s = f.number("observer_time_constant_s", p.observer_time_constant_s);
  require(p.observer_time_constant_s >= 0.002 && p.observer_time_constant_s <= 100, f, "observer_time_constant_s",
          "must be in [0.002, 100] s", fmt_num(p.observer_time_constant_s));
  p.identification_forgetting_time_s = f.number("identification_forgetting_time_s", p.identification_forgetting_time_s);
  require(p.identification_forgetting_time_s >= 0.1 && p.identification_forgetting_time_s <= 1000, f,
          "identification_forgetting_time_s", "must be in [0.1, 1000] s", fmt_num(p.identification_forgetting_time_s));
  f.finish();
  return p;
}

}  // namespace teleop::config
