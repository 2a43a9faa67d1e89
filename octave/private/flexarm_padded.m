function lim = flexarm_padded(v)
%FLEXARM_PADDED  Axis limits around the finite values of V with a 10% margin (internal).
v = v(isfinite(v));
if isempty(v)
    lim = [-1, 1];
    return;
end
lo = min(v);
hi = max(v);
m = 0.1 * (hi - lo);
if m == 0
    m = max(0.1 * abs(hi), 1e-3);
end
lim = [lo - m, hi + m];
end
