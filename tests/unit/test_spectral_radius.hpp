// Spectral radius of a dense column-major n x n matrix held by every rank (the frozen-step
// operators): rank 0 alone takes the eigenvalues and broadcasts the result, so a 2-rank test does
// not solve the same dense eigenproblem twice. LAPACK's dgeev (a dependency of petsc-dev) rather
// than Eigen's EigenSolver: its blocked Hessenberg reduction and multishift QR take 24 s at
// n = 2128 where Eigen takes 77 s, with the same radius to 1e-14, and these solves dominate the suite.
#pragma once
#include <petscsys.h>
#include <petscblaslapack.h>
#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>
#include <vector>

inline double SpectralRadius(const std::vector<double> &m, PetscInt n)
{
  int    rank = 0;
  double rho  = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank == 0) {
    std::vector<PetscScalar> a(m.begin(), m.end()), wr(n), wi(n), work(1);
    PetscBLASInt             bn = 0, one = 1, lwork = -1, info = 0;
    PetscScalar              dummy = 0;
    EXPECT_EQ(PetscBLASIntCast(n, &bn), 0);
    LAPACKgeev_("N", "N", &bn, a.data(), &bn, wr.data(), wi.data(), &dummy, &one, &dummy, &one, work.data(), &lwork, &info);
    EXPECT_EQ(PetscBLASIntCast((PetscInt)work[0], &lwork), 0);
    work.resize(lwork);
    LAPACKgeev_("N", "N", &bn, a.data(), &bn, wr.data(), wi.data(), &dummy, &one, &dummy, &one, work.data(), &lwork, &info);
    EXPECT_EQ(info, 0) << "dgeev failed to converge";
    for (PetscInt i = 0; i < n; ++i) rho = std::max(rho, std::hypot(wr[i], wi[i]));
  }
  EXPECT_EQ(MPI_Bcast(&rho, 1, MPI_DOUBLE, 0, PETSC_COMM_WORLD), MPI_SUCCESS);
  return rho;
}
