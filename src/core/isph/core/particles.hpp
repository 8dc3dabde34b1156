#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>
#include <vector>

#include "isph/core/vec2.hpp"

namespace isph {

enum class Kind : std::uint8_t { fluid = 0, wall = 1, dummy = 2 };

constexpr std::string_view to_string(Kind k) {
  switch (k) {
    case Kind::fluid:
      return "fluid";
    case Kind::wall:
      return "wall";
    case Kind::dummy:
      return "dummy";
  }
  return "?";
}

// Structure of arrays. Particles are stored by kind: fluid [0, n_fluid),
// wall [n_fluid, n_fluid + n_wall), dummy after that. Wall and dummy particles never
// move, so only the fluid range is ever permuted and dummy->wall ownership stays valid.
struct Particles {
  std::vector<Vec2> position;
  std::vector<Vec2> velocity;
  std::vector<double> pressure;
  std::vector<double> density;  // latest summation density (Eq. 16)
  std::vector<double> mass;
  std::vector<Kind> kind;
  std::vector<std::uint8_t> free_surface;  // 1 where p = 0 is imposed
  std::vector<std::uint8_t> active;        // 0 for a fluid particle that left the domain
  // Boundary data, indexed by particle (unused entries for fluid particles).
  std::vector<int> owner;           // dummy: the wall particle whose pressure it takes
  std::vector<int> segment;         // wall/dummy: global wall segment index, -1 for corners
  std::vector<double> wall_length;  // wall: length of wall it stands for (force integration)
  std::vector<Vec2> wall_normal;    // wall/dummy: unit normal pointing into the fluid
  // Per-particle diagnostics at the end of the step.
  std::vector<double> density_error;        // |rho - rho0| / rho0
  std::vector<double> velocity_divergence;  // Eq. 18
  std::vector<int> id;                      // stable identity, kept through re-sorting

  std::size_t n_fluid = 0;
  std::size_t n_wall = 0;
  std::size_t n_dummy = 0;

  std::size_t size() const { return position.size(); }
  std::size_t n_rows() const { return n_fluid + n_wall; }  // particles that get equations
  std::size_t first_wall() const { return n_fluid; }
  std::size_t first_dummy() const { return n_fluid + n_wall; }

  // Calls f(fill, field of p...) for every per-particle array a time step changes, of each
  // of the given particle sets together (fill: the value of a new entry). The one list of
  // them: resize, permute_fluid and a step's backup and restore use it.
  template <class F, class... P>
  static void for_each_step_field(F&& f, P&&... p) {
    f(Vec2{}, p.position...);
    f(Vec2{}, p.velocity...);
    f(0.0, p.pressure...);
    f(0.0, p.density...);
    f(std::uint8_t{0}, p.free_surface...);
    f(std::uint8_t{1}, p.active...);
    f(0.0, p.density_error...);
    f(0.0, p.velocity_divergence...);
  }
  // Likewise for the arrays fixed when the particles are built (id apart: see resize).
  template <class F, class... P>
  static void for_each_fixed_field(F&& f, P&&... p) {
    f(0.0, p.mass...);
    f(Kind::fluid, p.kind...);
    f(-1, p.owner...);
    f(-1, p.segment...);
    f(0.0, p.wall_length...);
    f(Vec2{}, p.wall_normal...);
  }

  void resize(std::size_t n) {
    auto grow = [n](auto fill, auto& v) { v.resize(n, fill); };
    for_each_step_field(grow, *this);
    for_each_fixed_field(grow, *this);
    const std::size_t old = id.size();
    id.resize(n);
    for (std::size_t i = old; i < n; ++i) id[i] = static_cast<int>(i);
  }

  // Reorders the fluid particles: new fluid particle i is old particle order[i]. Wall and
  // dummy particles keep their places, so dummy->wall ownership is untouched.
  void permute_fluid(const std::vector<int>& order) {
    auto apply = [&](auto, auto& v) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      std::vector<T> tmp(order.size());
      for (std::size_t i = 0; i < order.size(); ++i) tmp[i] = v[static_cast<std::size_t>(order[i])];
      std::copy(tmp.begin(), tmp.end(), v.begin());
    };
    for_each_step_field(apply, *this);
    for_each_fixed_field(apply, *this);
    apply(0, id);
  }
};

}  // namespace isph
