function v = flexarm_check_number(key, v)
%FLEXARM_CHECK_NUMBER  A finite real scalar (integers accepted; booleans, text, lists rejected) (internal).
if ~(isnumeric(v) && isreal(v) && isscalar(v))
    if isnumeric(v) && ~isscalar(v)
        flexarm_invalid(key, sprintf('must be a number (got a list of %d)', numel(v)));
    end
    flexarm_invalid(key, ['must be a number (got ' flexarm_fmt(v) ')']);
end
v = double(v);
if ~isfinite(v)
    flexarm_invalid(key, ['must be a finite number (got ' flexarm_fmt(v) ')']);
end
end
