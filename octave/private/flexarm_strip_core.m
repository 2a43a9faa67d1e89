function sc = flexarm_strip_core(sc, defaults)
%FLEXARM_STRIP_CORE  Check and remove the core-profile keys of a scenario struct (internal).
%   A field of SC that is not a one-joint-profile key but a key (or section) marked
%   "x-profile": "core" in the schema is accepted at its default and removed; at any
%   other value it is an error. Other unknown fields are left for the caller to reject.
schema = flexarm_schema();
if isempty(schema.keys) || ~isstruct(sc)
    return;
end
top = fieldnames(sc);
for i = 1:numel(top)
    k = top{i};
    v = sc.(k);
    if isfield(defaults, k) && isstruct(defaults.(k))
        if isstruct(v) && isscalar(v)
            sub = fieldnames(v);
            for j = 1:numel(sub)
                if ~isfield(defaults.(k), sub{j})
                    e = flexarm_schema_key(schema, [k '.' sub{j}]);
                    if ~isempty(e) && e.core
                        flexarm_core_check(e, flexarm_to_raw(v.(sub{j})));
                        v = rmfield(v, sub{j});
                    end
                end
            end
            sc.(k) = v;
        end
    elseif ~isfield(defaults, k)
        s = find(strcmp(schema.sections, k), 1);
        e = flexarm_schema_key(schema, k);
        if ~isempty(s) && schema.core_sections(s)
            if ~(isstruct(v) && isscalar(v))
                flexarm_invalid(k, ['must be an object of keys (got ' flexarm_describe(flexarm_to_raw(v)) ')']);
            end
            sub = fieldnames(v);
            for j = 1:numel(sub)
                e = flexarm_schema_key(schema, [k '.' sub{j}]);
                if isempty(e)
                    flexarm_unknown_key([k '.' sub{j}]);
                end
                flexarm_core_check(e, flexarm_to_raw(v.(sub{j})));
            end
            sc = rmfield(sc, k);
        elseif ~isempty(e) && e.core
            flexarm_core_check(e, flexarm_to_raw(v));
            sc = rmfield(sc, k);
        end
    end
end
end
