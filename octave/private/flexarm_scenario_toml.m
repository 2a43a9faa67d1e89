function text = flexarm_scenario_toml(sc)
%FLEXARM_SCENARIO_TOML  A resolved scenario as TOML text (internal): the top-level keys, then one
%   table per section, in the order of FLEXARM_SCENARIO_JSON. It reads back (with the Python and
%   Java tools' readers, or this tool's JSON form beside it) as the same scenario.
lines = {};
tables = {};
top = fieldnames(sc);
for i = 1:numel(top)
    v = sc.(top{i});
    if isstruct(v)
        tables{end + 1} = top{i}; %#ok<AGROW>
    else
        lines{end + 1} = sprintf('%s = %s', top{i}, toml_value(v)); %#ok<AGROW>
    end
end
for i = 1:numel(tables)
    v = sc.(tables{i});
    lines{end + 1} = ''; %#ok<AGROW>
    lines{end + 1} = sprintf('[%s]', tables{i}); %#ok<AGROW>
    sub = fieldnames(v);
    for j = 1:numel(sub)
        lines{end + 1} = sprintf('%s = %s', sub{j}, toml_value(v.(sub{j}))); %#ok<AGROW>
    end
end
text = sprintf('%s\n', lines{:});
end

function s = toml_value(v)
if ischar(v)
    % A JSON string is a TOML basic string but for DEL, which TOML wants escaped.
    s = strrep(flexarm_json_scalar(v), char(127), '\u007F');
elseif isnumeric(v) && isscalar(v)
    s = toml_number(v);
elseif isnumeric(v)
    parts = cell(1, numel(v));
    for k = 1:numel(v)
        parts{k} = toml_number(v(k));
    end
    s = ['[' strjoin(parts, ', ') ']'];
else
    error('flexarm:internal', 'no TOML form for a %s', class(v));
end
end

function s = toml_number(v)
if isnan(v)
    s = 'nan';
elseif isinf(v)
    s = 'inf';
    if v < 0
        s = '-inf';
    end
else
    s = flexarm_json_number(v);
end
end
