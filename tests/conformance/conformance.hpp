#pragma once
/// \file
/// The machinery of the model conformance suite (tests/conformance/test_conformance.cpp,
/// docs/testing.md "Model conformance"): what a case is, and the view of a model through which
/// the checks see it.
///
/// A *case* tells the suite how to instantiate a model and where its regular configurations
/// are. `ConformanceCase<Model>` is the default; a model that needs a particular instance or
/// poses specializes it (tests/conformance/model_cases.hpp), and a second instance of the same
/// model type is a struct with its own `model()` (deriving from the first case) listed by
/// itself. Members (all static):
///
/// | member | default | meaning |
/// |---|---|---|
/// | `model()` | `Model{}` | the instance under test |
/// | `poses(model)` | 4 pseudo-random q in [−1, 1]ⁿ | configurations near g = 0; the suite projects them onto it |
/// | `times()` | {0, 0.37, 1.3} s | the times of the states (rheonomic models only) |
/// | `kVelocityScale` | 1 | standard deviation of the random velocities before their projection |
/// | `kName` | from the type name | the test-name suffix |
/// | `potential(model, q)` | `model.potential_energy(q)` if it exists | Π(q), with h = C(q, v) v + ∂Π/∂q − (non-conservative forces) |
/// | `nonconservative_power(model, q, v)` | 0 | vᵀ Q_nc(q, v): the power of the forces in h that neither M nor Π account for (−damping power, a drive torque) |
/// | `kNoEnergyReason` | — | required when there is no potential: why the energy checks do not apply |
///
/// The checks do not see the model type: `make_view<Case>()` wraps every member in a
/// `std::function` on dynamic-size Eigen vectors, so that the checks (and Eigen's expression
/// templates in them) are compiled once for all models, and only this adapter and the model's
/// own members are instantiated per model (the suite's compile time grows by the model's
/// members, not by checks × models).

#include <cxxabi.h>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include <cctype>
#include <concepts>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <vector>

#include "daectl/core/constrained_model.hpp"
#include "daectl/core/types.hpp"

namespace daectl_conformance {

using daectl::Matrix;
using daectl::Vector;
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Four pseudo-random q in [−1, 1]ⁿ (fixed seed): the default poses.
template <class Model>
std::vector<Vector<double, Model::kNumCoordinates>> default_poses(const Model&) {
  std::mt19937 rng(20240601u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vector<double, Model::kNumCoordinates>> out(4);
  for (auto& q : out) {
    for (int i = 0; i < Model::kNumCoordinates; ++i) q(i) = u(rng);
  }
  return out;
}

template <class Model>
struct ConformanceCase {
  static Model model() { return Model{}; }
  static std::vector<Vector<double, Model::kNumCoordinates>> poses(const Model& m) { return default_poses(m); }
};

/// A type listed in the suite is either a model (its case is ConformanceCase<Model>) or a case
/// (a type with a static `model()`).
template <class T>
struct CaseOfImpl {
  using type = ConformanceCase<T>;
};
template <class T>
  requires requires { T::model(); }
struct CaseOfImpl<T> {
  using type = T;
};
template <class T>
using CaseOf = typename CaseOfImpl<T>::type;

template <class Case>
using ModelOf = std::remove_cvref_t<decltype(Case::model())>;

/// "PlanarArm_3_CircularSurface_double_double" for daectl::models::PlanarArm<3, CircularSurface<double>, double>.
inline std::string identifier_from_type_name(const char* mangled) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> demangled(abi::__cxa_demangle(mangled, nullptr, nullptr, &status), std::free);
  const std::string full = (status == 0 && demangled) ? demangled.get() : mangled;
  std::string out, token;
  auto flush = [&](bool keep) {
    if (keep && !token.empty()) out += (out.empty() ? "" : "_") + token;
    token.clear();
  };
  for (std::size_t i = 0; i < full.size(); ++i) {
    const char c = full[i];
    if (std::isalnum(static_cast<unsigned char>(c))) {
      token += c;
    } else if (c == ':' && i + 1 < full.size() && full[i + 1] == ':') {
      flush(false);  // a namespace or class qualifier
      ++i;
    } else {
      flush(true);
    }
  }
  flush(true);
  return out;
}

template <class Case>
std::string case_name() {
  if constexpr (requires { Case::kName; }) {
    return Case::kName;
  } else {
    return identifier_from_type_name(typeid(ModelOf<Case>).name());
  }
}

/// The test-name generator of the typed suite.
struct CaseNames {
  template <class T>
  static std::string GetName(int) {
    return case_name<CaseOf<T>>();
  }
};

// ---- the view -----------------------------------------------------------------------------------

/// The values of the cast<AutoDiff>() model at (q, v, t) (v constant), and the derivatives the
/// suite compares with G (q seeded with each unit direction in turn) and b (q seeded with v).
struct CastEvaluation {
  MatrixXd mass, bias, input, g, jacobian, bias_b, force_matrix, time_derivative;  ///< value parts
  MatrixXd dg_dq;   ///< ∂g/∂q from the derivative parts of g (m × n)
  VectorXd dgv_ds;  ///< d/ds G(q + s v) v (m; scleronomic models only, else empty)
};

/// A model seen through dynamic-size vectors. Optional members are empty std::functions.
struct ModelView {
  std::string name;
  int n = 0, m = 0, nu = 0;
  bool rheonomic = false;
  bool time_dependent_forces = false;
  double velocity_scale = 1.0;
  std::vector<VectorXd> poses;
  std::vector<double> times;

