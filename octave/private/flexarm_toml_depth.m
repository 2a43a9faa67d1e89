function d = flexarm_toml_depth(s)
%FLEXARM_TOML_DEPTH  The most brackets and braces open at once in the TOML text S, outside
%   strings and comments (unbalanced ones count too), found without parsing (internal).
d = 0;
depth = 0;
i = 1;
n = numel(s);
while i <= n
    c = s(i);
    if c == '"' || c == ''''
        if i + 2 <= n && s(i + 1) == c && s(i + 2) == c
            j = strfind(s(i + 3:end), [c c c]);
            if isempty(j)
                i = n + 1;
            else
                i = i + 3 + j(1) + 2;
            end
            continue;
        end
        j = i + 1;
        while j <= n && s(j) ~= c && s(j) ~= sprintf('\n')
            if c == '"' && s(j) == '\'
                j = j + 2;
            else
                j = j + 1;
            end
        end
        i = j + 1;
        continue;
    end
    if c == '#'
        j = find(s(i:end) == sprintf('\n'), 1);
        if isempty(j)
            i = n + 1;
        else
            i = i + j;
        end
        continue;
    end
    if c == '[' || c == '{'
        depth = depth + 1;
        d = max(d, depth);
    elseif c == ']' || c == '}'
        depth = max(0, depth - 1);
    end
    i = i + 1;
end
end
