#pragma once
/// @file
/// `SwitchedModel<Choice>`: an isotropic model (model.hpp) that is one of several, chosen at run
/// time. A problem that offers several energies (UV maps, deformations) builds one
/// `SimplexEnergy<SwitchedModel<...>, d>`, and with it one instantiation of the objective and of
/// every solver, instead of one per energy.
///
/// `Choice` holds the choice and provides
///
///     static constexpr bool kNeedsPositiveDeterminant;   // for the switched model as a whole
///     template <class F> decltype(auto) visit(F&& f) const;  // f(the chosen model)
///
/// `SwitchedModel` adds the model members, each forwarded to the chosen model through `visit`.
/// A choice may carry more (e.g. the chosen model's parameters, or a figure derived from the
/// choice); it stays accessible, `SwitchedModel` derives from it.
///
/// Example: `struct Pick { static constexpr bool kNeedsPositiveDeterminant = true; bool arap;
/// template <class F> decltype(auto) visit(F&& f) const { return arap ? f(Arap{}) :
/// f(SymmetricDirichlet{}); } };` and `SimplexEnergy<SwitchedModel<Pick>, 2>`.

#include "dd_opt/isotropic/model.hpp"

namespace dd_opt::isotropic {

template <class Choice>
struct SwitchedModel : Choice {
  static constexpr bool kNeedsPositiveDeterminant = Choice::kNeedsPositiveDeterminant;

  template <int d>
  double psi(const Vec<d>& s) const {
    return this->visit([&](const auto& m) -> double { return m.template psi<d>(s); });
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& s) const {
    return this->visit([&](const auto& m) -> Vec<d> { return m.template dpsi<d>(s); });
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>& s) const {
    return this->visit([&](const auto& m) -> Mat<d> { return m.template d2psi<d>(s); });
  }
  template <int d>
  double flip_eigenvalue(int i, int j, const Vec<d>& s) const {
    return this->visit([&](const auto& m) -> double { return m.template flip_eigenvalue<d>(i, j, s); });
  }
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& s) const {
    return this->visit([&](const auto& m) -> double { return m.template twist_eigenvalue<d>(i, j, s); });
  }
};

}  // namespace dd_opt::isotropic
