function v = flexarm_set_value(text, key)
%FLEXARM_SET_VALUE  A --set VALUE by the ports' rule of spec/CLI.md (internal).
%   V = FLEXARM_SET_VALUE(TEXT, KEY): true or false, a JSON number, a JSON string, a
%   'single-quoted' string (no quote or line break inside), or a JSON array of these
%   (a 1xN cell); any other TEXT that starts with a quote, a bracket or a brace is an error
%   of KEY; anything else is the bare string. V has the form of FLEXARM_JSON_PARSE.
num = '-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?';
str = '"(?:[^"\\\x00-\x1f]|\\["\\/bfnrt]|\\u[0-9a-fA-F]{4})*"';
item = ['(?:' num '|' str '|true|false)'];
if any(strcmp(text, {'true', 'false'}))
    v = strcmp(text, 'true');
elseif ~isempty(regexp(text, ['^' num '$'], 'once'))
    v = flexarm_number_literal(key, text);
elseif ~isempty(regexp(text, ['^' str '$'], 'once'))
    v = decode(text, key);
elseif ~isempty(regexp(text, ['^\[[ \t\r\n]*(?:' item '[ \t\r\n]*(?:,[ \t\r\n]*' item '[ \t\r\n]*)*)?\]$'], 'once'))
    items = regexp(text(2:end - 1), item, 'match');
    v = cell(1, numel(items));
    for i = 1:numel(items)
        v{i} = flexarm_set_value(items{i}, key);
    end
elseif ~isempty(regexp(text, '^''[^''\r\n]*''$', 'once'))
    v = text(2:end - 1);
elseif ~isempty(text) && any(text(1) == '"''[{')
    refuse(text, key);
else
    v = text;
end
end

function s = decode(text, key)
% jsondecode unescapes, and refuses an escape of half a surrogate pair ("\ud800")
try
    s = jsondecode(text);
catch
    refuse(text, key);
end
end

function refuse(text, key)
flexarm_invalid(key, sprintf(['a --set value here is a number, true, false, a "string", ' ...
    'a ''string'' or a flat list of them (got %s)'], regexprep(text, '[\r\n]+', ' ')));
end
