#include "dds/link_impairment.hpp"

#include <cmath>
#include <string>

namespace teleop::dds {

namespace {
[[noreturn]] void bad(const std::string& field, const std::string& problem, double value) {
  throw std::invalid_argument("LinkImpairment." + field + ": " + problem + " (got " + std::to_string(value) + ")");
}
}  // namespace

void LinkImpairment::validate() const {
  if (!std::isfinite(delay_s) || delay_s < 0) bad("delay_s", "must be finite and >= 0 s", delay_s);
  if (!std::isfinite(jitter_s) || jitter_s < 0) bad("jitter_s", "must be finite and >= 0 s", jitter_s);
  if (jitter != Jitter::none && jitter != Jitter::uniform && jitter != Jitter::normal)
    bad("jitter", "unknown jitter kind", static_cast<double>(static_cast<int>(jitter)));
  if (!(loss_probability >= 0 && loss_probability <= 1))
    bad("loss_probability", "must be in [0, 1]", loss_probability);
  double previous_at = -1;
  for (std::size_t i = 0; i < delay_steps.size(); ++i) {
    const auto& step = delay_steps[i];
    const std::string field = "delay_steps[" + std::to_string(i) + "]";
    if (!std::isfinite(step.at_s) || step.at_s < 0) bad(field + ".at_s", "must be finite and >= 0 s", step.at_s);
    if (step.at_s <= previous_at) bad(field + ".at_s", "must be later than the previous step", step.at_s);
    if (!std::isfinite(step.delay_s) || step.delay_s < 0) bad(field + ".delay_s", "must be finite and >= 0 s", step.delay_s);
    previous_at = step.at_s;
  }
}

ImpairmentSampler::ImpairmentSampler(const LinkImpairment& impairment) : imp_(impairment), rng_(impairment.seed) {
  imp_.validate();
}

int64_t ImpairmentSampler::draw_delay_ns(int64_t source_time_ns) {
  if (!have_origin_) {
    origin_ns_ = source_time_ns;
    have_origin_ = true;
  }
  double d = imp_.delay_steps.empty() ? imp_.delay_s : imp_.delay_at(static_cast<double>(source_time_ns - origin_ns_) * 1e-9);
  switch (imp_.jitter) {
    case LinkImpairment::Jitter::none: break;
    case LinkImpairment::Jitter::uniform: d += imp_.jitter_s * (2.0 * unit_(rng_) - 1.0); break;
    case LinkImpairment::Jitter::normal: d += imp_.jitter_s * normal_(rng_); break;
  }
  if (d < 0) d = 0;  // clipped at zero: a sample is never released before it was written
  return static_cast<int64_t>(std::llround(d * 1e9));
}

bool ImpairmentSampler::draw_loss() {
  const double u = unit_(rng_);  // always drawn, so the sequence does not depend on the probability
  return u < imp_.loss_probability;
}

}  // namespace teleop::dds
