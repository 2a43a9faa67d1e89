function [v, pos] = flexarm_toml_multiline(s, pos)
%FLEXARM_TOML_MULTILINE  A TOML multi-line string at S(POS) ("""...""" or '''...'''), POS past it (internal).
%   A newline right after the opening quotes is dropped. In """ strings the escapes of basic
%   strings apply, and a backslash at the end of a line drops the line break and the blanks
%   after it. A string that does not end is a syntax error ('flexarm:toml').
q = s(pos);
body = pos + 3;
k = strfind(s(body:end), [q q q]);
if q == '"'
    % the first """ that no backslash escapes
    k = k(arrayfun(@(j) mod(numel(regexp(s(body:body + j - 2), '\\*$', 'match', 'once')), 2) == 0, k));
end
if isempty(k)
    error('flexarm:toml', 'unterminated string');
end
raw = s(body:body + k(1) - 2);
pos = body + k(1) + 2;
if strncmp(raw, sprintf('\r\n'), 2)
    raw = raw(3:end);
elseif strncmp(raw, sprintf('\n'), 1)
    raw = raw(2:end);
end
if q == ''''
    v = raw;
    return;
end
% a line-ending backslash: drop it, the line break and the blanks after it
raw = regexprep(raw, '\\[ \t]*\r?\n[ \t\r\n]*', '');
v = blanks(0);
k = 1;
while k <= numel(raw)
    c = raw(k);
    if c ~= '\'
        v(end + 1) = c; %#ok<AGROW>
        k = k + 1;
        continue;
    end
    if k + 1 > numel(raw)
        error('flexarm:toml', 'invalid escape');
    end
    n = 0;
    switch raw(k + 1)
        case '"', v(end + 1) = '"'; %#ok<AGROW>
        case '\', v(end + 1) = '\'; %#ok<AGROW>
        case 'b', v(end + 1) = char(8); %#ok<AGROW>
        case 'f', v(end + 1) = char(12); %#ok<AGROW>
        case 'n', v(end + 1) = char(10); %#ok<AGROW>
        case 'r', v(end + 1) = char(13); %#ok<AGROW>
        case 't', v(end + 1) = char(9); %#ok<AGROW>
        case 'u', n = 4;
        case 'U', n = 8;
        otherwise
            error('flexarm:toml', 'invalid escape');
    end
    if n > 0
        hex = raw(k + 2:min(end, k + 1 + n));
        if numel(hex) ~= n || ~all(ismember(hex, '0123456789abcdefABCDEF'))
            error('flexarm:toml', 'invalid escape');
        end
        cp = hex2dec(hex);
        if (cp >= 55296 && cp <= 57343) || cp > 1114111
            error('flexarm:toml', 'invalid escape');
        end
        v = [v flexarm_utf8(cp)]; %#ok<AGROW>
    end
    k = k + 2 + n;
end
end
