function sc = flexarm_set(sc, key, value)
%FLEXARM_SET  Override one key of a scenario by its dotted path (the --set of spec/CLI.md).
%   SC = FLEXARM_SET(SC, 'plant.stiffness', 10)
%   SC = FLEXARM_SET(SC, 'reference.amplitudes', [0.1, 2])
%   SC = FLEXARM_SET(SC, 'sim.t_final', '0.1')    % text is read as a --set value
%   SC = FLEXARM_SET(SC, 'name', 'my_run')        % a bare word stays text
%
%   KEY is SECTION.KEY or a top-level key (name, description); spaces, tabs and line
%   breaks around it (and around VALUE) are ignored. A whole section cannot be set
%   ('plant: set one key, such as plant.stiffness'); any other form is 'KEY: must be a key such as plant.stiffness or
%   name'; an unknown key is 'KEY: unknown key'. A text VALUE is read by the ports' rule
%   of spec/CLI.md: a number (10, 1e-3), true or false, a "string" or a 'string', a flat
%   list ([0.05, 2.0]); another value that starts with a quote, a bracket or a brace is an
%   error of KEY; other text is the bare string, so '10 abc' for a number key is 'must be a
%   number (got '10 abc')'. The value
%   must have the key's type (a number, a list of numbers, a string); ranges and
%   cross-field rules are checked by FLEXARM_VALIDATE. A core-profile key (schema
%   "x-profile": "core") is accepted at its default only and not stored.
%   Errors have the identifier 'flexarm:invalid'.

if ~ischar(key)
    flexarm_invalid('--set', 'the key must be text such as plant.stiffness');
end
key = flexarm_set_trim(key);
if isempty(key)
    flexarm_invalid('--set', 'must name a key such as plant.stiffness or name');
end
defaults = flexarm_default_scenario();
schema = flexarm_schema();
parts = strsplit(key, '.');
entry = [];
if numel(parts) == 1
    if (isfield(defaults, key) && isstruct(defaults.(key))) || any(strcmp(schema.sections, key))
        flexarm_invalid(key, sprintf('set one key, such as %s', flexarm_example_key(key, defaults, schema)));
    end
    if ~isfield(defaults, key)
        entry = flexarm_schema_key(schema, key);
        if isempty(entry) || ~entry.core
            flexarm_invalid(key, 'must be a key such as plant.stiffness or name');
        end
    end
elseif numel(parts) == 2 && ~isempty(parts{1}) && ~isempty(parts{2})
    if ~(isfield(defaults, parts{1}) && isstruct(defaults.(parts{1})) && isfield(defaults.(parts{1}), parts{2}))
        entry = flexarm_schema_key(schema, key);
        if isempty(entry) || ~entry.core
            flexarm_unknown_key(key);
        end
    end
else
    flexarm_invalid(key, 'must be a key such as plant.stiffness or name');
end

if ischar(value)
    text = flexarm_set_trim(value);
    raw = flexarm_set_value(text, key);
else
    raw = flexarm_to_raw(value);   % numeric scalar: a number; other numeric arrays: a list
end
if ~isempty(entry)
    flexarm_core_check(entry, raw);
    return;
end
if numel(parts) == 1
    sc.(key) = flexarm_typed(key, raw, defaults.(key));
else
    sc.(parts{1}).(parts{2}) = flexarm_typed(key, raw, defaults.(parts{1}).(parts{2}));
end
end