  std::function<MatrixXd(const VectorXd& q)> mass_matrix, input_matrix;
  std::function<VectorXd(const VectorXd& q, const VectorXd& v, double t)> bias_forces, constraint_bias;
  std::function<VectorXd(const VectorXd& q, double t)> constraints, constraint_time_derivative;
  std::function<MatrixXd(const VectorXd& q, double t)> constraint_jacobian, constraint_force_matrix;

  std::function<VectorXd(const VectorXd& q)> own_project_positions;                      ///< project_positions, if any
  std::function<VectorXd(const VectorXd& q, const VectorXd& v)> own_project_velocities;  ///< project_velocities, if any
  std::function<double(const VectorXd& q, const VectorXd& v)> own_kinetic_energy;        ///< kinetic_energy, if any
  std::function<CastEvaluation(const VectorXd& q, const VectorXd& v, double t)> cast;    ///< if castable

  std::function<double(const VectorXd& q)> potential;  ///< Π, if the case has an energy
  std::function<double(const VectorXd& q, const VectorXd& v)> nonconservative_power;
  std::string no_energy_reason;
};

namespace detail {
template <int N>
Vector<double, N> fixed(const VectorXd& x) {
  return Vector<double, N>(x);
}
template <class Derived>
MatrixXd values_of(const Eigen::MatrixBase<Derived>& x) {
  MatrixXd out(x.rows(), x.cols());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index j = 0; j < x.cols(); ++j) out(i, j) = x(i, j).value();
  }
  return out;
}
}  // namespace detail

