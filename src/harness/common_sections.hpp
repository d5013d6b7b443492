#pragma once
// The key tables of what every experiment shares (src/harness/run_settings.hpp): the top level
// (name, duration, sampling), the disturbances, the integrator and the CSV decimation. An
// experiment type E holds `RunSettings run` and `DisturbanceSettings<N> disturbance`; its
// schema adds these sections around its own plant, controller, reference and metrics.

#include <string>
#include <utility>

#include "daectl/core/disturbance.hpp"
#include "daectl/version.hpp"
#include "harness/key_builders.hpp"
#include "harness/run_settings.hpp"

namespace daectl::harness {

/// The top level: name, duration_s, sample_period_s, mode, daectl_version.
template <class E>
Section<E> run_section() {
  using B = KeyBuilder<E>;
  Section<E> top{"", "experiment", "", "the run: name, duration, sampling", {}};
  Kind<E> run_kind{"run", "", {}};
  run_kind.keys = {
      B::string("name", "the run's name: <out>/<name>.csv and the metrics row (letters, digits, _, -)",
                DAECTL_FIELD(e.run.name)),
      B::real("duration_s", "s", kPositive, "simulated time, a whole number of sample periods", DAECTL_FIELD(e.run.duration)),
      B::real("sample_period_s", "s", kPositive, "control sample period Ts (controller and noise hold)",
              DAECTL_FIELD(e.run.sample_period)),
      B::template choice<LoopMode>("mode", "sampled: zero-order hold at Ts; continuous: the law runs inside the DAE residual",
                                   {{"sampled", LoopMode::kSampled}, {"continuous", LoopMode::kContinuous}},
                                   DAECTL_FIELD(e.run.mode)),
      Key<E>{"daectl_version", ValueType::kString, 1, "", {}, {},
             "the library version that wrote a resolved scenario (informational; any value is accepted)",
             [](const E&, std::size_t) { return Value(std::string(DAECTL_VERSION_STRING)); },
             [](E&, std::size_t, const Value&) {}},
  };
  top.kinds.push_back(std::move(run_kind));
  return top;
}

/// [disturbance.white_noise] and [[disturbance.sinusoid]] on the N coordinates described by
/// `coordinates` (e.g. "s = [theta1..3, x, y, z]") in `unit`.
template <class E, int N>
std::pair<Section<E>, Section<E>> disturbance_sections(const std::string& coordinates, const std::string& unit) {
  using B = KeyBuilder<E>;
  Section<E> noise{"disturbance.white_noise", "disturbance", "", "white noise drawn once per sample and held", {}};
  Kind<E> white{"white_noise", "Gaussian white noise per coordinate (WhiteNoise); all sigma 0: none", {}};
  white.keys = {
      B::template vector<N>("sigma", unit, kNonNegative, "standard deviation per coordinate of " + coordinates,
                            DAECTL_FIELD(e.disturbance.noise_sigma)),
      B::integer("seed", "", kSeedRange, "seed of the noise generator", DAECTL_FIELD(e.disturbance.seed)),
  };
  noise.kinds.push_back(std::move(white));

  Section<E> sinusoid{"disturbance.sinusoid", "disturbance", "", "smooth sinusoids, one [[disturbance.sinusoid]] table each", {}};
  Kind<E> sine{"sinusoid", "a_i sin(omega t + phi_i) on coordinate i of " + coordinates + " (SinusoidalDisturbance term)", {}};
  auto item = [](auto member) {
    return [member](E& e, std::size_t i) -> auto& { return e.disturbance.sinusoids[i].*member; };
  };
  sine.keys = {
      B::template vector<N>("amplitude", unit, kFinite, "amplitude per coordinate", item(&SinusoidTerm<N>::amplitude)),
      B::real("frequency_rad_per_s", "rad/s", kNonNegative, "angular frequency omega", item(&SinusoidTerm<N>::angular_frequency)),
      B::template vector<N>("phase_rad", "rad", kFinite, "phase per coordinate (pi/2: a cosine)", item(&SinusoidTerm<N>::phase)),
  };
  sinusoid.kinds.push_back(std::move(sine));
  sinusoid.repeated = true;
  sinusoid.max_items = static_cast<std::size_t>(SinusoidalDisturbance<N>::kMaxTerms);
  sinusoid.items = [](const E& e) { return e.disturbance.sinusoids.size(); };
  sinusoid.resize = [](E& e, std::size_t n) { e.disturbance.sinusoids.resize(n); };
  return {std::move(noise), std::move(sinusoid)};
}

/// [integrator] (rtol, restart) and [output] (every).
template <class E>
std::pair<Section<E>, Section<E>> integrator_and_output_sections() {
  using B = KeyBuilder<E>;
  Section<E> integrator{"integrator", "experiment", "", "IDA (everything not listed: the library's defaults)", {}};
  Kind<E> ida{"ida", "", {}};
  ida.keys = {
      B::real("rtol", "", Range{0.0, 1.0, false, false}, "IDA relative tolerance; the absolute tolerances are the model's (docs/scenarios.md, \"Integrator\")",
              DAECTL_FIELD(e.run.rtol)),
      B::template choice<RestartKind>(
          "restart", "at each sample: shift the BDF history by the input jump, continue blindly, or re-initialize",
          {{"shift", RestartKind::kShift}, {"continue", RestartKind::kContinue}, {"reinit", RestartKind::kReinit}},
          DAECTL_FIELD(e.run.restart)),
  };
  integrator.kinds.push_back(std::move(ida));

  Section<E> output{"output", "experiment", "", "the per-sample CSV", {}};
  Kind<E> csv{"csv", "", {}};
  csv.keys = {B::integer("every", "samples", Range{1.0, 9.2233720368547758e18, true, false},
                         "a CSV row every k samples and at the end (metrics use every sample)",
                         DAECTL_FIELD(e.run.output_every))};
  output.kinds.push_back(std::move(csv));
  return {std::move(integrator), std::move(output)};
}

/// Appends, in this order, [disturbance.white_noise], [[disturbance.sinusoid]], [integrator] and
/// [output]: the sections every schema has between its reference and its metrics.
template <class E, int N>
void add_disturbance_integrator_output(Schema<E>& schema, const std::string& coordinates, const std::string& unit) {
  auto [noise, sinusoid] = disturbance_sections<E, N>(coordinates, unit);
  schema.sections.push_back(std::move(noise));
  schema.sections.push_back(std::move(sinusoid));
  auto [integrator, output] = integrator_and_output_sections<E>();
  schema.sections.push_back(std::move(integrator));
  schema.sections.push_back(std::move(output));
}

}  // namespace daectl::harness
