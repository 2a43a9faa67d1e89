function v = flexarm_normalize(v)
%FLEXARM_NORMALIZE  Canonical form of a decoded scenario value (internal).
%   jsondecode turns [] into a 0x0 double and numeric arrays into column vectors:
%   numeric vectors become row vectors, empty numeric becomes zeros(1,0), integer
%   classes become double. Strings, booleans, cells and structs are left alone so
%   that flexarm_validate can name what they are.
if isnumeric(v)
    if isempty(v)
        v = zeros(1, 0);
    elseif isvector(v)
        v = reshape(double(v), 1, []);
    else
        v = double(v);
    end
elseif iscell(v) && isempty(v)
    v = zeros(1, 0);
end
end