template <class Case>
ModelView make_view() {
  using Model = ModelOf<Case>;
  constexpr int n = Model::kNumCoordinates, m = Model::kNumConstraints, nu = Model::kNumInputs;
  using Q = Vector<double, n>;
  static_assert(daectl::check_constrained_model<Model>());
  using detail::fixed;
  const auto model = std::make_shared<const Model>(Case::model());

  ModelView view;
  view.name = case_name<Case>();
  view.n = n;
  view.m = m;
  view.nu = nu;
  view.rheonomic = daectl::kHasTimeDependentConstraints<Model>;
  view.time_dependent_forces = daectl::HasTimeDependentForces<Model>;
  if constexpr (requires { Case::kVelocityScale; }) view.velocity_scale = Case::kVelocityScale;
  for (const Q& q : Case::poses(*model)) view.poses.emplace_back(q);
  if constexpr (requires { Case::times(); }) {
    view.times = Case::times();
  } else {
    view.times = {0.0, 0.37, 1.3};
  }
  if (!view.rheonomic) view.times = {0.0};

  view.mass_matrix = [model](const VectorXd& q) -> MatrixXd { return model->mass_matrix(fixed<n>(q)); };
  view.input_matrix = [model](const VectorXd& q) -> MatrixXd { return model->input_matrix(fixed<n>(q)); };
  view.bias_forces = [model](const VectorXd& q, const VectorXd& v, double t) -> VectorXd {
    return daectl::bias_forces(*model, fixed<n>(q), fixed<n>(v), t);
  };
  view.constraints = [model](const VectorXd& q, double t) -> VectorXd { return daectl::constraint_values(*model, fixed<n>(q), t); };
  view.constraint_jacobian = [model](const VectorXd& q, double t) -> MatrixXd {
    return daectl::constraint_jacobian(*model, fixed<n>(q), t);
  };
  view.constraint_time_derivative = [model](const VectorXd& q, double t) -> VectorXd {
    return daectl::constraint_time_derivative(*model, fixed<n>(q), t);
  };
  view.constraint_bias = [model](const VectorXd& q, const VectorXd& v, double t) -> VectorXd {
    return daectl::constraint_bias(*model, fixed<n>(q), fixed<n>(v), t);
  };
  view.constraint_force_matrix = [model](const VectorXd& q, double t) -> MatrixXd {
    return daectl::constraint_force_matrix(*model, fixed<n>(q), t);
  };

  if constexpr (daectl::HasPositionProjection<Model>) {
    view.own_project_positions = [model](const VectorXd& q) -> VectorXd { return model->project_positions(fixed<n>(q)); };
  }
  if constexpr (daectl::HasVelocityProjection<Model>) {
    view.own_project_velocities = [model](const VectorXd& q, const VectorXd& v) -> VectorXd {
      return model->project_velocities(fixed<n>(q), fixed<n>(v));
    };
  }
  if constexpr (requires(const Model& mm, const Q& q) {
                  { mm.kinetic_energy(q, q) } -> std::convertible_to<double>;
                }) {
    view.own_kinetic_energy = [model](const VectorXd& q, const VectorXd& v) -> double {
      return model->kinetic_energy(fixed<n>(q), fixed<n>(v));
    };
  }

  if constexpr (requires(const Q& q) { Case::potential(*model, q); }) {
    view.potential = [model](const VectorXd& q) -> double { return Case::potential(*model, fixed<n>(q)); };
  } else if constexpr (requires(const Q& q) {
                         { model->potential_energy(q) } -> std::convertible_to<double>;
                       }) {
    view.potential = [model](const VectorXd& q) -> double { return model->potential_energy(fixed<n>(q)); };
  } else {
    static_assert(requires { Case::kNoEnergyReason; }, "give the case a potential(model, q) or a kNoEnergyReason");
    view.no_energy_reason = Case::kNoEnergyReason;
  }
  if constexpr (requires(const Q& q) { Case::nonconservative_power(*model, q, q); }) {
    view.nonconservative_power = [model](const VectorXd& q, const VectorXd& v) -> double {
      return Case::nonconservative_power(*model, fixed<n>(q), fixed<n>(v));
    };
  } else {
    view.nonconservative_power = [](const VectorXd&, const VectorXd&) { return 0.0; };
  }

  // One derivative direction at a time: the same AutoDiff scalar for every model, so that its
  // expression templates are instantiated once (a derivative vector of size n would make every
  // model's AutoDiff arithmetic a new set of types; n evaluations cost nothing at run time).
  using Ad = Eigen::AutoDiffScalar<Vector<double, 1>>;
  if constexpr (daectl::CastableModel<Model, Ad>) {
    view.cast = [model](const VectorXd& qx, const VectorXd& vx, double t) -> CastEvaluation {
      using detail::values_of;
      const auto ad_model = model->template cast<Ad>();
      static_assert(daectl::ConstrainedModel<std::remove_cvref_t<decltype(ad_model)>>);
      /// q + s d as AutoDiff in s, and a constant v.
      const auto along = [&](const Vector<double, n>& d) {
        Vector<Ad, n> q;
        for (int k = 0; k < n; ++k) q(k) = Ad(qx(k), Vector<double, 1>(d(k)));
        return q;
      };
      Vector<Ad, n> v;
      for (int k = 0; k < n; ++k) v(k) = Ad(vx(k), Vector<double, 1>::Zero());
      const Vector<Ad, n> q = along(Vector<double, n>::Zero());
      CastEvaluation out;
      out.mass = values_of(ad_model.mass_matrix(q));
      out.bias = values_of(daectl::bias_forces(ad_model, q, v, t));
      out.input = values_of(ad_model.input_matrix(q));
      out.g = values_of(daectl::constraint_values(ad_model, q, t));
      out.jacobian = values_of(daectl::constraint_jacobian(ad_model, q, t));
      out.bias_b = values_of(daectl::constraint_bias(ad_model, q, v, t));
      out.force_matrix = values_of(daectl::constraint_force_matrix(ad_model, q, t));
      out.time_derivative = values_of(daectl::constraint_time_derivative(ad_model, q, t));
      out.dg_dq.resize(m, n);
      for (int j = 0; j < n; ++j) {
        const Vector<Ad, m> g = daectl::constraint_values(ad_model, along(Vector<double, n>::Unit(j)), t);
        for (int i = 0; i < m; ++i) out.dg_dq(i, j) = g(i).derivatives()(0);
      }
      if constexpr (!daectl::kHasTimeDependentConstraints<Model>) {
        const Vector<Ad, m> gv = daectl::constraint_jacobian(ad_model, along(fixed<n>(vx)), t) * v;
        out.dgv_ds.resize(m);
        for (int i = 0; i < m; ++i) out.dgv_ds(i) = gv(i).derivatives()(0);
      }
      return out;
    };
  }
  return view;
}

}  // namespace daectl_conformance
