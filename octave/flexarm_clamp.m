function v = flexarm_clamp(v, low, high)
%FLEXARM_CLAMP  Clamp an estimate to [LOW, HIGH] after a step; NaN stays NaN.
%   V = FLEXARM_CLAMP(V, LOW, HIGH), elementwise. (min/max would turn NaN into a bound
%   and hide a divergence.)
v(v < low) = low;
v(v > high) = high;
end
