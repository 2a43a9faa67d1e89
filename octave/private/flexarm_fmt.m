function s = flexarm_fmt(v)
%FLEXARM_FMT  Shortest text that reads back as the same double (internal).
%   Numeric arrays become '[a, b, ...]'; other values a short description.
if ischar(v)
    s = ['''' v ''''];
elseif islogical(v)
    s = 'a boolean';
elseif isstruct(v)
    s = 'an object';
elseif iscell(v)
    s = sprintf('a list of %d mixed entries', numel(v));
elseif isnumeric(v) && isscalar(v)
    v = double(v);
    s = sprintf('%.15g', v);
    if ~(str2double(s) == v) && isfinite(v)
        s = sprintf('%.16g', v);
    end
    if ~(str2double(s) == v) && isfinite(v)
        s = sprintf('%.17g', v);
    end
elseif isnumeric(v)
    parts = cell(1, numel(v));
    for i = 1:numel(v)
        parts{i} = flexarm_fmt(v(i));
    end
    s = ['[' strjoin(parts, ', ') ']'];
else
    s = class(v);
end
end
