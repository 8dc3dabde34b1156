#pragma once
// The one name table of each named choice in a case file. The reader, the writer of the
// resolved configuration (run.json, isph check), to_string() and the test that checks
// docs/case-file.md all read these, so a name is written once.
#include <array>
#include <string>
#include <string_view>
#include <utility>

#include "isph/cases/case.hpp"

namespace isph {

template <class E>
struct NameTable;  // static constexpr std::array<std::pair<std::string_view, E>, N> entries

template <class E>
using Named = std::pair<std::string_view, E>;

template <>
struct NameTable<Scheme> {
  static constexpr std::array entries{Named<Scheme>{"isph", Scheme::isph},
                                      Named<Scheme>{"paper", Scheme::paper},
                                      Named<Scheme>{"exact_projection", Scheme::exact_projection}};
};
template <>
struct NameTable<SourceTerm> {
  static constexpr std::array entries{Named<SourceTerm>{"density", SourceTerm::density},
                                      Named<SourceTerm>{"divergence", SourceTerm::divergence},
                                      Named<SourceTerm>{"mixed", SourceTerm::mixed}};
};
template <>
struct NameTable<SurfaceCriterion> {
  static constexpr std::array entries{
      Named<SurfaceCriterion>{"auto", SurfaceCriterion::automatic},
      Named<SurfaceCriterion>{"density", SurfaceCriterion::density},
      Named<SurfaceCriterion>{"position_divergence", SurfaceCriterion::position_divergence},
      Named<SurfaceCriterion>{"either", SurfaceCriterion::either},
      Named<SurfaceCriterion>{"none", SurfaceCriterion::none}};
};
template <>
struct NameTable<SurfaceGradient> {
  static constexpr std::array entries{
      Named<SurfaceGradient>{"renormalised", SurfaceGradient::renormalised},
      Named<SurfaceGradient>{"symmetric", SurfaceGradient::symmetric}};
};
template <>
struct NameTable<GradientCorrection> {
  static constexpr std::array entries{
      Named<GradientCorrection>{"none", GradientCorrection::none},
      Named<GradientCorrection>{"kernel", GradientCorrection::kernel}};
};
template <>
struct NameTable<PpeSolver> {
  static constexpr std::array entries{Named<PpeSolver>{"eigen", PpeSolver::eigen},
                                      Named<PpeSolver>{"hypre", PpeSolver::hypre},
                                      Named<PpeSolver>{"auto", PpeSolver::automatic}};
};
template <>
struct NameTable<Preconditioner> {
  static constexpr std::array entries{Named<Preconditioner>{"jacobi", Preconditioner::jacobi},
                                      Named<Preconditioner>{"ilut", Preconditioner::ilut}};
};
template <>
struct NameTable<Krylov> {
  static constexpr std::array entries{Named<Krylov>{"bicgstab", Krylov::bicgstab},
                                      Named<Krylov>{"gmres", Krylov::gmres}};
};
template <>
struct NameTable<ShortRangeGradient> {
  static constexpr std::array entries{
      Named<ShortRangeGradient>{"kernel", ShortRangeGradient::kernel},
      Named<ShortRangeGradient>{"peak", ShortRangeGradient::peak}};
};
template <>
struct NameTable<KernelKind> {
  static constexpr std::array entries{Named<KernelKind>{"cubic_spline", KernelKind::cubic_spline},
                                      Named<KernelKind>{"wendland_c2", KernelKind::wendland_c2}};
};
template <>
struct NameTable<DummyPressure> {
  static constexpr std::array entries{
      Named<DummyPressure>{"wall", DummyPressure::wall},
      Named<DummyPressure>{"hydrostatic", DummyPressure::hydrostatic}};
};
template <>
struct NameTable<WallTangent> {
  static constexpr std::array entries{Named<WallTangent>{"wall", WallTangent::wall},
                                      Named<WallTangent>{"fluid", WallTangent::fluid}};
};
template <>
struct NameTable<WallContact> {
  static constexpr std::array entries{Named<WallContact>{"criterion", WallContact::criterion},
                                      Named<WallContact>{"approach", WallContact::approach}};
};
template <>
struct NameTable<Shifting> {
  static constexpr std::array entries{Named<Shifting>{"none", Shifting::none},
                                      Named<Shifting>{"lind2012", Shifting::lind2012}};
};
template <>
struct NameTable<SolitaryTheory> {
  static constexpr std::array entries{
      Named<SolitaryTheory>{"fully_nonlinear", SolitaryTheory::fully_nonlinear},
      Named<SolitaryTheory>{"first_order", SolitaryTheory::first_order}};
};
template <>
struct NameTable<SolitaryLayout> {
  static constexpr std::array entries{
      Named<SolitaryLayout>{"lagrangian", SolitaryLayout::lagrangian},
      Named<SolitaryLayout>{"lattice", SolitaryLayout::lattice}};
};
template <>
struct NameTable<FluidSide> {
  static constexpr std::array entries{Named<FluidSide>{"left", FluidSide::left},
                                      Named<FluidSide>{"right", FluidSide::right}};
};

template <class E>
constexpr std::string_view name_of(E value) {
  for (const auto& [name, v] : NameTable<E>::entries)
    if (v == value) return name;
  return "?";
}

// The names of the tables above.
std::string to_string(Scheme s);
std::string to_string(SourceTerm s);
std::string to_string(PpeSolver s);
std::string to_string(Krylov k);
std::string to_string(SurfaceCriterion s);

// The source terms `isph study` runs, in its order.
inline constexpr std::array kSourceTerms{SourceTerm::density, SourceTerm::divergence,
                                         SourceTerm::mixed};

}  // namespace isph
