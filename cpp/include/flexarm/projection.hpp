// Parameter projection (lesson §5, §9): keep an estimate inside [low, high].
#pragma once

#include <algorithm>

namespace flexarm {

/// The update `rate` unless it would push `value` further out of [low, high], then 0.
template <typename Scalar = double>
Scalar projection(Scalar value, Scalar rate, double low, double high) {
    if ((value <= low && rate < 0) || (value >= high && rate > 0)) return Scalar(0);
    return rate;
}

/// Clamp applied to each estimate after every RK4 step.
template <typename Scalar = double>
Scalar clamp_estimate(Scalar value, double low, double high) {
    return std::min<Scalar>(std::max<Scalar>(value, Scalar(low)), Scalar(high));
}

}  // namespace flexarm
