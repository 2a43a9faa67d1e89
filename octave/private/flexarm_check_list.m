function v = flexarm_check_list(key, v, len)
%FLEXARM_CHECK_LIST  A list (row vector) of finite numbers; LEN >= 0 demands that many entries (internal).
if isnumeric(v) && isempty(v)
    v = zeros(1, 0);
end
if ~(isnumeric(v) && isreal(v) && (isvector(v) || isempty(v)))
    flexarm_invalid(key, ['must be a list of numbers (got ' flexarm_fmt(v) ')']);
end
v = reshape(double(v), 1, []);
if len >= 0 && numel(v) ~= len
    flexarm_invalid(key, sprintf('must have %d entries (got %d)', len, numel(v)));
end
bad = find(~isfinite(v), 1);
if ~isempty(bad)
    flexarm_invalid(key, sprintf('entries must be finite numbers (entry %d is %s)', bad, flexarm_fmt(v(bad))));
end
end
