function sc = flexarm_set(sc, key, value)
%FLEXARM_SET  Override one key of a scenario by its dotted path.
%   SC = FLEXARM_SET(SC, 'plant.stiffness', 10)
%   SC = FLEXARM_SET(SC, 'reference.amplitudes', [0.1, 2])
%   SC = FLEXARM_SET(SC, 'sim.t_final', '0.1')   % text is parsed as a JSON number or list
%
%   An unknown key throws 'flexarm:invalid' ('plant.stifness: unknown key'). Text values
%   of keys other than name and description are parsed as JSON ('10', '[0.1,2]'); text
%   that is not JSON stays text, which FLEXARM_VALIDATE then rejects as not a number.
%   The value is not checked here: call FLEXARM_VALIDATE afterwards.

if ~ischar(key) || isempty(key)
    flexarm_invalid('--set', 'the key must be a dotted name such as plant.stiffness');
end
parts = strsplit(key, '.');
defaults = flexarm_default_scenario();
if numel(parts) == 1
    if ~isfield(defaults, key) || isstruct(defaults.(key))
        if isfield(defaults, key)
            flexarm_invalid(key, 'is a section; name one of its keys, e.g. plant.stiffness');
        end
        flexarm_invalid(key, 'unknown key');
    end
elseif numel(parts) == 2
    if ~isfield(defaults, parts{1}) || ~isstruct(defaults.(parts{1}))
        flexarm_invalid(key, 'unknown key');
    end
    if ~isfield(defaults.(parts{1}), parts{2})
        flexarm_invalid(key, 'unknown key');
    end
else
    flexarm_invalid(key, 'unknown key');
end

is_text_key = any(strcmp(key, {'name', 'description'}));
if ischar(value) && ~is_text_key
    text = strtrim(value);
    try
        value = jsondecode(text);
    catch
        value = text;
    end
end
value = flexarm_normalize(value);
if numel(parts) == 1
    sc.(key) = value;
else
    sc.(parts{1}).(parts{2}) = value;
end
end
