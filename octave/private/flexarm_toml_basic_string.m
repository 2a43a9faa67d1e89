function [v, pos] = flexarm_toml_basic_string(s, pos)
%FLEXARM_TOML_BASIC_STRING  A TOML "basic" string at S(POS), escapes decoded (internal).
v = blanks(0);
k = pos + 1;
while true
    if k > numel(s) || s(k) == sprintf('\n')
        error('flexarm:toml', 'unterminated string');
    end
    c = s(k);
    if c == '"'
        pos = k + 1;
        return;
    end
    if c ~= '\'
        v(end + 1) = c; %#ok<AGROW>
        k = k + 1;
        continue;
    end
    if k + 1 > numel(s)
        error('flexarm:toml', 'unterminated string');
    end
    e = s(k + 1);
    n = 0;
    switch e
        case '"', v(end + 1) = '"';
        case '\', v(end + 1) = '\';
        case 'b', v(end + 1) = char(8);
        case 'f', v(end + 1) = char(12);
        case 'n', v(end + 1) = char(10);
        case 'r', v(end + 1) = char(13);
        case 't', v(end + 1) = char(9);
        case 'u', n = 4;
        case 'U', n = 8;
        otherwise
            error('flexarm:toml', 'invalid escape');
    end
    if n > 0
        hex = s(k + 2:min(end, k + 1 + n));
        if numel(hex) ~= n || ~all(ismember(hex, '0123456789abcdefABCDEF'))
            error('flexarm:toml', 'invalid escape');
        end
        cp = hex2dec(hex);
        if (cp >= 55296 && cp <= 57343) || cp > 1114111
            error('flexarm:toml', 'invalid escape');   % a surrogate or beyond Unicode: no scalar value
        end
        v = [v flexarm_utf8(cp)]; %#ok<AGROW>
    end
    k = k + 2 + n;
end
end
