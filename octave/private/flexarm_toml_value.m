function [ok, v] = flexarm_toml_value(text, key)
%FLEXARM_TOML_VALUE  Read TEXT as one TOML value, as spec/CLI.md reads --set values (internal).
%   [OK, V] = FLEXARM_TOML_VALUE(TEXT, KEY): OK is false when TEXT is not a TOML value
%   (then the caller takes it as a bare string). V has the form of FLEXARM_JSON_PARSE:
%   numbers (integers, floats with '_' separators, 0x/0o/0b integers, inf and nan),
%   "basic" and 'literal' strings, true/false, arrays (1xN cell) and inline tables
%   (objects), multi-line strings; comments. A TOML date or time is read and refused (no key
%   takes one); a value nested deeper than the document 'v = TEXT' may be (64 levels) is an
%   error of KEY.
%   A number that overflows a double or an integer above 2^53 in magnitude is the error
%   of spec/CLI.md for KEY.
ok = false;
v = [];
if 1 + flexarm_toml_depth(text) > 64   % as the document 'v = TEXT' would be
    flexarm_invalid(key, 'the value is nested deeper than 64 levels');
end
try
    [v, pos] = flexarm_toml_at(text, 1, key);
    % after the value only blanks, line breaks and comments (the document 'v = TEXT' holds v only)
    pos = flexarm_toml_skip(text, pos, true);
    if pos <= numel(text)
        v = [];
        return;
    end
    ok = true;
catch err
    if ~strcmp(err.identifier, 'flexarm:toml')
        rethrow(err);
    end
    v = [];
end
d = datetime_in(v);
if ok && ~isempty(d)
    flexarm_invalid(key, ['must be a number, a list or a string, not a TOML date or time (got ' d ')']);
end
end

function d = datetime_in(v)
% the first TOML date or time in a parsed value, '' if none
d = '';
if isstruct(v) && isfield(v, 'toml_datetime')
    d = v.toml_datetime;
elseif iscell(v)
    for i = 1:numel(v)
        d = datetime_in(v{i});
        if ~isempty(d)
            return;
        end
    end
elseif isstruct(v) && isfield(v, 'json_values')
    d = datetime_in(v.json_values);
end
end
