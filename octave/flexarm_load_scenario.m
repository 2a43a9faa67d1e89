function sc = flexarm_load_scenario(src)
%FLEXARM_LOAD_SCENARIO  Read a JSON scenario and overlay it over the defaults.
%   SC = FLEXARM_LOAD_SCENARIO(FILE) reads FILE (JSON, e.g. spec/scenarios/json/*.json).
%   SC = FLEXARM_LOAD_SCENARIO(TEXT) parses TEXT when it starts with '{'.
%   SC = FLEXARM_LOAD_SCENARIO(PARTIAL) overlays an already decoded struct.
%   SC = FLEXARM_LOAD_SCENARIO() returns the defaults.
%
%   Every absent key takes its default; an unknown key is an error (identifier
%   'flexarm:invalid', message 'plant.link_inertai: unknown key'). Lists become row
%   vectors. The result is not yet validated: apply overrides with FLEXARM_SET, then
%   call FLEXARM_VALIDATE (FLEXARM_SIMULATE validates too).

sc = flexarm_default_scenario();
if nargin < 1 || isempty(src)
    return;
end
if ischar(src)
    text = strtrim(src);
    origin = 'scenario';
    if isempty(text) || text(1) ~= '{'
        origin = src;
        if exist(src, 'file') ~= 2
            error('flexarm:io', '%s: no such scenario file', src);
        end
        text = fileread(src);
    end
    try
        if exist('OCTAVE_VERSION', 'builtin')
            % Keep keys verbatim so that 'link-inertia' is reported, not renamed.
            partial = jsondecode(text, 'makeValidName', false);
        else
            partial = jsondecode(text);
        end
    catch err
        error('flexarm:invalid', '%s: not valid JSON (%s)', origin, err.message);
    end
    if ~exist('OCTAVE_VERSION', 'builtin')
        % MATLAB's jsondecode renames keys that are not identifiers: refuse them here.
        raw = flexarm_json_keys(text);
        for i = 1:numel(raw)
            if ~isvarname(raw{i})
                flexarm_invalid(raw{i}, 'unknown key');
            end
        end
    end
elseif isstruct(src)
    partial = src;
else
    error('flexarm:invalid', 'scenario: must be a JSON object, a file name or a struct');
end
if ~(isstruct(partial) && isscalar(partial))
    flexarm_invalid('scenario', 'must be a JSON object (a table of sections)');
end

keys = fieldnames(partial);
for i = 1:numel(keys)
    key = keys{i};
    value = partial.(key);
    if ~isfield(sc, key)
        flexarm_invalid(key, 'unknown key');
    end
    if isstruct(sc.(key))
        if ~(isstruct(value) && isscalar(value))
            flexarm_invalid(key, ['must be an object of keys (got ' flexarm_fmt(value) ')']);
        end
        sub = fieldnames(value);
        for j = 1:numel(sub)
            if ~isfield(sc.(key), sub{j})
                flexarm_invalid([key '.' sub{j}], 'unknown key');
            end
            sc.(key).(sub{j}) = flexarm_normalize(value.(sub{j}));
        end
    else
        sc.(key) = flexarm_normalize(value);
    end
end
end
