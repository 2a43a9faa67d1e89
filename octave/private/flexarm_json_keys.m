function keys = flexarm_json_keys(text)
%FLEXARM_JSON_KEYS  The object keys of a JSON text, verbatim (internal).
%   MATLAB's jsondecode renames keys that are not identifiers ('link-inertia' becomes
%   'link_inertia'); this lists the keys as written so that such a key is reported as
%   unknown instead of being accepted under another name.
tokens = regexp(text, '"((?:[^"\\]|\\.)*)"\s*:', 'tokens');
keys = cellfun(@(t) t{1}, tokens, 'UniformOutput', false);
end
