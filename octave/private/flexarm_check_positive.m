function v = flexarm_check_positive(key, v)
%FLEXARM_CHECK_POSITIVE  A finite number > 0 (internal).
v = flexarm_check_number(key, v);
if ~(v > 0)
    flexarm_invalid(key, ['must be > 0 (got ' flexarm_fmt(v) ')']);
end
end
