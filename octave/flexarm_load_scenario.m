function sc = flexarm_load_scenario(src)
%FLEXARM_LOAD_SCENARIO  Read a JSON scenario and overlay it over the defaults.
%   SC = FLEXARM_LOAD_SCENARIO(FILE) reads FILE (JSON, e.g. spec/scenarios/json/*.json);
%        a name that is no file but a built-in scenario ('soft_joint') reads
%        spec/scenarios/json/NAME.json.
%   SC = FLEXARM_LOAD_SCENARIO(TEXT) parses TEXT when it starts with '{'.
%   SC = FLEXARM_LOAD_SCENARIO(PARTIAL) overlays an already decoded struct.
%   SC = FLEXARM_LOAD_SCENARIO() returns the defaults.
%
%   Every absent key takes its default; an unknown key is an error (identifier
%   'flexarm:invalid', message 'plant.link_inertai: unknown key'). Files and text follow
%   the reading rules of spec/CLI.md: a regular .json file (any letter case) of at most
%   1 MiB, strict JSON (no trailing content, no duplicate keys, at most 64 levels deep,
%   numbers that fit a double, integers up to 2^53), a number where a number belongs
%   (not a list of one), a flat list of numbers where a list belongs. Keys marked
%   "x-profile": "core" in spec/schema/scenario.schema.json are accepted at their
%   default only (this implementation runs the one-joint profile) and not kept.
%   Lists become row vectors. The result is not yet validated: apply overrides with
%   FLEXARM_SET, then call FLEXARM_VALIDATE (FLEXARM_SIMULATE validates too).

sc = flexarm_default_scenario();
if nargin < 1 || isempty(src)
    return;
end
if ischar(src)
    text = strtrim(src);
    if ~isempty(text) && text(1) == '{'
        origin = 'scenario';
    else
        origin = flexarm_find_scenario(src);
        text = flexarm_read_scenario_file(origin);
    end
    sc = flexarm_apply_object(sc, flexarm_json_parse(text, origin), origin);
    return;
end
if ~(isstruct(src) && isscalar(src))
    flexarm_invalid('scenario', 'must be a JSON object, a file name or a struct');
end
partial = flexarm_strip_core(src, sc);
keys = fieldnames(partial);
for i = 1:numel(keys)
    key = keys{i};
    value = partial.(key);
    if ~isfield(sc, key)
        flexarm_unknown_key(key);
    end
    if isstruct(sc.(key))
        if ~(isstruct(value) && isscalar(value))
            flexarm_invalid(key, ['must be an object of keys (got ' flexarm_fmt(value) ')']);
        end
        sub = fieldnames(value);
        for j = 1:numel(sub)
            if ~isfield(sc.(key), sub{j})
                flexarm_unknown_key([key '.' sub{j}]);
            end
            sc.(key).(sub{j}) = flexarm_normalize(value.(sub{j}));
        end
    else
        sc.(key) = flexarm_normalize(value);
    end
end
end
