function s = flexarm_set_trim(s)
%FLEXARM_SET_TRIM  S without the spaces, tabs and line breaks around it: what --set ignores
%   around KEY and VALUE (spec/CLI.md), and nothing else (internal).
s = regexprep(s, '^[ \t\r\n]+|[ \t\r\n]+$', '');
end
