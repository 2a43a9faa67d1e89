function [v, pos] = flexarm_toml_at(s, pos, key)
%FLEXARM_TOML_AT  Parse the TOML value that starts at S(POS); POS moves past it (internal).
%   A syntax error throws 'flexarm:toml' (caught by FLEXARM_TOML_VALUE).
if pos > numel(s)
    error('flexarm:toml', 'value expected');
end
c = s(pos);
rest = s(pos:end);
if strncmp(rest, '"""', 3) || strncmp(rest, "'''", 3)
    [v, pos] = flexarm_toml_multiline(s, pos);
elseif c == '"'
    [v, pos] = flexarm_toml_basic_string(s, pos);
elseif c == ''''
    j = find(s(pos + 1:end) == '''', 1);
    if isempty(j)
        error('flexarm:toml', 'unterminated string');
    end
    v = s(pos + 1:pos + j - 1);
    if any(v == sprintf('\n'))
        error('flexarm:toml', 'newline in a string');
    end
    pos = pos + j + 1;
elseif c == '['
    v = cell(1, 0);
    pos = flexarm_toml_skip(s, pos + 1, true);
    while pos <= numel(s) && s(pos) ~= ']'
        [x, pos] = flexarm_toml_at(s, pos, key);
        v{end + 1} = x; %#ok<AGROW>
        pos = flexarm_toml_skip(s, pos, true);
        if pos <= numel(s) && s(pos) == ','
            pos = flexarm_toml_skip(s, pos + 1, true);
        elseif pos > numel(s) || s(pos) ~= ']'
            error('flexarm:toml', 'expected , or ]');
        end
    end
    if pos > numel(s)
        error('flexarm:toml', 'unterminated array');
    end
    pos = pos + 1;
elseif c == '{'
    v = struct();
    v.json_keys = {};
    v.json_values = {};
    pos = flexarm_toml_skip(s, pos + 1, false);
    if pos <= numel(s) && s(pos) == '}'
        pos = pos + 1;
        return;
    end
    while true
        tok = regexp(s(pos:end), '^(?:[A-Za-z0-9_-]+|"[^"\n]*"|''[^''\n]*'')(?:[ \t]*\.[ \t]*(?:[A-Za-z0-9_-]+|"[^"\n]*"|''[^''\n]*''))*', 'match', 'once');
        if isempty(tok)
            error('flexarm:toml', 'key expected');
        end
        pos = flexarm_toml_skip(s, pos + numel(tok), false);
        if pos > numel(s) || s(pos) ~= '='
            error('flexarm:toml', '= expected');
        end
        pos = flexarm_toml_skip(s, pos + 1, false);
        [x, pos] = flexarm_toml_at(s, pos, key);
        % a key given twice makes no TOML value (the key as written, quotes and blanks aside)
        name = regexprep(regexprep(tok, '[ \t]*\.[ \t]*', '.'), '"([^"]*)"|''([^'']*)''', '$1$2');
        if any(strcmp(regexprep(regexprep(v.json_keys, '[ \t]*\.[ \t]*', '.'), '"([^"]*)"|''([^'']*)''', '$1$2'), name))
            error('flexarm:toml', 'duplicate key');
        end
        v.json_keys{end + 1} = tok;
        v.json_values{end + 1} = x;
        pos = flexarm_toml_skip(s, pos, false);
        if pos <= numel(s) && s(pos) == ','
            pos = flexarm_toml_skip(s, pos + 1, false);
        elseif pos <= numel(s) && s(pos) == '}'
            pos = pos + 1;
            return;
        else
            error('flexarm:toml', 'expected , or }');
        end
    end
elseif strncmp(rest, 'true', 4) && flexarm_toml_ends(s, pos + 4)
    v = true;
    pos = pos + 4;
elseif strncmp(rest, 'false', 5) && flexarm_toml_ends(s, pos + 5)
    v = false;
    pos = pos + 5;
else
    [d, after] = flexarm_toml_datetime(s, pos);
    if ~isempty(d)
        v = struct('toml_datetime', d);   % refused by FLEXARM_TOML_VALUE: no key takes a date
        pos = after;
    else
        [v, pos] = flexarm_toml_number(s, pos, key);
    end
end
end
