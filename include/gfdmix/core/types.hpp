// Basic types shared by every gfdmix module: points, particle kinds, the spatial box.
#pragma once
#include <Eigen/Dense>
#include <gfdmix/core/petsc_compat.hpp>

namespace gfdmix {

template <int Dim>
using Point = Eigen::Matrix<double, Dim, 1>;

template <int Dim>
using Tensor = Eigen::Matrix<double, Dim, Dim>;

// What a particle is. Fluid particles move; wall particles sit on a boundary and carry its
// velocity; dummy particles fill the kernel support behind a wall. Neither of the last two moves.
enum class Kind : int { Fluid = 0, Wall = 1, Dummy = 2 };

inline bool isFluid(int k) { return k == static_cast<int>(Kind::Fluid); }

// Axis-aligned box [lo, hi].
template <int Dim>
struct Box {
  Point<Dim> lo = Point<Dim>::Zero();
  Point<Dim> hi = Point<Dim>::Ones();
  bool contains(const Point<Dim> &x) const
  {
    return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
  }
};

} // namespace gfdmix
