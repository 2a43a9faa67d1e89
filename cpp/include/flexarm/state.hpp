// The closed-loop state x = [q, q', theta, theta', J_hat, b_hat].
#pragma once

#include <array>
#include <cstddef>

namespace flexarm {

template <typename Scalar = double>
using State = std::array<Scalar, 6>;

/// Indices into State, named for the physics.
enum StateIndex : std::size_t { kQ = 0, kQDot = 1, kTheta = 2, kThetaDot = 3, kJHat = 4, kBHat = 5 };

}  // namespace flexarm
