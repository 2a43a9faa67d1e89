function b = flexarm_check_interval(key, b, strict_low)
%FLEXARM_CHECK_INTERVAL  A [min, max] interval; min > 0 when STRICT_LOW, else min >= 0 (internal).
b = flexarm_check_list(key, b, 2);
if strict_low && ~(b(1) > 0)
    flexarm_invalid(key, ['min must be > 0 (got ' flexarm_fmt(b(1)) ')']);
end
if ~strict_low && ~(b(1) >= 0)
    flexarm_invalid(key, ['min must be >= 0 (got ' flexarm_fmt(b(1)) ')']);
end
if b(1) > b(2)
    flexarm_invalid(key, ['min must be <= max (got ' flexarm_fmt(b) ')']);
end
end
