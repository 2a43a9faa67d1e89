function flexarm_unknown_key(key)
%FLEXARM_UNKNOWN_KEY  Raise 'KEY: unknown key' with the closest known key, as the Python tool words
%   it (internal): for a key of a known section the closest of that section's keys, else the
%   closest of every dotted and top-level key (and, for a key without a dot, the section names).
schema = flexarm_schema();
rule = 'unknown key';
if ~isempty(schema.keys)
    dotted = {schema.keys.dotted};
    sections = {schema.keys.section};
    dot = find(key == '.', 1);
    if ~isempty(dot) && any(strcmp(schema.sections, key(1:dot - 1)))
        section = key(1:dot - 1);
        c = flexarm_closest(key(dot + 1:end), {schema.keys(strcmp(sections, section)).name});
        if ~isempty(c)
            rule = [rule ' (did you mean ' section '.' c '?)'];
        end
    else
        names = dotted;
        if isempty(dot)
            names = [names, schema.sections(:)'];
        end
        rule = [rule flexarm_did_you_mean(key, names)];
    end
end
flexarm_invalid(key, rule);
end
