function [v, pos] = flexarm_toml_datetime(s, pos)
%FLEXARM_TOML_DATETIME  A TOML date, time or date-time at S(POS), if one starts there (internal).
%   V is the literal's text when one does (the caller refuses it: no scenario key takes a
%   date), else empty; POS moves past it. The forms of TOML 1.0: YYYY-MM-DD, HH:MM:SS[.frac],
%   and YYYY-MM-DD[T ]HH:MM:SS[.frac][Z|+HH:MM]; a date or time out of range (1979-13-45) is
%   a syntax error ('flexarm:toml').
v = '';
rest = s(pos:end);
date = '(\d{4})-(\d{2})-(\d{2})';
time = '(\d{2}):(\d{2}):(\d{2})(?:\.\d+)?';
offset = '(?:[Zz]|[+-](\d{2}):(\d{2}))?';
tok = regexp(rest, ['^' date '[Tt ]' time offset], 'tokens', 'once');
m = regexp(rest, ['^' date '[Tt ]' time offset], 'match', 'once');
if isempty(m)
    tok = regexp(rest, ['^' date], 'tokens', 'once');
    m = regexp(rest, ['^' date], 'match', 'once');
    if isempty(m)
        t = regexp(rest, ['^' time], 'tokens', 'once');
        tok = [{'2000', '01', '01'}, t(:)'];
        m = regexp(rest, ['^' time], 'match', 'once');
    end
end
if isempty(m) || ~flexarm_toml_ends(s, pos + numel(m))
    return;
end
n = str2double(tok(:)');
n(isnan(n)) = 0;
n(end + 1:8) = 0;
y = n(1);
days = [31, 28 + (mod(y, 4) == 0 && (mod(y, 100) ~= 0 || mod(y, 400) == 0)), 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
if n(2) < 1 || n(2) > 12 || n(3) < 1 || n(3) > days(n(2)) || n(4) > 23 || n(5) > 59 || n(6) > 59 ...
        || n(7) > 23 || n(8) > 59
    error('flexarm:toml', 'not a date or time');
end
v = m;
pos = pos + numel(m);
end
