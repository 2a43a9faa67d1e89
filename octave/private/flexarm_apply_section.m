function sec = flexarm_apply_section(sec, defaults, name, v, schema)
%FLEXARM_APPLY_SECTION  Overlay the decoded object V on section NAME of a scenario (internal).
if ~flexarm_is_object(v)
    flexarm_invalid(name, ['must be an object of keys (got ' flexarm_describe(v) ')']);
end
for j = 1:numel(v.json_keys)
    k = v.json_keys{j};
    dotted = [name '.' k];
    if isfield(defaults, k)
        sec.(k) = flexarm_typed(dotted, v.json_values{j}, defaults.(k));
    else
        e = flexarm_schema_key(schema, dotted);
        if isempty(e) || ~e.core
            flexarm_unknown_key(dotted);
        end
        flexarm_core_check(e, v.json_values{j});
    end
end
end
