function sc = flexarm_apply_object(sc, obj, origin)
%FLEXARM_APPLY_OBJECT  Overlay a decoded JSON object (FLEXARM_JSON_PARSE) on the scenario SC (internal).
%   Keys of the one-joint profile are type-checked (FLEXARM_TYPED) and stored; keys
%   that spec/schema/scenario.schema.json marks "x-profile": "core" are accepted at
%   their default only (FLEXARM_CORE_CHECK) and not stored; any other key is unknown.
if ~flexarm_is_object(obj)
    flexarm_invalid(origin, ['must hold a JSON object of sections (got ' flexarm_describe(obj) ')']);
end
defaults = flexarm_default_scenario();
schema = flexarm_schema();
for i = 1:numel(obj.json_keys)
    k = obj.json_keys{i};
    v = obj.json_values{i};
    if isfield(defaults, k) && isstruct(defaults.(k))
        sc.(k) = flexarm_apply_section(sc.(k), defaults.(k), k, v, schema);
    elseif isfield(defaults, k)
        sc.(k) = flexarm_typed(k, v, defaults.(k));
    elseif any(strcmp(schema.sections, k))
        flexarm_apply_section(struct(), struct(), k, v, schema);
    else
        e = flexarm_schema_key(schema, k);
        if isempty(e) || ~e.core
            flexarm_unknown_key(k);
        end
        flexarm_core_check(e, v);
    end
end
end
