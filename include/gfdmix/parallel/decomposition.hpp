// Spatial decomposition: a background grid of cells no smaller than the kernel support, cells
// assigned to ranks by a METIS k-way partition weighted by particle counts.
#pragma once
#include <gfdmix/particles/particle_set.hpp>
#include <array>
#include <vector>

namespace gfdmix {

template <int Dim>
class Decomposition {
public:
  // box must contain every particle (walls and dummies included) for the whole run.
  PetscErrorCode setUp(MPI_Comm comm, const Box<Dim> &box, PetscReal support);
  // Repartitions the cells from the current owned particles. Collective.
  PetscErrorCode balance(const ParticleSet<Dim> &ps);

  int cellOf(const Point<Dim> &x) const;
  int rankOfCell(int c) const { return cellRank_[c]; }
  int rankOf(const Point<Dim> &x) const { return cellRank_[cellOf(x)]; }
  // Other ranks owning a cell within `radius` of x (radius <= cell width).
  void ranksNear(const Point<Dim> &x, PetscReal radius, std::vector<int> &ranks) const;

  MPI_Comm comm() const { return comm_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  int numCells() const { return ncellTotal_; }
  const Box<Dim> &box() const { return box_; }

private:
  std::array<int, Dim> cellCoord(int c) const;
  int cellIndex(const std::array<int, Dim> &ic) const;
  PetscErrorCode partition(const std::vector<int> &counts);

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  Box<Dim> box_;
  std::array<int, Dim> ncell_{};
  Point<Dim> width_;
  int ncellTotal_ = 0;
  std::vector<int> cellRank_;
};

// Largest owned count over the mean, minus 1 (0 = perfect balance). Collective.
template <int Dim>
PetscErrorCode ParticleImbalance(MPI_Comm comm, const ParticleSet<Dim> &ps, PetscReal *imbalance);

} // namespace gfdmix
