// The dense decompositions the core needs, behind six small functions. Eigen's solvers are most of
// the core's compile time: g++ 12 spends about 25 s instantiating them in every translation unit that
// includes the core, whether it calls them or not. A program of many translation units defines
// FLEXARM_COMPILED_CORE and links their one compiled copy (cpp/src/compiled_core.cpp, the CMake target
// flexarm_compiled); every other program gets them inline, as the rest of the header-only core.
#pragma once

#include <Eigen/Core>

#if defined(FLEXARM_COMPILED_CORE) && !defined(FLEXARM_COMPILING_CORE)
#define FLEXARM_LINALG_DECLARED_ONLY 1
#define FLEXARM_LINALG
#elif defined(FLEXARM_COMPILED_CORE)
#define FLEXARM_LINALG  // compiled_core.cpp: the one out-of-line copy
#else
#define FLEXARM_LINALG inline
#endif

namespace flexarm::linalg {

/// The eigenvalues (ascending) and eigenvectors (the columns, in the same order, M-normalised) of
/// K v = lambda M v (K symmetric, M symmetric positive definite).
struct GeneralizedEigen {
    Eigen::VectorXd values;
    Eigen::MatrixXd vectors;
};

/// The eigenvalues of a real 4x4 matrix (Eigen's EigenSolver, in its order).
FLEXARM_LINALG Eigen::Vector4cd eigenvalues(const Eigen::Matrix4d& A);
/// The eigenvalues of the symmetric matrix A, ascending.
FLEXARM_LINALG Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& A);
/// The eigenvalues lambda of K v = lambda M v (K symmetric, M symmetric positive definite), ascending.
FLEXARM_LINALG Eigen::VectorXd generalized_eigenvalues(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M);
/// generalized_eigenvalues with the eigenvectors too.
FLEXARM_LINALG GeneralizedEigen generalized_eigen(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M);
/// X with A X = B, by LU decomposition with full pivoting.
FLEXARM_LINALG Eigen::Matrix4d solve(const Eigen::Matrix4d& A, const Eigen::Matrix4d& B);
/// The right singular vector of A's smallest singular value (a null vector of a singular A).
FLEXARM_LINALG Eigen::Vector4d null_vector(const Eigen::Matrix4d& A);

}  // namespace flexarm::linalg

#ifndef FLEXARM_LINALG_DECLARED_ONLY
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace flexarm::linalg {

FLEXARM_LINALG Eigen::Vector4cd eigenvalues(const Eigen::Matrix4d& A) { return Eigen::EigenSolver<Eigen::Matrix4d>(A, false).eigenvalues(); }

FLEXARM_LINALG Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& A) {
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues();
}

FLEXARM_LINALG Eigen::VectorXd generalized_eigenvalues(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
    return Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(K, M, Eigen::EigenvaluesOnly).eigenvalues();
}

FLEXARM_LINALG GeneralizedEigen generalized_eigen(const Eigen::MatrixXd& K, const Eigen::MatrixXd& M) {
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(K, M);
    return {es.eigenvalues(), es.eigenvectors()};
}

FLEXARM_LINALG Eigen::Matrix4d solve(const Eigen::Matrix4d& A, const Eigen::Matrix4d& B) { return A.fullPivLu().solve(B); }

FLEXARM_LINALG Eigen::Vector4d null_vector(const Eigen::Matrix4d& A) {
    return Eigen::JacobiSVD<Eigen::Matrix4d>(A, Eigen::ComputeFullV).matrixV().col(3);
}

}  // namespace flexarm::linalg
#endif
#undef FLEXARM_LINALG
#undef FLEXARM_LINALG_DECLARED_ONLY
