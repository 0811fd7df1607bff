// Every random-stream purpose of pkmlab, in one place. A draw is keyed (seed, trial, purpose)
// (core/counter_rng.hpp), so a purpose, once given, is fixed forever: a study's draws never
// change when another quantity is added. A new quantity (a machine's drawn parameter, a study's
// draw, an effect) takes a new entry here and a new number; numbers are never reused, across
// machines and studies alike. Uniqueness of numbers and names is checked at compile time (the
// static_assert below); tests/core/test_random_streams.cpp checks that every drawn parameter of
// every registered machine takes its number from here.
#pragma once

#include <cstdint>
#include <string_view>

namespace pkmlab {

struct RandomStream {
  std::uint64_t id;
  std::string_view name;  // "<owner>.<quantity>"
};

inline constexpr RandomStream kRandomStreams[] = {
    // The 3-PRC's drawn parameters.
    {1, "prc3.masses.m_p"},
    {2, "prc3.masses.m_s"},
    {3, "prc3.masses.m_l"},
    {5, "prc3.prototype.leg_com_fraction"},
    {6, "prc3.prototype.leg_inertia"},
    // The Monte-Carlo study's own draws.
    {4, "montecarlo.payload"},
    {7, "montecarlo.initial_position"},
    {8, "montecarlo.joint_noise"},
    {26, "montecarlo.initial_orientation"},
    // The Delta's drawn parameters.
    {9, "delta.masses.m_platform"},
    {10, "delta.masses.m_arm"},
    {11, "delta.masses.m_elbow"},
    {12, "delta.masses.m_bar"},
    {13, "delta.prototype.forearm_com_fraction"},
    {14, "delta.prototype.bar_inertia"},
    {15, "delta.arm.inertia"},
    // The hexapod's drawn parameters.
    {16, "hexapod.masses.m_platform"},
    {17, "hexapod.masses.m_cylinder"},
    {18, "hexapod.masses.m_rod"},
    {19, "hexapod.inertia.platform_ixx"},
    {20, "hexapod.inertia.platform_iyy"},
    {21, "hexapod.inertia.platform_izz"},
    {22, "hexapod.prototype.cylinder_com"},
    {23, "hexapod.prototype.cylinder_inertia"},
    {24, "hexapod.prototype.rod_com"},
    {25, "hexapod.prototype.rod_inertia"},
    // The realistic machine's effects, drawn per trial ([vary.*] of a study).
    {101, "effects.friction"},
    {102, "effects.passive_friction"},
    {103, "effects.actuator_bandwidth"},
    {104, "effects.mode_frequency"},
    {105, "effects.mode_damping"},
    {106, "effects.encoder_resolution"},
    {107, "effects.delay_periods"},
    // workspace-w's erroneous controller models.
    {201, "workspace_w.mass_factors"},
    // Identification's measurement noise and its Monte-Carlo trials.
    {1401, "identification.joint_noise"},
    {1402, "identification.force_noise"},
    {1403, "identification.noise_trial"},
};

// The entry of `name`, or nullptr.
constexpr const RandomStream* find_random_stream(std::string_view name) {
  for (const RandomStream& s : kRandomStreams)
    if (s.name == name) return &s;
  return nullptr;
}
// The number of the stream `name`, at compile time: a name not listed does not compile. (No
// pointer comparison here: GCC 12 does not evaluate one in a constant expression under UBSan.)
consteval std::uint64_t random_stream(std::string_view name) {
  for (const RandomStream& s : kRandomStreams)
    if (s.name == name) return s.id;
  throw "pkmlab: no such random stream in core/random_streams.hpp";
}

namespace detail {
constexpr bool random_streams_unique() {
  constexpr auto n = sizeof(kRandomStreams) / sizeof(kRandomStreams[0]);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (kRandomStreams[i].id == kRandomStreams[j].id ||
          kRandomStreams[i].name == kRandomStreams[j].name)
        return false;
  return true;
}
}  // namespace detail
static_assert(detail::random_streams_unique(),
              "core/random_streams.hpp: a random-stream number or name is given twice");

}  // namespace pkmlab
