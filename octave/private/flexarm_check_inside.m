function v = flexarm_check_inside(key, v, b, bounds)
%FLEXARM_CHECK_INSIDE  A number inside the interval B, named BOUNDS in the message (internal).
v = flexarm_check_number(key, v);
if v < b(1) || v > b(2)
    flexarm_invalid(key, ['must lie in ' bounds ' = ' flexarm_fmt(b) ' (got ' flexarm_fmt(v) ')']);
end
end
